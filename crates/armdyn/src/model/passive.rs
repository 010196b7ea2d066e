//! Passive forces a description may add to the rigid-body model: joint springs and gravity
//! compensation (MJCF's `stiffness`/`springref` and `gravcomp`).
//!
//! Neither is part of M, the bias C q̇ + g or the inverse dynamics τ (as MuJoCo's `qfrc_bias`
//! and `mj_inverse` keep them apart, in `qfrc_passive`): `armdyn eval` reports them under their
//! own keys, and the simulator applies them beside the input torque.
//!
//! ```text
//! spring:   τ_s,i = −k_i (q_i − q_ref,i),   P_s = Σ ½ k_i (q_i − q_ref,i)²
//! gravcomp: τ_gc = Σ_b J_b(c_b)ᵀ (−γ_b m_b g)   (body b's centre of mass c_b, factor γ_b)
//! ```
//! On a model with coupled joints both act on every joint of the full tree (a coupled joint's
//! spring at its own `q_j = k q_i + c`) and reach the reduced coordinates as `τ = Gᵀ τ_full`
//! (see `model::coupling`); their entries are per joint of the full tree.
//!
//! On a model with joints of several degrees of freedom (a free-flyer base, spherical or planar
//! joints) the springs act on its one-axis joints, each at its own `q[idx_q]` into `τ[idx_v]`; a
//! multi-dof joint's spring must have zero stiffness (MuJoCo's stiffness on a ball or free joint
//! pulls the quaternion towards `qpos_spring`, which armdyn does not model), and
//! [`Model::with_springs`] refuses a non-zero one naming the joint. The gravity compensation
//! acts on every body, a multi-dof joint's included: its force at the body's centre through the
//! joint's motion subspace (for a free-flyer base the wrench that holds the body's weight), as
//! MuJoCo's `qfrc_gravcomp` does.
//!
//! For the gravity compensation only the products γ_b m_b and γ_b m_b c_b of the bodies a joint
//! carries matter (the force is a pure force along g), so each moving joint keeps one point mass:
//! [`GravityCompensation`].

use super::Model;
use crate::error::{ModelError, Result};
use crate::spatial::Vec3;

/// A joint spring: the passive torque `−k (q − q_ref)` (N·m or N) with potential `½ k (q − q_ref)²`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct JointSpring {
    /// Stiffness k ≥ 0 (N·m/rad or N/m).
    pub stiffness: f64,
    /// The rest position q_ref (rad or m).
    pub reference: f64,
}

/// The gravity compensation on a joint's body: the bodies it carries, each weighted by its
/// compensation factor γ (1: gravity cancelled), as one point mass.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct GravityCompensation {
    /// Σ γ_b m_b (kg).
    pub mass: f64,
    /// Σ γ_b m_b c_b / Σ γ_b m_b, in the joint frame (m).
    pub com: Vec3,
}

/// The passive terms of a model, one entry per joint (empty: none).
#[derive(Clone, Debug, Default)]
pub(crate) struct Passive {
    pub springs: Vec<JointSpring>,
    pub gravcomp: Vec<GravityCompensation>,
    /// Per dof of the full tree (empty: none), the compensated mass Σ γ m: each joint's on the
    /// dof that carries its body, zero on a multi-dof joint's other dofs.
    pub gravcomp_mass: Vec<f64>,
    /// Per dof of the full tree, the compensation point in the dof's internal frame.
    pub gravcomp_internal: Vec<Vec3>,
}

impl Model {
    /// The joint springs, one per joint in model order (coupled joints included; empty when the
    /// model has none).
    pub fn springs(&self) -> &[JointSpring] {
        &self.passive.springs
    }

    /// The gravity compensation per joint (empty when the model has none).
    pub fn gravity_compensation(&self) -> &[GravityCompensation] {
        &self.passive.gravcomp
    }

    /// Returns a copy with joint springs (one per joint, coupled joints included; all stiffnesses
    /// zero removes them).
    ///
    /// # Errors
    /// A slice of the wrong length, or a negative or non-finite stiffness or rest position; a
    /// non-zero stiffness on a joint of several degrees of freedom
    /// ([`crate::AlgorithmError::Unsupported`] naming it).
    pub fn with_springs(mut self, springs: &[JointSpring]) -> Result<Self> {
        self.check_full_len("springs", springs.len())?;
        for (k, (j, s)) in self.joints.iter().zip(springs).enumerate() {
            super::check_coefficient(&j.name, "stiffness", s.stiffness)?;
            if s.stiffness != 0.0 {
                self.require_one_axis_joint(k, "a joint spring (a non-zero stiffness)")?;
            }
            if !s.reference.is_finite() {
                let e = ModelError::Coefficient {
                    joint: j.name.clone(),
                    what: "spring reference",
                    value: s.reference,
                };
                return Err(e.into());
            }
        }
        self.passive.springs =
            if springs.iter().all(|s| s.stiffness == 0.0) { Vec::new() } else { springs.to_vec() };
        Ok(self)
    }

    /// Returns a copy with gravity compensation (one entry per joint, coupled joints included; all
    /// masses zero removes it).
    ///
    /// # Errors
    /// A slice of the wrong length, or a negative or non-finite mass or centre.
    pub fn with_gravity_compensation(mut self, gravcomp: &[GravityCompensation]) -> Result<Self> {
        self.check_full_len("gravity compensation", gravcomp.len())?;
        for (j, g) in self.joints.iter().zip(gravcomp) {
            super::check_coefficient(&j.name, "gravity compensation mass", g.mass)?;
            if !g.com.iter().all(|x| x.is_finite()) {
                let e = ModelError::Coefficient {
                    joint: j.name.clone(),
                    what: "gravity compensation centre",
                    value: f64::NAN,
                };
                return Err(e.into());
            }
        }
        self.passive.gravcomp_mass = Vec::new();
        self.passive.gravcomp_internal = Vec::new();
        if gravcomp.iter().all(|g| g.mass == 0.0) {
            self.passive.gravcomp = Vec::new();
        } else {
            self.passive.gravcomp = gravcomp.to_vec();
            let n = self.nv_full();
            let (mut mass, mut point) = (vec![0.0; n], vec![Vec3::zeros(); n]);
            for (j, g) in gravcomp.iter().enumerate() {
                let i = self.body_dof(j);
                mass[i] = g.mass;
                point[i] = self.internal[i].inverse().act_point(&g.com);
            }
            (self.passive.gravcomp_mass, self.passive.gravcomp_internal) = (mass, point);
        }
        Ok(self)
    }

    /// Writes the spring torque `τ_s,i = −k_i (q_i − q_ref,i)` into `tau` (zeros without springs);
    /// with coupled joints `τ_s = Gᵀ τ_s,full`, each coupled joint's spring at its own
    /// `q_j = k q_i + c`; beside multi-dof joints each one-axis joint's at `q[idx_q]` into
    /// `τ[idx_v]`. Allocates nothing; `q` has nq entries, `tau` nv (unchecked).
    pub fn spring_torque(&self, q: &[f64], tau: &mut [f64]) {
        tau.fill(0.0);
        for (j, s) in self.passive.springs.iter().enumerate() {
            if s.stiffness == 0.0 {
                continue; // (every multi-dof joint's)
            }
            let (iq, iv, k, c) = self.one_axis_dof(j);
            tau[iv] += -s.stiffness * (k * q[iq] + c - s.reference) * k;
        }
    }

    /// The springs' potential energy `Σ ½ k_i (q_i − q_ref,i)²` over every joint (coupled ones at
    /// their own q) (J; 0 without springs).
    pub fn spring_energy(&self, q: &[f64]) -> f64 {
        let at = |j: usize| {
            let (iq, _, k, c) = self.one_axis_dof(j);
            k * q[iq] + c
        };
        self.passive
            .springs
            .iter()
            .enumerate()
            .filter(|(_, s)| s.stiffness != 0.0)
            .map(|(j, s)| 0.5 * s.stiffness * (at(j) - s.reference).powi(2))
            .sum()
    }
}
