//! The right-hand side of the simulated system, `ẏ = f(t, y)`, with its workspace:
//!
//! ```text
//! y = (q, q̇, W_τ, W_f),   ẏ = (q̇, q̈, q̇ᵀ τ, q̇ᵀ τ_f),   q̈ = forward_dynamics(q, q̇, τ(t, q, q̇))
//! ```

use super::input::{Input, InputWork};
use crate::algorithms::aba::forward_dynamics;
use crate::algorithms::rnea::Friction;
use crate::data::Data;
use crate::error::Result;
use crate::model::Model;
use crate::scalar::Real;
use nalgebra::DVector;

/// The right-hand side `ẏ = f(t, y)` with its workspace.
pub(super) struct Rhs<'m> {
    pub(super) model: &'m Model,
    pub(super) data: Data,
    pub(super) input: Input,
    pub(super) work: InputWork,
    pub(super) friction: Friction,
    pub(super) torque_limits: Option<Vec<f64>>,
    pub(super) tau: DVector<f64>,
    pub(super) evaluations: u64,
}

impl Rhs<'_> {
    /// Writes the applied torque at (t, q, q̇) into `self.tau`.
    pub(super) fn torque(&mut self, t: f64, q: &[f64], qd: &[f64]) {
        self.input.torque(
            self.model,
            &mut self.data,
            &mut self.work,
            self.friction,
            t,
            q,
            qd,
            self.tau.as_mut_slice(),
        );
        if let Some(lim) = &self.torque_limits {
            for (tau, l) in self.tau.iter_mut().zip(lim) {
                *tau = tau.clamp(-l, *l);
            }
        }
    }

    /// `dy = f(t, y)`: `(q̇, q̈, q̇ᵀ τ, q̇ᵀ τ_f)`.
    pub(super) fn eval(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<()> {
        let n = self.model.nv();
        let (q, qd) = (&y[..n], &y[n..2 * n]);
        self.torque(t, q, qd);
        self.evaluations += 1;
        let qdd = forward_dynamics(self.model, &mut self.data, q, qd, self.tau.as_slice(), self.friction)?;
        dy[..n].copy_from_slice(qd);
        dy[n..2 * n].copy_from_slice(qdd.as_slice());
        dy[2 * n] = power(qd, self.tau.as_slice());
        dy[2 * n + 1] = power(qd, self.data.friction_torque.as_slice());
        Ok(())
    }
}

/// The power `q̇ᵀ τ` of a torque, summed in joint order from 0.
#[inline]
pub(super) fn power<S: Real>(qd: &[S], tau: &[S]) -> S {
    qd.iter().zip(tau).fold(S::zero(), |p, (a, b)| p + *a * *b)
}
