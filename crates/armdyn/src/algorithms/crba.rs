//! The joint-space mass matrix by the Composite Rigid Body Algorithm.
//!
//! Featherstone (2008) §6.2, Table 6.2; spatial_v2 `HandC.m`; Pinocchio `crba`
//! (`Convention::LOCAL`). Everything stays in the joint frames: with the DH-shaped internal frames
//! of the crate-private `dh` module, carrying an inertia or a force across a joint is four elementary steps, and
//! `S_jᵀ F` is one component of F, so no forward kinematics is needed.

use crate::data::Data;
use crate::error::Result;
use crate::model::Model;
use crate::spatial::{Force, Inertia};
use nalgebra::DMatrix;

/// Computes the mass matrix M(q), full and symmetric (both triangles filled).
///
/// ```text
/// forward:   λ(i)X_i(q_i)
/// backward:  I^c_i = I_i + Σ_{children c} λ(c)X*_c I^c_c cX_λ(c)
///            F = I^c_i S_i
///            M_ii = S_iᵀ F + armature_i
///            for every ancestor j of i, walking up from i: F = λ(k)X*_k F (k the child of j on
///            the path), M_ji = M_ij = S_jᵀ F
/// ```
/// Stored in `data.mass_matrix` (nv × nv) and returned. Allocates nothing.
///
/// # Errors
/// `q` of the wrong length or not finite.
///
/// ```
/// use armdyn::{builtin, crba, Data};
/// let model = builtin::planar2(&Default::default()).unwrap();
/// let mut data = Data::new(&model);
/// let m = crba(&model, &mut data, &[0.3, 0.0]).unwrap();
/// // q2 = 0: M11 = m1 L1² + m2 (L1 + L2)² = 5, M12 = m2 (L2² + L1 L2) = 2, M22 = m2 L2² = 1.
/// assert!((m[(0, 0)] - 5.0).abs() < 1e-12 && (m[(0, 1)] - 2.0).abs() < 1e-12 && (m[(1, 1)] - 1.0).abs() < 1e-12);
/// ```
#[doc(alias = "mass_matrix")]
#[doc(alias = "M")]
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d DMatrix<f64>> {
    model.check_input("q", q)?;
    crba_unchecked(model, data, q);
    Ok(&data.mass_matrix)
}

pub(crate) fn crba_unchecked(model: &Model, data: &mut Data, q: &[f64]) {
    if model.dh_chain {
        return crba_dh_chain(model, data, q);
    }
    let n = model.nv();
    model.joint_sin_cos(data, q);
    for i in 0..n {
        // λ(i)_M_i(q_i); the root's is never needed (no parent to carry inertia or force to)
        if model.parent[i].is_some() {
            data.xj[i] = model.joint_x(i, q[i], data.sin_q[i], data.cos_q[i]);
        }
        data.i_c[i] = model.inertia[i];
    }
    let m = data.mass_matrix.as_mut_slice();
    for i in (0..n).rev() {
        // every child has a larger index, so I^c_i is complete here
        let ic = data.i_c[i];
        // F = I^c_i S_i
        let mut f = model.inertia_times_axis(i, &ic);
        m[i * n + i] = model.joint_project(i, &f) + model.armature[i];
        let mut j = i;
        while let Some(k) = model.parent[j] {
            // F = λ(j)X*_j F;  M_ki = M_ik = S_kᵀ F  (column-major: (k, i) is k + i n)
            f = data.xj[j].act_force(&f);
            let mki = model.joint_project(k, &f);
            m[i * n + k] = mki;
            m[k * n + i] = mki;
            j = k;
        }
        if let Some(p) = model.parent[i] {
            // I^c_λ += λ(i)X*_i I^c_i iX_λ(i)
            let moved = data.xj[i].act_inertia(&ic);
            data.i_c[p] += moved;
        }
    }
    // Entries of joints in different branches are zero; clear them (they are never written above).
    clear_unrelated(model, data);
}

/// [`crba_unchecked`] for a serial chain whose every placement but the root's is DH-shaped (every
/// real arm): the same sweep with the composite inertia carried in registers and no parent
/// look-ups, specialised for chains of revolute joints only. Writes both triangles as it goes.
fn crba_dh_chain(model: &Model, data: &mut Data, q: &[f64]) {
    if model.revolute_only {
        crba_dh_chain_impl::<true>(model, data, q)
    } else {
        crba_dh_chain_impl::<false>(model, data, q)
    }
}

#[inline(always)]
fn crba_dh_chain_impl<const REVOLUTE: bool>(model: &Model, data: &mut Data, q: &[f64]) {
    let n = model.nv();
    model.joint_sin_cos(data, q);
    let dhx = &mut data.dhx[..n];
    let (s, c) = (&data.sin_q[..n], &data.cos_q[..n]);
    for i in 1..n {
        dhx[i] = model.dh_at(i, q[i], s[i], c[i]);
    }
    let dhx = &data.dhx[..n];
    let inertia = &model.inertia[..n];
    // S_k = [e_z; 0] known at compile time for all-revolute chains, else the model's per-joint choice
    let seed = |k: usize, ic: &Inertia| {
        if REVOLUTE {
            ic.times_z_rotation()
        } else {
            model.inertia_times_axis(k, ic)
        }
    };
    let project = |k: usize, f: &Force| if REVOLUTE { f.n.z } else { model.joint_project(k, f) };
    let m = data.mass_matrix.as_mut_slice();
    // Columns i and i − 1 walk up together (two independent chains of the same transforms):
    // F = kX*_(k+1) F,  M_ki = S_kᵀ F.
    let mut ic = inertia[n - 1];
    let mut i = n - 1;
    loop {
        // F_a = I^c_i S_i,  M_ii = S_iᵀ F_a + armature_i
        let mut fa = seed(i, &ic);
        m[i * n + i] = project(i, &fa) + model.armature[i];
        if i == 0 {
            break;
        }
        // I^c_(i−1) = I_(i−1) + (i−1)X*_i I^c_i iX_(i−1)
        let x = &dhx[i];
        ic = x.act_inertia_plus(&ic, &inertia[i - 1]);
        fa = x.act_force(&fa);
        let j = i - 1;
        let m_ji = project(j, &fa);
        m[i * n + j] = m_ji;
        m[j * n + i] = m_ji;
        let mut fb = seed(j, &ic);
        m[j * n + j] = project(j, &fb) + model.armature[j];
        for k in (0..j).rev() {
            let x = &dhx[k + 1];
            fa = x.act_force(&fa);
            fb = x.act_force(&fb);
            let (m_ki, m_kj) = (project(k, &fa), project(k, &fb));
            m[i * n + k] = m_ki;
            m[j * n + k] = m_kj;
            m[k * n + i] = m_ki;
            m[k * n + j] = m_kj;
        }
        if j == 0 {
            break;
        }
        ic = dhx[j].act_inertia_plus(&ic, &inertia[j - 1]);
        i = j - 1;
    }
}

/// Zeroes M_ij for joints i, j on different branches (neither is an ancestor of the other).
#[inline]
pub(crate) fn clear_unrelated(model: &Model, data: &mut Data) {
    if model.is_chain() {
        return;
    }
    let n = model.nv();
    for i in 0..n {
        for k in 0..i {
            if !model.is_ancestor(k, i) {
                data.mass_matrix[(k, i)] = 0.0;
                data.mass_matrix[(i, k)] = 0.0;
            }
        }
    }
}
