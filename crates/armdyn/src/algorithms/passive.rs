//! Gravity compensation, MuJoCo's `gravcomp` (`qfrc_gravcomp`): the joint torque of the forces
//! `−γ_b m_b g` at the bodies' centres of mass, and its potential. Kept out of g(q), the bias and
//! τ, as MuJoCo keeps it in `qfrc_passive` (see [`crate::model::GravityCompensation`]).
//!
//! ```text
//! world pass:  oMi, oS_i                                   (forward kinematics)
//! i = n−1..0:  F_i += (c_i × f_i, f_i),  f_i = −m_γ,i g,   c_i = oMi c_γ,i
//!              τ_i = oS_iᵀ F_i,  F_λ(i) += F_i
//! P_gc = Σ_i m_γ,i gᵀ c_i                                  (so that −∂P_gc/∂q = τ_gc)
//! ```
//!
//! On a model with multi-dof joints each joint's compensation sits on the dof that carries its
//! body (the others carry none), and the passes run over every dof.
//!
//! With coupled joints the passes run on the full tree at `q_full = G q + c` (one compensation
//! per joint, followers included) and `τ_gc = Gᵀ τ_gc,full`, the potential's gradient in the
//! reduced coordinates.

use super::coupled::{self, reduced_dof};
use super::kinematics::world_pass;
use crate::data::Data;
use crate::error::{AlgorithmError, Result};
use crate::model::Model;
use crate::spatial::Vec3;

/// Writes the gravity-compensation torque at `q` into `tau` (nv; zeros when the model has
/// none), with `forces` (one per dof of the full tree, [`Model::nv_full`]: nv without coupled
/// joints; `[n; f]` in the world frame) as scratch. Allocates nothing.
///
/// # Errors
/// `q`, `tau` or `forces` of the wrong length, or `q` not finite.
pub fn gravity_compensation(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    tau: &mut [f64],
    forces: &mut [[f64; 6]],
) -> Result<(), AlgorithmError> {
    model.check_state(q, &[])?;
    model.check_len("tau", tau.len())?;
    if forces.len() != model.nv_full() {
        let (expected, got) = (model.nv_full(), forces.len());
        return Err(AlgorithmError::Dimension { arg: "forces", expected, got });
    }
    tau.fill(0.0);
    if model.passive.gravcomp.is_empty() {
        return Ok(());
    }
    coupled::run(model, data, q, [], &[], |data, q, []| torque(model, data, q, tau, forces))
}

/// The passes of the module docs at the full tree's q, τ projected (`τ[b] += g τ_full,i` for
/// each full dof i: `Gᵀ τ_full`, tau zeroed first).
fn torque(model: &Model, data: &mut Data, q: &[f64], tau: &mut [f64], forces: &mut [[f64; 6]]) {
    let comp = &model.passive.gravcomp_mass;
    forces.fill([0.0; 6]);
    world_pass(model, data, q);
    let g = model.gravity();
    for i in (0..model.nv_full()).rev() {
        let c = data.o_m_i[i].act_point(&model.passive.gravcomp_internal[i]);
        let f = -comp[i] * g;
        let n = c.cross(&f);
        let acc = &mut forces[i];
        // F_i = (Σ children) + own; the children were added into forces[i] below
        let own = [n.x, n.y, n.z, f.x, f.y, f.z];
        let sum: [f64; 6] = std::array::from_fn(|k| acc[k] + own[k]);
        let s = &data.o_s[i];
        let tau_i = s.w.dot(&Vec3::new(sum[0], sum[1], sum[2])) + s.v.dot(&Vec3::new(sum[3], sum[4], sum[5]));
        match reduced_dof::<f64>(model, i) {
            None => tau[i] = tau_i,
            Some((b, k)) => tau[b] += k * tau_i,
        }
        if let Some(p) = model.parent[i] {
            for k in 0..6 {
                forces[p][k] += sum[k];
            }
        }
        forces[i] = [0.0; 6];
    }
}

/// The potential of the gravity compensation, `P_gc = Σ m_γ gᵀ c` (J; 0 when the model has none).
///
/// # Errors
/// `q` of the wrong length or not finite.
pub fn gravity_compensation_energy(model: &Model, data: &mut Data, q: &[f64]) -> Result<f64, AlgorithmError> {
    model.check_state(q, &[])?;
    let comp = &model.passive.gravcomp_mass;
    if comp.is_empty() {
        return Ok(0.0);
    }
    coupled::run(model, data, q, [], &[], |data, q, []| {
        world_pass(model, data, q);
        let g = model.gravity();
        (0..model.nv_full())
            .map(|i| comp[i] * g.dot(&data.o_m_i[i].act_point(&model.passive.gravcomp_internal[i])))
            .sum()
    })
}
