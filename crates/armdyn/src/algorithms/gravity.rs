//! The gravity torque g(q) and the potential energy P(q).
//!
//! RNEA with q̇ = q̈ = 0 reduces to a static balance: the subtree of joint i, of mass m^c_i and
//! first moment h^c_i, feels the force `F = I^c_i (0; −g) = (−h^c_i × g; −m^c_i g)`, and
//! `g_i = S_iᵀ F`. Pinocchio `computeGeneralizedGravity`.

use crate::data::Data;
use crate::error::Result;
use crate::model::Model;
use crate::spatial::{Inertia, Mat3, Motion, Vec3};
use nalgebra::DVector;

use super::kinematics::world_pass;

/// Computes the gravity torque `g(q) = ∂P/∂q`, the torque that holds the arm still.
///
/// ```text
/// forward:   λ(i)_M_i = X_T(i) X_J(q_i),  g_i = λ(i)R_iᵀ g_λ(i)      (g_0 = gravity, world)
/// backward:  m^c_i = m_i + Σ children,  h^c_i = h_i + Σ_children (R h^c_c + m^c_c t)
///            g_i = S_iᵀ (−h^c_i × g_i ; −m^c_i g_i)
/// ```
/// All in the joint frames (RNEA with q̇ = q̈ = 0). Stored in `data.gravity_torque`; also fills
/// `data.a` with `(0; −g_i)`. Allocates nothing.
///
/// # Errors
/// `q` of the wrong length or not finite.
#[doc(alias = "g")]
#[doc(alias = "generalized_gravity")]
pub fn gravity<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d DVector<f64>> {
    model.check_input("q", q)?;
    gravity_unchecked(model, data, q);
    Ok(&data.gravity_torque)
}

pub(crate) fn gravity_unchecked(model: &Model, data: &mut Data, q: &[f64]) {
    let n = model.nv();
    let g0 = model.gravity();
    model.joint_sin_cos(data, q);
    for i in 0..n {
        let x = model.joint_x(i, q[i], data.sin_q[i], data.cos_q[i]);
        data.xj[i] = x;
        // g_i = Rᵀ g_λ: gravity in joint i's frame, stored as the base acceleration a_i = (0; −g_i)
        let g_p = match model.parent[i] {
            Some(p) => -data.a[p].v,
            None => g0,
        };
        data.a[i] = Motion { w: Vec3::zeros(), v: -x.rotate_inv(&g_p) };
        let b = &model.inertia[i];
        data.i_c[i].mass = b.mass;
        data.i_c[i].h = b.h;
    }
    for i in (0..n).rev() {
        let (m, h) = (data.i_c[i].mass, data.i_c[i].h);
        let g_i = -data.a[i].v;
        // g_i = S_iᵀ (g × h^c ; −m^c g)
        data.gravity_torque[i] = if model.prismatic[i] { -m * g_i.z } else { g_i.x * h.y - g_i.y * h.x };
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
fn first_moments(model: &Model, data: &mut Data) {
    for i in 0..model.nv() {
        let b = &model.inertia[i];
        let o = &data.o_m_i[i];
        data.o_i_c[i] = Inertia { mass: b.mass, h: o.rot * b.h + o.trans * b.mass, i_o: Mat3::zeros() };
    }
}

/// Computes the potential energy `P(q) = −Σ_i m_i gᵀ c_i` (J), with c_i the world centre of mass
/// of body i and the world origin as zero (Pinocchio's convention). The fixed base is left out.
///
/// # Errors
/// `q` of the wrong length or not finite.
pub fn potential_energy(model: &Model, data: &mut Data, q: &[f64]) -> Result<f64> {
    model.check_input("q", q)?;
    world_pass(model, data, q);
    first_moments(model, data);
    let g = model.gravity();
    Ok(-data.o_i_c.iter().map(|c| g.dot(&c.h)).sum::<f64>())
}
