//! Kinetic and mechanical energy.

use crate::data::Data;
use crate::error::Result;
use crate::model::Model;
use crate::scalar::Real;
use crate::spatial::Motion;

/// Computes the kinetic energy `T = ½ q̇ᵀ M(q) q̇ = Σ_i ½ v_iᵀ I_i v_i + Σ_i ½ armature_i q̇_i²` (J).
///
/// Body velocities by the RNEA forward pass (stored in `data.v`); allocates nothing.
///
/// # Errors
/// `q`, `qd` of the wrong length or not finite.
pub fn kinetic_energy<S: Real>(model: &Model, data: &mut Data<S>, q: &[S], qd: &[S]) -> Result<S> {
    model.check_input("q", q)?;
    model.check_input("qd", qd)?;
    let mut t = S::zero();
    let half = S::from_f64(0.5);
    for i in 0..model.nv() {
        let x = model.jm[i].transform(q[i]);
        data.li_m_i[i] = x;
        let v_j = model.jm[i].motion(qd[i]);
        let v = match model.parent[i] {
            Some(p) => x.inv_act_motion(&data.v[p]) + v_j,
            None => v_j + Motion::zero(),
        };
        data.v[i] = v;
        t += model.inertia[i].lifted::<S>().kinetic_energy(&v)
            + half * S::from_f64(model.armature[i]) * qd[i] * qd[i];
    }
    Ok(t)
}

/// Computes the mechanical energy `E = T + P` (J).
///
/// # Errors
/// As [`kinetic_energy`].
pub fn mechanical_energy<S: Real>(model: &Model, data: &mut Data<S>, q: &[S], qd: &[S]) -> Result<S> {
    Ok(kinetic_energy(model, data, q, qd)? + super::gravity::potential_energy(model, data, q)?)
}
