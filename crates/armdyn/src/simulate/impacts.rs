//! Joint limits: a joint past its position limit is put back on it and stopped by a perfectly
//! inelastic impact, `M Δq̇ = Σ e_k λ_k`, the impulses found by projected Gauss–Seidel; a joint
//! resting on its limit is held there by hybrid dynamics while the limit pushes (see the module
//! documentation of [`crate::simulate`]).

use nalgebra::DVector;

use crate::algorithms::aba::hybrid_dynamics_unchecked;
use crate::data::Data;
use crate::error::Result;
use crate::model::Model;

/// The joints' position limits, ±∞ where a joint has none.
struct Limits {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl Limits {
    fn new(model: &Model) -> Self {
        let limit = |l: Option<f64>, none: f64| l.unwrap_or(none);
        Self {
            lower: model.joints().iter().map(|j| limit(j.limits.lower, f64::NEG_INFINITY)).collect(),
            upper: model.joints().iter().map(|j| limit(j.limits.upper, f64::INFINITY)).collect(),
        }
    }
}

/// Buffers of the resting joints' hybrid dynamics (see [`forward_dynamics_resting`]).
pub(super) struct RestingWork {
    limits: Limits,
    /// Joints held on their limit.
    held: Vec<bool>,
    /// The held joints' indices, in joint order (capacity nv).
    held_joints: Vec<usize>,
    /// The prescribed accelerations of the held joints: zero.
    zeros: Vec<f64>,
}

impl RestingWork {
    /// Whether a joint rests on a limit at (q, q̇): on it and still (see
    /// [`forward_dynamics_resting`]).
    pub(super) fn any_resting(&self, q: &[f64], qd: &[f64]) -> bool {
        let Limits { lower, upper } = &self.limits;
        (0..self.held.len()).any(|k| rests(q[k], qd[k], lower[k], upper[k]))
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
    let RestingWork { limits: Limits { lower, upper }, held, held_joints, zeros } = work;
    let (q, qd, net) = (&q[..n], &qd[..n], &net[..n]);
    let (lower, upper, held) = (&lower[..n], &upper[..n], &mut held[..n]);
    held_joints.clear();
    for k in 0..n {
        // (a moving joint, the common case, is one branch the predictor learns)
        held[k] = qd[k] == 0.0 && rests(q[k], qd[k], lower[k], upper[k]);
        if held[k] {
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
            let sigma = f64::from(u8::from(q[k] == lower[k])) - f64::from(u8::from(q[k] == upper[k]));
            let push = sigma * (tau[k] - net[k]);
            if push < worst.map_or(0.0, |(_, pull)| pull) {
                worst = Some((at, push));
            }
        }
        match worst {
            None => return Ok(true),
            Some((at, _)) => held[held_joints.remove(at)] = false,
        }
    }
}

/// Buffers of the joint-limit impacts (see the module documentation).
pub(super) struct ImpactWork {
    limits: Limits,
    /// Joints on a limit: `(joint, +1 at a lower limit / −1 at an upper one)`.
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
        let limited =
            model.joints().iter().filter(|j| j.limits.lower.is_some() || j.limits.upper.is_some()).count();
        let (active, w, lambda) = (Vec::with_capacity(n), vec![DVector::zeros(n); limited], vec![0.0; n]);
        Self { limits: Limits::new(model), active, w, lambda }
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

/// Applies the inelastic stops to the state `y = (q, q̇, …)`: puts every joint past a limit
/// back on it and stops the joints moving into their limits by impulses (see
/// [`limit_impacts`]). Allocates nothing.
pub(super) fn apply_joint_limits(
    model: &Model,
    data: &mut Data,
    y: &mut [f64],
    work: &mut ImpactWork,
) -> Result<Stops> {
    let n = model.nv();
    let mut out = Stops::default();
    if !stops_now(&work.limits, y) {
        return Ok(out);
    }
    // the energy the stop removes, E⁻ − E⁺, is accounted as W_s
    let energy_before = mechanical_energy(model, data, y)?;
    let active = &mut work.active;
    active.clear();
    let mut into = false;
    for (k, j) in model.joints().iter().enumerate() {
        if let Some(lo) = j.limits.lower {
            if y[k] < lo {
                y[k] = lo;
                out.changed = true;
                out.stops += 1;
            }
            if y[k] <= lo {
                active.push((k, 1.0));
                into |= y[n + k] < 0.0;
            }
        }
        if let Some(hi) = j.limits.upper {
            if y[k] > hi {
                y[k] = hi;
                out.changed = true;
                out.stops += 1;
            }
            if y[k] >= hi {
                active.push((k, -1.0));
                into |= y[n + k] > 0.0;
            }
        }
    }
    if into {
        limit_impacts(model, data, y, work)?;
        out.changed = true;
    }
    out.energy_removed = energy_before - mechanical_energy(model, data, y)?;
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
fn limit_impacts(model: &Model, data: &mut Data, y: &mut [f64], work: &mut ImpactWork) -> Result<()> {
    use crate::algorithms::aba::{aba_solve_in_place, aba_unchecked};
    let n = model.nv();
    let ImpactWork { active, w, lambda, .. } = work;
    let (q, qd) = y.split_at(n);
    // the factorisation depends on q only: any q̇ and τ will do
    lambda.fill(0.0);
    aba_unchecked(model, data, q, &qd[..n], lambda)?;
    for (a, &(k, _)) in active.iter().enumerate() {
        w[a].fill(0.0);
        w[a][k] = 1.0;
        aba_solve_in_place(model, data, w[a].as_mut_slice());
        lambda[a] = 0.0;
    }
    let qd = &mut y[n..2 * n];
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
fn stops_now(limits: &Limits, y: &[f64]) -> bool {
    let n = limits.lower.len();
    let (q, qd, lower, upper) = (&y[..n], &y[n..2 * n], &limits.lower[..n], &limits.upper[..n]);
    let mut any = false;
    for k in 0..n {
        let (q, v, lo, hi) = (q[k], qd[k], lower[k], upper[k]);
        // strictly inside the range (the common case, one branch the predictor learns)
        if (q > lo) & (q < hi) {
            continue;
        }
        any |= q.is_finite() & ((q < lo) | ((q <= lo) & (v < 0.0)) | (q > hi) | ((q >= hi) & (v > 0.0)));
    }
    any
}

/// The mechanical energy `T + P` of the state (J).
fn mechanical_energy(model: &Model, data: &mut Data, y: &[f64]) -> Result<f64> {
    let n = model.nv();
    let (q, qd) = (&y[..n], &y[n..2 * n]);
    Ok(crate::algorithms::energy::mechanical_energy(model, data, q, qd)?)
}
