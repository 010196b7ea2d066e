//! Arguments that are not arrays of states, read from Python: the friction setting (the
//! library's `Friction` names), a full joint vector, a path.
//!
//! Every reader names the argument in its error and parses names with the library's `FromStr`
//! (the CLI parses the same names the same way).

use crate::arrays::{entries, extract, shape_str};
use crate::errors::{invalid, value_error};
use armdyn::{Friction, Model};
use numpy::PyUntypedArrayMethods;
use pyo3::prelude::*;

/// Reads the `friction` argument: `"none"`, `"viscous"`, `"full"`, or `None` for `default`.
/// Interned names (every string literal) are matched by identity, which saves the UTF-8 copy
/// that reading a `str` costs under abi3 before Python 3.10; other strings are parsed by the
/// library (`Friction::from_str`).
pub fn friction_arg(obj: Option<&Bound<'_, PyAny>>, default: Friction) -> PyResult<Friction> {
    let Some(obj) = obj else { return Ok(default) };
    let py = obj.py();
    if obj.is(pyo3::intern!(py, "full")) {
        return Ok(Friction::Full);
    }
    if obj.is(pyo3::intern!(py, "none")) {
        return Ok(Friction::None);
    }
    if obj.is(pyo3::intern!(py, "viscous")) {
        return Ok(Friction::Viscous);
    }
    if obj.is_none() {
        return Ok(default);
    }
    let name: std::borrow::Cow<'_, str> = obj
        .cast::<pyo3::types::PyString>()
        .map_err(|_| pyo3::exceptions::PyTypeError::new_err("friction must be 'none', 'viscous' or 'full'"))?
        .to_cow()?;
    parse_friction(&name)
}

/// Parses a friction name (`Friction::from_str`): `"none"`, `"viscous"` or `"full"`.
pub fn parse_friction(name: &str) -> PyResult<Friction> {
    name.parse().map_err(value_error)
}

/// Parses the identification's `method`: `"ols"`, `"wls"` or `"physical"` (the names of
/// `identify::Method::name`).
pub fn method_arg(method: &str) -> PyResult<armdyn::identify::Method> {
    use armdyn::identify::Method;
    [Method::Ols, Method::Wls, Method::Physical]
        .into_iter()
        .find(|m| m.name() == method)
        .ok_or_else(|| invalid(format!("unknown method '{method}' (known: ols, wls, physical)")))
}

/// A full joint vector: shape (nv,), finite; the error names the argument and the joint.
pub fn joint_vector(name: &str, obj: &Bound<'_, PyAny>, model: &Model) -> PyResult<Vec<f64>> {
    let a = extract(name, obj)?;
    let nv = model.nv();
    if a.shape() != [nv] {
        return Err(invalid(format!(
            "{name} has shape {}, but the model has nv = {nv} (joints {})",
            shape_str(a.shape()),
            model.joint_names().join(", ")
        )));
    }
    let v = entries(&a).into_owned();
    if let Some(k) = v.iter().position(|x| !x.is_finite()) {
        return Err(invalid(format!(
            "{name}[{k}] is {} (joint '{}'): it must be finite",
            v[k],
            model.joints()[k].name
        )));
    }
    Ok(v)
}

/// A path argument (str, bytes or os.PathLike) as a string (`os.fsdecode`).
pub fn path_arg(name: &str, obj: &Bound<'_, PyAny>) -> PyResult<String> {
    let p = obj.py().import("os")?.getattr("fsdecode")?.call1((obj,))?;
    p.extract().map_err(|_| invalid(format!("{name} must be a str or an os.PathLike giving a str")))
}

/// Writes `bytes` to `path` whole or not at all (a temporary file beside it, then renamed over
/// it); `OSError` naming the path when it cannot.
pub fn write_whole(py: Python<'_>, path: &str, bytes: &[u8]) -> PyResult<()> {
    use std::io::Write;
    let target = std::path::Path::new(path);
    let fail =
        |e: std::io::Error| pyo3::exceptions::PyOSError::new_err(format!("cannot write '{path}': {e}"));
    let name = target.file_name().ok_or_else(|| fail(std::io::Error::other("not a file name")))?;
    let tmp = target.with_file_name(format!(".{}.{}.tmp", name.to_string_lossy(), std::process::id()));
    let written = py.detach(|| {
        std::fs::File::create(&tmp)
            .and_then(|mut f| {
                f.write_all(bytes)?;
                f.sync_all()
            })
            .and_then(|()| std::fs::rename(&tmp, target))
    });
    written.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        fail(e)
    })
}
