//! The divergence guard: after every step the state must be finite and within
//! [`Settings::max_state`](super::Settings::max_state); a sample's output columns must be
//! finite; errors of the right-hand side met inside a step become divergence errors naming the
//! step.

use crate::error::{AlgorithmError, Divergence, Error, OutputQuantity, Result, SimulationError};
use crate::model::Model;

/// Checks the state `y = (q, q̇, …)` after step `step` at time t: every `|q_i|`, `|q̇_i|`
/// finite and within `bound`.
pub(super) fn check_state(model: &Model, y: &[f64], bound: f64, step: u64, t: f64) -> Result<()> {
    let n = model.nv();
    // one pass over (q, q̇) without exits (NaN fails `<=`); the joint is looked for only then
    if y[..2 * n].iter().fold(true, |ok, v| ok & (v.abs() <= bound)) {
        return Ok(());
    }
    for k in 0..n {
        let j = &model.joints()[model.joint_of_dof(k)];
        // (on the manifold y[..n] is δ: its q_n is checked by `check_configuration`)
        for (quantity, value) in [("q", y[k]), ("qd", y[n + k])] {
            if !value.is_finite() || value.abs() > bound {
                let cause =
                    if value.is_finite() { Divergence::ExceedsBound(bound) } else { Divergence::NotFinite };
                let joint = j.name.clone();
                return Err(SimulationError::Diverged { step, t, joint, quantity, value, cause }.into());
            }
        }
    }
    Ok(())
}

/// The divergence guard on a configuration of nq entries (the manifold's q_n): finite, and every
/// coordinate within `bound`; the error names the joint of the coordinate.
pub(super) fn check_configuration(model: &Model, q: &[f64], bound: f64, step: u64, t: f64) -> Result<()> {
    if q.iter().fold(true, |ok, v| ok & (v.abs() <= bound)) {
        return Ok(());
    }
    for j in model.joints() {
        for &value in &q[j.idx_q..j.idx_q + j.kind.nq()] {
            if !value.is_finite() || value.abs() > bound {
                let cause =
                    if value.is_finite() { Divergence::ExceedsBound(bound) } else { Divergence::NotFinite };
                let joint = j.name.clone();
                return Err(SimulationError::Diverged { step, t, joint, quantity: "q", value, cause }.into());
            }
        }
    }
    Ok(())
}

/// Checks the output columns of a sample: the torques, the energies and the works
/// (`work = [W_τ, W_f]`) must be finite.
pub(super) fn check_outputs(
    model: &Model,
    tau: &[f64],
    energies: [f64; 2],
    work: [f64; 2],
    step: u64,
    t: f64,
) -> Result<()> {
    let [kinetic, potential] = energies;
    let bad = tau
        .iter()
        .position(|v| !v.is_finite())
        .map(|k| {
            (OutputQuantity::Torque { joint: model.joints()[model.joint_of_dof(k)].name.clone() }, tau[k])
        })
        .or_else(|| (!kinetic.is_finite()).then_some((OutputQuantity::KineticEnergy, kinetic)))
        .or_else(|| (!potential.is_finite()).then_some((OutputQuantity::PotentialEnergy, potential)))
        .or_else(|| (!work[0].is_finite()).then_some((OutputQuantity::ActuatorWork, work[0])))
        .or_else(|| (!work[1].is_finite()).then_some((OutputQuantity::FrictionWork, work[1])));
    match bad {
        Some((quantity, value)) => Err(SimulationError::OutputDiverged { step, t, quantity, value }.into()),
        None => Ok(()),
    }
}

/// Turns an error of a right-hand-side evaluation into a divergence error naming the step.
pub(super) fn divergence_of_error(e: impl Into<Error>, step: u64, t: f64) -> Error {
    let e = e.into();
    match e {
        Error::Algorithm(AlgorithmError::NonFinite { arg, joint, value, .. }) => {
            let cause = Divergence::NotFiniteInStage;
            SimulationError::Diverged { step, t, joint, quantity: arg, value, cause }.into()
        }
        Error::Algorithm(AlgorithmError::SingularMassMatrix { .. }) => {
            SimulationError::Stopped { step, t, cause: Box::new(e) }.into()
        }
        e => e,
    }
}
