//! The right-hand side of the simulated system, `ẏ = f(t, y)`, with its workspace:
//!
//! ```text
//! y = (q, q̇, W_τ, W_f),   ẏ = (q̇, q̈, q̇ᵀ τ, q̇ᵀ τ_f),   q̈ = forward_dynamics(q, q̇, τ(t, q, q̇))
//! ```
//! with the joints resting on a limit held there (hybrid dynamics) under inelastic stops.

use super::impacts::{forward_dynamics_resting, RestingWork};
use super::input::{Input, InputWork};
use crate::algorithms::aba::{aba_unchecked, forward_dynamics, net_torque_unchecked};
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
    /// The net torque `τ − τ_friction`.
    pub(super) net: DVector<f64>,
    pub(super) evaluations: u64,
    /// Evaluations with a joint held on its limit.
    pub(super) held_evaluations: u64,
    /// With inelastic stops: the buffers that hold the joints resting on a limit.
    pub(super) resting: Option<RestingWork>,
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
        let (model, data, tau) = (self.model, &mut self.data, self.tau.as_slice());
        if all_finite(q) & all_finite(qd) & all_finite(tau) {
            // q̈ = FD(q, q̇, τ − τ_f), the joints resting on a limit held there
            net_torque_unchecked(model, data, qd, tau, self.friction, self.net.as_mut_slice());
            let held = match &mut self.resting {
                Some(work) => forward_dynamics_resting(model, data, q, qd, self.net.as_slice(), work)?,
                None => false,
            };
            self.held_evaluations += u64::from(held);
            if !held {
                aba_unchecked(model, data, q, qd, self.net.as_slice())?;
            }
        } else {
            // the checked path names the argument and the joint that is not finite
            forward_dynamics(model, data, q, qd, tau, self.friction)?;
        }
        dy[..n].copy_from_slice(qd);
        dy[n..2 * n].copy_from_slice(self.data.qdd.as_slice());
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

/// Whether every entry is finite (no early exit: one pass the compiler vectorises).
#[inline]
fn all_finite(x: &[f64]) -> bool {
    x.iter().fold(true, |ok, v| ok & v.is_finite())
}
