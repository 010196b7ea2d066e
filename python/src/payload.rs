//! `Model.with_payload` and `Model.estimate_payload`: the library's `Model::with_payload` and
//! `identify::estimate_payload`, with the arguments read from Python (the methods themselves are
//! in `model.rs`'s one `#[pymethods]` block).

use crate::arrays::{entries, extract, shape_str, vector};
use crate::errors::{invalid, value_error};
use armdyn::identify::{estimate_payload, Log, Method, PayloadOptions};
use armdyn::spatial::{Mat3, Vec3};
use armdyn::Model;
use numpy::PyUntypedArrayMethods;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// An optional (3, 3) matrix argument, finite entries; zero when `None`.
pub fn matrix3(name: &str, obj: Option<&Bound<'_, PyAny>>) -> PyResult<Mat3> {
    let Some(obj) = obj else { return Ok(Mat3::zeros()) };
    let a = extract(name, obj)?;
    if a.shape() != [3, 3] {
        return Err(invalid(format!("{name} has shape {}, expected (3, 3)", shape_str(a.shape()))));
    }
    let v = entries(&a);
    if let Some(k) = v.iter().position(|x| !x.is_finite()) {
        return Err(invalid(format!("{name}[{}, {}] is {}: it must be finite", k / 3, k % 3, v[k])));
    }
    Ok(Mat3::from_row_slice(&v))
}

/// The model carrying a payload (see `Model.with_payload`); `frame` defaults to the last joint.
pub fn with_payload(
    model: &Model,
    mass: f64,
    com: &Bound<'_, PyAny>,
    inertia: Option<&Bound<'_, PyAny>>,
    frame: Option<&str>,
) -> PyResult<Model> {
    let c = vector("com", com, 3)?;
    let inertia = matrix3("inertia", inertia)?;
    let last = model.joint_names().last().map(|s| s.to_string());
    let frame = match (frame, &last) {
        (Some(f), _) => f.to_string(),
        (None, Some(l)) => l.clone(),
        (None, None) => return Err(invalid("the model has no moving body to carry a payload")),
    };
    model.clone().with_payload(&frame, mass, Vec3::new(c[0], c[1], c[2]), inertia).map_err(value_error)
}

/// Rows of a `(N, nv)` array argument `log[key]`.
fn rows(log: &Bound<'_, PyAny>, key: &str, n: usize, samples: Option<usize>) -> PyResult<Vec<Vec<f64>>> {
    let name = format!("log['{key}']");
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
    if log.is_instance_of::<PyDict>() || log.hasattr("keys")? {
        let has = |k: &str| -> PyResult<bool> { log.call_method1("__contains__", (k,))?.extract() };
        for key in ["t", "q", "tau"] {
            if !has(key)? {
                return Err(invalid(format!(
                    "log has no '{key}': a log mapping needs t (N,), q and tau (N, nv), and may have qd, qdd"
                )));
            }
        }
        let t = extract("log['t']", &log.get_item("t")?)?;
        if t.shape().len() != 1 {
            return Err(invalid(format!("log['t'] has shape {}, expected (N,)", shape_str(t.shape()))));
        }
        let t = entries(&t).into_owned();
        let n = model.nv();
        let q = rows(log, "q", n, Some(t.len()))?;
        let tau = rows(log, "tau", n, Some(t.len()))?;
        let qd = if has("qd")? { Some(rows(log, "qd", n, Some(t.len()))?) } else { None };
        let qdd = if has("qdd")? { Some(rows(log, "qdd", n, Some(t.len()))?) } else { None };
        return Log::from_samples("log", model, t, q, qd, qdd, tau).map_err(value_error);
    }
    let not_a_log = || {
        let kind = log.get_type().name().map(|n| n.to_string()).unwrap_or_default();
        pyo3::exceptions::PyTypeError::new_err(format!(
            "log must be a CSV path (str or os.PathLike) or a mapping of arrays, not {kind}"
        ))
    };
    let path = py.import("os")?.getattr("fsdecode")?.call1((log,)).map_err(|_| not_a_log())?;
    let path: String = path.extract().map_err(|_| not_a_log())?;
    let text = std::fs::read_to_string(&path).map_err(|e| {
        value_error(armdyn::Error::Io { path: path.clone(), kind: e.kind(), message: e.to_string() })
    })?;
    Log::from_csv(&text, &path, model).map_err(value_error)
}

/// `Model.estimate_payload`: `(estimate, report)`, the estimate as `with_payload`'s keywords.
pub fn estimate<'py>(
    py: Python<'py>,
    model: &Model,
    log: &Bound<'py, PyAny>,
    frame: &str,
    method: &str,
    friction: &str,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyAny>)> {
    let method = match method {
        "ols" => Method::Ols,
        "wls" => Method::Wls,
        "physical" => Method::Physical,
        _ => return Err(invalid(format!("unknown method '{method}' (known: ols, wls, physical)"))),
    };
    let friction = crate::model::parse_friction(friction)?;
    let log = read_log(py, model, log)?;
    let options = PayloadOptions { method, friction };
    let est = py.detach(|| estimate_payload(model, &log, frame, options)).map_err(value_error)?;
    let mut report = est.report(model);
    report["samples"] = log.t.len().into();
    report["notes"] = log.notes.clone().into();
    let report = py.import("json")?.getattr("loads")?.call1((report.to_string(),))?;
    let estimate = PyDict::new(py);
    estimate.set_item("mass", est.mass.0)?;
    estimate.set_item("com", crate::arrays::owned_array(py, vec![3], est.com.0.as_slice().to_vec())?)?;
    let i: Vec<f64> = (0..9).map(|k| est.inertia_com[(k / 3, k % 3)]).collect();
    estimate.set_item("inertia", crate::arrays::owned_array(py, vec![3, 3], i)?)?;
    estimate.set_item("frame", frame)?;
    Ok((estimate, report))
}
