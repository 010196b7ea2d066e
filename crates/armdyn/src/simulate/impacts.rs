//! Joint limits: a joint past its position limit is put back on it and stopped by a perfectly
//! inelastic impact, `M Δq̇ = Σ e_k λ_k`, the impulses found by projected Gauss–Seidel; a joint
//! resting on its limit is held there by hybrid dynamics while the limit pushes (see the module
//! documentation of [`crate::simulate`]).
//!
//! The stops act on the one-axis joints (revolute, prismatic, continuous, helical), each through
//! its coordinate `q[idx_q]` and velocity `q̇[idx_v]` (a coupled joint's limits through its
//! primary's, as bounds that keep the follower within its own); a multi-dof joint's limits (a free-flyer's
//! or planar joint's translations) bound [`crate::random_configuration`] only, as Pinocchio's.

use nalgebra::DVector;

use crate::algorithms::aba::hybrid_dynamics_unchecked;
use crate::data::Data;
use crate::error::Result;
use crate::model::Model;

/// The one-axis joints' position limits, ±∞ where a joint has none, with each joint's indices
/// into q and q̇ (the same on a model of one-axis joints only).
struct Limits {
    iq: Vec<usize>,
    iv: Vec<usize>,
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl Limits {
    fn new(model: &Model) -> Self {
        // a coupled joint's limits bound its primary's coordinate (`Model::limits_in_q`)
        let one_axis = || model.joints().iter().filter(|j| j.kind.nv() == 1 && j.kind.nq() == 1);
        Self {
            iq: one_axis().map(|j| j.idx_q).collect(),
            iv: one_axis().map(|j| j.idx_v).collect(),
            lower: one_axis().map(|j| model.limits_in_q(j).0).collect(),
            upper: one_axis().map(|j| model.limits_in_q(j).1).collect(),
        }
    }

    /// `(q_k, q̇_k, lower_k, upper_k)` of the k-th one-axis joint.
    #[inline(always)]
    fn at(&self, k: usize, q: &[f64], qd: &[f64]) -> (f64, f64, f64, f64) {
        (q[self.iq[k]], qd[self.iv[k]], self.lower[k], self.upper[k])
    }
}

/// Buffers of the resting joints' hybrid dynamics (see [`forward_dynamics_resting`]).
pub(super) struct RestingWork {
    limits: Limits,
    /// Degrees of freedom held (nv entries: a held joint's velocity index).
    held: Vec<bool>,
    /// The held joints, as indices of the one-axis joints in `limits`, in joint order.
    held_joints: Vec<usize>,
    /// The prescribed accelerations of the held joints: zero.
    zeros: Vec<f64>,
}

impl RestingWork {
    /// Whether a joint rests on a limit at (q, q̇): on it and still (see
    /// [`forward_dynamics_resting`]).
    pub(super) fn any_resting(&self, q: &[f64], qd: &[f64]) -> bool {
        (0..self.limits.lower.len()).any(|k| {
            let (q, qd, lower, upper) = self.limits.at(k, q, qd);
            rests(q, qd, lower, upper)
        })
    }

    /// The joints the last [`forward_dynamics_resting`] held.
    pub(super) fn held(&self) -> &[bool] {
        &self.held
    }

    pub(super) fn new(model: &Model) -> Self {
        let n = model.nv();
        let (held, held_joints, zeros) = (vec![false; n], Vec::with_capacity(n), vec![0.0; n]);
        Self { limits: Limits::new(model), held, held_joints, zeros }
    }
}

/// Whether a joint at `(q, q̇)` rests on one of its limits: exactly on it and still.
#[inline(always)]
fn rests(q: f64, qd: f64, lower: f64, upper: f64) -> bool {
    (qd == 0.0) & ((q == lower) | (q == upper))
}

/// Forward dynamics under the net torque `net` (friction included) with the joints resting on a
/// limit held there, into `data.qdd`: returns `false` (and computes nothing) when no joint
/// rests. The inputs must be finite (checked by the caller).
///
/// A joint rests when it is on a limit and still (`q_k` equal to the limit, `q̇_k = 0`, as an
/// impact leaves it). It is held (`q̈_k = 0`, by [`crate::hybrid_dynamics`]) while the torque
/// that holds it, `λ_k = τ_k(held) − τ_k`, pushes it into the limit's side of the range
/// (`σ_k λ_k ≥ 0`, σ = +1 at a lower limit, −1 at an upper one, 0 where both limits are the
/// same value and the joint is held whatever the torque), the acceleration-level
/// complementarity of the impact's: while held `σ_k λ_k ≥ 0` and `q̈_k = 0`; released, `λ_k = 0`.
/// Each joint whose holding torque would pull is released, the worst first, one hybrid pass
/// each, until every joint still held pushes (at most one pass per resting joint more). A
/// held joint's velocity stays exactly zero, so a step leaves it exactly on its limit: no
/// impact, and no work done by the limit (`λ_k q̇_k = 0`). Allocates nothing.
pub(super) fn forward_dynamics_resting(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    net: &[f64],
    work: &mut RestingWork,
) -> Result<bool> {
    let n = model.nv();
    let RestingWork { limits, held, held_joints, zeros } = work;
    let (qd, net, held) = (&qd[..n], &net[..n], &mut held[..n]);
    held_joints.clear();
    for k in 0..limits.lower.len() {
        let (q_k, qd_k, lower, upper) = limits.at(k, q, qd);
        // (a moving joint, the common case, is one branch the predictor learns)
        let rest = qd_k == 0.0 && rests(q_k, qd_k, lower, upper);
        held[limits.iv[k]] = rest;
        if rest {
            held_joints.push(k);
        }
    }
    if held_joints.is_empty() {
        return Ok(false);
    }
    loop {
        hybrid_dynamics_unchecked(model, data, q, qd, zeros, net, held)?;
        // the held joint whose limit would pull hardest: σ_k λ_k < 0 most (the first of equals)
        let tau = &data.tau.as_slice()[..n];
        let mut worst: Option<(usize, f64)> = None;
        for (at, &k) in held_joints.iter().enumerate() {
            let (q_k, _, lower, upper) = limits.at(k, q, qd);
            let v = limits.iv[k];
            let sigma = f64::from(u8::from(q_k == lower)) - f64::from(u8::from(q_k == upper));
            let push = sigma * (tau[v] - net[v]);
            if push < worst.map_or(0.0, |(_, pull)| pull) {
                worst = Some((at, push));
            }
        }
        match worst {
            None => return Ok(true),
            Some((at, _)) => held[limits.iv[held_joints.remove(at)]] = false,
        }
    }
}

/// Buffers of the joint-limit impacts (see the module documentation).
pub(super) struct ImpactWork {
    limits: Limits,
    /// Joints on a limit: `(velocity index, +1 at a lower limit / −1 at an upper one)`.
    active: Vec<(usize, f64)>,
    /// Columns `M⁻¹ e_k` of the active joints, in `active` order (one per joint with a limit: only
    /// those can be active, so a model without limits holds none).
    w: Vec<DVector<f64>>,
    /// Accumulated impulses, in `active` order.
    lambda: Vec<f64>,
}

impl ImpactWork {
    pub(super) fn new(model: &Model) -> Self {
        let n = model.nv();
        let limits = Limits::new(model);
        // at most one active entry per finite bound (a joint whose two limits are one value has two)
        let bounds = limits.lower.iter().chain(&limits.upper).filter(|b| b.is_finite()).count();
        // (λ is also the zero torque of the factorisation's ABA pass: at least nv long; with coupled
        // joints a follower's bounds act on its primary's rate, so there may be more bounds than dofs)
        let (active, w, lambda) =
            (Vec::with_capacity(bounds), vec![DVector::zeros(n); bounds], vec![0.0; n.max(bounds)]);
        Self { limits, active, w, lambda }
    }
}

/// What applying the joint limits did to a state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct Stops {
    /// Whether the state changed.
    pub changed: bool,
    /// Joints put back on a limit.
    pub stops: u64,
    /// Mechanical energy removed, `E⁻ − E⁺` (J).
    pub energy_removed: f64,
}

/// Applies the inelastic stops to the state: configuration `q` (nq entries) and velocity `qd`
/// (nv): puts every joint past a limit back on it and stops the joints moving into their limits
/// by impulses (see [`limit_impacts`]). Allocates nothing.
pub(super) fn apply_joint_limits(
    model: &Model,
    data: &mut Data,
    q: &mut [f64],
    qd: &mut [f64],
    work: &mut ImpactWork,
) -> Result<Stops> {
    let mut out = Stops::default();
    if !stops_now(&work.limits, q, qd) {
        return Ok(out);
    }
    // the energy the stop removes, E⁻ − E⁺, is accounted as W_s
    let energy_before = crate::algorithms::energy::mechanical_energy(model, data, q, qd)?;
    let ImpactWork { limits, active, .. } = work;
    active.clear();
    let mut into = false;
    for k in 0..limits.lower.len() {
        let (iq, iv, lo, hi) = (limits.iq[k], limits.iv[k], limits.lower[k], limits.upper[k]);
        if lo > f64::NEG_INFINITY {
            if q[iq] < lo {
                q[iq] = lo;
                out.changed = true;
                out.stops += 1;
            }
            if q[iq] <= lo {
                active.push((iv, 1.0));
                into |= qd[iv] < 0.0;
            }
        }
        if hi < f64::INFINITY {
            if q[iq] > hi {
                q[iq] = hi;
                out.changed = true;
                out.stops += 1;
            }
            if q[iq] >= hi {
                active.push((iv, -1.0));
                into |= qd[iv] > 0.0;
            }
        }
    }
    if into {
        limit_impacts(model, data, q, qd, work)?;
        out.changed = true;
    }
    out.energy_removed = energy_before - crate::algorithms::energy::mechanical_energy(model, data, q, qd)?;
    Ok(out)
}

/// The inelastic impacts of the joints in `work.active` (on a limit, some moving into it):
/// impulses `λ` with `M Δq̇ = Σ e_k λ_k` by projected Gauss–Seidel,
///
/// ```text
/// W = M⁻¹ (columns of the active joints),  for each active k, repeatedly:
///   λ'_k = σ_k max(0, σ_k (λ_k − q̇_k / W_kk)),  q̇ += W e_k (λ'_k − λ_k)
/// ```
/// with σ_k = +1 at a lower limit and −1 at an upper one, until no impulse changes. Each
/// update lowers the kinetic energy (W is positive definite). Allocates nothing.
///
/// The columns of W come from the articulated-body factorisation of M at q (one ABA pass,
/// then O(n) per column, see `aba_solve_in_place`), never from M itself: an impact costs
/// O(n · active joints), not the O(n³) of factoring the dense M.
fn limit_impacts(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &mut [f64],
    work: &mut ImpactWork,
) -> Result<()> {
    use crate::algorithms::aba::{aba_solve_in_place, aba_unchecked};
    let n = model.nv();
    let ImpactWork { active, w, lambda, .. } = work;
    // the factorisation depends on q only: any q̇ and τ will do
    lambda.fill(0.0);
    aba_unchecked(model, data, q, &qd[..n], &lambda[..n])?;
    for (a, &(k, _)) in active.iter().enumerate() {
        w[a].fill(0.0);
        w[a][k] = 1.0;
        aba_solve_in_place(model, data, w[a].as_mut_slice());
        lambda[a] = 0.0;
    }
    let qd = &mut qd[..n];
    for _sweep in 0..100 * active.len() {
        let mut change = 0.0f64;
        for (a, &(k, sigma)) in active.iter().enumerate() {
            let new = sigma * (sigma * (lambda[a] - qd[k] / w[a][k])).max(0.0);
            let delta = new - lambda[a];
            if delta != 0.0 {
                for (v, wi) in qd.iter_mut().zip(w[a].iter()) {
                    *v += wi * delta;
                }
                lambda[a] = new;
                change = change.max((delta * w[a][k]).abs());
            }
        }
        let scale = qd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if change <= 1e-14 * scale.max(f64::MIN_POSITIVE) {
            break;
        }
    }
    // the stopped joints' velocities are now zero up to rounding (q̇⁺_k = 0 where λ_k ≠ 0, and
    // none moves into its limit): make it exact, so that they rest (see
    // `forward_dynamics_resting`)
    for (a, &(k, sigma)) in active.iter().enumerate() {
        if lambda[a] != 0.0 || sigma * qd[k] < 0.0 {
            qd[k] = 0.0;
        }
    }
    Ok(())
}

/// Whether the joint limits change the state: a joint past a limit, or on one and moving into
/// it (a joint whose q is not finite is left to the divergence guard).
fn stops_now(limits: &Limits, q: &[f64], qd: &[f64]) -> bool {
    let mut any = false;
    for k in 0..limits.lower.len() {
        let (q, v, lo, hi) = limits.at(k, q, qd);
        // strictly inside the range (the common case, one branch the predictor learns)
        if (q > lo) & (q < hi) {
            continue;
        }
        any |= q.is_finite() & ((q < lo) | ((q <= lo) & (v < 0.0)) | (q > hi) | ((q >= hi) & (v > 0.0)));
    }
    any
}
