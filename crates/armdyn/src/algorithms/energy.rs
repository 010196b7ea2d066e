//! Kinetic and mechanical energy.

use super::coupled;
use super::topology::{angles, dispatch_tree, placement, velocity, Topology};
use crate::data::Data;
use crate::error::{AlgorithmError, Result};
use crate::model::Model;
use crate::scalar::{lift3, Real};
use crate::spatial::{mat_vec, Motion};

/// Computes the kinetic energy `T = ½ q̇ᵀ M(q) q̇ = Σ_i ½ v_iᵀ I_i v_i + Σ_i ½ armature_i q̇_i²` (J).
///
/// Body velocities by the RNEA forward pass (stored in `data.v`); allocates nothing.
///
/// # Errors
/// `q`, `qd` of the wrong length or not finite.
pub fn kinetic_energy<S: Real>(
    model: &Model,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
) -> Result<S, AlgorithmError> {
    model.check_state(q, &[("qd", qd)])?;
    coupled::run(model, data, q, [qd], &[], |data, q, [qd]| energies(model, data, q, qd, false).0)
}

/// Computes the mechanical energy `E = T + P` (J): [`kinetic_energy`] and
/// [`potential_energy`](super::gravity::potential_energy) in one forward pass.
///
/// # Errors
/// As [`kinetic_energy`].
pub fn mechanical_energy<S: Real>(
    model: &Model,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
) -> Result<S, AlgorithmError> {
    model.check_state(q, &[("qd", qd)])?;
    coupled::run(model, data, q, [qd], &[], |data, q, [qd]| {
        let (t, p) = energies(model, data, q, qd, true);
        t + p
    })
}

/// `(T, P)` in one forward pass (P = 0 unless `potential`):
///
/// ```text
/// i = 0..n:  ⁱX_λ(q_i),  v_i = ⁱX_λ v_λ + S_i q̇_i,       T += ½ v_iᵀ I_i v_i + ½ armature_i q̇_i²
///            ⁰M_i = ⁰M_λ λM_i,                            P −= gᵀ (⁰R_i h_i + m_i ⁰t_i)
/// ```
/// (h_i = m_i c_i, so ⁰R_i h_i + m_i ⁰t_i is m_i times the world centre of mass). Velocities in
/// `data.v`, poses in `data.o_m_i`.
#[inline]
fn energies<S: Real>(model: &Model, data: &mut Data<S>, q: &[S], qd: &[S], potential: bool) -> (S, S) {
    dispatch_tree!(model, energies_impl::<S>(model, data, q, qd, potential))
}

/// [`energies`] over a [`Topology`] (one-axis or multi-dof).
#[inline(always)]
fn energies_impl<S: Real, T: Topology>(
    model: &Model,
    data: &mut Data<S>,
    q: &[S],
    qd: &[S],
    potential: bool,
) -> (S, S) {
    angles::<S, T>(model, data, q);
    let g = lift3::<S>(&model.gravity());
    let (mut t, mut p) = (S::zero(), S::zero());
    let half = S::from_f64(0.5);
    for i in 0..model.nv_full() {
        let x = placement::<S, T>(model, data, q, i);
        let v = match model.parent[i] {
            Some(p) => velocity::<S, T>(model, i, x.inv_act_motion(&data.v[p]), qd),
            None => velocity::<S, T>(model, i, Motion::zero(), qd),
        };
        data.v[i] = v;
        let body = &model.inertia[i];
        t += body.lifted::<S>().kinetic_energy(&v) + half * S::from_f64(model.armature[i]) * qd[i] * qd[i];
        if potential {
            let o = x.compose_onto(model.parent[i].map(|p| &data.o_m_i[p]));
            let m = S::from_f64(body.mass);
            p -= g.dot(&(mat_vec(&o.rot, &lift3(&body.h)) + o.trans * m));
            data.o_m_i[i] = o;
        }
    }
    (t, p)
}
