//! The simulated state on the configuration manifold, for models with joints of several degrees
//! of freedom (nq ≠ nv): Runge–Kutta–Munthe-Kaas in the tangent space at the step's start.
//!
//! The integrators keep their vector form on `y = (δ, q̇, W_τ, W_f)`, where δ ∈ ℝ^nv is the
//! displacement from the step's starting configuration q_n, zero at the start of every step:
//!
//! ```text
//! q(δ) = q_n ⊕ δ                                   (Model::integrate, the exponential map)
//! δ̇ = dexp⁻¹_{−δ}(q̇) = q̇ + ½ [δ, q̇] + (1/12) [δ, [δ, q̇]] − (1/720) ad_δ⁴ q̇ + O(|δ|⁶)
//! k_s = f(t + c_s h, (δ_s, q̇_s)),   δ_s = h Σ_j a_sj k_j^δ,   q_s = q_n ⊕ δ_s
//! q_{n+1} = q_n ⊕ h Σ_s b_s k_s^δ,   then δ ← 0
//! ```
//!
//! (Munthe-Kaas, *High order Runge–Kutta methods on manifolds*, Appl. Numer. Math. 29, 1999;
//! Hairer, Lubich & Wanner, *Geometric Numerical Integration*, §IV.8.) The brackets are those
//! of each joint's group, in its own velocity coordinates: so(3) `[a, b] = a × b` (spherical),
//! se(3) `[(v_a, ω_a), (v_b, ω_b)] = (ω_a × v_b − ω_b × v_a, ω_a × ω_b)` (free-flyer), se(2)
//! `[(v_a, ω_a), (v_b, ω_b)] = (ω_a J v_b − ω_b J v_a, 0)` with J a quarter turn (planar); one-axis
//! joints commute and take `δ̇ = q̇`. With the series truncated after ad⁴ the error of δ̇ is
//! O(h⁶), so each method keeps its classical order (Euler 1, RK4 4, Dormand–Prince 5); without
//! the correction (`δ̇ = q̇`, the plain "integrate with Σ a_sj v_j") a non-commutative joint
//! would drop every method above order 2 to order 2. Quaternions stay unit: every q is a
//! product of exponentials, normalised by `integrate` (tested over long runs).

use crate::joint::JointKind;
use crate::model::Model;

/// The step's starting configuration q_n and the stage configuration `q_n ⊕ δ_s`.
pub(super) struct ManifoldWork {
    /// q_n (nq entries).
    pub(super) q: Vec<f64>,
    /// The configuration of the stage being evaluated (nq entries).
    pub(super) q_stage: Vec<f64>,
}

impl ManifoldWork {
    /// The work of `model` starting at `q0` (length nq, checked by the caller).
    pub(super) fn new(q0: &[f64]) -> Self {
        Self { q: q0.to_vec(), q_stage: q0.to_vec() }
    }

    /// Ends a step: `q_n ← q_n ⊕ δ`, `δ ← 0`. Allocates nothing.
    pub(super) fn commit(&mut self, model: &Model, delta: &mut [f64]) {
        model.integrate_unchecked(&self.q, delta, &mut self.q_stage);
        std::mem::swap(&mut self.q, &mut self.q_stage);
        delta.fill(0.0);
    }
}

/// Overwrites the rates `rate` (= q̇ on entry) of the joints that do not commute with
/// `dexp⁻¹_{−δ}(q̇)`, the rate of the tangent displacement δ (see the module documentation).
pub(crate) fn tangent_rate(model: &Model, delta: &[f64], rate: &mut [f64]) {
    for j in model.joints() {
        let Some(bracket) = bracket_of(j.kind) else { continue };
        let (k, nv) = (j.idx_v, j.kind.nv());
        let (mut d, mut v) = ([0.0; 6], [0.0; 6]);
        d[..nv].copy_from_slice(&delta[k..k + nv]);
        v[..nv].copy_from_slice(&rate[k..k + nv]);
        // ad_δ v, ad_δ² v, ad_δ³ v, ad_δ⁴ v
        let w1 = bracket(&d, &v);
        let w2 = bracket(&d, &w1);
        let w4 = bracket(&d, &bracket(&d, &w2));
        for i in 0..nv {
            rate[k + i] = v[i] + 0.5 * w1[i] + w2[i] / 12.0 - w4[i] / 720.0;
        }
    }
}

/// A Lie bracket in a joint's velocity coordinates (the first nv of six entries).
pub(crate) type Bracket = fn(&[f64; 6], &[f64; 6]) -> [f64; 6];

/// The bracket of a joint's group (see the module documentation), `None` for one-axis joints
/// (they commute).
pub(crate) fn bracket_of(kind: JointKind) -> Option<Bracket> {
    match kind {
        JointKind::Spherical => Some(so3),
        JointKind::FreeFlyer => Some(se3),
        JointKind::Planar => Some(se2),
        _ => None,
    }
}

/// The Jacobians of the rate of the tangent displacement, `r(δ, v) = dexp⁻¹_{−δ}(v)` as
/// [`tangent_rate`] computes it (the series to ad⁴): `dr_ddelta = ∂r/∂δ`, `dr_dv = ∂r/∂v`
/// (nv × nv, block-diagonal by joint; 0 and 1 on one-axis joints), exact derivatives of the
/// truncated series: `∂(ad_δᵏ v)/∂δ · e = Σ_i ad_δ^i [e, ad_δ^{k−1−i} v]`.
pub(crate) fn tangent_rate_jacobians(
    model: &Model,
    delta: &[f64],
    v: &[f64],
    dr_ddelta: &mut nalgebra::DMatrix<f64>,
    dr_dv: &mut nalgebra::DMatrix<f64>,
) {
    dr_ddelta.fill(0.0);
    dr_dv.fill(0.0);
    for j in model.joints() {
        let (k, nv) = (j.idx_v, j.kind.nv());
        let Some(b) = bracket_of(j.kind) else {
            for i in k..k + nv {
                dr_dv[(i, i)] = 1.0;
            }
            continue;
        };
        let (mut d, mut w) = ([0.0; 6], [0.0; 6]);
        d[..nv].copy_from_slice(&delta[k..k + nv]);
        w[..nv].copy_from_slice(&v[k..k + nv]);
        // ad_δ^i v, i = 0..3
        let mut pw = [w; 4];
        for i in 1..4 {
            pw[i] = b(&d, &pw[i - 1]);
        }
        let ad_pow = |x: [f64; 6], i: usize| (0..i).fold(x, |y, _| b(&d, &y));
        for c in 0..nv {
            let mut e = [0.0; 6];
            e[c] = 1.0;
            // ∂/∂v: the series applied to e
            let (e1, e2) = (b(&d, &e), ad_pow(e, 2));
            let e4 = ad_pow(e2, 2);
            // ∂/∂δ: each power's product rule
            let dpow = |p: usize| {
                let mut s = [0.0; 6];
                for i in 0..p {
                    let t = ad_pow(b(&e, &pw[p - 1 - i]), i);
                    (0..6).for_each(|r| s[r] += t[r]);
                }
                s
            };
            let (d1, d2, d4) = (dpow(1), dpow(2), dpow(4));
            for r in 0..nv {
                dr_dv[(k + r, k + c)] = e[r] + 0.5 * e1[r] + e2[r] / 12.0 - e4[r] / 720.0;
                dr_ddelta[(k + r, k + c)] = 0.5 * d1[r] + d2[r] / 12.0 - d4[r] / 720.0;
            }
        }
    }
}

fn cross(a: &[f64], b: &[f64]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

/// so(3): `[a, b] = a × b` (angular velocities, entries 0..3).
fn so3(a: &[f64; 6], b: &[f64; 6]) -> [f64; 6] {
    let c = cross(&a[..3], &b[..3]);
    [c[0], c[1], c[2], 0.0, 0.0, 0.0]
}

/// se(3) in (linear, angular) coordinates: `(ω_a × v_b − ω_b × v_a, ω_a × ω_b)`.
fn se3(a: &[f64; 6], b: &[f64; 6]) -> [f64; 6] {
    let (x, y, w) = (cross(&a[3..], &b[..3]), cross(&b[3..], &a[..3]), cross(&a[3..], &b[3..]));
    [x[0] - y[0], x[1] - y[1], x[2] - y[2], w[0], w[1], w[2]]
}

/// se(2) in (v_x, v_y, ω) coordinates: `(ω_a J v_b − ω_b J v_a, 0)`, `J (x, y) = (−y, x)`.
fn se2(a: &[f64; 6], b: &[f64; 6]) -> [f64; 6] {
    let (wa, wb) = (a[2], b[2]);
    [-wa * b[1] + wb * a[1], wa * b[0] - wb * a[0], 0.0, 0.0, 0.0, 0.0]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The brackets are those of the matrix groups: `[A, B] = AB − BA` of the hat matrices.
    #[test]
    fn brackets_are_the_matrix_commutators() {
        use nalgebra::Matrix4;
        let hat3 = |v: &[f64], w: &[f64]| {
            Matrix4::new(
                0.0, -w[2], w[1], v[0], w[2], 0.0, -w[0], v[1], -w[1], w[0], 0.0, v[2], 0.0, 0.0, 0.0, 0.0,
            )
        };
        let a = [0.3, -1.2, 0.7, 0.4, 0.9, -0.5];
        let b = [1.1, 0.2, -0.6, -0.8, 0.1, 1.3];
        let (ha, hb) = (hat3(&a[..3], &a[3..]), hat3(&b[..3], &b[3..]));
        let c = ha * hb - hb * ha;
        let se3_ab = se3(&a, &b);
        let expect = [c[(0, 3)], c[(1, 3)], c[(2, 3)], c[(2, 1)], c[(0, 2)], c[(1, 0)]];
        for i in 0..6 {
            assert!((se3_ab[i] - expect[i]).abs() < 1e-14, "se3 {i}");
        }
        let so3_ab = so3(&[a[3], a[4], a[5], 0.0, 0.0, 0.0], &[b[3], b[4], b[5], 0.0, 0.0, 0.0]);
        for i in 0..3 {
            assert!((so3_ab[i] - expect[3 + i]).abs() < 1e-14, "so3 {i}");
        }
        // se(2) as the (x, y, ω_z) block of se(3)
        let (a2, b2) = ([a[0], a[1], a[5], 0.0, 0.0, 0.0], [b[0], b[1], b[5], 0.0, 0.0, 0.0]);
        let (h2a, h2b) =
            (hat3(&[a[0], a[1], 0.0], &[0.0, 0.0, a[5]]), hat3(&[b[0], b[1], 0.0], &[0.0, 0.0, b[5]]));
        let c2 = h2a * h2b - h2b * h2a;
        let se2_ab = se2(&a2, &b2);
        assert!((se2_ab[0] - c2[(0, 3)]).abs() < 1e-14 && (se2_ab[1] - c2[(1, 3)]).abs() < 1e-14);
        assert_eq!(se2_ab[2], 0.0);
    }
}
