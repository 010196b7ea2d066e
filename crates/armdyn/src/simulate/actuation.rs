//! The model's own actuators as the simulator's input ([`Input::Actuators`](super::Input)), and
//! the passive forces the simulator applies beside the input: joint springs and gravity
//! compensation (see [`crate::model::JointSpring`], [`crate::model::GravityCompensation`]).
//!
//! ```text
//! τ_in = Σ_a G_a f_a(ctrl_a(t), q, q̇)          (Model::actuator_torque)
//! q̈ = FD(q, q̇, τ_in − τ_friction + τ_spring(q) + τ_gc(q))
//! ```

use super::series::TorqueSeries;
use crate::algorithms::passive::{gravity_compensation, gravity_compensation_energy};
use crate::data::Data;
use crate::error::{Error, Result, SimulationError};
use crate::model::Model;

/// The actuators' controls over time: constant, or a CSV series `t,ctrl_<actuator>...`
/// (linearly interpolated, held before the first and after the last row).
#[derive(Clone, Debug, PartialEq)]
pub enum Controls {
    /// One control per actuator, in the model's actuator order.
    Constant(Vec<f64>),
    /// A time series of the controls.
    Series(TorqueSeries),
}

impl Controls {
    /// Reads a CSV of controls with header `t,ctrl_<actuator>...` for `model`'s actuators.
    ///
    /// # Errors
    /// [`Error::Io`] or [`Error::Parse`] naming the line (see [`TorqueSeries::from_csv`]).
    pub fn from_csv_file(path: &str, model: &Model) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, &e))?;
        let names: Vec<&str> = model.actuators().iter().map(|a| a.name.as_str()).collect();
        Ok(Controls::Series(TorqueSeries::from_csv_named(&text, path, &names, "ctrl")?))
    }

    pub(super) fn check(&self, model: &Model) -> Result<()> {
        let nu = model.actuators().len();
        if nu == 0 {
            return Err(SimulationError::NoActuators.into());
        }
        match self {
            Controls::Constant(c) => {
                if c.len() != nu {
                    return Err(
                        SimulationError::ControlCount { what: "ctrl", got: c.len(), expected: nu }.into()
                    );
                }
                if let Some(k) = c.iter().position(|x| !x.is_finite()) {
                    return Err(
                        SimulationError::InputNotFinite { what: "ctrl", index: k, value: c[k] }.into()
                    );
                }
                Ok(())
            }
            Controls::Series(s) if s.nv() != nu => {
                Err(SimulationError::ControlCount { what: "the control series", got: s.nv(), expected: nu }
                    .into())
            }
            Controls::Series(_) => Ok(()),
        }
    }

    /// Writes the controls at time t into `ctrl`. Allocates nothing.
    pub(super) fn eval(&self, t: f64, ctrl: &mut [f64]) {
        match self {
            Controls::Constant(c) => ctrl.copy_from_slice(c),
            Controls::Series(s) => s.eval(t, ctrl),
        }
    }
}

/// Writes the diagonal of ∂τ_in/∂q and ∂τ_in/∂q̇ of the actuators at (ctrl, q, q̇) (zero where a
/// range clamps) into `dq`, `dqd` (for implicit Euler's Newton iteration); an actuator on a
/// coupled joint on its primary's dof, times k².
pub(super) fn actuator_jacobian(
    model: &Model,
    ctrl: &[f64],
    q: &[f64],
    qd: &[f64],
    dq: &mut [f64],
    dqd: &mut [f64],
) {
    dq.fill(0.0);
    dqd.fill(0.0);
    for (a, &c) in model.actuators().iter().zip(ctrl) {
        // its joint at q_j = k q_r + c (k = 1 unless coupled): τ_r += k τ_j, so k² on the diagonal
        let (iq, r, k, offset) = model.one_axis_dof(a.joint);
        let u = a.ctrl_range.map_or(c, |[lo, hi]| c.clamp(lo, hi));
        let f = a.force(c, k * q[iq] + offset, k * qd[r]);
        let clamped = a.force_range.is_some_and(|[lo, hi]| f <= lo || f >= hi);
        if !clamped {
            let g2 = k * k * a.gear * a.gear;
            dq[r] += g2 * (a.gain[1] * u + a.bias[1]);
            dqd[r] += g2 * (a.gain[2] * u + a.bias[2]);
        }
    }
}

/// The buffers of the passive forces, allocated once (`None` in [`super::rhs`] when the model
/// has neither springs nor gravity compensation).
pub(crate) struct PassiveWork {
    spring: Vec<f64>,
    gravcomp: Vec<f64>,
    forces: Vec<[f64; 6]>,
}

impl PassiveWork {
    pub(crate) fn new(model: &Model) -> Option<Self> {
        let n = model.nv();
        (!model.springs().is_empty() || !model.gravity_compensation().is_empty()).then(|| Self {
            spring: vec![0.0; n],
            gravcomp: vec![0.0; n],
            forces: vec![[0.0; 6]; model.nv_full()],
        })
    }

    /// Adds `τ_spring(q) + τ_gc(q)` to `net`. Allocates nothing.
    pub(crate) fn add_to(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        net: &mut [f64],
    ) -> Result<()> {
        model.spring_torque(q, &mut self.spring);
        gravity_compensation(model, data, q, &mut self.gravcomp, &mut self.forces)?;
        for ((t, s), g) in net.iter_mut().zip(&self.spring).zip(&self.gravcomp) {
            *t += s + g;
        }
        Ok(())
    }
}

/// The potential of the passive forces at q: springs and gravity compensation (J).
pub(crate) fn passive_energy(model: &Model, data: &mut Data, q: &[f64]) -> Result<f64> {
    Ok(model.spring_energy(q) + gravity_compensation_energy(model, data, q)?)
}
