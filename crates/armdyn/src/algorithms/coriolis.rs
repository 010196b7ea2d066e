//! The Christoffel-consistent Coriolis matrix C(q, q̇), by a recursive O(n²) algorithm.
//!
//! Echeandia & Wensing, "Numerical methods to compute the Coriolis matrix and Christoffel
//! symbols for rigid-body systems", J. Comput. Nonlinear Dyn. 16(9), 2021; Pinocchio
//! `computeCoriolisMatrix`. With J_k the world Jacobian of body k and
//!
//! ```text
//! B_k = ½ [ (v_k ×*) I_k − I_k (v_k ×) + (I_k v_k) ×̄* ]      (f ×̄* v := v ×* f)
//! C   = Σ_k J_kᵀ (I_k J̇_k + B_k J_k)
//! ```
//!
//! `C q̇ = Σ J_kᵀ (I_k J̇_k q̇ + v_k ×* I_k v_k)` is the bias without gravity, and
//! `B_k + B_kᵀ = İ_k`, so `Ṁ = C + Cᵀ`: this C is the one given by the Christoffel symbols of M.
//! In world coordinates (about the world origin) `B_k` has the sparse form
//!
//! ```text
//! B_k = [[B11, 0], [−[l]×, 0]],  B11 = ½([ω]× Ī − Ī [ω]×) − ½(h uᵀ + u hᵀ) + (u·h) 1 − ½ [n]×
//! ```
//! with `v_k = (ω, u)`, `I_k = (m, h, Ī)` and momentum `I_k v_k = (n, l)`, so composite sums are
//! a 3×3 block and a 3-vector per joint.

use crate::data::Data;
use crate::error::{AlgorithmError, Result};
use crate::joint::DofRole;
use crate::model::Model;
use crate::scalar::Real;
use crate::spatial::{Force, Inertia, Motion, M3};
use nalgebra::DMatrix;

use super::coupled::{self, Out};
use super::crba::clear_unrelated;
use super::kinematics::world_pass;

/// Computes the Coriolis matrix C(q, q̇), the factorisation given by the Christoffel symbols of
/// the first kind, `c_kj = Σ_i ½ (∂m_kj/∂q_i + ∂m_ki/∂q_j − ∂m_ij/∂q_k) q̇_i`, so that
/// `Ṁ − 2C` is skew-symmetric and `C q̇ + g = bias`.
///
/// ```text
/// forward:   0_M_i, S_i, v_i = v_λ + S_i q̇_i, Ṡ_i = v_i × S_i, I_i, B_i   (world)
/// backward:  I^c_i = I_i + Σ children,  B^c_i = B_i + Σ children
///            F1 = I^c_i Ṡ_i + B^c_i S_i,  F2 = I^c_i S_i,  F3 = B^c_iᵀ S_i
///            C_ii = S_iᵀ F1,  M_ii = S_iᵀ F2 + armature_i
///            for each ancestor j of i:  C_ji = S_jᵀ F1,  C_ij = Ṡ_jᵀ F2 + S_jᵀ F3,  M_ij = S_jᵀ F2
/// ```
/// Stored in `data.coriolis`; the mass matrix comes for free and is stored in
/// `data.mass_matrix`. Allocates nothing.
///
/// # Errors
/// `q`, `qd` of the wrong length or not finite.
///
/// ```
/// use armdyn::{builtin, coriolis, Data};
/// let model = builtin::planar2(&Default::default()).unwrap();
/// let mut data = Data::new(&model);
/// let (q, qd) = ([0.1, 0.7], [0.4, -1.1]);
/// let c = coriolis(&model, &mut data, &q, &qd).unwrap();
/// // C12 = −m2 L1 L2 sin q2 (q̇1 + q̇2)
/// assert!((c[(0, 1)] + 0.7f64.sin() * (0.4 - 1.1)).abs() < 1e-12);
/// ```
#[doc(alias = "C")]
#[doc(alias = "coriolis_matrix")]
pub fn coriolis<'d, S: Real>(
    model: &Model,
    data: &'d mut Data<S>,
    q: &[S],
    qd: &[S],
) -> Result<&'d DMatrix<S>, AlgorithmError> {
    model.check_state(q, &[("qd", qd)])?;
    coupled::run(model, data, q, [qd], &[Out::Coriolis, Out::Mass], |data, q, [qd]| {
        data.reserve_mass_matrix()?;
        data.reserve_coriolis()?;
        coriolis_unchecked(model, data, q, qd);
        Ok::<(), AlgorithmError>(())
    })??;
    Ok(&data.coriolis)
}

/// The passes of [`coriolis`] on checked inputs, M and C reserved. Leaves the world composite inertias `I^c_i` in `data.o_i_c` and
/// the world motion subspaces in `data.o_s` (for [`super::all_terms`]).
pub(crate) fn coriolis_unchecked<S: Real>(model: &Model, data: &mut Data<S>, q: &[S], qd: &[S]) {
    world_pass(model, data, q);
    let n = model.nv_full();
    for i in 0..n {
        let s = data.o_s[i];
        // v_i = v_λ + S_i q̇_i (a multi-dof joint's dofs all move with its child: the head adds
        // Σ_k S_k q̇_k, the followers nothing)
        let v_p = match model.parent[i] {
            Some(p) => data.o_v[p],
            None => Motion::zero(),
        };
        let v = match model.jm[i].role {
            DofRole::Single { .. } => v_p + s * qd[i],
            DofRole::Head { head } => {
                let nv = model.heads[head].nv;
                (i..i + nv).fold(v_p, |v, k| v + data.o_s[k] * qd[k])
            }
            DofRole::Follower { .. } => v_p,
        };
        data.o_v[i] = v;
        // Ṡ_i = v_i × S_i
        data.o_sdot[i] = v.cross_motion(&s);
        let inertia = model.inertia[i].lifted::<S>().transformed(&data.o_m_i[i]);
        let mom = inertia.mul_motion(&v);
        data.o_i_c[i] = inertia;
        data.o_b11_c[i] = coriolis_block(&inertia, &v, &mom);
        data.o_l_c[i] = mom.f;
    }
    let (c, m) = (data.coriolis.as_mut_slice(), data.mass_matrix.as_mut_slice());
    for i in (0..n).rev() {
        let (ic, b11, l) = (data.o_i_c[i], data.o_b11_c[i], data.o_l_c[i]);
        if let Some(p) = model.parent[i] {
            data.o_i_c[p] += ic;
            data.o_b11_c[p] += b11;
            data.o_l_c[p] += l;
        }
        let (s, sd) = (data.o_s[i], data.o_sdot[i]);
        // F1 = I^c Ṡ + B^c S, with B^c S = (B11 S_ω, −l × S_ω)
        let f1 = ic.mul_motion(&sd) + Force { n: b11 * s.w, f: s.w.cross(&l) };
        // F2 = I^c S
        let f2 = ic.mul_motion(&s);
        // F3 = B^cᵀ S = (B11ᵀ S_ω + l × S_v, 0)
        let f3n = b11.tr_mul(&s.w) + l.cross(&s.v);
        c[i * n + i] = s.dot(&f1);
        m[i * n + i] = s.dot(&f2) + S::from_f64(model.armature[i]);
        let mut j = model.parent[i];
        while let Some(k) = j {
            let (sk, sdk) = (&data.o_s[k], &data.o_sdot[k]);
            // column-major: (row k, column i) is k + i n
            c[i * n + k] = sk.dot(&f1);
            c[k * n + i] = sdk.dot(&f2) + sk.w.dot(&f3n);
            let mki = sk.dot(&f2);
            m[i * n + k] = mki;
            m[k * n + i] = mki;
            j = model.parent[k];
        }
    }
    if !model.chain {
        clear_unrelated(model, data);
        for i in 0..n {
            for k in 0..i {
                if !model.is_ancestor(k, i) {
                    data.coriolis[(k, i)] = S::zero();
                    data.coriolis[(i, k)] = S::zero();
                }
            }
        }
    }
}

/// The angular block of `B = ½[(v ×*) I − I (v ×) + (I v) ×̄*]` in world coordinates:
/// `B11 = ½([ω]× Ī − Ī [ω]×) − ½(h uᵀ + u hᵀ) + (u·h) 1 − ½ [n]×`, with `(n, l) = I v`.
#[inline(always)]
fn coriolis_block<S: Real>(inertia: &Inertia<S>, v: &Motion<S>, mom: &Force<S>) -> M3<S> {
    let (w, u, h, ii) = (&v.w, &v.v, &inertia.h, &inertia.i_o);
    // W Ī with W = [ω]×: row r of W Ī is ω × (column r of Ī)... written out for the 6 sums below.
    let wi = |r: usize, c: usize| match r {
        0 => w.y * ii[(2, c)] - w.z * ii[(1, c)],
        1 => w.z * ii[(0, c)] - w.x * ii[(2, c)],
        _ => w.x * ii[(1, c)] - w.y * ii[(0, c)],
    };
    let uh = u.dot(h);
    let half = S::from_f64(0.5);
    let sym = |r: usize, c: usize| half * (wi(r, c) + wi(c, r)) - half * (h[r] * u[c] + u[r] * h[c]);
    let (s00, s11, s22) = (sym(0, 0) + uh, sym(1, 1) + uh, sym(2, 2) + uh);
    let (s01, s02, s12) = (sym(0, 1), sym(0, 2), sym(1, 2));
    let n = mom.n * half;
    M3::new(s00, s01 + n.z, s02 - n.y, s01 - n.z, s11, s12 + n.x, s02 + n.y, s12 - n.x, s22)
}
