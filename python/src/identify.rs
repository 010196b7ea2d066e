//! `armdyn.identify(model, log, ...)` and its result, `armdyn.Identification`: the library's
//! `identify::identify` (what `armdyn identify` runs), its summary, report, validation and URDF.
//!
//! ```text
//! τ = Y(q, q̇, q̈) p,   p = [π_1 … π_n | b | τ_c]      β̂ = argmin ‖Y_B β − τ‖²  (ols, wls),
//! physical: p̂ = argmin ‖Y_B E p − τ‖² with every body's pseudo-inertia ≻ 0
//! ```

use crate::arrays::owned_array;
use crate::errors::{invalid, value_error};
use crate::model::PyModel;
use armdyn::identify as library;
use armdyn::identify::{Columns, Identification, Method};
use armdyn::{Friction, Model};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::Arc;

/// The result of `armdyn.identify`: the identified parameters of an arm's structure from a log.
#[pyclass(name = "Identification", module = "armdyn", frozen)]
pub struct PyIdentification {
    model: Arc<Model>,
    spec: Option<String>,
    id: Identification,
    method: Method,
    friction: Friction,
    summary: Vec<String>,
    report: Py<PyAny>,
    residuals: Py<PyAny>,
    validation: Option<Py<PyAny>>,
}

/// Identifies the dynamic parameters of `model`'s structure from `log` (see the stub).
#[pyfunction]
#[pyo3(signature = (model, log, *, friction = "full", method = "physical", validate = None))]
pub fn identify<'py>(
    py: Python<'py>,
    model: PyRef<'py, PyModel>,
    log: &Bound<'py, PyAny>,
    friction: &str,
    method: &str,
    validate: Option<&Bound<'py, PyAny>>,
) -> PyResult<PyIdentification> {
    let friction = crate::args::parse_friction(friction)?;
    let method = crate::args::method_arg(method)?;
    let arm = model.model.clone();
    let log = crate::log::read_log_named(py, &arm, log, "log")?;
    let held_out = validate.map(|v| crate::log::read_log_named(py, &arm, v, "validate")).transpose()?;
    let columns = Columns::from_friction(friction);
    let (id, residuals, validation) = py
        .detach(|| -> armdyn::Result<_> {
            let id = library::identify(&arm, &log, columns, method)?;
            let predicted = library::predictions(&arm, columns, &id.parameters, &log)?;
            let residuals: Vec<f64> = log
                .tau
                .iter()
                .zip(&predicted)
                .flat_map(|(t, p)| t.iter().zip(p).map(|(t, p)| t - p))
                .collect();
            let validation = held_out.as_ref().map(|h| library::validate(&arm, &id, h)).transpose()?;
            Ok((id, residuals, validation))
        })
        .map_err(value_error)?;
    let identified = library::model_with_parameters(&arm, columns, &id.parameters).ok();
    let json = py.import("json")?.getattr("loads")?;
    let report = json.call1((id.report(&arm, &log, method, identified.as_ref()).to_string(),))?;
    let mut summary = id.summary(&arm, &log, method);
    let validation = match (validation, validate) {
        (Some(v), Some(source)) => {
            let name = match crate::args::path_arg("validate", source) {
                Ok(path) => path,
                Err(_) => "validate".to_string(),
            };
            summary.push(v.summary(&name));
            let d = PyDict::new(py);
            d.set_item("samples", v.samples)?;
            d.set_item("catalogue", v.catalogue)?;
            d.set_item("identified", v.identified)?;
            Some(d.into_any().unbind())
        }
        _ => None,
    };
    let residuals = owned_array(py, vec![log.t.len(), arm.nv()], residuals)?.unbind();
    Ok(PyIdentification {
        model: arm,
        spec: model.spec.clone(),
        id,
        method,
        friction,
        summary,
        report: report.unbind(),
        residuals,
        validation,
    })
}

#[pymethods]
impl PyIdentification {
    /// The full parameter set p (the bodies' ten each, then b and τ_c per joint as `friction`
    /// asks), shape (P,); physically consistent for method="physical".
    #[getter]
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        owned_array(py, vec![self.id.parameters.len()], self.id.parameters.as_slice().to_vec())
    }

    /// The names of `parameters` (`m_1`, `mc_x_1`, …, `I_zz_6`, `b_1`, `tc_1`; 1-based joints).
    #[getter]
    fn parameter_names(&self) -> Vec<String> {
        self.id.names.clone()
    }

    /// The model's own (catalogue) parameters in the same order, shape (P,).
    #[getter]
    fn catalogue<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        owned_array(py, vec![self.id.catalogue.len()], self.id.catalogue.as_slice().to_vec())
    }

    /// The identified base parameters β̂ (the identifiable combinations), shape (B,).
    #[getter]
    fn base_parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        owned_array(py, vec![self.id.beta.len()], self.id.beta.as_slice().to_vec())
    }

    /// Each base parameter's combination of `parameter_names` (`m_2 + 0.425*mc_x_3`), (B,).
    #[getter]
    fn base_names(&self) -> Vec<String> {
        self.id.base.names(&self.id.names)
    }

    /// The torque residual τ − Y p at every sample of the log (N·m or N), shape (N, nv).
    #[getter]
    fn residuals(&self, py: Python<'_>) -> Py<PyAny> {
        self.residuals.clone_ref(py)
    }

    /// The RMS residual per joint, shape (nv,).
    #[getter]
    fn rms_residual<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        owned_array(py, vec![self.id.fit.rms_residual.len()], self.id.fit.rms_residual.clone())
    }

    /// ‖τ − Y p‖ / ‖τ‖ over the log.
    #[getter]
    fn relative_error(&self) -> f64 {
        self.id.fit.relative_error
    }

    /// The condition number of the base regressor (columns scaled to unit norm).
    #[getter]
    fn condition_number(&self) -> f64 {
        self.id.fit.condition_number
    }

    /// Warnings (poor excitation, bodies of an ols/wls fit that are not physical).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.id.warnings.clone()
    }

    /// The fit: "ols", "wls" or "physical".
    #[getter]
    fn method(&self) -> &'static str {
        self.method.name()
    }

    /// The friction columns: "none", "viscous" or "full".
    #[getter]
    fn friction(&self) -> &'static str {
        self.friction.name()
    }

    /// The held-out validation, {"samples", "catalogue", "identified"} (relative RMS torque
    /// errors of the two parameter sets), or None without `validate`.
    #[getter]
    fn validation(&self, py: Python<'_>) -> Option<Py<PyAny>> {
        self.validation.as_ref().map(|v| v.clone_ref(py))
    }

    /// The report of `armdyn identify --output` as a dict (parameters, base parameters with
    /// their combinations, bodies, fit, physical fit, warnings).
    #[getter]
    fn report(&self, py: Python<'_>) -> Py<PyAny> {
        self.report.clone_ref(py)
    }

    /// The lines `armdyn identify` prints (and the validation line with `validate`).
    #[getter]
    fn summary(&self) -> Vec<String> {
        self.summary.clone()
    }

    /// Whether `parameters` are physically consistent (every body's pseudo-inertia ≻ 0).
    #[getter]
    fn physically_consistent(&self) -> bool {
        library::model_with_parameters(&self.model, self.id.columns, &self.id.parameters).is_ok()
    }

    /// The model with the identified parameters in place of its own (a physically consistent
    /// set; ValueError otherwise).
    fn model(&self) -> PyResult<PyModel> {
        let m = library::model_with_parameters(&self.model, self.id.columns, &self.id.parameters)
            .map_err(|e| invalid(format!("the identified parameters are not physically consistent: {e}")))?;
        Ok(PyModel::new(m))
    }

    /// Writes the model's URDF with the identified `<inertial>` and `<dynamics>` to `path`
    /// (`armdyn identify --urdf-out`): needs a model loaded from a URDF (a built-in arm or a
    /// .urdf file) and a physically consistent fit. Written whole or not at all.
    fn to_urdf(&self, py: Python<'_>, path: &Bound<'_, PyAny>) -> PyResult<()> {
        let path = crate::args::path_arg("path", path)?;
        let spec = self.spec.as_deref().ok_or_else(|| {
            invalid(
                "to_urdf needs a model loaded by armdyn.load from a URDF (a copy made by with_* has no file)",
            )
        })?;
        let (text, source) = armdyn::ModelSpec::parse(spec)
            .and_then(|s| s.urdf_text())
            .map_err(value_error)?
            .ok_or_else(|| {
                invalid(format!("to_urdf needs a URDF model (a built-in arm or a .urdf file), not '{spec}'"))
            })?;
        let identified = library::model_with_parameters(&self.model, self.id.columns, &self.id.parameters)
            .map_err(|e| invalid(format!("the identified parameters are not physically consistent: {e}")))?;
        let out =
            armdyn::loaders::urdf_write::with_dynamics(&text, &source, &identified).map_err(value_error)?;
        crate::args::write_whole(py, &path, out.as_bytes())
    }

    fn __str__(&self) -> String {
        self.summary.join("\n")
    }

    fn __repr__(&self) -> String {
        format!(
            "armdyn.Identification(model='{}', method='{}', {} parameters, {} base parameters, relative error {:.3e})",
            self.model.name,
            self.method.name(),
            self.id.names.len(),
            self.id.base.len(),
            self.id.fit.relative_error
        )
    }
}
