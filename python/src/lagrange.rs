//! `armdyn.Lagrange` (`model.lagrange`): the Euler–Lagrange route, an implementation of the
//! same quantities independent of the recursive algorithms, for checking (O(n⁴), allocates).
//!
//! ```text
//! M(q) = Σ_i m_i J_v,iᵀ J_v,i + J_ω,iᵀ I_i J_ω,i        (centre-of-mass Jacobians)
//! c_ij = Σ_k ½ (∂m_ij/∂q_k + ∂m_ik/∂q_j − ∂m_jk/∂q_i) q̇_k   (∂M/∂q by dual numbers)
//! g(q) = ∂P/∂q                                         (dual numbers)
//! ```

use crate::args::friction_arg;
use crate::arrays::{write_row_major, Evaluator, Work};
use armdyn::{lagrange, Friction, Model};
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

crate::call::table! {
    PyLagrange, LAGRANGE;

    /// M(q) = Σ_i m_i J_v,iᵀ J_v,i + J_ω,iᵀ I_i J_ω,i (+ armature).
    ///
    /// q: (nv,) or (N, nv). Returns (nv, nv) or (N, nv, nv).
    fn mass_matrix(q;; *) "($self, q)" => |this, py| {
        let nv = this.model.nv();
        this.eval().call(py, [("q", q)], &[nv, nv], &["M"], |m, _, [q], out| {
            out.copy_from_slice(lagrange::mass_matrix(m, q)?.as_slice());
            Ok(())
        })
    };

    /// ∂M/∂q_k for every k, exactly (dual numbers): out[k, i, j] = ∂m_ij/∂q_k.
    ///
    /// q: (nv,) or (N, nv). Returns (nv, nv, nv) or (N, nv, nv, nv).
    fn mass_matrix_derivatives(q;; *) "($self, q)" => |this, py| {
        let nv = this.model.nv();
        this.eval().call(py, [("q", q)], &[nv, nv, nv], &["dM_dq"], move |m, _, [q], out| {
            for (k, dm) in lagrange::mass_matrix_derivatives(m, q)?.iter().enumerate() {
                out[k * nv * nv..(k + 1) * nv * nv].copy_from_slice(dm.as_slice());
            }
            Ok(())
        })
    };

    /// C(q, q̇) from the Christoffel symbols of M.
    ///
    /// q, qd: (nv,) or (N, nv). Returns (nv, nv) or (N, nv, nv).
    fn coriolis(q, qd;; *) "($self, q, qd)" => |this, py| {
        let nv = this.model.nv();
        this.eval().call(py, [("q", q), ("qd", qd)], &[nv, nv], &["C"], |m, _, [q, qd], out| {
            write_row_major(&lagrange::coriolis(m, q, qd)?, out);
            Ok(())
        })
    };

    /// g(q) = ∂P/∂q (dual numbers).
    ///
    /// q: (nv,) or (N, nv). Returns (nv,) or (N, nv).
    fn gravity(q;; *) "($self, q)" => |this, py| {
        this.eval().call(py, [("q", q)], &[this.model.nv()], &["g"], |m, _, [q], out| {
            out.copy_from_slice(lagrange::gravity(m, q)?.as_slice());
            Ok(())
        })
    };

    /// C(q, q̇) q̇ + g(q).
    ///
    /// q, qd: (nv,) or (N, nv). Returns (nv,) or (N, nv).
    fn bias(q, qd;; *) "($self, q, qd)" => |this, py| {
        this.eval().call(py, [("q", q), ("qd", qd)], &[this.model.nv()], &["bias"], |m, _, [q, qd], out| {
            out.copy_from_slice(lagrange::bias(m, q, qd)?.as_slice());
            Ok(())
        })
    };

    /// τ = M q̈ + C q̇ + g + τ_f(q̇) (the library's `lagrange::inverse_dynamics`).
    ///
    /// q, qd, qdd: (nv,) or (N, nv). Returns (nv,) or (N, nv).
    fn inverse_dynamics(q, qd, qdd; friction; *) "($self, q, qd, qdd, friction='full')" => |this, py| {
        let fr = friction_arg(friction.as_ref(), Friction::Full)?;
        this.eval().call(py, [("q", q), ("qd", qd), ("qdd", qdd)], &[this.model.nv()], &["tau"], move |m, _, [q, qd, qdd], out| {
            out.copy_from_slice(lagrange::inverse_dynamics(m, q, qd, qdd, fr)?.as_slice());
            Ok(())
        })
    };

    /// q̈ = M⁻¹ (τ − C q̇ − g − τ_f(q̇)) by a Cholesky solve.
    ///
    /// q, qd, tau: (nv,) or (N, nv). Returns (nv,) or (N, nv).
    fn forward_dynamics(q, qd, tau; friction; *) "($self, q, qd, tau, friction='full')" => |this, py| {
        let fr = friction_arg(friction.as_ref(), Friction::Full)?;
        this.eval().call(py, [("q", q), ("qd", qd), ("tau", tau)], &[this.model.nv()], &["qdd"], move |m, _, [q, qd, tau], out| {
            out.copy_from_slice(lagrange::forward_dynamics(m, q, qd, tau, fr)?.as_slice());
            Ok(())
        })
    };

    /// T = ½ q̇ᵀ M(q) q̇ (J).
    ///
    /// q, qd: (nv,) or (N, nv). Returns a float or (N,).
    fn kinetic_energy(q, qd;; *) "($self, q, qd)" => |this, py| {
        this.eval().call(py, [("q", q), ("qd", qd)], &[], &["kinetic_energy"], |m, _, [q, qd], out| {
            out[0] = lagrange::kinetic_energy(m, q, qd)?;
            Ok(())
        })
    };

    /// P = −Σ_i m_i gᵀ c_i(q) (J).
    ///
    /// q: (nv,) or (N, nv). Returns a float or (N,).
    fn potential_energy(q;; *) "($self, q)" => |this, py| {
        this.eval().call(py, [("q", q)], &[], &["potential_energy"], |m, _, [q], out| {
            out[0] = lagrange::potential_energy(m, q)?;
            Ok(())
        })
    };
}

#[pymethods]
impl PyLagrange {
    fn __repr__(&self) -> String {
        format!("armdyn.Lagrange(model='{}', nv={})", self.model.name, self.model.nv())
    }
}
