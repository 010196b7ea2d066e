//! Backward (implicit) Euler with Newton iterations on the analytical Jacobian of the dynamics.
//!
//! ```text
//! q̇ᵗ⁺¹ = q̇ᵗ + Δt f(qᵗ⁺¹, q̇ᵗ⁺¹),   qᵗ⁺¹ = qᵗ + Δt q̇ᵗ⁺¹,   f = q̈ of forward dynamics with the
//!                                                           input's torque τ(t + Δt, qᵗ⁺¹, q̇ᵗ⁺¹)
//! ```
//!
//! Eliminating qᵗ⁺¹ leaves n equations in u = q̇ᵗ⁺¹, `r(u) = u − q̇ᵗ − Δt f(qᵗ + Δt u, u) = 0`,
//! solved by Newton's method. Multiplied by M, the Newton matrix needs no M⁻¹:
//!
//! ```text
//! M ∂r/∂u = K = M + Δt (∂τ_ID/∂q̇ − ∂τ_in/∂q̇) + Δt² (∂τ_ID/∂q − ∂τ_in/∂q),    K δ = −M r,  u += δ
//! ```
//!
//! with τ_ID the inverse dynamics with friction at (qᵗ⁺¹, u, f) ([`crate::rnea_derivatives`] with friction,
//! which also gives M) and τ_in the input plus the passive torques (joint springs, gravity
//! compensation: ∂/∂q by central differences), the input differentiated analytically: −K_p, −K_d for the PD
//! controllers (plus ∂g/∂q with gravity compensation), `∂τ_ID/∂x − M K` for computed torque, zero
//! for open-loop torques; rows of joints held at a torque limit are zero. Iterations stop when
//! `|δ|∞ ≤ 1e-10 (1 + |u|∞)`; a step that has not converged after 20 iterations is an error.
//! The method is L-stable: stiff gains and large viscous friction damp instead of diverging.
//! A joint resting on a limit is held through the step (`u_k = 0`, its row of the Newton
//! equations replaced by that; the other rows of `M r` do not contain the holding torque) when
//! the right-hand side at the step's start holds it, as the explicit methods' does (see
//! [`crate::simulate`]).
//! An external wrench ([`crate::simulate::Settings::wrench`]) enters τ_in as the explicit
//! methods take it, `Jᵀ(qᵗ⁺¹) w(t + Δt)`, its ∂/∂q by central differences, its power in `W_τ`.
//! Coulomb friction is taken at the step's initial velocity q̇ᵗ (its derivative is zero, and its
//! jump at q̇ = 0 would leave the Newton equations without a solution when a joint stops).
//!
//! On a model with multi-dof joints (nq ≠ nv) the step lives on the configuration manifold
//! (Pinocchio's tangent-space convention): u has nv entries and
//!
//! ```text
//! qᵗ⁺¹ = qᵗ ⊕ Δt u                        (Model::integrate),   r(u) = u − q̇ᵗ − Δt f(qᵗ ⊕ Δt u, u)
//! K = M + Δt (∂τ_ID/∂q̇ − ∂τ_in/∂q̇) + Δt² (∂τ_ID/∂q − ∂τ_in/∂q) J_v,   J_v = ∂(qᵗ ⊕ v)/∂v at v = Δt u
//! ```
//!
//! with ∂τ/∂q in the tangent space at qᵗ⁺¹ and J_v the Jacobian of `integrate` with respect to
//! its velocity ([`Model::integrate_jacobian`]: the right Jacobian of the exponential of each
//! SO(3), SE(3) or SE(2) joint, the identity on one-axis joints, so one-axis models take the
//! plain arithmetic above, bit for bit). Its passive torques' ∂/∂q (joint springs and gravity
//! compensation on its one-axis joints) are taken on the manifold, `q ⊕ ±ε e_k`; the joint-limit
//! holds act on its one-axis joints, as the explicit methods' do. Quaternions stay unit: qᵗ⁺¹ is an exponential's product.

use super::guard::divergence_of_error;
use super::input::{Controller, Input};
use super::rhs::Rhs;
use super::task_space::TaskSpaceWork;
use crate::algorithms::aba::aba;
use crate::algorithms::derivatives::gravity::gravity_derivatives;
use crate::algorithms::derivatives::rnea::rnea_derivatives;
use crate::algorithms::derivatives::Derivatives;
use crate::algorithms::rnea::coulomb_torque;
use crate::error::{Result, SimulationError};
use crate::model::{IntegrateArgument, Model};
use crate::Friction;
use nalgebra::{DMatrix, DVector};

/// Newton iterations per step before giving up.
const MAX_NEWTON: usize = 20;
/// Convergence: `|δ|∞ ≤ NEWTON_TOL (1 + |u|∞)`.
const NEWTON_TOL: f64 = 1e-10;

/// Buffers of the implicit Euler step, allocated with the simulator.
#[derive(Clone, Debug)]
pub(super) struct ImplicitWork {
    /// The unknown q̇ᵗ⁺¹, the position qᵗ⁺¹ = qᵗ ⊕ Δt q̇ᵗ⁺¹ (nq entries) and the Newton
    /// update / right side.
    u: DVector<f64>,
    q1: DVector<f64>,
    delta: DVector<f64>,
    /// On the manifold (nq ≠ nv, else empty): the step's start qᵗ (nq), Δt u, the Jacobian
    /// J_v of `integrate` with respect to the velocity at (qᵗ, Δt u) and the product
    /// (∂τ_ID/∂q − ∂τ_in/∂q) J_v.
    manifold: Option<ManifoldNewton>,
    /// The Newton matrix K, factorised in place (LU with partial pivoting, `perm`).
    k: DMatrix<f64>,
    perm: Vec<usize>,
    /// ∂τ_in/∂q, ∂τ_in/∂q̇.
    tq: DMatrix<f64>,
    tv: DMatrix<f64>,
    /// Coulomb torque at the step's initial velocity, and τ_in minus it.
    coulomb: DVector<f64>,
    net: DVector<f64>,
    /// The right-hand side at the step's start (for the resting joints).
    dy: Vec<f64>,
    /// The joints held on their limit through the step.
    held: Vec<bool>,
    /// Reference position (nq), velocity, acceleration (computed torque), and the error
    /// `q_ref ⊖ q` on the manifold.
    q_ref: Vec<f64>,
    error: Vec<f64>,
    qd_ref: Vec<f64>,
    qdd_ref: Vec<f64>,
    /// The derivatives of the inverse dynamics (and of g), with their scratch.
    derivatives: Derivatives,
    /// The passive torques (springs, gravity compensation) at q ± h e_k, and that q.
    passive_plus: DVector<f64>,
    passive_minus: DVector<f64>,
    q_step: DVector<f64>,
    /// The external wrench's torques Jᵀ w at qᵗ⁺¹ (with a wrench), and a tangent step.
    external: DVector<f64>,
    tangent: DVector<f64>,
}

/// The implicit step's buffers on the configuration manifold (see [`ImplicitWork`]).
#[derive(Clone, Debug)]
struct ManifoldNewton {
    q0: DVector<f64>,
    hu: DVector<f64>,
    jv: DMatrix<f64>,
    gj: DMatrix<f64>,
}

impl ImplicitWork {
    /// The buffers for `model`, the derivatives' results reserved (a step allocates nothing).
    pub(super) fn new(model: &Model) -> Result<Self> {
        let (n, nq) = (model.nv(), model.nq());
        let mut derivatives = Derivatives::new(model);
        derivatives.reserve_all()?;
        Ok(Self {
            derivatives,
            u: DVector::zeros(n),
            q1: DVector::zeros(nq),
            delta: DVector::zeros(n),
            manifold: (!model.is_one_axis()).then(|| ManifoldNewton {
                q0: DVector::zeros(nq),
                hu: DVector::zeros(n),
                jv: DMatrix::zeros(n, n),
                gj: DMatrix::zeros(n, n),
            }),
            k: DMatrix::zeros(n, n),
            perm: vec![0; n],
            coulomb: DVector::zeros(n),
            net: DVector::zeros(n),
            tq: DMatrix::zeros(n, n),
            tv: DMatrix::zeros(n, n),
            dy: vec![0.0; 2 * n + 2],
            held: vec![false; n],
            q_ref: vec![0.0; nq.max(n)],
            error: vec![0.0; n],
            qd_ref: vec![0.0; n],
            qdd_ref: vec![0.0; n],
            passive_plus: DVector::zeros(n),
            passive_minus: DVector::zeros(n),
            q_step: DVector::zeros(nq),
            external: DVector::zeros(n),
            tangent: DVector::zeros(n),
        })
    }
}

/// One backward Euler step of length h from (t, y) (see the module documentation); `step`
/// names the step in errors. Allocates nothing.
pub(super) fn implicit_euler_step(
    rhs: &mut Rhs<'_>,
    w: &mut ImplicitWork,
    state: &mut DVector<f64>,
    t: f64,
    h: f64,
    step: u64,
) -> Result<()> {
    let model = rhs.model;
    let n = model.nv();
    let y = state.as_slice();
    // Coulomb friction at q̇ᵗ (explicit: its derivative is zero, and a sign change inside the
    // Newton iterations would make the equations discontinuous); viscous friction implicit.
    let friction = match rhs.friction {
        Friction::Full => Friction::Viscous,
        f => f,
    };
    coulomb_torque(model, &mut rhs.data, &y[n..2 * n], rhs.friction, w.coulomb.as_mut_slice())
        .map_err(|e| divergence_of_error(e, step, t))?;
    w.u.as_mut_slice().copy_from_slice(&y[n..2 * n]);
    // on the manifold y holds δ = 0 and the step starts at the right-hand side's q_n
    if let (Some(mw), Some(m)) = (&mut w.manifold, &rhs.manifold) {
        mw.q0.as_mut_slice().copy_from_slice(&m.q);
    }
    let q_start = match &w.manifold {
        Some(mw) => mw.q0.as_slice(),
        None => &y[..n],
    };
    // the joints resting on a limit that the right-hand side at (t, y) holds stay there: u_k = 0
    w.held.fill(false);
    if rhs.resting.as_ref().is_some_and(|r| r.any_resting(q_start, &y[n..2 * n])) {
        rhs.eval(t, y, &mut w.dy).map_err(|e| divergence_of_error(e, step, t))?;
        if let Some(r) = &rhs.resting {
            w.held.copy_from_slice(r.held());
        }
    }
    let mut converged = false;
    let mut last = f64::INFINITY;
    for _ in 0..MAX_NEWTON {
        match &mut w.manifold {
            None => {
                for j in 0..n {
                    w.q1[j] = y[j] + h * w.u[j];
                }
            }
            Some(mw) => {
                // qᵗ⁺¹ = qᵗ ⊕ h u and J_v at (qᵗ, h u)
                for j in 0..n {
                    mw.hu[j] = h * w.u[j];
                }
                model.integrate_unchecked(mw.q0.as_slice(), mw.hu.as_slice(), w.q1.as_mut_slice());
                model.integrate_jacobian_unchecked(mw.hu.as_slice(), IntegrateArgument::Velocity, &mut mw.jv);
            }
        }
        let (q1, u) = (w.q1.as_slice(), w.u.as_slice());
        // τ_in and its Jacobian at (t + h, qᵗ⁺¹, u)
        rhs.torque(t + h, q1, u)?;
        input_jacobian(rhs, w, t + h)?;
        // f = q̈(qᵗ⁺¹, u, τ_in); ∂τ_ID/∂q, ∂τ_ID/∂q̇ (+ B) and M at (qᵗ⁺¹, u, f)
        rhs.evaluations += 1;
        let data = &mut rhs.data;
        for k in 0..n {
            w.net[k] = rhs.tau[k] - w.coulomb[k];
        }
        if let Some(p) = &mut rhs.passive {
            // the springs and gravity compensation at qᵗ⁺¹, as the explicit methods add them
            p.add_to(model, data, w.q1.as_slice(), w.net.as_mut_slice())
                .map_err(|e| divergence_of_error(e, step, t))?;
            add_torque_jacobian(model, w, |q, out| p.add_to(model, data, q, out))?;
        }
        if let Some(wrench) = &rhs.wrench {
            // the external wrench's torques Jᵀ w at (t + h, qᵗ⁺¹), as the explicit methods add them
            w.external.fill(0.0);
            if w.q1.iter().all(|x| x.is_finite()) {
                wrench.add_torques(model, data, t + h, w.q1.as_slice(), w.external.as_mut_slice());
                add_torque_jacobian(model, w, |q, out| {
                    wrench.add_torques(model, data, t + h, q, out);
                    Ok(())
                })?;
            }
            w.net += &w.external;
        }
        let (q1, u) = (w.q1.as_slice(), w.u.as_slice());
        aba(model, data, q1, u, w.net.as_slice(), friction).map_err(|e| divergence_of_error(e, step, t))?;
        let qdd = std::mem::take(&mut data.qdd);
        rnea_derivatives(model, data, &mut w.derivatives, q1, u, qdd.as_slice(), friction)
            .map_err(|e| divergence_of_error(e, step, t))?;
        // −M r with r = u − q̇ᵗ − h f
        let m = &data.mass_matrix;
        for i in 0..n {
            let mut s = 0.0;
            for j in 0..n {
                s += m[(i, j)] * (w.u[j] - y[n + j] - h * qdd[j]);
            }
            w.delta[i] = -s;
        }
        data.qdd = qdd;
        // K = M + h (∂τ_ID/∂q̇ − ∂τ_in/∂q̇) + h² (∂τ_ID/∂q − ∂τ_in/∂q)  [· J_v on the manifold]
        let d = &w.derivatives;
        match &mut w.manifold {
            None => {
                for j in 0..n {
                    for i in 0..n {
                        w.k[(i, j)] = m[(i, j)]
                            + h * (d.dtau_dqd[(i, j)] - w.tv[(i, j)])
                            + h * h * (d.dtau_dq[(i, j)] - w.tq[(i, j)]);
                    }
                }
            }
            Some(mw) => {
                position_columns(model, &d.dtau_dq, &w.tq, &mw.jv, &mut mw.gj);
                for j in 0..n {
                    for i in 0..n {
                        w.k[(i, j)] =
                            m[(i, j)] + h * (d.dtau_dqd[(i, j)] - w.tv[(i, j)]) + h * h * mw.gj[(i, j)];
                    }
                }
            }
        }
        // a held joint's equation is u_k = 0 (it starts there and stays)
        for k in (0..n).filter(|&k| w.held[k]) {
            for j in 0..n {
                w.k[(k, j)] = 0.0;
            }
            w.k[(k, k)] = 1.0;
            w.delta[k] = -w.u[k];
        }
        if !lu_solve_in_place(&mut w.k, &mut w.perm, &mut w.delta) {
            return Err(SimulationError::SingularNewton { step, t }.into());
        }
        w.u += &w.delta;
        let size = w.delta.amax();
        last = size;
        if !size.is_finite() {
            break;
        }
        if size <= NEWTON_TOL * (1.0 + w.u.amax()) {
            converged = true;
            break;
        }
    }
    if !converged {
        let e = SimulationError::NewtonNotConverged { step, t, last_update: last, iterations: MAX_NEWTON };
        return Err(e.into());
    }
    // qᵗ⁺¹ = qᵗ + h u (on the manifold δ = h u, which the simulator's commit integrates:
    // qᵗ ⊕ h u), q̇ᵗ⁺¹ = u; the works with the last torques (backward Euler)
    let power: f64 = if rhs.wrench.is_some() {
        (0..n).map(|k| w.u[k] * (rhs.tau[k] + w.external[k])).sum()
    } else {
        w.u.iter().zip(rhs.tau.iter()).map(|(a, b)| a * b).sum()
    };
    let loss: f64 = (0..n).map(|k| w.u[k] * (rhs.data.friction_torque[k] + w.coulomb[k])).sum();
    let y = state.as_mut_slice();
    for j in 0..n {
        y[j] += h * w.u[j];
        y[n + j] = w.u[j];
    }
    y[2 * n] += h * power;
    y[2 * n + 1] += h * loss;
    Ok(())
}

/// `out = (∂τ_ID/∂q − ∂τ_in/∂q) J_v` with J_v block-diagonal by joint (one-axis joints'
/// columns copied: their block is 1). Allocates nothing.
fn position_columns(
    model: &Model,
    dtau_dq: &DMatrix<f64>,
    tq: &DMatrix<f64>,
    jv: &DMatrix<f64>,
    out: &mut DMatrix<f64>,
) {
    let n = model.nv();
    for j in model.joints() {
        let (k, nv) = (j.idx_v, j.kind.nv());
        for c in k..k + nv {
            for i in 0..n {
                out[(i, c)] = if nv == 1 {
                    dtau_dq[(i, c)] - tq[(i, c)]
                } else {
                    (k..k + nv).map(|r| (dtau_dq[(i, r)] - tq[(i, r)]) * jv[(r, c)]).sum()
                };
            }
        }
    }
}

/// Adds `∂τ/∂q` at `w.q1` to `w.tq` of a torque `τ(q)` that `torque(q, out)` adds into a zeroed
/// `out` (the passive torques τ_spring + τ_gc, the external wrench's `Jᵀ(q) w(t)`: part of the
/// input τ_in on the Newton matrix), by central differences: `q ± ε e_k` with
/// ε = 1e-6 (1 + |q_k|) on one-axis models, `q ⊕ ±ε e_k` with ε = 1e-6 on the manifold.
/// Allocates nothing.
fn add_torque_jacobian(
    model: &Model,
    w: &mut ImplicitWork,
    mut torque: impl FnMut(&[f64], &mut [f64]) -> Result<()>,
) -> Result<()> {
    let n = model.nv();
    for k in 0..n {
        let eps = if w.manifold.is_some() { 1e-6 } else { 1e-6 * (1.0 + w.q1[k].abs()) };
        for (sign, out) in [(1.0, &mut w.passive_plus), (-1.0, &mut w.passive_minus)] {
            if w.manifold.is_some() {
                w.tangent.fill(0.0);
                w.tangent[k] = sign * eps;
                model.integrate_unchecked(w.q1.as_slice(), w.tangent.as_slice(), w.q_step.as_mut_slice());
            } else {
                w.q_step.copy_from(&w.q1);
                w.q_step[k] += sign * eps;
            }
            out.fill(0.0);
            torque(w.q_step.as_slice(), out.as_mut_slice())?;
        }
        for i in 0..n {
            w.tq[(i, k)] += (w.passive_plus[i] - w.passive_minus[i]) / (2.0 * eps);
        }
    }
    Ok(())
}

/// Writes ∂τ_in/∂q and ∂τ_in/∂q̇ of the simulator's input at (t, q1, u) into `w.tq`, `w.tv`
/// (`rhs.tau` holds the limited torque there); rows of joints at a torque limit are zero.
fn input_jacobian(rhs: &mut Rhs<'_>, w: &mut ImplicitWork, t: f64) -> Result<()> {
    let n = rhs.model.nv();
    let model = rhs.model;
    w.tq.fill(0.0);
    w.tv.fill(0.0);
    let (q1, u) = (w.q1.as_slice(), w.u.as_slice());
    match &rhs.input {
        Input::Zero | Input::Constant(_) | Input::Series(_) => {}
        Input::Actuators(c) => {
            // the actuators act on their own joints: diagonal ∂τ/∂q, ∂τ/∂q̇
            c.eval(t, rhs.work.ctrl.as_mut_slice());
            let (dq, dqd) = (&mut w.q_ref[..n], &mut w.qd_ref);
            super::actuation::actuator_jacobian(model, rhs.work.ctrl.as_slice(), q1, u, dq, dqd);
            for j in 0..n {
                w.tq[(j, j)] = w.q_ref[j];
                w.tv[(j, j)] = w.qd_ref[j];
            }
        }
        Input::Controller(Controller::Pd { gains, .. }) => {
            for j in 0..n {
                w.tq[(j, j)] = -gains.kp[j];
                w.tv[(j, j)] = -gains.kd[j];
            }
        }
        Input::Controller(Controller::PdGravity { gains, .. }) => {
            let dg = gravity_derivatives(model, &mut rhs.data, &mut w.derivatives, q1)?;
            w.tq.copy_from(dg);
            for j in 0..n {
                w.tq[(j, j)] -= gains.kp[j];
                w.tv[(j, j)] = -gains.kd[j];
            }
        }
        Input::Controller(Controller::ComputedTorque { gains, reference }) => {
            // τ = ID(q, q̇, q̈_cmd), q̈_cmd = q̈_ref + K_d (q̇_ref − q̇) + K_p (q_ref − q):
            // ∂τ/∂q = ∂ID/∂q − M K_p,  ∂τ/∂q̇ = ∂ID/∂q̇ − M K_d
            // (q_ref ⊖ q on the manifold; its ∂/∂q is −1 on one-axis joints, about −1 elsewhere:
            // Newton's matrix, not its fixed point)
            let nq = model.nq();
            reference.eval(t, &mut w.q_ref[..nq], &mut w.qd_ref, &mut w.qdd_ref);
            if model.is_one_axis() {
                for j in 0..n {
                    w.qdd_ref[j] += gains.kd[j] * (w.qd_ref[j] - u[j]) + gains.kp[j] * (w.q_ref[j] - q1[j]);
                }
            } else {
                model.difference_unchecked(q1, &w.q_ref[..nq], &mut w.error);
                for j in 0..n {
                    w.qdd_ref[j] += gains.kd[j] * (w.qd_ref[j] - u[j]) + gains.kp[j] * w.error[j];
                }
            }
            let d =
                rnea_derivatives(model, &mut rhs.data, &mut w.derivatives, q1, u, &w.qdd_ref, rhs.friction)?;
            let m = &rhs.data.mass_matrix;
            for j in 0..n {
                for i in 0..n {
                    w.tq[(i, j)] = d.dtau_dq[(i, j)] - m[(i, j)] * gains.kp[j];
                    w.tv[(i, j)] = d.dtau_dqd[(i, j)] - m[(i, j)] * gains.kd[j];
                }
            }
        }
        Input::Controller(Controller::TaskSpace(c)) => {
            // the law's own derivatives, by central differences (see `task_space`)
            let work = rhs.work.task.get_or_insert_with(|| Box::new(TaskSpaceWork::new(model)));
            c.torque_jacobian(model, &mut rhs.data, work, rhs.friction, t, (q1, u), &mut w.tq, &mut w.tv)?;
        }
    }
    if let Some(lim) = &rhs.torque_limits {
        for i in 0..n {
            if rhs.tau[i].abs() >= lim[i] {
                for j in 0..n {
                    w.tq[(i, j)] = 0.0;
                    w.tv[(i, j)] = 0.0;
                }
            }
        }
    }
    Ok(())
}

/// Solves `K x = b` in place (b becomes x) by LU with partial pivoting; `false` if K is singular.
fn lu_solve_in_place(k: &mut DMatrix<f64>, perm: &mut [usize], b: &mut DVector<f64>) -> bool {
    let n = k.nrows();
    let scale = k.amax().max(f64::MIN_POSITIVE);
    for (i, p) in perm.iter_mut().enumerate() {
        *p = i;
    }
    for c in 0..n {
        let (mut best, mut arg) = (0.0, c);
        for r in c..n {
            if k[(r, c)].abs() > best {
                best = k[(r, c)].abs();
                arg = r;
            }
        }
        if best <= 1e-14 * scale {
            return false;
        }
        if arg != c {
            k.swap_rows(arg, c);
            b.swap_rows(arg, c);
            perm.swap(arg, c);
        }
        let pivot = k[(c, c)];
        for r in c + 1..n {
            let f = k[(r, c)] / pivot;
            if f != 0.0 {
                for j in c..n {
                    let x = k[(c, j)];
                    k[(r, j)] -= f * x;
                }
                let x = b[c];
                b[r] -= f * x;
            }
        }
    }
    for r in (0..n).rev() {
        let mut s = b[r];
        for j in r + 1..n {
            s -= k[(r, j)] * b[j];
        }
        b[r] = s / k[(r, r)];
    }
    true
}
