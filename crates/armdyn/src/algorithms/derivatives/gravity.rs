//! The derivative of the gravity torque, `∂g/∂q`: [`super::rnea`]'s equations at q̇ = q̈ = 0,
//! where only masses and first moments remain.
//!
//! Pinocchio `computeGeneralizedGravityDerivatives`.

use crate::data::reserve_square;
use crate::data::Data;
use crate::error::AlgorithmError;
use crate::model::Model;
use crate::spatial::{Force, Motion, Vec3};
use nalgebra::DMatrix;

use super::rnea::{turns, world_subspace};
use super::Derivatives;
use crate::algorithms::topology::{angles, dispatch_tree, placement, Topology};

/// Computes the derivative of the gravity torque, `∂g/∂q` (nv × nv).
///
/// World frame, a_0 = (0; −g) the base acceleration, m^c_i and h^c_i the subtree mass and world
/// first moment of joint i:
///
/// ```text
/// forward:   α_i = a_0 × S_i = (0; −g × ω_i)                     (S_i = (ω_i; v_i), world)
/// backward:  m^c_i, h^c_i = Σ over the subtree of i
///            F_i = I^c_i a_0 = (g × h^c_i; −m^c_i g)              g_i = S_i·F_i
///            u_i = m^c_i v_i + ω_i × h^c_i      (linear part of I^c_i S_i)
///            Γ_i = I^c_i α_i + S_i ×* F_i
/// ∂g_i/∂q_k = α_k·(0; u_i)  (k ancestor of i or i),   S_i·Γ_k  (k descendant of i),   else 0
/// ```
///
/// The equations of [`super::rnea::rnea_derivatives`] with v = 0, q̈ = 0 (ψ = 0, İ = 0); on a
/// multi-dof model "k ancestor of i or i" counts every dof of i's own joint, and ∂/∂q is in the
/// tangent space.
/// Pinocchio `computeGeneralizedGravityDerivatives`. Stored in `derivatives.dg_dq` (row i =
/// torque i, column k = coordinate k); g itself in `data.gravity_torque`. Allocates nothing
/// after the first call.
///
/// # Errors
/// `q` of the wrong length or not finite; [`AlgorithmError::Memory`] when the first call cannot
/// allocate the result.
///
/// ```
/// use armdyn::{builtin, Data, Derivatives, gravity_derivatives};
/// let model = builtin::planar2(&Default::default()).unwrap();
/// let (mut data, mut derivatives) = (Data::new(&model), Derivatives::new(&model));
/// // g_2 = g m2 L2 cos(q1 + q2): ∂g_2/∂q_1 = ∂g_2/∂q_2 = −9.81 · 1 · 1 · sin(π/2) at q = (π/2, 0)
/// let q = [std::f64::consts::FRAC_PI_2, 0.0];
/// let dg = gravity_derivatives(&model, &mut data, &mut derivatives, &q).unwrap();
/// assert!((dg[(1, 0)] + 9.81).abs() < 1e-12 && (dg[(1, 1)] + 9.81).abs() < 1e-12);
/// ```
#[doc(alias = "computeGeneralizedGravityDerivatives")]
pub fn gravity_derivatives<'w>(
    model: &Model,
    data: &mut Data,
    derivatives: &'w mut Derivatives,
    q: &[f64],
) -> Result<&'w DMatrix<f64>, AlgorithmError> {
    model.check_state(q, &[])?;
    if let Some(r) = model.reduction.as_deref() {
        let body = |data: &mut Data, d: &mut Derivatives, q: &[f64]| {
            gravity_derivatives_unchecked(model, data, d, q)
        };
        return super::coupled::gravity(model, r, data, derivatives, q, body);
    }
    reserve_square(&mut derivatives.dg_dq, model.nv_full(), "∂g/∂q")?;
    gravity_derivatives_unchecked(model, data, derivatives, q);
    Ok(&derivatives.dg_dq)
}

/// [`gravity_derivatives`] on a checked q, its result reserved.
pub(crate) fn gravity_derivatives_unchecked(model: &Model, data: &mut Data, d: &mut Derivatives, q: &[f64]) {
    dispatch_tree!(model, gravity_impl(model, data, d, q));
}

/// [`gravity_derivatives_unchecked`] over a [`Topology`] (at rest every body accelerates with
/// a_0, so α_k needs no parent; on a multi-dof model "k ancestor of i or i" reads "k's joint is
/// an ancestor of i or i's own joint", see [`turns`]).
#[inline(always)]
fn gravity_impl<T: Topology>(model: &Model, data: &mut Data, d: &mut Derivatives, q: &[f64]) {
    let n = model.nv_full();
    let g = model.gravity();
    angles::<f64, T>(model, data, q);
    for i in 0..n {
        let x = placement::<f64, T>(model, data, q, i);
        let o = x.compose_onto(model.parent[i].map(|p| &data.o_m_i[p]));
        let s = world_subspace(model.jm[i].prismatic, &o);
        // α_i = a_0 × S_i = (0; −g × ω_i)
        d.alpha[i] = Motion { w: Vec3::zeros(), v: s.w.cross(&g) };
        // body mass and world first moment h = R h_body + m t
        let b = &model.inertia[i];
        d.i_c[i].mass = b.mass;
        d.i_c[i].h = o.rot * b.h + o.trans * b.mass;
        data.o_s[i] = s;
        data.o_m_i[i] = o;
    }
    for i in (0..n).rev() {
        let s = data.o_s[i];
        let (m, h) = (d.i_c[i].mass, d.i_c[i].h);
        let alpha = d.alpha[i].v;
        // F_i = I^c a_0 = (g × h; −m g), g_i = S_i·F_i
        let f = Force { n: g.cross(&h), f: -g * m };
        data.gravity_torque[i] = s.dot(&f);
        // u_i = m S_v + S_ω × h;  Γ_i = I^c α + S ×* F with I^c (0; α_v) = (h × α_v; m α_v)
        d.u[i] = Force { n: Vec3::zeros(), f: s.v * m + s.w.cross(&h) };
        d.gamma[i] = Force { n: h.cross(&alpha), f: alpha * m } + s.cross_force(&f);
        if let Some(p) = model.parent[i] {
            d.i_c[p].mass += m;
            d.i_c[p].h += h;
        }
    }
    let dg = &mut d.dg_dq;
    for k in 0..n {
        let (alpha_k, gamma_k) = (d.alpha[k].v, d.gamma[k]);
        for i in 0..n {
            dg[(i, k)] = if turns::<T>(model, k, i) {
                alpha_k.dot(&d.u[i].f)
            } else if model.is_ancestor(i, k) {
                data.o_s[i].dot(&gamma_k)
            } else {
                0.0
            };
        }
    }
}
