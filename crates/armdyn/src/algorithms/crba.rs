//! The joint-space mass matrix by the Composite Rigid Body Algorithm.
//!
//! Featherstone (2008) §6.2, Table 6.2; spatial_v2 `HandC.m`; Pinocchio `crba`
//! (`Convention::WORLD`). The composite inertias are summed in the world frame, where adding a
//! child's inertia to its parent's needs no transform and `M_ji = S_jᵀ I^c_i S_i` is a dot product.

use crate::data::Data;
use crate::error::Result;
use crate::model::Model;
use nalgebra::DMatrix;

use super::kinematics::world_pass;

/// Computes the mass matrix M(q), full and symmetric (both triangles filled).
///
/// ```text
/// forward:   0_M_i = 0_M_λ(i) λ(i)_M_i(q_i);  S_i, I_i in world axes
/// backward:  I^c_i = I_i + Σ_{children c} I^c_c
///            F = I^c_i S_i
///            M_ii = S_iᵀ F + armature_i
///            M_ji = M_ij = S_jᵀ F   for every ancestor j of i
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
    world_pass(model, data, q);
    let n = model.nv();
    for i in 0..n {
        // I_i in world axes about the world origin
        data.o_i_c[i] = model.inertia[i].transformed(&data.o_m_i[i]);
    }
    let m = data.mass_matrix.as_mut_slice();
    for i in (0..n).rev() {
        let ic = data.o_i_c[i];
        if let Some(p) = model.parent[i] {
            // I^c_λ += I^c_i
            data.o_i_c[p] += ic;
        }
        // F = I^c_i S_i
        let f = ic.mul_motion(&data.o_s[i]);
        m[i * n + i] = data.o_s[i].dot(&f) + model.armature[i];
        let mut j = model.parent[i];
        while let Some(k) = j {
            // M_ki = M_ik = S_kᵀ F (column-major: (k, i) is k + i n)
            let mki = data.o_s[k].dot(&f);
            m[i * n + k] = mki;
            m[k * n + i] = mki;
            j = model.parent[k];
        }
    }
    // Entries of joints in different branches are zero; clear them (they are never written above).
    clear_unrelated(model, data);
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
