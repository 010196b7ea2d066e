//! A recorded trajectory from Python, for the identification (`armdyn.identify`,
//! `Model.estimate_payload`): a CSV path in the layout `armdyn simulate` writes, or a mapping of
//! arrays; read into the library's `identify::Log` (missing q̇, q̈ differentiated there).

use crate::arrays::{entries, extract, shape_str};
use crate::errors::{invalid, value_error};
use armdyn::identify::Log;
use armdyn::Model;
use numpy::PyUntypedArrayMethods;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Rows of a `(N, nv)` array argument `log[key]`.
fn rows(
    log: &Bound<'_, PyAny>,
    arg: &str,
    key: &str,
    n: usize,
    samples: Option<usize>,
) -> PyResult<Vec<Vec<f64>>> {
    let name = format!("{arg}['{key}']");
    let a = extract(&name, &log.get_item(key)?)?;
    let shape = a.shape();
    if shape.len() != 2 || shape[1] != n || samples.is_some_and(|s| s != shape[0]) {
        let want = samples.map_or("N".to_string(), |s| s.to_string());
        return Err(invalid(format!("{name} has shape {}, expected ({want}, {n})", shape_str(shape))));
    }
    Ok(entries(&a).chunks(n).map(<[f64]>::to_vec).collect())
}

/// The log: a CSV path (str or os.PathLike, the layout `simulate` writes) or a mapping of arrays
/// `t` (N,), `q`, `tau` (N, nv) and optionally `qd`, `qdd` (N, nv).
pub fn read_log(py: Python<'_>, model: &Model, log: &Bound<'_, PyAny>) -> PyResult<Log> {
    read_log_named(py, model, log, "log")
}

/// [`read_log`] of an argument called `name` in messages (`log`, `validate`).
pub fn read_log_named(py: Python<'_>, model: &Model, log: &Bound<'_, PyAny>, name: &str) -> PyResult<Log> {
    if log.is_instance_of::<PyDict>() || log.hasattr("keys")? {
        let has = |k: &str| -> PyResult<bool> { log.call_method1("__contains__", (k,))?.extract() };
        for key in ["t", "q", "tau"] {
            if !has(key)? {
                return Err(invalid(format!(
                    "{name} has no '{key}': a log mapping needs t (N,), q and tau (N, nv), and may have qd, qdd"
                )));
            }
        }
        let t = extract(&format!("{name}['t']"), &log.get_item("t")?)?;
        if t.shape().len() != 1 {
            return Err(invalid(format!("{name}['t'] has shape {}, expected (N,)", shape_str(t.shape()))));
        }
        let t = entries(&t).into_owned();
        let n = model.nv();
        let q = rows(log, name, "q", n, Some(t.len()))?;
        let tau = rows(log, name, "tau", n, Some(t.len()))?;
        let qd = if has("qd")? { Some(rows(log, name, "qd", n, Some(t.len()))?) } else { None };
        let qdd = if has("qdd")? { Some(rows(log, name, "qdd", n, Some(t.len()))?) } else { None };
        return Log::from_samples(name, model, t, q, qd, qdd, tau).map_err(value_error);
    }
    let not_a_log = || {
        let kind = log.get_type().name().map(|n| n.to_string()).unwrap_or_default();
        pyo3::exceptions::PyTypeError::new_err(format!(
            "{name} must be a CSV path (str or os.PathLike) or a mapping of arrays, not {kind}"
        ))
    };
    let path = py.import("os")?.getattr("fsdecode")?.call1((log,)).map_err(|_| not_a_log())?;
    let path: String = path.extract().map_err(|_| not_a_log())?;
    let text = std::fs::read_to_string(&path).map_err(|e| {
        value_error(armdyn::Error::Io { path: path.clone(), kind: e.kind(), message: e.to_string() })
    })?;
    Log::from_csv(&text, &path, model).map_err(value_error)
}
