//! `Model.with_payload` and `Model.estimate_payload`: the library's `Model::with_payload` and
//! `identify::estimate_payload`, with the arguments read from Python (the methods themselves are
//! in `model.rs`'s one `#[pymethods]` block).

use crate::arrays::{entries, extract, shape_str, vector};
use crate::errors::{invalid, value_error};
use armdyn::identify::{estimate_payload, PayloadOptions};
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

/// `Model.estimate_payload`: `(estimate, report)`, the estimate as `with_payload`'s keywords.
pub fn estimate<'py>(
    py: Python<'py>,
    model: &Model,
    log: &Bound<'py, PyAny>,
    frame: &str,
    method: &str,
    friction: &str,
) -> PyResult<(Bound<'py, PyDict>, Bound<'py, PyAny>)> {
    let method = crate::args::method_arg(method)?;
    let friction = crate::args::parse_friction(friction)?;
    let log = crate::log::read_log(py, model, log)?;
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
