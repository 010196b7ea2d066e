//! The gravity torque g(q) and the potential energy P(q).
//!
//! RNEA with q̇ = q̈ = 0 reduces to a static balance: the subtree of joint i, of mass m^c_i and
//! first moment h^c_i, feels the force `F = I^c_i (0; −g) = (−h^c_i × g; −m^c_i g)`, and
//! `g_i = S_iᵀ F`. Pinocchio `computeGeneralizedGravity`.

use crate::data::Data;
use crate::error::{AlgorithmError, Result};
use crate::model::Model;
use crate::scalar::{lift3, Real};
use crate::spatial::{Inertia, M3};
use nalgebra::DVector;

use super::coupled::{self, Out};
use super::kinematics::world_pass;
use super::topology::{angles, dispatch_tree, placement, Topology};

/// Computes the gravity torque `g(q) = ∂P/∂q`, the torque that holds the arm still.
///
/// ```text
/// forward:   λ(i)_M_i = X_T(i) X_J(q_i),  g_i = λ(i)R_iᵀ g_λ(i)      (g_0 = gravity, world)
/// backward:  m^c_i = m_i + Σ children,  h^c_i = h_i + Σ_children (R h^c_c + m^c_c t)
///            g_i = S_iᵀ (−h^c_i × g_i ; −m^c_i g_i)
/// ```
/// All in the joint frames (RNEA with q̇ = q̈ = 0). Stored in `data.gravity_torque`. Allocates
/// nothing.
///
/// # Errors
/// `q` of the wrong length or not finite.
#[doc(alias = "g")]
#[doc(alias = "generalized_gravity")]
pub fn gravity<'d, S: Real>(
    model: &Model,
    data: &'d mut Data<S>,
    q: &[S],
) -> Result<&'d DVector<S>, AlgorithmError> {
    model.check_state(q, &[])?;
    coupled::run(model, data, q, [], &[Out::Gravity], |data, q, []| gravity_unchecked(model, data, q))?;
    Ok(&data.gravity_torque)
}

pub(crate) fn gravity_unchecked<S: Real>(model: &Model, data: &mut Data<S>, q: &[S]) {
    dispatch_tree!(model, gravity_impl::<S>(model, data, q));
}

/// [`gravity_unchecked`] over a [`Topology`] (one-axis or multi-dof).
#[inline(always)]
fn gravity_impl<S: Real, T: Topology>(model: &Model, data: &mut Data<S>, q: &[S]) {
    let n = model.nv_full();
    let g0 = lift3::<S>(&model.gravity());
    angles::<S, T>(model, data, q);
    for i in 0..n {
        let x = placement::<S, T>(model, data, q, i);
        data.xj[i] = x;
        // g_i = Rᵀ g_λ: gravity in joint i's frame
        let g_p = match model.parent[i] {
            Some(p) => data.g_local[p],
            None => g0,
        };
        data.g_local[i] = x.rotate_inv(&g_p);
        let b = &model.inertia[i];
        data.i_c[i].mass = S::from_f64(b.mass);
        data.i_c[i].h = lift3(&b.h);
    }
    for i in (0..n).rev() {
        let (m, h) = (data.i_c[i].mass, data.i_c[i].h);
        let g_i = data.g_local[i];
        // g_i = S_iᵀ (g × h^c ; −m^c g)
        data.gravity_torque[i] = if model.jm[i].prismatic { -m * g_i.z } else { g_i.x * h.y - g_i.y * h.x };
        if let Some(p) = model.parent[i] {
            // h^c_λ += R h^c + m^c t,  m^c_λ += m^c
            let x = &data.xj[i];
            let moved = x.rotate(&h) + x.translation() * m;
            data.i_c[p].h += moved;
            data.i_c[p].mass += m;
        }
    }
}

/// Fills `data.o_i_c[i]` with body i's mass and world first moment (rotational part zero).
#[inline]
fn first_moments<S: Real>(model: &Model, data: &mut Data<S>) {
    for i in 0..model.nv_full() {
        let b = &model.inertia[i];
        let o = &data.o_m_i[i];
        let m = S::from_f64(b.mass);
        data.o_i_c[i] = Inertia { mass: m, h: o.rot * lift3(&b.h) + o.trans * m, i_o: M3::zeros() };
    }
}

/// Computes the potential energy `P(q) = −Σ_i m_i gᵀ c_i` (J), with c_i the world centre of mass
/// of body i and the world origin as zero (Pinocchio's convention). The fixed base is left out.
///
/// # Errors
/// `q` of the wrong length or not finite.
pub fn potential_energy<S: Real>(model: &Model, data: &mut Data<S>, q: &[S]) -> Result<S, AlgorithmError> {
    model.check_state(q, &[])?;
    coupled::run(model, data, q, [], &[], |data, q, []| {
        world_pass(model, data, q);
        first_moments(model, data);
        let g = lift3::<S>(&model.gravity());
        let mut p = S::zero();
        for c in &data.o_i_c {
            p -= g.dot(&c.h);
        }
        p
    })
}
