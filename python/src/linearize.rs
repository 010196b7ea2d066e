//! `Model.linearize(...)` and its result, `armdyn.Linearization`: the library's
//! `armdyn::linearize` (what `armdyn linearize` prints).
//!
//! ```text
//! ẋ = f(x, τ), x = (q, q̇):   A = ∂f/∂x (2n × 2n),  B = ∂f/∂τ (2n × n);
//! with dt: A_d = ∂x⁺/∂x, B_d = ∂x⁺/∂τ of one integrator step with τ held
//! ```
//!
//! On a model with multi-dof joints q has nq entries and the matrices are in the tangent space
//! (δx = (δq, δq̇) of 2 nv entries, `q ⊕ δq`), as the library's.

use crate::args::joint_vector;
use crate::arrays::{any_vector, owned_array};
use crate::errors::{invalid, value_error};
use armdyn::linearize::{Linearization, Point};
use armdyn::simulate::Integrator;
use armdyn::{Friction, Model};
use nalgebra::DMatrix;
use pyo3::prelude::*;

/// The linearisation of a model at one state (`Model.linearize`).
#[pyclass(name = "Linearization", module = "armdyn", frozen)]
pub struct PyLinearization {
    lin: Linearization,
    friction: Friction,
}

/// The arguments of `Model.linearize`.
pub struct Options<'a, 'py> {
    pub q: &'a Bound<'py, PyAny>,
    pub qd: Option<&'a Bound<'py, PyAny>>,
    pub tau: Option<&'a Bound<'py, PyAny>>,
    pub qdd: Option<&'a Bound<'py, PyAny>>,
    pub dt: Option<f64>,
    pub integrator: &'a str,
    pub friction: Friction,
}

/// Runs `Model.linearize`.
pub fn linearize(py: Python<'_>, model: &Model, o: Options<'_, '_>) -> PyResult<PyLinearization> {
    let q = if model.is_one_axis() {
        joint_vector("q", o.q, model)?
    } else {
        // nq entries, checked (length, finite, unit quaternions) by the library, naming q
        any_vector("q", o.q)?
    };
    let qd = match o.qd {
        Some(v) => joint_vector("qd", v, model)?,
        None => vec![0.0; model.nv()],
    };
    let given = match (o.tau, o.qdd) {
        (Some(_), Some(_)) => return Err(invalid("give tau or qdd, not both")),
        (Some(t), None) => (true, joint_vector("tau", t, model)?),
        (None, Some(a)) => (false, joint_vector("qdd", a, model)?),
        (None, None) => (false, vec![0.0; model.nv()]),
    };
    let integrator: Integrator = o.integrator.replace('_', "-").parse().map_err(value_error)?;
    let point = if given.0 { Point::Torque(&given.1) } else { Point::Acceleration(&given.1) };
    let step = o.dt.map(|h| (integrator, h));
    let lin = py
        .detach(|| armdyn::linearize::linearize(model, &q, &qd, point, o.friction, step))
        .map_err(value_error)?;
    Ok(PyLinearization { lin, friction: o.friction })
}

/// A matrix as a C-ordered numpy array.
fn matrix<'py>(py: Python<'py>, m: &DMatrix<f64>) -> PyResult<Bound<'py, PyAny>> {
    let mut v = vec![0.0; m.len()];
    crate::arrays::write_row_major(m, &mut v);
    owned_array(py, vec![m.nrows(), m.ncols()], v)
}

#[pymethods]
impl PyLinearization {
    /// A = ∂f/∂x = [[0, 1], [∂q̈/∂q, ∂q̈/∂q̇]], shape (2 nv, 2 nv); with multi-dof joints in the
    /// tangent space, [[−ad_q̇, 1], …].
    #[getter(A)]
    fn a<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        matrix(py, &self.lin.a)
    }

    /// B = ∂f/∂τ = [[0], [M⁻¹]], shape (2 nv, nv).
    #[getter(B)]
    fn b<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        matrix(py, &self.lin.b)
    }

    /// A_d = ∂x⁺/∂x of one step, shape (2 nv, 2 nv); None without `dt`.
    #[getter(Ad)]
    fn ad<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.lin.step.as_ref().map(|s| matrix(py, &s.ad)).transpose()
    }

    /// B_d = ∂x⁺/∂τ of one step, shape (2 nv, nv); None without `dt`.
    #[getter(Bd)]
    fn bd<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.lin.step.as_ref().map(|s| matrix(py, &s.bd)).transpose()
    }

    /// The torque at the point (given, or the inverse dynamics of the given q̈), shape (nv,).
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        owned_array(py, vec![self.lin.tau.len()], self.lin.tau.as_slice().to_vec())
    }

    /// The acceleration at the point, q̈ = f(q, q̇, τ), shape (nv,).
    #[getter]
    fn qdd<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        owned_array(py, vec![self.lin.qdd.len()], self.lin.qdd.as_slice().to_vec())
    }

    /// The state after the step, x⁺ = (q⁺, q̇⁺), shape (nq + nv,); None without `dt`.
    #[getter]
    fn x_next<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.lin.step.as_ref().map(|s| owned_array(py, vec![s.x_next.len()], s.x_next.clone())).transpose()
    }

    /// The step (s), None without `dt`.
    #[getter]
    fn dt(&self) -> Option<f64> {
        self.lin.step.as_ref().map(|s| s.dt)
    }

    /// The integrator whose step Ad, Bd linearise, None without `dt`.
    #[getter]
    fn integrator(&self) -> Option<&'static str> {
        self.lin.step.as_ref().map(|s| s.integrator.name())
    }

    /// The friction terms in f: "none", "viscous" or "full".
    #[getter]
    fn friction(&self) -> &'static str {
        self.friction.name()
    }

    /// `A, B = m.linearize(...)`, or `A, B, Ad, Bd = m.linearize(..., dt=h)`.
    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut items = vec![self.a(py)?, self.b(py)?];
        if let (Some(ad), Some(bd)) = (self.ad(py)?, self.bd(py)?) {
            items.extend([ad, bd]);
        }
        pyo3::types::PyTuple::new(py, items)?.try_iter().map(Bound::into_any)
    }

    fn __repr__(&self) -> String {
        let n = self.lin.tau.len();
        match &self.lin.step {
            Some(s) => format!(
                "armdyn.Linearization(nv={n}, friction='{}', A, B, and Ad, Bd of {} at dt={})",
                self.friction.name(),
                s.integrator.name(),
                s.dt
            ),
            None => format!("armdyn.Linearization(nv={n}, friction='{}', A, B)", self.friction.name()),
        }
    }
}
