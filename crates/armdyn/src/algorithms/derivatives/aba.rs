//! Derivatives of forward dynamics, `∂q̈/∂q`, `∂q̈/∂q̇`, `∂q̈/∂τ = M⁻¹`, from the derivatives of
//! inverse dynamics at the forward-dynamics solution and one Cholesky factorisation of M.
//!
//! Carpentier & Mansard, RSS 2018, §IV (Pinocchio `computeABADerivatives`): differentiating
//! `τ = ID(q, q̇, FD(q, q̇, τ))` gives `∂q̈/∂x = −M⁻¹ ∂ID/∂x` and `∂q̈/∂τ = M⁻¹`.

use crate::algorithms::cholesky::cholesky_solve_in_place;
use crate::algorithms::rnea::{check_forces, friction_unchecked};
use crate::data::Data;
use crate::error::AlgorithmError;
use crate::model::Model;
use crate::spatial::Force;
use crate::Friction;
use nalgebra::DMatrix;

use super::{Derivatives, ForwardDynamicsDerivatives};

use super::rnea::{add_acceleration, add_viscous, fill_derivatives, fill_mass_matrix, passes};

/// Computes the derivatives of the forward dynamics
/// `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q) − τ_f(q̇))` with respect to q, q̇ and τ, with the friction
/// terms `τ_f` that `friction` selects.
///
/// ```text
/// passes of rnea_derivatives at q̈ = 0: bias C q̇ + g, M (and everything but the q̈ terms)
/// M = L Lᵀ (Cholesky),  q̈ = M⁻¹ (τ − τ_f − bias),  then the q̈ terms (linear in q̈) added
/// ∂τ/∂q, ∂τ/∂q̇ (+ B) at (q, q̇, q̈)              M⁻¹ = L⁻ᵀ L⁻¹
/// ∂q̈/∂q = −M⁻¹ ∂τ/∂q     ∂q̈/∂q̇ = −M⁻¹ ∂τ/∂q̇     ∂q̈/∂τ = M⁻¹
/// ```
///
/// Carpentier & Mansard (RSS 2018) §IV; Pinocchio `computeABADerivatives` (which is
/// `Friction::None`, and obtains q̈ and M⁻¹ from ABA-like sweeps instead). Here M comes free
/// with the RNEA-derivative passes, so q̈ needs no ABA: one Cholesky factorisation gives q̈ and
/// M⁻¹ (measured faster than running ABA first and the derivative passes at its q̈). Viscous
/// friction adds B = diag(b) to ∂τ/∂q̇; Coulomb friction is piecewise constant in q̇ (zero
/// derivative for q̇ ≠ 0; at q̇ = 0 the jump has none, and zero is used). Results (nv × nv,
/// row i = acceleration i, column k = coordinate k) in `derivatives.dqdd_dq`, `.dqdd_dqd`,
/// `.minv`, returned by name; q̈ in `data.qdd`; also fills `dtau_dq`, `dtau_dqd`,
/// `data.mass_matrix` and `data.chol`. `q` has length nq, `qd` and `tau` nv; derivatives in q
/// are in the tangent space (as [`super::rnea::rnea_derivatives`]'s, on multi-dof models too).
/// Allocates nothing after the first call.
///
/// # Errors
/// Wrong lengths or non-finite inputs; [`AlgorithmError::SingularMassMatrix`] naming the joint;
/// [`AlgorithmError::Memory`] when the first call cannot allocate the results.
///
/// ```
/// use armdyn::{builtin, crba, Data, Derivatives, Friction, aba_derivatives};
/// let model = builtin::planar2(&Default::default()).unwrap();
/// let (mut data, mut derivatives) = (Data::new(&model), Derivatives::new(&model));
/// let (q, qd, tau) = ([0.3, -0.2], [0.5, 1.0], [0.1, 0.2]);
/// let d = aba_derivatives(&model, &mut data, &mut derivatives, &q, &qd, &tau, Friction::None).unwrap();
/// let minv = d.minv.clone();
/// let m = crba(&model, &mut data, &q).unwrap();
/// assert!((m * minv - nalgebra::DMatrix::<f64>::identity(2, 2)).abs().max() < 1e-12);
/// ```
#[doc(alias = "computeABADerivatives")]
#[doc(alias = "forward_dynamics_derivatives")]
pub fn aba_derivatives<'w>(
    model: &Model,
    data: &mut Data,
    derivatives: &'w mut Derivatives,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    friction: Friction,
) -> Result<ForwardDynamicsDerivatives<'w>, AlgorithmError> {
    model.check_state(q, &[("qd", qd), ("tau", tau)])?;
    aba_derivatives_unchecked(model, data, derivatives, q, qd, tau, friction, None)
}

/// Computes the derivatives of the forward dynamics under external forces,
/// `q̈ = M⁻¹ (τ − C q̇ − g − τ_f + Σ_j J_jᵀ f_j)` ([`crate::aba_with_forces`]), with respect to
/// q, q̇ and τ: Pinocchio's `computeABADerivatives(model, data, q, v, tau, fext)`.
///
/// ```text
/// q̈ as aba_with_forces;  ∂q̈/∂q = −M⁻¹ ∂τ/∂q,  ∂q̈/∂q̇ = −M⁻¹ ∂τ/∂q̇,  ∂q̈/∂τ = M⁻¹
/// ```
///
/// with ∂τ/∂q, ∂τ/∂q̇ those of [`super::rnea::rnea_derivatives_with_forces`] at (q, q̇, q̈) (the
/// forces are constant in their joint frames and turn with the bodies). Results as
/// [`aba_derivatives`]. Allocates nothing after the first call.
///
/// # Errors
/// As [`aba_derivatives`]; `fext` of another length than the number of joints, or not finite.
#[doc(alias = "computeABADerivatives")]
#[allow(clippy::too_many_arguments)]
pub fn aba_derivatives_with_forces<'w>(
    model: &Model,
    data: &mut Data,
    derivatives: &'w mut Derivatives,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    fext: &[Force],
    friction: Friction,
) -> Result<ForwardDynamicsDerivatives<'w>, AlgorithmError> {
    model.check_state(q, &[("qd", qd), ("tau", tau)])?;
    check_forces(model, fext)?;
    aba_derivatives_unchecked(model, data, derivatives, q, qd, tau, friction, Some(fext))
}

/// [`aba_derivatives`] (with `fext`: [`aba_derivatives_with_forces`]) on checked inputs.
#[allow(clippy::too_many_arguments)]
fn aba_derivatives_unchecked<'w>(
    model: &Model,
    data: &mut Data,
    derivatives: &'w mut Derivatives,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    friction: Friction,
    fext: Option<&[Force]>,
) -> Result<ForwardDynamicsDerivatives<'w>, AlgorithmError> {
    data.reserve_mass_matrix()?;
    data.reserve_cholesky()?;
    derivatives.reserve_forward(model.nv())?;
    let d = derivatives;
    let n = model.nv();
    // the passes at q̈ = 0: the bias C q̇ + g (− Σ Jᵀ f_ext) in data.tau, M
    friction_unchecked(model, data, qd, friction);
    passes(model, data, d, q, qd, None, true, fext);
    fill_mass_matrix(model, data, d);
    // M = L Lᵀ;  q̈ = M⁻¹ (τ − τ_f − bias)
    factor_lower(data.mass_matrix.as_slice(), data.chol.as_mut_slice(), n).map_err(|(k, pivot)| {
        AlgorithmError::SingularMassMatrix {
            joint: model.joints()[model.joint_of_dof(k)].name.clone(),
            pivot,
        }
    })?;
    let mut qdd = std::mem::take(&mut data.qdd);
    for k in 0..n {
        qdd[k] = tau[k] - data.friction_torque[k] - data.tau[k];
    }
    cholesky_solve_in_place(data, &mut qdd);
    // what q̈ adds (α, Γ, τ), then ∂τ/∂q, ∂τ/∂q̇ (+ B)
    add_acceleration(model, data, d, qdd.as_slice());
    data.qdd = qdd;
    fill_derivatives(model, data, d);
    add_viscous(model, &mut d.dtau_dqd, friction);
    // M⁻¹ = L⁻ᵀ L⁻¹
    inverse_from_cholesky(data.chol.as_slice(), d.dqdd_dqd.as_mut_slice(), d.minv.as_mut_slice(), n);
    // ∂q̈/∂q = −M⁻¹ ∂τ/∂q,  ∂q̈/∂q̇ = −M⁻¹ ∂τ/∂q̇
    neg_product(&d.minv, &d.dtau_dq, &mut d.dqdd_dq);
    neg_product(&d.minv, &d.dtau_dqd, &mut d.dqdd_dqd);
    Ok(ForwardDynamicsDerivatives { dqdd_dq: &d.dqdd_dq, dqdd_dqd: &d.dqdd_dqd, minv: &d.minv })
}

/// `out = −a b` for square matrices of one size (nalgebra's `gemm` may allocate packing
/// buffers). Up to 8 × 8 the columns of `out` are accumulated in registers (one 8-lane vector:
/// the matrices are copied into zero-padded 8 × 8 arrays first); larger sizes go column by column.
fn neg_product(a: &DMatrix<f64>, b: &DMatrix<f64>, out: &mut DMatrix<f64>) {
    let n = a.nrows();
    if n <= 8 {
        let mut pa = [[0.0f64; 8]; 8];
        for (k, col) in pa.iter_mut().enumerate().take(n) {
            col[..n].copy_from_slice(&a.as_slice()[k * n..(k + 1) * n]);
        }
        for j in 0..n {
            let bj = &b.as_slice()[j * n..(j + 1) * n];
            let mut acc = [0.0f64; 8];
            for (col, x) in pa.iter().zip(bj) {
                for (o, a) in acc.iter_mut().zip(col) {
                    *o -= a * x;
                }
            }
            out.as_mut_slice()[j * n..(j + 1) * n].copy_from_slice(&acc[..n]);
        }
        return;
    }
    for j in 0..n {
        let col = &mut out.as_mut_slice()[j * n..(j + 1) * n];
        col.fill(0.0);
        for k in 0..n {
            let x = -b[(k, j)];
            let a_k = &a.as_slice()[k * n..(k + 1) * n];
            for (o, a) in col.iter_mut().zip(a_k) {
                *o += a * x;
            }
        }
    }
}

/// `M⁻¹ = L⁻ᵀ L⁻¹` from the lower Cholesky factor `l` (column-major n × n); `linv` is scratch
/// (it holds L⁻¹ afterwards, upper triangle zero).
fn inverse_from_cholesky(l: &[f64], linv: &mut [f64], minv: &mut [f64], n: usize) {
    // column j of L⁻¹: L x = e_j by forward substitution, column-oriented (axpy on L's columns)
    for j in 0..n {
        let x = &mut linv[j * n..(j + 1) * n];
        x.fill(0.0);
        x[j] = 1.0;
        for k in j..n {
            let l_k = &l[k * n..(k + 1) * n];
            let xk = x[k] / l_k[k];
            x[k] = xk;
            for (xi, lik) in x[k + 1..].iter_mut().zip(&l_k[k + 1..]) {
                *xi -= lik * xk;
            }
        }
    }
    // M⁻¹_ij = Σ_k L⁻¹_ki L⁻¹_kj, k ≥ max(i, j): a dot product of two columns of L⁻¹
    for j in 0..n {
        let cj = &linv[j * n..(j + 1) * n];
        for i in j..n {
            let ci = &linv[i * n..(i + 1) * n];
            let s: f64 = ci[i..].iter().zip(&cj[i..]).map(|(a, b)| a * b).sum();
            minv[j * n + i] = s;
            minv[i * n + j] = s;
        }
    }
}

/// `M = L Lᵀ` for the column-major n × n `m` into the lower triangle of `l` (left-looking, by
/// columns); `Err((k, pivot))` at the first pivot that is not positive (relative 1e-12).
fn factor_lower(m: &[f64], l: &mut [f64], n: usize) -> std::result::Result<(), (usize, f64)> {
    let scale = (0..n).map(|k| m[k * n + k].abs()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    for j in 0..n {
        let (done, rest) = l.split_at_mut(j * n);
        let col = &mut rest[..n];
        col[j..].copy_from_slice(&m[j * n + j..(j + 1) * n]);
        // column j −= L_jk column k, k < j (rows j..n)
        for k in 0..j {
            let ck = &done[k * n..(k + 1) * n];
            let ljk = ck[j];
            for (c, x) in col[j..].iter_mut().zip(&ck[j..]) {
                *c -= ljk * x;
            }
        }
        let d = col[j];
        if d.is_nan() || d <= 1e-12 * scale {
            return Err((j, d));
        }
        let d = d.sqrt();
        col[j] = d;
        let inv = 1.0 / d;
        for c in &mut col[j + 1..] {
            *c *= inv;
        }
    }
    Ok(())
}
