//! The joint-space mass matrix by the Composite Rigid Body Algorithm.
//!
//! Featherstone (2008) §6.2, Table 6.2; spatial_v2 `HandC.m`; Pinocchio `crba`
//! (`Convention::LOCAL`). Everything stays in the joint frames: with the DH-shaped internal frames
//! of the joint layer (`joint`), carrying an inertia or a force across a joint is four elementary steps, and
//! `S_jᵀ F` is one component of F, so no forward kinematics is needed.

use crate::data::Data;
use crate::error::{AlgorithmError, Result};
use crate::model::Model;
use crate::scalar::Real;
use nalgebra::DMatrix;

use super::coupled::{self, Out};
use super::topology::{angles, dispatch_tree, placement, Topology};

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
pub fn crba<'d, S: Real>(
    model: &Model,
    data: &'d mut Data<S>,
    q: &[S],
) -> Result<&'d DMatrix<S>, AlgorithmError> {
    model.check_state(q, &[])?;
    coupled::run(model, data, q, [], &[Out::Mass], |data, q, []| {
        data.reserve_mass_matrix().map(|()| crba_unchecked(model, data, q))
    })??;
    Ok(&data.mass_matrix)
}

/// [`crba`] on a checked q, M reserved.
pub(crate) fn crba_unchecked<S: Real>(model: &Model, data: &mut Data<S>, q: &[S]) {
    if model.dh_chain {
        return super::crba_chain::crba_dh_chain(model, data, q);
    }
    dispatch_tree!(model, crba_tree::<S>(model, data, q));
}

/// The CRBA as in Featherstone's Table 6.2, for any tree (the reference the chain kernel
/// `crba_chain` is tested against).
pub(crate) fn crba_tree<S: Real, T: Topology>(model: &Model, data: &mut Data<S>, q: &[S]) {
    let n = model.nv_full();
    angles::<S, T>(model, data, q);
    for i in 0..n {
        // λ(i)_M_i(q_i); the root's is never needed (no parent to carry inertia or force to)
        if model.parent[i].is_some() {
            data.xj[i] = placement::<S, T>(model, data, q, i);
        }
        data.i_c[i] = model.inertia[i].lift();
    }
    let m = data.mass_matrix.as_mut_slice();
    for i in (0..n).rev() {
        // every child has a larger index, so I^c_i is complete here
        let ic = data.i_c[i];
        // F = I^c_i S_i
        let mut f = model.jm[i].inertia_times_axis(&ic);
        m[i * n + i] = model.jm[i].project(&f) + S::from_f64(model.armature[i]);
        let mut j = i;
        while let Some(k) = model.parent[j] {
            // F = λ(j)X*_j F;  M_ki = M_ik = S_kᵀ F  (column-major: (k, i) is k + i n)
            f = data.xj[j].act_force(&f);
            let mki = model.jm[k].project(&f);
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

/// Zeroes M_ij for joints i, j on different branches (neither is an ancestor of the other).
#[inline]
pub(crate) fn clear_unrelated<S: Real>(model: &Model, data: &mut Data<S>) {
    if model.chain {
        return;
    }
    let n = model.nv_full();
    for i in 0..n {
        for k in 0..i {
            if !model.is_ancestor(k, i) {
                data.mass_matrix[(k, i)] = S::zero();
                data.mass_matrix[(i, k)] = S::zero();
            }
        }
    }
}
