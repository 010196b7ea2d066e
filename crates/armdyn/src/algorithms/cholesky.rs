//! Forward dynamics by a Cholesky solve with the mass matrix: `M q̈ = τ − bias − τ_friction`.
//!
//! The O(n³) textbook route, used as a cross-check of [`super::aba::aba`] and wherever M is needed
//! anyway. M comes from [`super::crba::crba`], the bias from RNEA with q̈ = 0.

use crate::data::Data;
use crate::error::{Error, Result};
use crate::model::Model;
use nalgebra::{DMatrix, DVector};

use super::crba::crba_unchecked;
use super::rnea::{bias_unchecked, friction_unchecked, Friction};

/// Factorises `data.mass_matrix = L Lᵀ` in place into `data.chol` (lower triangle).
///
/// # Errors
/// [`Error::SingularMassMatrix`] naming the first joint whose pivot is not positive.
pub fn cholesky_factor(model: &Model, data: &mut Data) -> Result<()> {
    factor(&data.mass_matrix, &mut data.chol)
        .map_err(|(k, pivot)| Error::SingularMassMatrix { joint: model.joints()[k].name.clone(), pivot })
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

/// Computes the joint accelerations by a Cholesky solve,
/// `q̈ = M(q)⁻¹ (τ − C q̇ − g − τ_friction)`.
///
/// CRBA for M, RNEA with q̈ = 0 for the bias, then `M = L Lᵀ`. Stored in `data.qdd` (M in
/// `data.mass_matrix`, L in `data.chol`); allocates nothing.
///
/// # Errors
/// Wrong lengths or non-finite inputs; [`Error::SingularMassMatrix`] naming the joint.
pub fn forward_dynamics_cholesky<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    friction: Friction,
) -> Result<&'d DVector<f64>> {
    model.check_input("q", q)?;
    model.check_input("qd", qd)?;
    model.check_input("tau", tau)?;
    crba_unchecked(model, data, q);
    bias_unchecked(model, data, q, qd);
    friction_unchecked(model, data, qd, friction);
    cholesky_factor(model, data)?;
    let mut x = std::mem::take(&mut data.qdd);
    for k in 0..model.nv() {
        x[k] = tau[k] - data.bias[k] - data.friction_torque[k];
    }
    cholesky_solve_in_place(data, &mut x);
    data.qdd = x;
    Ok(&data.qdd)
}
