//! Actuators and keyframes a description may carry (MJCF's `<actuator>` and `<keyframe>`).
//!
//! An [`Actuator`] drives one joint through a gear ratio, with MuJoCo's affine gain and bias
//! (the `general` actuator; `motor`, `position` and `velocity` are special cases):
//!
//! ```text
//! l = G q,  l̇ = G q̇,  u = clamp(ctrl, ctrlrange)
//! f = (g₀ + g₁ l + g₂ l̇) u + b₀ + b₁ l + b₂ l̇,   f ← clamp(f, forcerange)
//! τ_j = Σ_{actuators on j} G f,                   τ_j ← clamp(τ_j, the joint's actuatorfrcrange)
//! ```
//! `motor`: g = (1, 0, 0), b = 0; `position` with kp, kv: g = (kp, 0, 0), b = (0, −kp, −kv);
//! `velocity` with kv: g = (kv, 0, 0), b = (0, 0, −kv).
//!
//! With coupled joints an actuator acts on its joint in the full tree: on a coupled joint
//! (q_j = k q_i + c) at l = G (k q_i + c), l̇ = G k q̇_i, its joint's total clamped there, and it
//! reaches the reduced coordinates as τ = Gᵀ τ_full (τ_i += k τ_j).
//!
//! On a model with joints of several degrees of freedom (a free-flyer base, spherical or planar
//! joints) the actuators drive its one-axis joints, each at its own coordinate `q[idx_q]` and
//! rate `q̇[idx_v]`, into `τ[idx_v]`; a multi-dof joint takes no actuator (MuJoCo's `joint`
//! transmission on a ball or free joint is a rarity; use a torque input for such a joint), and
//! [`Model::with_actuators`] refuses one naming it. A keyframe's q is a configuration (nq
//! entries, unit quaternions), its q̇ has nv entries.

use super::Model;
use crate::error::{AlgorithmError, Error, ModelError, Result};

/// An actuator on one joint (see the module docs for its force).
#[derive(Clone, Debug, PartialEq)]
pub struct Actuator {
    /// Its name (MJCF `name`, or `actuatorK`).
    pub name: String,
    /// The joint it drives (model order; a coupled joint drives its primary through the coupling,
    /// see the module docs).
    pub joint: usize,
    /// The gear ratio G (length l = G q, torque τ = G f).
    pub gear: f64,
    /// Gain `[g₀, g₁, g₂]`: gain = g₀ + g₁ l + g₂ l̇.
    pub gain: [f64; 3],
    /// Bias `[b₀, b₁, b₂]`: bias = b₀ + b₁ l + b₂ l̇.
    pub bias: [f64; 3],
    /// The control's range, when limited (`ctrlrange`).
    pub ctrl_range: Option<[f64; 2]>,
    /// The force's range, when limited (`forcerange`).
    pub force_range: Option<[f64; 2]>,
}

impl Actuator {
    /// The actuator's force `f(ctrl, q, q̇)` at its joint's q, q̇ (clamped as MuJoCo clamps).
    #[inline]
    pub fn force(&self, ctrl: f64, q: f64, qd: f64) -> f64 {
        let (l, ld) = (self.gear * q, self.gear * qd);
        let u = match self.ctrl_range {
            Some([lo, hi]) => ctrl.clamp(lo, hi),
            None => ctrl,
        };
        let [g0, g1, g2] = self.gain;
        let [b0, b1, b2] = self.bias;
        let f = (g0 + g1 * l + g2 * ld) * u + b0 + b1 * l + b2 * ld;
        match self.force_range {
            Some([lo, hi]) => f.clamp(lo, hi),
            None => f,
        }
    }
}

/// A named state of the model (MJCF `<key>`): positions, velocities and controls.
#[derive(Clone, Debug, PartialEq)]
pub struct Keyframe {
    /// The key's name (MJCF `name`, or `keyK`).
    pub name: String,
    /// The configuration (nq entries: the independent joints' with coupled joints; a free-flyer's
    /// position and quaternion x y z w, as every q).
    pub q: Vec<f64>,
    /// Joint velocities (nv: the independent joints').
    pub qd: Vec<f64>,
    /// Controls, one per actuator.
    pub ctrl: Vec<f64>,
}

/// The actuators of a model, the per-joint bound on their total force, and the keyframes.
#[derive(Clone, Debug, Default)]
pub(crate) struct Actuation {
    pub actuators: Vec<Actuator>,
    /// Per joint (empty: none), the range the actuators' total torque is clamped to.
    pub joint_force_range: Vec<Option<[f64; 2]>>,
    pub keyframes: Vec<Keyframe>,
}

impl Model {
    /// The actuators, in the order of the description.
    pub fn actuators(&self) -> &[Actuator] {
        &self.actuation.actuators
    }

    /// Per joint (model order, coupled joints included), the range the total actuator torque is
    /// clamped to (MJCF `actuatorfrcrange`); empty when no joint has one.
    pub fn actuator_force_ranges(&self) -> &[Option<[f64; 2]>] {
        &self.actuation.joint_force_range
    }

    /// The keyframes, in the order of the description.
    pub fn keyframes(&self) -> &[Keyframe] {
        &self.actuation.keyframes
    }

    /// The keyframe named `name`.
    pub fn keyframe(&self, name: &str) -> Option<&Keyframe> {
        self.actuation.keyframes.iter().find(|k| k.name == name)
    }

    /// Returns a copy with these actuators and per-joint torque ranges (empty, or one per joint,
    /// coupled joints included).
    ///
    /// # Errors
    /// An actuator on a joint the model does not have, a non-finite parameter, a range whose
    /// lower end is above its upper end, or a range list of another length than the joints'
    /// (nv without coupled and multi-dof joints); an actuator on, or a range for, a joint of
    /// several degrees of freedom ([`AlgorithmError::Unsupported`] naming it).
    pub fn with_actuators(
        mut self,
        actuators: Vec<Actuator>,
        joint_force_range: Vec<Option<[f64; 2]>>,
    ) -> Result<Self> {
        let n = self.nv();
        if !joint_force_range.is_empty() {
            self.check_full_len("joint_force_range", joint_force_range.len())?;
        }
        let bad = |joint: &str, what: &'static str, value: f64| {
            Error::from(ModelError::Coefficient { joint: joint.into(), what, value })
        };
        let range_ok =
            |r: &Option<[f64; 2]>| r.is_none_or(|[lo, hi]| lo.is_finite() && hi.is_finite() && lo <= hi);
        for a in &actuators {
            let Some(joint) = self.joints.get(a.joint) else {
                return Err(
                    AlgorithmError::Dimension { arg: "actuator joint", expected: n, got: a.joint }.into()
                );
            };
            let values = [a.gear].into_iter().chain(a.gain).chain(a.bias);
            if let Some(v) = values.clone().find(|v| !v.is_finite()) {
                return Err(bad(&joint.name, "actuator parameter", v));
            }
            if !range_ok(&a.ctrl_range) || !range_ok(&a.force_range) {
                return Err(bad(&joint.name, "actuator range", f64::NAN));
            }
            self.require_one_axis_joint(a.joint, "an actuator")?;
        }
        for (k, (j, r)) in self.joints.iter().zip(&joint_force_range).enumerate() {
            if !range_ok(r) {
                return Err(bad(&j.name, "actuator force range", f64::NAN));
            }
            if r.is_some() {
                self.require_one_axis_joint(k, "an actuator force range")?;
            }
        }
        self.actuation.actuators = actuators;
        self.actuation.joint_force_range = joint_force_range;
        Ok(self)
    }

    /// Returns a copy whose warnings are `warnings` (a loader's, which it composes with the
    /// builder's).
    pub(crate) fn with_warnings(mut self, warnings: Vec<String>) -> Self {
        self.warnings = warnings;
        self
    }

    /// Returns a copy with these keyframes.
    ///
    /// # Errors
    /// A keyframe whose q has another length than nq (or a quaternion that is not unit), whose
    /// q̇ has another length than nv, whose ctrl has another length than the number of actuators,
    /// or with a non-finite entry.
    pub fn with_keyframes(mut self, keyframes: Vec<Keyframe>) -> Result<Self> {
        for k in &keyframes {
            if !self.one_axis {
                self.check_configuration("keyframe q", &k.q)?;
            }
            for (arg, v, n) in [
                ("keyframe q", &k.q, self.nq()),
                ("keyframe qd", &k.qd, self.nv()),
                ("keyframe ctrl", &k.ctrl, self.actuators().len()),
            ] {
                if v.len() != n {
                    return Err(AlgorithmError::Dimension { arg, expected: n, got: v.len() }.into());
                }
                if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                    // (a multi-dof model's q is checked above; its q̇ is named by each rate's joint)
                    let j = if !self.one_axis && arg == "keyframe qd" { self.joint_of_rate(i) } else { i };
                    let joint = self.joints.get(j).map(|j| j.name.clone()).unwrap_or_default();
                    return Err(AlgorithmError::NonFinite { arg, index: i, joint, value: v[i] }.into());
                }
            }
        }
        self.actuation.keyframes = keyframes;
        Ok(self)
    }

    /// Writes the actuators' joint torques `τ = Σ G f(ctrl)` (clamped per joint) into `tau`; with
    /// coupled joints `τ = Gᵀ τ_full` (see the module docs); on a model with multi-dof joints
    /// each one-axis joint's at `q[idx_q]`, `q̇[idx_v]` into `τ[idx_v]`, zero on the multi-dof
    /// joints' rates. Allocates nothing; `ctrl` has one entry per actuator, `q` nq, `qd`, `tau`
    /// nv (unchecked).
    pub fn actuator_torque(&self, ctrl: &[f64], q: &[f64], qd: &[f64], tau: &mut [f64]) {
        tau.fill(0.0);
        let (actuators, ranges) = (&self.actuation.actuators, &self.actuation.joint_force_range);
        let clamp = |t: f64, j: usize| match ranges.get(j) {
            Some(Some([lo, hi])) => t.clamp(*lo, *hi),
            _ => t,
        };
        // the independent joints: the sum on each, clamped per joint
        let mut on_coupled = false;
        for (a, &u) in actuators.iter().zip(ctrl) {
            let (iq, iv, _, _) = self.one_axis_dof(a.joint);
            if self.joint_of_rate(iv) == a.joint {
                tau[iv] += a.gear * a.force(u, q[iq], qd[iv]);
            } else {
                on_coupled = true;
            }
        }
        if !ranges.is_empty() {
            for (v, t) in tau.iter_mut().enumerate() {
                *t = clamp(*t, self.joint_of_rate(v));
            }
        }
        if !on_coupled {
            return;
        }
        // the coupled joints: the sum on joint j at q_j = k q_r + c, clamped, τ_r += k τ_j
        for j in 0..self.joints.len() {
            if !self.joints[j].kind.is_one_axis() {
                continue;
            }
            let (iq, iv, k, c) = self.one_axis_dof(j);
            if self.joint_of_rate(iv) == j {
                continue;
            }
            let mut t = 0.0;
            for (a, &u) in actuators.iter().zip(ctrl).filter(|(a, _)| a.joint == j) {
                t += a.gear * a.force(u, k * q[iq] + c, k * qd[iv]);
            }
            tau[iv] += k * clamp(t, j);
        }
    }
}
