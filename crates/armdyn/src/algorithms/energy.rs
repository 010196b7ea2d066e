//! Kinetic and mechanical energy.

use crate::data::Data;
use crate::error::Result;
use crate::model::Model;
use crate::spatial::Motion;

/// Computes the kinetic energy `T = ½ q̇ᵀ M(q) q̇ = Σ_i ½ v_iᵀ I_i v_i + Σ_i ½ armature_i q̇_i²` (J).
///
/// Body velocities by the RNEA forward pass (stored in `data.v`); allocates nothing.
///
/// # Errors
/// `q`, `qd` of the wrong length or not finite.
pub fn kinetic_energy(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> Result<f64> {
    model.check_input("q", q)?;
    model.check_input("qd", qd)?;
    let mut t = 0.0;
    for i in 0..model.nv() {
        let x = model.joint_transform(i, q[i]);
        data.li_m_i[i] = x;
        let v_j = model.joint_motion(i, qd[i]);
        let v = match model.parent[i] {
            Some(p) => x.inv_act_motion(&data.v[p]) + v_j,
            None => v_j + Motion::zero(),
        };
        data.v[i] = v;
        t += model.inertia[i].kinetic_energy(&v) + 0.5 * model.armature[i] * qd[i] * qd[i];
    }
    Ok(t)
}

/// Computes the mechanical energy `E = T + P` (J).
///
/// # Errors
/// As [`kinetic_energy`].
pub fn mechanical_energy(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> Result<f64> {
    Ok(kinetic_energy(model, data, q, qd)? + super::gravity::potential_energy(model, data, q)?)
}
