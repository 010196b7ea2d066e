//! `armdyn.Lagrange` (`model.lagrange`): the Euler–Lagrange route, an implementation of the
//! same quantities independent of the recursive algorithms, for checking (O(n⁴), allocates).
//!
//! ```text
//! M(q) = Σ_i m_i J_v,iᵀ J_v,i + J_ω,iᵀ I_i J_ω,i        (centre-of-mass Jacobians)
//! c_ij = Σ_k ½ (∂m_ij/∂q_k + ∂m_ik/∂q_j − ∂m_jk/∂q_i) q̇_k   (∂M/∂q by dual numbers)
//! g(q) = ∂P/∂q                                         (dual numbers)
//! ```

use crate::arrays::{write_row_major, Evaluator, Work};
use crate::model::friction_arg;
use armdyn::{lagrange, Model};
use nalgebra::DVector;
use pyo3::prelude::*;
use std::sync::{Arc, Mutex};

/// The Euler–Lagrange route on a model (`model.lagrange`): the same functions and shapes as on
/// `armdyn.Model`, computed from the Lagrangian instead of by the recursive algorithms.
#[pyclass(name = "Lagrange", module = "armdyn", frozen)]
pub struct PyLagrange {
    model: Arc<Model>,
    data: Mutex<Work>,
}

impl PyLagrange {
    pub fn new(model: Arc<Model>) -> Self {
        let data = Mutex::new(Work::new(&model));
        Self { model, data }
    }

    fn eval(&self) -> Evaluator<'_> {
        Evaluator { model: &self.model, data: &self.data }
    }
}

/// The library's entry check (length nv, finite entries) for `qdd`, which no Euler–Lagrange
/// function takes.
fn check_qdd(model: &Model, qdd: &[f64]) -> armdyn::Result<()> {
    if qdd.len() != model.nv() {
        return Err(armdyn::Error::Dimension { arg: "qdd", expected: model.nv(), got: qdd.len() });
    }
    match qdd.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(armdyn::Error::NonFinite {
            arg: "qdd",
            index,
            joint: model.joints()[index].name.clone(),
            value: qdd[index],
        }),
        None => Ok(()),
    }
}

#[pymethods]
impl PyLagrange {
    /// M(q) = Σ_i m_i J_v,iᵀ J_v,i + J_ω,iᵀ I_i J_ω,i (+ armature). q: (nv,) or (N, nv) →
    /// (nv, nv) or (N, nv, nv).
    fn mass_matrix<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let nv = self.model.nv();
        self.eval().call(py, [("q", q)], &[nv, nv], |m, _, [q], out| {
            out.copy_from_slice(lagrange::mass_matrix(m, q)?.as_slice());
            Ok(())
        })
    }

    /// ∂M/∂q_k for every k, exactly (dual numbers): out[k, i, j] = ∂m_ij/∂q_k.
    /// q: (nv,) or (N, nv) → (nv, nv, nv) or (N, nv, nv, nv).
    fn mass_matrix_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let nv = self.model.nv();
        self.eval().call(py, [("q", q)], &[nv, nv, nv], move |m, _, [q], out| {
            for (k, dm) in lagrange::mass_matrix_derivatives(m, q)?.iter().enumerate() {
                out[k * nv * nv..(k + 1) * nv * nv].copy_from_slice(dm.as_slice());
            }
            Ok(())
        })
    }

    /// C(q, q̇) from the Christoffel symbols of M. q, qd: (nv,) or (N, nv) → (nv, nv) or
    /// (N, nv, nv).
    fn coriolis<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let nv = self.model.nv();
        self.eval().call(py, [("q", q), ("qd", qd)], &[nv, nv], |m, _, [q, qd], out| {
            write_row_major(&lagrange::coriolis(m, q, qd)?, out);
            Ok(())
        })
    }

    /// g(q) = ∂P/∂q. q: (nv,) or (N, nv) → (nv,) or (N, nv).
    fn gravity<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let nv = self.model.nv();
        self.eval().call(py, [("q", q)], &[nv], |m, _, [q], out| {
            out.copy_from_slice(lagrange::gravity(m, q)?.as_slice());
            Ok(())
        })
    }

    /// C(q, q̇) q̇ + g(q). q, qd: (nv,) or (N, nv) → (nv,) or (N, nv).
    fn bias<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let nv = self.model.nv();
        self.eval().call(py, [("q", q), ("qd", qd)], &[nv], |m, _, [q, qd], out| {
            out.copy_from_slice(lagrange::bias(m, q, qd)?.as_slice());
            Ok(())
        })
    }

    /// τ = M q̈ + C q̇ + g + τ_f(q̇). q, qd, qdd: (nv,) or (N, nv) → (nv,) or (N, nv).
    #[pyo3(signature = (q, qd, qdd, friction = None))]
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        friction: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let fr = friction_arg(friction)?;
        let nv = self.model.nv();
        self.eval().call(py, [("q", q), ("qd", qd), ("qdd", qdd)], &[nv], move |m, w, [q, qd, qdd], out| {
            let d = &mut w.data;
            check_qdd(m, qdd)?;
            let tau = lagrange::mass_matrix(m, q)? * DVector::from_column_slice(qdd)
                + lagrange::bias(m, q, qd)?
                + armdyn::friction_torque(m, d, qd, fr)?;
            out.copy_from_slice(tau.as_slice());
            Ok(())
        })
    }

    /// q̈ = M⁻¹ (τ − C q̇ − g − τ_f(q̇)) by a Cholesky solve. q, qd, tau: (nv,) or (N, nv) →
    /// (nv,) or (N, nv).
    #[pyo3(signature = (q, qd, tau, friction = None))]
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        friction: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let fr = friction_arg(friction)?;
        let nv = self.model.nv();
        self.eval().call(py, [("q", q), ("qd", qd), ("tau", tau)], &[nv], move |m, _, [q, qd, tau], out| {
            out.copy_from_slice(lagrange::forward_dynamics(m, q, qd, tau, fr)?.as_slice());
            Ok(())
        })
    }

    /// T = ½ q̇ᵀ M(q) q̇. q, qd: (nv,) or (N, nv) → float or (N,).
    fn kinetic_energy<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.eval().call(py, [("q", q), ("qd", qd)], &[], |m, _, [q, qd], out| {
            out[0] = lagrange::kinetic_energy(m, q, qd)?;
            Ok(())
        })
    }

    /// P = −Σ_i m_i gᵀ c_i(q). q: (nv,) or (N, nv) → float or (N,).
    fn potential_energy<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        self.eval().call(py, [("q", q)], &[], |m, _, [q], out| {
            out[0] = lagrange::potential_energy(m, q)?;
            Ok(())
        })
    }

    fn __repr__(&self) -> String {
        format!("armdyn.Lagrange(model='{}', nv={})", self.model.name, self.model.nv())
    }
}
