//! The gravity torque g(q) and the potential energy P(q).
//!
//! RNEA with q̇ = q̈ = 0 reduces to a static balance: the subtree of joint i, of mass m^c_i and
//! first moment h^c_i (world), feels the force `F = I^c_i (0; −g) = (−h^c_i × g; −m^c_i g)`,
//! and `g_i = S_iᵀ F`. Pinocchio `computeGeneralizedGravity`.

use crate::data::Data;
use crate::error::Result;
use crate::model::Model;
use crate::spatial::{Force, Inertia, Mat3};
use nalgebra::DVector;

use super::kinematics::world_pass;

/// Computes the gravity torque `g(q) = ∂P/∂q`, the torque that holds the arm still.
///
/// ```text
/// forward:   0_M_i, S_i (world);  m_i, h_i = m_i c_i (world)
/// backward:  m^c_i = m_i + Σ children,  h^c_i = h_i + Σ children
///            g_i = S_iᵀ (−h^c_i × g ; −m^c_i g)
/// ```
/// Stored in `data.gravity_torque`; allocates nothing.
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
    world_pass(model, data, q);
    first_moments(model, data);
    let g = model.gravity();
    for i in (0..model.nv()).rev() {
        let c = data.o_i_c[i];
        if let Some(p) = model.parent[i] {
            data.o_i_c[p].mass += c.mass;
            data.o_i_c[p].h += c.h;
        }
        let f = Force { n: g.cross(&c.h), f: -g * c.mass };
        data.gravity_torque[i] = data.o_s[i].dot(&f);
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
