//! Derivatives of forward dynamics, `∂q̈/∂q`, `∂q̈/∂q̇`, `∂q̈/∂τ = M⁻¹`, from the derivatives of
//! inverse dynamics at the forward-dynamics solution and one Cholesky factorisation of M.
//!
//! Carpentier & Mansard, RSS 2018, §IV (Pinocchio `computeABADerivatives`): differentiating
//! `τ = ID(q, q̇, FD(q, q̇, τ))` gives `∂q̈/∂x = −M⁻¹ ∂ID/∂x` and `∂q̈/∂τ = M⁻¹`. On a serial
//! chain M is dense (`L Lᵀ`, dense products); on a branched tree the factor is the sparse
//! `M = Lᵀ L` of Featherstone's RBDA §6.5 and the products skip the zero blocks.

use crate::algorithms::cholesky::ltl_factor;
use crate::algorithms::rnea::{check_forces, friction_unchecked};
use crate::data::Data;
use crate::error::AlgorithmError;
use crate::model::Model;
use crate::spatial::Force;
use crate::Friction;

use super::{neg_product, Derivatives, ForwardDynamicsDerivatives};

use super::rnea::{add_acceleration, add_viscous, fill_derivatives, fill_mass_matrix, passes};

/// Computes the derivatives of the forward dynamics
/// `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q) − τ_f(q̇))` with respect to q, q̇ and τ, with the friction
/// terms `τ_f` that `friction` selects.
///
/// ```text
/// passes of rnea_derivatives at q̈ = 0: bias C q̇ + g, M (and everything but the q̈ terms)
/// M = L Lᵀ (Cholesky),  M⁻¹ = L⁻ᵀ L⁻¹,  q̈ = M⁻¹ (τ − τ_f − bias)
/// then the q̈ terms (linear in q̈) added: ∂τ/∂q, ∂τ/∂q̇ (+ B) at (q, q̇, q̈)
/// ∂q̈/∂q = −M⁻¹ ∂τ/∂q     ∂q̈/∂q̇ = −M⁻¹ ∂τ/∂q̇     ∂q̈/∂τ = M⁻¹
/// ```
///
/// That is the route on a serial chain, where M is dense. On a branched tree (a floating base
/// with legs and arms) the factor is Featherstone's `M = Lᵀ L`, which has no fill-in, M⁻¹ is
/// `L⁻¹ L⁻ᵀ` with `L⁻¹` on L's pattern, and the products skip the blocks of ∂τ/∂q, ∂τ/∂q̇
/// between joints on different branches, which are zero (RBDA §6.5).
///
/// Carpentier & Mansard (RSS 2018) §IV; Pinocchio `computeABADerivatives` (which is
/// `Friction::None`, and obtains q̈ and M⁻¹ from ABA-like sweeps instead). Here M comes free
/// with the RNEA-derivative passes, so q̈ needs no ABA: one Cholesky factorisation gives q̈ and
/// M⁻¹ (measured faster than running ABA first and the derivative passes at its q̈). Viscous
/// friction adds B = diag(b) to ∂τ/∂q̇; Coulomb friction is piecewise constant in q̇ (zero
/// derivative for q̇ ≠ 0; at q̇ = 0 the jump has none, and zero is used). Results (nv × nv,
/// row i = acceleration i, column k = coordinate k) in `derivatives.dqdd_dq`, `.dqdd_dqd`,
/// `.minv`, returned by name; q̈ in `data.qdd`; also fills `dtau_dq`, `dtau_dqd`,
/// `data.mass_matrix` and `data.chol` (L Lᵀ on a chain, Lᵀ L on a tree). `q` has length nq,
/// `qd` and `tau` nv; derivatives in q are in the tangent space (as
/// [`super::rnea::rnea_derivatives`]'s, on multi-dof models too). Allocates nothing after the
/// first call.
///
/// # Errors
/// Wrong lengths or non-finite inputs; [`AlgorithmError::SingularMassMatrix`] naming the joint
/// (on a chain the first from the root whose pivot is not positive, on a tree the first from
/// the tips);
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
    if let Some(r) = model.reduction.as_deref() {
        return super::coupled::forward_dynamics(
            model,
            r,
            data,
            derivatives,
            (q, qd, tau),
            None,
            friction,
            full_tree,
        );
    }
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
    if let Some(r) = model.reduction.as_deref() {
        return super::coupled::forward_dynamics(
            model,
            r,
            data,
            derivatives,
            (q, qd, tau),
            Some(fext),
            friction,
            full_tree,
        );
    }
    aba_derivatives_unchecked(model, data, derivatives, q, qd, tau, friction, Some(fext))
}

/// The inverse-dynamics derivatives of the full tree at (q, q̇, q̈) with `fext`, for the coupled
/// route (`coupled::forward_dynamics`).
fn full_tree(
    model: &Model,
    data: &mut Data,
    d: &mut Derivatives,
    (q, qd, qdd): (&[f64], &[f64], &[f64]),
    fext: Option<&[Force]>,
    friction: Friction,
) {
    super::rnea::rnea_derivatives_unchecked(model, data, d, q, qd, Some(qdd), true, fext);
    add_viscous(model, &mut d.dtau_dqd, friction);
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
    derivatives.reserve_forward(model.nv_full())?;
    let d = derivatives;
    // the passes at q̈ = 0: the bias C q̇ + g (− Σ Jᵀ f_ext) in data.tau, M
    friction_unchecked(model, data, qd, friction);
    passes(model, data, d, q, qd, None, true, fext);
    fill_mass_matrix(model, data, d);
    if model.is_chain() {
        dense_tail(model, data, d, tau, friction)?;
    } else {
        sparse_tail(model, data, d, tau, friction)?;
    }
    Ok(ForwardDynamicsDerivatives { dqdd_dq: &d.dqdd_dq, dqdd_dqd: &d.dqdd_dqd, minv: &d.minv })
}

/// The rest of [`aba_derivatives`] on a serial chain, where M is dense: q̈, the q̈ terms, and
/// `M⁻¹`, `−M⁻¹ ∂τ/∂q`, `−M⁻¹ ∂τ/∂q̇` from the dense `M = L Lᵀ` in `data.chol`.
fn dense_tail(
    model: &Model,
    data: &mut Data,
    d: &mut Derivatives,
    tau: &[f64],
    friction: Friction,
) -> Result<(), AlgorithmError> {
    let n = model.nv_full();
    // M = L Lᵀ;  M⁻¹ = L⁻ᵀ L⁻¹;  q̈ = M⁻¹ (τ − τ_f − bias)
    factor_lower(data.mass_matrix.as_slice(), data.chol.as_mut_slice(), n).map_err(|(k, pivot)| {
        AlgorithmError::SingularMassMatrix { joint: model.joints()[model.dof_joint[k]].name.clone(), pivot }
    })?;
    inverse_from_cholesky(data.chol.as_slice(), d.dqdd_dqd.as_mut_slice(), d.minv.as_mut_slice(), n);
    acceleration_from_inverse(data, d.minv.as_slice(), tau, n);
    // what q̈ adds (α, Γ, τ), then ∂τ/∂q, ∂τ/∂q̇ (+ B)
    let qdd = std::mem::take(&mut data.qdd);
    add_acceleration(model, data, d, qdd.as_slice());
    data.qdd = qdd;
    fill_derivatives(model, data, d);
    add_viscous(model, &mut d.dtau_dqd, friction);
    // ∂q̈/∂q = −M⁻¹ ∂τ/∂q,  ∂q̈/∂q̇ = −M⁻¹ ∂τ/∂q̇
    neg_product(&d.minv, &d.dtau_dq, &mut d.dqdd_dq);
    neg_product(&d.minv, &d.dtau_dqd, &mut d.dqdd_dqd);
    Ok(())
}

/// The rest of [`aba_derivatives`] on a branched tree, where M has the tree's sparsity: q̈, the
/// q̈ terms, and the three results from Featherstone's `M = Lᵀ L` (no fill-in) in `data.chol`.
///
/// ```text
/// M = Lᵀ L                 L_ik ≠ 0 only for k ⪯ i (RBDA §6.5, Table 6.3)
/// X = L⁻¹                  column k of X is nonzero on k's subtree [k, e_k) only
/// M⁻¹ = X Xᵀ:             column j sums X_{:,k} X_jk over the k ⪯ j (X_jk ≠ 0)
/// q̈ = M⁻¹ (τ − τ_f − bias)
/// −M⁻¹ B, B = ∂τ/∂q, ∂τ/∂q̇: column j sums M⁻¹_{:,k} (−B_kj) over the k with B_kj ≠ 0
///                          (B_kj = 0 for k and j on different branches)
/// ```
fn sparse_tail(
    model: &Model,
    data: &mut Data,
    d: &mut Derivatives,
    tau: &[f64],
    friction: Friction,
) -> Result<(), AlgorithmError> {
    let n = model.nv_full();
    // M = Lᵀ L;  X = L⁻¹ (in dqdd_dqd as scratch), M⁻¹ = X Xᵀ;  q̈ = M⁻¹ (τ − τ_f − bias)
    ltl_factor(model, data)?;
    ltl_inverse(&model.subtree_end, data.chol.as_slice(), &mut d.inv_diag, d.dqdd_dqd.as_mut_slice(), n);
    let x = d.dqdd_dqd.as_slice();
    product_skipping_zeros(x, |k, j| x[k * n + j], 1.0, d.minv.as_mut_slice(), n);
    acceleration_from_inverse(data, d.minv.as_slice(), tau, n);
    // what q̈ adds (α, Γ, τ), then ∂τ/∂q, ∂τ/∂q̇ (+ B)
    let qdd = std::mem::take(&mut data.qdd);
    add_acceleration(model, data, d, qdd.as_slice());
    data.qdd = qdd;
    fill_derivatives(model, data, d);
    add_viscous(model, &mut d.dtau_dqd, friction);
    // ∂q̈/∂q = −M⁻¹ ∂τ/∂q,  ∂q̈/∂q̇ = −M⁻¹ ∂τ/∂q̇
    let (minv, b) = (d.minv.as_slice(), d.dtau_dq.as_slice());
    product_skipping_zeros(minv, |k, j| b[j * n + k], -1.0, d.dqdd_dq.as_mut_slice(), n);
    let b = d.dtau_dqd.as_slice();
    product_skipping_zeros(minv, |k, j| b[j * n + k], -1.0, d.dqdd_dqd.as_mut_slice(), n);
    Ok(())
}

/// `q̈ = M⁻¹ (τ − τ_f − bias)` into `data.qdd` from the `M⁻¹` that the tails form anyway (the
/// friction torque in `data.friction_torque`, the bias in `data.tau`):
///
/// ```text
/// q̈ = Σ_k M⁻¹_{:,k} r_k,   r = τ − τ_f − bias
/// ```
///
/// a sum of independent column updates, where the two triangular solves with the factor are
/// chains of dependent steps (one per dof each way).
fn acceleration_from_inverse(data: &mut Data, minv: &[f64], tau: &[f64], n: usize) {
    let qdd = data.qdd.as_mut_slice();
    qdd.fill(0.0);
    for (k, col) in minv.chunks_exact(n).enumerate() {
        let r_k = tau[k] - data.friction_torque[k] - data.tau[k];
        for (x, m) in qdd.iter_mut().zip(col) {
            *x += m * r_k;
        }
    }
}

/// `X = L⁻¹` for the factor `M = Lᵀ L` of [`ltl_factor`] (column-major n × n `l`, read only on
/// the branch entries `L_ik`, k ⪯ i, and the diagonal) into `x`, by columns:
///
/// ```text
/// L x = e_k:  x_m = (e_k − Σ_{p ≺ m} L_mp x_p)_m · (1 / L_mm),  m = k..e_k in order (x_m = 0 elsewhere),
///             column-oriented: x_{m+1..e_m} −= L_{m+1..e_m, m} x_m
/// ```
///
/// where `[m, e_m)` is m's subtree (`subtree_end`): the descendants of m, the only rows of
/// column m of L that are not zero. Entries of `x` outside the columns' subtrees are zero.
fn ltl_inverse(subtree_end: &[usize], l: &[f64], inv_diag: &mut [f64], x: &mut [f64], n: usize) {
    x.fill(0.0);
    // (by the reciprocals, taken once: no division waits on x_m's dependency chain)
    for (m, r) in inv_diag.iter_mut().enumerate() {
        *r = 1.0 / l[m * n + m];
    }
    for k in 0..n {
        let e_k = subtree_end[k];
        let xk = &mut x[k * n..(k + 1) * n];
        xk[k] = 1.0;
        for m in k..e_k {
            let l_m = &l[m * n..(m + 1) * n];
            let xm = xk[m] * inv_diag[m];
            xk[m] = xm;
            let e_m = subtree_end[m];
            for (xi, lim) in xk[m + 1..e_m].iter_mut().zip(&l_m[m + 1..e_m]) {
                *xi -= lim * xm;
            }
        }
    }
}

/// `out = s a b` for n × n column-major `a`, `out` and `b(k, j)` = b_kj, skipping the k with
/// `b_kj` exactly zero (∂τ/∂q, ∂τ/∂q̇ across branches; L⁻¹ off the branches):
///
/// ```text
/// out_{:,j} = Σ_{k: b_kj ≠ 0} a_{:,k} (s b_kj),   summed in increasing k from 0
/// ```
///
/// The speed kernel: a column of `out` is accumulated in registers, rows in blocks of 8 (the
/// last block ends at row n and may overlap the one before: those rows get the same bits), up
/// to four blocks (32 rows) per pass over k. Below 8 rows, one plain loop. (Testing each b_kj
/// measured faster than walking the tree for the k that may be nonzero.)
fn product_skipping_zeros(a: &[f64], b: impl Fn(usize, usize) -> f64, s: f64, out: &mut [f64], n: usize) {
    if n < BLOCK {
        for (j, col) in out.chunks_exact_mut(n).enumerate() {
            col.fill(0.0);
            for k in 0..n {
                let bkj = b(k, j);
                if bkj == 0.0 {
                    continue;
                }
                let x = s * bkj;
                for (o, a) in col.iter_mut().zip(&a[k * n..(k + 1) * n]) {
                    *o += a * x;
                }
            }
        }
        return;
    }
    let blocks = n.div_ceil(BLOCK);
    for j in 0..n {
        let mut first = 0;
        while first < blocks {
            let start = |g: usize| (BLOCK * (first + g)).min(n - BLOCK);
            match blocks - first {
                1 => block_pass::<1>(a, &b, s, out, n, j, [start(0)]),
                2 => block_pass::<2>(a, &b, s, out, n, j, [start(0), start(1)]),
                3 => block_pass::<3>(a, &b, s, out, n, j, [start(0), start(1), start(2)]),
                _ => block_pass::<4>(a, &b, s, out, n, j, [start(0), start(1), start(2), start(3)]),
            }
            first += 4;
        }
    }
}

/// Rows per register block of [`product_skipping_zeros`] (two AVX2 registers).
const BLOCK: usize = 8;

/// One pass of [`product_skipping_zeros`] over k for column j: the G row blocks that start at
/// `starts` (each of [`BLOCK`] rows, within n).
#[inline(always)]
fn block_pass<const G: usize>(
    a: &[f64],
    b: &impl Fn(usize, usize) -> f64,
    s: f64,
    out: &mut [f64],
    n: usize,
    j: usize,
    starts: [usize; G],
) {
    let mut acc = [[0.0f64; BLOCK]; G];
    for k in 0..n {
        let bkj = b(k, j);
        if bkj == 0.0 {
            continue;
        }
        let x = s * bkj;
        let a_k = &a[k * n..(k + 1) * n];
        for (acc, &r) in acc.iter_mut().zip(&starts) {
            let a_k: &[f64; BLOCK] = a_k[r..r + BLOCK].try_into().expect("a block within the column");
            for (o, a) in acc.iter_mut().zip(a_k) {
                *o += a * x;
            }
        }
    }
    let col = &mut out[j * n..(j + 1) * n];
    for (acc, &r) in acc.iter().zip(&starts) {
        col[r..r + BLOCK].copy_from_slice(acc);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    /// The register kernel equals the plain sum `Σ_{k: b_kj ≠ 0} a_ik (s b_kj)` in increasing k,
    /// bit for bit, at every size from 1 to 41 (below one block of 8, at and across block and
    /// pass boundaries: the overlapping last block, a second pass above 32 rows), with about half
    /// of b's entries exactly zero, for both signs of s.
    #[test]
    fn product_skipping_zeros_is_the_plain_sum_bit_for_bit() {
        let mut rng = SplitMix64::new(5);
        for n in 1..=41 {
            let a: Vec<f64> = (0..n * n).map(|_| rng.uniform(-2.0, 2.0)).collect();
            let b: Vec<f64> =
                (0..n * n).map(|_| if rng.below(2) == 0 { 0.0 } else { rng.uniform(-2.0, 2.0) }).collect();
            for s in [1.0, -1.0] {
                let mut out = vec![f64::NAN; n * n];
                product_skipping_zeros(&a, |k, j| b[j * n + k], s, &mut out, n);
                for j in 0..n {
                    for i in 0..n {
                        let mut expected = 0.0;
                        for k in 0..n {
                            if b[j * n + k] != 0.0 {
                                expected += a[k * n + i] * (s * b[j * n + k]);
                            }
                        }
                        assert_eq!(out[j * n + i].to_bits(), expected.to_bits(), "n {n}, s {s}, ({i}, {j})");
                    }
                }
            }
        }
    }
}
