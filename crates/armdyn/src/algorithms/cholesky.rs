//! Forward dynamics by factorising the mass matrix: `M q̈ = τ − bias − τ_friction`.
//!
//! The textbook route beside [`super::aba::aba`]: M from [`super::crba::crba`], the bias from
//! RNEA with q̈ = 0, then Featherstone's LTL factorisation `M = Lᵀ L`, which keeps the
//! branch-induced sparsity of M (RBDA §6.5, Tables 6.3 and 6.5): `L_ij ≠ 0` only where j is i or
//! an ancestor of i, so factorising costs O(n d²) and solving O(n d) for a tree of depth d (O(n³)
//! and O(n²) on a serial chain, where M is dense). The dense `L Lᵀ` factorisation below is
//! `cholesky_factor`; the derivatives of forward dynamics factor M densely on serial chains and
//! as `Lᵀ L` on branched trees.

use crate::data::Data;
use crate::error::{AlgorithmError, Result};
use crate::model::Model;
use nalgebra::{DMatrix, DVector};

use super::crba::crba_unchecked;
use super::rnea::{bias_unchecked, friction_unchecked};
use crate::model::Friction;

/// Factorises `data.mass_matrix = L Lᵀ` in place into `data.chol` (lower triangle), densely, for
/// [`cholesky_solve_in_place`]. With coupled joints M is the reduced one (nv × nv, as
/// [`crate::crba`] leaves it), dense across the branches a coupling joins, and so is its factor.
///
/// # Errors
/// [`AlgorithmError::SingularMassMatrix`] naming the first joint whose pivot is not positive (an
/// independent joint with coupled joints).
pub fn cholesky_factor(model: &Model, data: &mut Data) -> Result<(), AlgorithmError> {
    data.reserve_cholesky()?;
    factor(&data.mass_matrix, &mut data.chol).map_err(|(k, pivot)| AlgorithmError::SingularMassMatrix {
        joint: model.joints()[model.joint_of_dof(k)].name.clone(),
        pivot,
    })
}

fn factor(m: &DMatrix<f64>, l: &mut DMatrix<f64>) -> std::result::Result<(), (usize, f64)> {
    let n = m.nrows();
    let scale = (0..n).map(|k| m[(k, k)].abs()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    for j in 0..n {
        let mut d = m[(j, j)];
        for k in 0..j {
            d -= l[(j, k)] * l[(j, k)];
        }
        if d.is_nan() || d <= 1e-12 * scale {
            return Err((j, d));
        }
        let d = d.sqrt();
        l[(j, j)] = d;
        for i in j + 1..n {
            let mut s = m[(i, j)];
            for k in 0..j {
                s -= l[(i, k)] * l[(j, k)];
            }
            l[(i, j)] = s / d;
        }
    }
    Ok(())
}

/// Solves `L Lᵀ x = b` in place with the factor in `data.chol`.
pub fn cholesky_solve_in_place(data: &Data, x: &mut DVector<f64>) {
    let l = &data.chol;
    let n = l.nrows();
    for i in 0..n {
        let mut s = x[i];
        for k in 0..i {
            s -= l[(i, k)] * x[k];
        }
        x[i] = s / l[(i, i)];
    }
    for i in (0..n).rev() {
        let mut s = x[i];
        for k in i + 1..n {
            s -= l[(k, i)] * x[k];
        }
        x[i] = s / l[(i, i)];
    }
}

/// Factorises `data.mass_matrix = Lᵀ L` into the lower triangle of `data.chol`, touching only
/// the entries of joints on one branch (Featherstone 2008, Table 6.3):
///
/// ```text
/// for k = n..1:  L_kk = √H_kk
///                L_ki = H_ki / L_kk              for every ancestor i of k
///                H_ij −= L_ki L_kj               for every ancestor i of k and ancestor j of i (j ≤ i)
/// ```
///
/// # Errors
/// [`AlgorithmError::SingularMassMatrix`] naming the first joint (from the tips) whose pivot is not
/// positive.
pub(crate) fn ltl_factor(model: &Model, data: &mut Data) -> Result<(), AlgorithmError> {
    if model.is_chain() {
        return ltl_factor_chain(model, data);
    }
    ltl_factor_tree(model, data)
}

/// [`ltl_factor`] on any tree, walking up the parents.
fn ltl_factor_tree(model: &Model, data: &mut Data) -> Result<(), AlgorithmError> {
    let n = model.nv_full();
    let (h, l) = (&data.mass_matrix, &mut data.chol);
    let scale = (0..n).map(|k| h[(k, k)].abs()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    // Copy the branch entries of M's lower triangle (the others stay untouched and unread).
    for k in 0..n {
        l[(k, k)] = h[(k, k)];
        let mut i = model.parent[k];
        while let Some(a) = i {
            l[(k, a)] = h[(k, a)];
            i = model.parent[a];
        }
    }
    let l = l.as_mut_slice();
    for k in (0..n).rev() {
        // (i, j) is i + j n
        let d = l[k + k * n];
        if d.is_nan() || d <= 1e-12 * scale {
            return Err(AlgorithmError::SingularMassMatrix {
                joint: model.joints()[model.dof_joint[k]].name.clone(),
                pivot: d,
            });
        }
        let d = d.sqrt();
        l[k + k * n] = d;
        // k's ancestors, nearest first: an ancestor a's own ancestors are the rest of the path
        let mut depth = 0;
        let mut i = model.parent[k];
        while let Some(a) = i {
            data.path[depth] = a;
            depth += 1;
            i = model.parent[a];
        }
        let path = &data.path[..depth];
        // (by the reciprocal: one division per pivot, not one per entry)
        let inv = 1.0 / d;
        for &a in path {
            l[k + a * n] *= inv;
        }
        for (m, &a) in path.iter().enumerate() {
            let l_ka = l[k + a * n];
            for &b in &path[m..] {
                l[a + b * n] -= l_ka * l[k + b * n];
            }
        }
    }
    Ok(())
}

/// [`ltl_factor`] on a serial chain, where the ancestors of k are k − 1, …, 0: the same
/// operations in the same order (so the same bits), on the column-major slices of M and L
/// without the walk up the parents.
fn ltl_factor_chain(model: &Model, data: &mut Data) -> Result<(), AlgorithmError> {
    let n = model.nv_full();
    let (h, l) = (data.mass_matrix.as_slice(), data.chol.as_mut_slice());
    let scale = (0..n).map(|k| h[k + k * n].abs()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    // (i, j) is i + j n; the lower triangle of M
    for j in 0..n {
        l[j + j * n..(j + 1) * n].copy_from_slice(&h[j + j * n..(j + 1) * n]);
    }
    for k in (0..n).rev() {
        let d = l[k + k * n];
        if d.is_nan() || d <= 1e-12 * scale {
            return Err(AlgorithmError::SingularMassMatrix {
                joint: model.joints()[k].name.clone(),
                pivot: d,
            });
        }
        let d = d.sqrt();
        l[k + k * n] = d;
        let inv = 1.0 / d;
        for a in (0..k).rev() {
            l[k + a * n] *= inv;
        }
        for a in (0..k).rev() {
            let l_ka = l[k + a * n];
            for b in (0..=a).rev() {
                l[a + b * n] -= l_ka * l[k + b * n];
            }
        }
    }
    Ok(())
}

/// Solves `Lᵀ L x = b` in place with the factor of [`ltl_factor`] (Featherstone 2008, Table 6.5):
/// `Lᵀ y = b` from the tips down, then `L x = y` from the root up, each along the branches.
pub(crate) fn ltl_solve_in_place(model: &Model, data: &Data, x: &mut DVector<f64>) {
    ltl_solve_transposed_in_place(model, data, x.as_mut_slice());
    ltl_solve_lower_in_place(model, data, x.as_mut_slice());
}

/// The first half of [`ltl_solve_in_place`]: `Lᵀ y = b` in place, from the tips down.
pub(crate) fn ltl_solve_transposed_in_place(model: &Model, data: &Data, x: &mut [f64]) {
    let l = &data.chol;
    let n = model.nv_full();
    for i in (0..n).rev() {
        x[i] /= l[(i, i)];
        let xi = x[i];
        let mut j = model.parent[i];
        while let Some(a) = j {
            x[a] -= l[(i, a)] * xi;
            j = model.parent[a];
        }
    }
}

/// The second half of [`ltl_solve_in_place`]: `L x = y` in place, from the root up.
pub(crate) fn ltl_solve_lower_in_place(model: &Model, data: &Data, x: &mut [f64]) {
    let l = &data.chol;
    for i in 0..model.nv_full() {
        let mut s = x[i];
        let mut j = model.parent[i];
        while let Some(a) = j {
            s -= l[(i, a)] * x[a];
            j = model.parent[a];
        }
        x[i] = s / l[(i, i)];
    }
}

/// [`ltl_solve_transposed_in_place`] for W right-hand sides at once, held as the rows of `y`
/// (`y[i]` = entry i of each): `Lᵀ Y = B` in place, from the tips down, W entries per step;
/// each column the same operations as the one-vector solve (the same bits).
pub(crate) fn ltl_solve_transposed_rows<const W: usize>(model: &Model, data: &Data, y: &mut [[f64; W]]) {
    let n = model.nv_full();
    let l = data.chol.as_slice();
    for i in (0..n).rev() {
        // column-major: L_ia is l[i + a n]
        let l_ii = l[i + i * n];
        let yi = y[i].map(|x| x / l_ii);
        y[i] = yi;
        let mut j = model.parent[i];
        while let Some(a) = j {
            let l_ia = l[i + a * n];
            for (ya, yi) in y[a].iter_mut().zip(yi) {
                *ya -= l_ia * yi;
            }
            j = model.parent[a];
        }
    }
}

/// [`ltl_solve_lower_in_place`] for W right-hand sides held as the rows of `x`: `L X = Y` in
/// place, from the root up; each column the same bits as the one-vector solve.
pub(crate) fn ltl_solve_lower_rows<const W: usize>(model: &Model, data: &Data, x: &mut [[f64; W]]) {
    let n = model.nv_full();
    let l = data.chol.as_slice();
    for i in 0..n {
        let mut s = x[i];
        let mut j = model.parent[i];
        while let Some(a) = j {
            let l_ia = l[i + a * n];
            for (s, xa) in s.iter_mut().zip(x[a]) {
                *s -= l_ia * xa;
            }
            j = model.parent[a];
        }
        let l_ii = l[i + i * n];
        x[i] = s.map(|v| v / l_ii);
    }
}

/// Computes the joint accelerations by factorising the mass matrix,
/// `q̈ = M(q)⁻¹ (τ − C q̇ − g − τ_friction)`.
///
/// CRBA for M, RNEA with q̈ = 0 for the bias, then the sparse `M = Lᵀ L` (Featherstone Table 6.3) and
/// its solve: a second algorithm for [`crate::aba`]'s quantity, independent of it (the tests
/// check one against the other). Stored in `data.qdd` (M in `data.mass_matrix`); allocates
/// nothing after the first call.
///
/// # Errors
/// Wrong lengths or non-finite inputs; [`AlgorithmError::SingularMassMatrix`] naming the joint.
pub fn forward_dynamics_cholesky<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    friction: Friction,
) -> Result<&'d DVector<f64>, AlgorithmError> {
    model.check_state(q, &[("qd", qd), ("tau", tau)])?;
    if model.is_coupled() {
        // the reduced M is dense across the branches a coupling joins: factorised densely
        super::coupled::forward_dynamics(model, data, q, qd, tau, |data, q, qd| {
            crba_unchecked(model, data, q);
            bias_unchecked(model, data, q, qd);
            friction_unchecked(model, data, qd, friction);
        })?;
        return Ok(&data.qdd);
    }
    data.reserve_mass_matrix()?;
    data.reserve_cholesky()?;
    crba_unchecked(model, data, q);
    bias_unchecked(model, data, q, qd);
    friction_unchecked(model, data, qd, friction);
    ltl_factor(model, data)?;
    let mut x = std::mem::take(&mut data.qdd);
    for k in 0..model.nv_full() {
        x[k] = tau[k] - data.bias[k] - data.friction_torque[k];
    }
    ltl_solve_in_place(model, data, &mut x);
    data.qdd = x;
    Ok(&data.qdd)
}

#[cfg(test)]
mod tests {
    use crate::testing::{random_model, random_state, RandomModelOptions, SplitMix64};
    use crate::*;

    /// `Lᵀ L` rebuilds M, L keeps M's branch sparsity, and the solve inverts M, on trees and
    /// chains.
    #[test]
    fn ltl_factor_keeps_the_branch_sparsity_and_solves() {
        for seed in 0..10 {
            let opts = if seed % 2 == 0 {
                RandomModelOptions::everything(14, seed)
            } else {
                RandomModelOptions::chain(9, seed)
            };
            let model = random_model(&opts).unwrap();
            let n = model.nv_full();
            let (q, ..) = random_state(&model, &mut SplitMix64::new(seed));
            let mut data = Data::new(&model);
            data.reserve_all().unwrap();
            crba(&model, &mut data, &q).unwrap();
            data.chol.fill(0.0);
            super::ltl_factor(&model, &mut data).unwrap();
            let mut l = data.chol.clone();
            for i in 0..n {
                for j in i + 1..n {
                    l[(i, j)] = 0.0;
                }
                for j in 0..i {
                    if !model.is_ancestor(j, i) {
                        assert_eq!(l[(i, j)], 0.0, "seed {seed}: fill-in at ({i}, {j})");
                    }
                }
            }
            let m = &data.mass_matrix;
            let err = (l.transpose() * &l - m).abs().max();
            assert!(err <= 1e-12 * m.abs().max(), "seed {seed}: LᵀL − M = {err:e}");
            if model.is_chain() {
                // the chain path is the tree path's operations without the walk: the same bits
                let mut tree = data.clone();
                super::ltl_factor_tree(&model, &mut tree).unwrap();
                for i in 0..n {
                    for j in 0..=i {
                        assert_eq!(tree.chol[(i, j)].to_bits(), data.chol[(i, j)].to_bits(), "seed {seed}");
                    }
                }
            }
            // the solves of six right-hand sides at once give each column's bits
            let b6: Vec<[f64; 6]> =
                (0..n).map(|k| std::array::from_fn(|r| ((k * 6 + r) as f64 * 0.37).cos())).collect();
            let (mut lower, mut upper) = (b6.clone(), b6.clone());
            super::ltl_solve_transposed_rows(&model, &data, &mut upper);
            super::ltl_solve_lower_rows(&model, &data, &mut lower);
            for r in 0..6 {
                let (mut up, mut lo): (Vec<f64>, Vec<f64>) =
                    (b6.iter().map(|x| x[r]).collect(), b6.iter().map(|x| x[r]).collect());
                super::ltl_solve_transposed_in_place(&model, &data, &mut up);
                super::ltl_solve_lower_in_place(&model, &data, &mut lo);
                for k in 0..n {
                    assert_eq!(
                        upper[k][r].to_bits(),
                        up[k].to_bits(),
                        "seed {seed}: Lᵀ solve, column {r}, row {k}"
                    );
                    assert_eq!(
                        lower[k][r].to_bits(),
                        lo[k].to_bits(),
                        "seed {seed}: L solve, column {r}, row {k}"
                    );
                }
            }
            let b = nalgebra::DVector::from_fn(n, |k, _| (k as f64 * 0.7).sin());
            let mut x = b.clone();
            super::ltl_solve_in_place(&model, &data, &mut x);
            let r = (m * &x - &b).abs().max();
            assert!(r <= 1e-10 * (1.0 + b.abs().max()), "seed {seed}: residual {r:e}");
        }
    }
}
