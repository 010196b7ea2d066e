//! Linearisation: the state-space matrices of `ẋ = f(x, τ)`, `x = (q, q̇)`, at one state, from
//! the analytical derivatives of forward dynamics ([`crate::aba_derivatives`]); and the
//! Jacobians of one integrator step.
//!
//! ```text
//! A = ∂f/∂x = [[0, 1], [∂q̈/∂q, ∂q̈/∂q̇]]   (2n × 2n)      B = ∂f/∂τ = [[0], [M⁻¹]]   (2n × n)
//! ```
//!
//! With a step h, also the Jacobians `A_d = ∂x⁺/∂x`, `B_d = ∂x⁺/∂τ` of one step `x⁺ = Φ_h(x, τ)`
//! of an integrator with τ held over the step (exact derivatives of the step map, not of the
//! continuous flow): euler `A_d = 1 + h A`, `B_d = h B`; semi-implicit-euler (q̇ first, then q
//! with the new q̇); rk4 (the chain rule through the four stages, A and B at each stage);
//! implicit-euler `A_d = (1 − h A⁺)⁻¹`, `B_d = (1 − h A⁺)⁻¹ h B⁺` at the new state x⁺, which the
//! library's simulator finds (joint limits ignored; Coulomb friction at the initial velocity, as
//! the simulator's implicit Euler takes it). `armdyn linearize` and Python's `Model.linearize`
//! print and return these.
//!
//! **Multi-dof joints (free-flyer, spherical, planar; nq ≠ nv).** The state x = (q, q̇) has
//! nq + nv numbers (`x_next` too), but the linearisation is in the tangent space (Pinocchio's
//! and Crocoddyl's convention): its state is the perturbation δx = (δq, δq̇) of 2 nv entries,
//! the configuration perturbed by `q ⊕ δq` ([`Model::integrate`]) and measured by
//! `q' ⊖ q` ([`Model::difference`]); A, A_d are 2 nv × 2 nv, B, B_d 2 nv × nv. Then
//! `A = [[−ad_q̇, 1], [∂q̈/∂q, ∂q̈/∂q̇]]` with ∂q̈/∂q in the tangent space and `ad_q̇` each
//! multi-dof joint's adjoint at its velocity (the rate of δq is `δq̇ + [δq, q̇]`: zero at rest,
//! always zero on one-axis joints), and `A_d = ∂δx⁺/∂δx` maps the tangent perturbation at the
//! step's start to the one at its end, through the Jacobians of `integrate`
//! ([`Model::integrate_jacobian`]) of each integrator's step on the manifold (module
//! `manifold`). One-axis models take the vector formulas above, unchanged.
//!
//! ```
//! use armdyn::{builtin, linearize, Friction};
//! use armdyn::linearize::{linearize, Point};
//! use armdyn::simulate::Integrator;
//! let model = builtin::planar2(&Default::default()).unwrap();
//! let lin = linearize(&model, &[0.3, -0.2], &[0.0, 0.0], Point::Acceleration(&[0.0, 0.0]),
//!                     Friction::Full, Some((Integrator::Euler, 1e-3))).unwrap();
//! assert_eq!((lin.a.shape(), lin.b.shape()), ((4, 4), (4, 2)));
//! assert_eq!(lin.a[(0, 2)], 1.0);                 // q̇ is the rate of q
//! let step = lin.step.unwrap();
//! assert_eq!(step.ad[(0, 0)], 1.0 + 1e-3 * lin.a[(0, 0)]); // euler: A_d = 1 + h A
//! ```

use crate::algorithms::derivatives::aba::aba_derivatives;
use crate::algorithms::derivatives::Derivatives;
use crate::algorithms::rnea::{coulomb_torque, rnea};
use crate::data::Data;
use crate::error::{check_finite, Error, Result, SimulationError};
use crate::model::{Friction, Model};
use crate::simulate::{Input, Integrator, JointLimits, PassiveWork, Settings, Simulator};
use nalgebra::{DMatrix, DVector};

mod manifold;

/// What holds at the linearisation point besides (q, q̇).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Point<'a> {
    /// The torque τ held at the point.
    Torque(&'a [f64]),
    /// The acceleration q̈ at the point: τ = inverse dynamics (q, q̇, q̈) minus the passive
    /// torques (joint springs, gravity compensation) that f adds (zeros: the torque that holds
    /// the state).
    Acceleration(&'a [f64]),
}

/// The Jacobians of one integrator step (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The integrator.
    pub integrator: Integrator,
    /// The step h (s).
    pub dt: f64,
    /// The state after the step, `x⁺ = (q⁺, q̇⁺)` (nq + nv).
    pub x_next: Vec<f64>,
    /// `A_d = ∂x⁺/∂x` (2 nv × 2 nv; in the tangent space with multi-dof joints, see the module
    /// documentation).
    pub ad: DMatrix<f64>,
    /// `B_d = ∂x⁺/∂τ` (2 nv × nv).
    pub bd: DMatrix<f64>,
}

/// The linearisation at one state (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct Linearization {
    /// The torque at the point (given, or from the acceleration).
    pub tau: DVector<f64>,
    /// The acceleration at the point, `q̈ = f(q, q̇, τ)`.
    pub qdd: DVector<f64>,
    /// `A = ∂f/∂x` (2 nv × 2 nv; in the tangent space with multi-dof joints, see the module
    /// documentation).
    pub a: DMatrix<f64>,
    /// `B = ∂f/∂τ` (2 nv × nv).
    pub b: DMatrix<f64>,
    /// One step's Jacobians, when a step was asked for.
    pub step: Option<Step>,
}

/// Linearises `ẋ = f(x, τ)` at `(q, q̇)` and the [`Point`]'s τ or q̈, with `friction` in f,
/// and, for `step = Some((integrator, h))`, one step of that integrator (euler,
/// semi-implicit-euler, rk4 or implicit-euler). `q` has nq entries; on a model with multi-dof
/// joints A, B and the step's A_d, B_d are in the tangent space (see the module documentation).
/// Allocates.
///
/// # Errors
/// An input of the wrong length, not finite or with a non-unit quaternion (naming it), a
/// singular mass matrix, a step that is
/// not finite and > 0 or of another integrator ([`SimulationError::Setting`],
/// [`SimulationError::StepJacobianUnsupported`]), the simulator's errors for the step, and
/// [`Error::Overflow`] naming the first result (`tau`, `qdd`, `A`, `B`, `x_next`, `Ad`, `Bd`) that
/// is not finite.
pub fn linearize(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    point: Point<'_>,
    friction: Friction,
    step: Option<(Integrator, f64)>,
) -> Result<Linearization> {
    let mut data = Data::new(model);
    let tau = match point {
        Point::Torque(tau) => {
            model.check_state(q, &[("qd", qd), ("tau", tau)])?;
            tau.to_vec()
        }
        Point::Acceleration(qdd) => {
            // the input that gives q̈ with the passive torques the simulator adds: τ = ID − τ_p(q)
            let mut tau = rnea(model, &mut data, q, qd, qdd, friction)?.as_slice().to_vec();
            if let Some(p) = passive_torque(model, &mut data, q)? {
                tau.iter_mut().zip(p).for_each(|(t, p)| *t -= p);
            }
            tau
        }
    };
    check_finite("tau", &tau)?;
    if let Some((integrator, h)) = step {
        if !(h.is_finite() && h > 0.0) {
            let requirement = crate::error::Requirement::Positive;
            return Err(SimulationError::Setting { name: "dt", value: h, requirement }.into());
        }
        if integrator == Integrator::Dopri5 {
            return Err(SimulationError::StepJacobianUnsupported { integrator: integrator.name() }.into());
        }
    }
    let x: Vec<f64> = q.iter().chain(qd).copied().collect();
    let (a, b, qdd) = continuous(model, &mut data, &x, &tau, friction)?;
    for (name, m) in [("qdd", qdd.as_slice()), ("A", a.as_slice()), ("B", b.as_slice())] {
        check_finite(name, m)?;
    }
    let step = match step {
        Some((integrator, h)) => {
            let (ad, bd, x_next) = discrete(model, &mut data, integrator, h, &x, &tau, friction)?;
            for (name, m) in [("x_next", &x_next[..]), ("Ad", ad.as_slice()), ("Bd", bd.as_slice())] {
                check_finite(name, m)?;
            }
            Some(Step { integrator, dt: h, x_next, ad, bd })
        }
        None => None,
    };
    Ok(Linearization { tau: DVector::from_vec(tau), qdd, a, b, step })
}

/// The passive torques the simulator adds to its input at q, `τ_p = τ_spring + τ_gc` (`None`
/// on a model without springs or gravity compensation).
fn passive_torque(model: &Model, data: &mut Data, q: &[f64]) -> Result<Option<Vec<f64>>> {
    let Some(mut work) = PassiveWork::new(model) else { return Ok(None) };
    let mut out = vec![0.0; model.nv()];
    work.add_to(model, data, q, &mut out)?;
    Ok(Some(out))
}

/// `(A, B)` of `ẋ = f(x, τ)` at `(q, q̇, τ)`, and q̈ there: `f = (q̇, FD(q, q̇, τ + τ_p(q)))` with
/// the passive torques τ_p, so `∂q̈/∂q = ∂FD/∂q + M⁻¹ ∂τ_p/∂q` (the last by central differences,
/// step 1e-6 (1 + |q_k|)).
fn continuous(
    model: &Model,
    data: &mut Data,
    x: &[f64],
    tau: &[f64],
    friction: Friction,
) -> Result<(DMatrix<f64>, DMatrix<f64>, DVector<f64>)> {
    let n = model.nv();
    let (q, qd) = x.split_at(model.nq());
    let mut net = tau.to_vec();
    let mut dp = None;
    if let Some(p) = passive_torque(model, data, q)? {
        net.iter_mut().zip(&p).for_each(|(t, p)| *t += p);
        // central differences: q ± h e_k on a one-axis model, q ⊕ ±h e_k (tangent) otherwise
        let one_axis = model.is_one_axis();
        let mut jac = DMatrix::zeros(n, n);
        let (mut qs, mut tangent) = (q.to_vec(), vec![0.0; n]);
        let mut at = |k: usize, h: f64, qs: &mut Vec<f64>| {
            if one_axis {
                qs.copy_from_slice(q);
                qs[k] += h;
            } else {
                tangent.fill(0.0);
                tangent[k] = h;
                model.integrate_unchecked(q, &tangent, qs);
            }
        };
        for k in 0..n {
            let h = if one_axis { 1e-6 * (1.0 + q[k].abs()) } else { 1e-6 };
            at(k, h, &mut qs);
            let plus = passive_torque(model, data, &qs)?.unwrap_or_default();
            at(k, -h, &mut qs);
            let minus = passive_torque(model, data, &qs)?.unwrap_or_default();
            for i in 0..n {
                jac[(i, k)] = (plus[i] - minus[i]) / (2.0 * h);
            }
        }
        dp = Some(jac);
    }
    let mut derivatives = Derivatives::new(model);
    let d = aba_derivatives(model, data, &mut derivatives, q, qd, &net, friction)?;
    let (dq, dv, minv) = (d.dqdd_dq, d.dqdd_dqd, d.minv);
    let dq = match &dp {
        Some(jac) => dq + minv * jac,
        None => dq.clone(),
    };
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    let mut b = DMatrix::zeros(2 * n, n);
    for i in 0..n {
        a[(i, n + i)] = 1.0;
    }
    if !model.is_one_axis() {
        manifold::add_transport(model, qd, &mut a);
    }
    a.view_mut((n, 0), (n, n)).copy_from(&dq);
    a.view_mut((n, n), (n, n)).copy_from(dv);
    b.view_mut((n, 0), (n, n)).copy_from(minv);
    // aba_derivatives leaves q̈ in data.qdd (documented there)
    Ok((a, b, data.qdd.clone()))
}

/// One step of `integrator` from x with τ held: the new state (the library's simulator).
fn step_of(
    model: &Model,
    integrator: Integrator,
    h: f64,
    x: &[f64],
    tau: &[f64],
    friction: Friction,
) -> Result<Vec<f64>> {
    let n = model.nv();
    let settings = Settings {
        integrator,
        dt: h,
        friction,
        joint_limits: JointLimits::Ignore,
        max_state: f64::MAX,
        ..Settings::default()
    };
    let nq = model.nq();
    debug_assert_eq!(x.len(), nq + n);
    let mut sim = Simulator::new(model, settings, Input::Constant(tau.to_vec()), &x[..nq], &x[nq..])?;
    sim.advance_to(h)?;
    Ok(sim.q().iter().chain(sim.qd()).copied().collect())
}

/// Implicit Euler's torque and friction at the new state: Coulomb friction at the step's
/// initial velocity, held in the torque (`τ − τ_c(q̇)`), viscous friction in f.
fn implicit_torque(
    model: &Model,
    data: &mut Data,
    x: &[f64],
    tau: &[f64],
    friction: Friction,
) -> Result<(Vec<f64>, Friction)> {
    let viscous = if friction == Friction::Full { Friction::Viscous } else { friction };
    let mut held = vec![0.0; model.nv()];
    coulomb_torque(model, data, &x[model.nq()..], friction, &mut held)?;
    for (h, t) in held.iter_mut().zip(tau) {
        *h = t - *h;
    }
    Ok((held, viscous))
}

/// `(A_d, B_d, x⁺)` of one step (see the module documentation).
fn discrete(
    model: &Model,
    data: &mut Data,
    integrator: Integrator,
    h: f64,
    x: &[f64],
    tau: &[f64],
    friction: Friction,
) -> Result<(DMatrix<f64>, DMatrix<f64>, Vec<f64>)> {
    let n = model.nv();
    let x_next = step_of(model, integrator, h, x, tau, friction)?;
    if !model.is_one_axis() {
        let (held, viscous) = implicit_torque(model, data, x, tau, friction)?;
        let (ad, bd) =
            manifold::discrete(model, data, integrator, h, (x, &x_next), tau, friction, (&held, viscous))?;
        return Ok((ad, bd, x_next));
    }
    let id = DMatrix::<f64>::identity(2 * n, 2 * n);
    let (ad, bd) = match integrator {
        Integrator::Euler => {
            let (a, b, _) = continuous(model, data, x, tau, friction)?;
            (&id + &a * h, b * h)
        }
        Integrator::SemiImplicitEuler => {
            // q̇⁺ = q̇ + h q̈(q, q̇, τ),  q⁺ = q + h q̇⁺
            let (a, b, _) = continuous(model, data, x, tau, friction)?;
            let lower_a = a.rows(n, n).into_owned();
            let lower_b = b.rows(n, n).into_owned();
            let mut dvx = lower_a * h; // ∂q̇⁺/∂x
            for i in 0..n {
                dvx[(i, n + i)] += 1.0;
            }
            let dvb = lower_b * h;
            let mut ad = DMatrix::zeros(2 * n, 2 * n);
            let mut bd = DMatrix::zeros(2 * n, n);
            // ∂q⁺/∂x = [1, 0] + h ∂q̇⁺/∂x,  ∂q⁺/∂τ = h ∂q̇⁺/∂τ
            let mut dqx = &dvx * h;
            for i in 0..n {
                dqx[(i, i)] += 1.0;
            }
            ad.rows_mut(0, n).copy_from(&dqx);
            ad.rows_mut(n, n).copy_from(&dvx);
            bd.rows_mut(0, n).copy_from(&(&dvb * h));
            bd.rows_mut(n, n).copy_from(&dvb);
            (ad, bd)
        }
        Integrator::Rk4 => {
            // x_s = x + c_s h k_{s−1};  dk_s = A_s dx_s + B_s dτ;  x⁺ = x + h/6 (k1 + 2 k2 + 2 k3 + k4)
            let xv = DVector::from_column_slice(x);
            let mut stage_x = xv.clone();
            let (mut dxs_x, mut dxs_t) = (id.clone(), DMatrix::zeros(2 * n, n));
            let (mut ad, mut bd) = (id.clone(), DMatrix::zeros(2 * n, n));
            for (s, (c, weight)) in [(0.5, 1.0), (0.5, 2.0), (1.0, 2.0), (0.0, 1.0)].into_iter().enumerate() {
                let (a, b, qdd) = continuous(model, data, stage_x.as_slice(), tau, friction)?;
                let k = DVector::from_iterator(
                    2 * n,
                    stage_x.rows(n, n).iter().copied().chain(qdd.iter().copied()),
                );
                let dk_x = &a * &dxs_x;
                let dk_t = &a * &dxs_t + &b;
                ad += &dk_x * (h * weight / 6.0);
                bd += &dk_t * (h * weight / 6.0);
                if s < 3 {
                    stage_x = &xv + &k * (c * h);
                    dxs_x = &id + &dk_x * (c * h);
                    dxs_t = &dk_t * (c * h);
                }
            }
            (ad, bd)
        }
        Integrator::ImplicitEuler => {
            // x⁺ = x + h f(x⁺, τ):  (1 − h A⁺) dx⁺ = dx + h B⁺ dτ, with Coulomb friction at the
            // step's initial velocity, as the simulator takes it (constant in x⁺; with coupled
            // joints Gᵀ τ_c(G q̇))
            let (held, viscous) = implicit_torque(model, data, x, tau, friction)?;
            let (a, b, _) = continuous(model, data, &x_next, &held, viscous)?;
            let lu = (&id - &a * h).lu();
            let ad = lu.try_inverse().ok_or(Error::from(SimulationError::SingularStepMatrix { dt: h }))?;
            let bd = &ad * &b * h;
            (ad, bd)
        }
        other => {
            return Err(SimulationError::StepJacobianUnsupported { integrator: other.name() }.into());
        }
    };
    Ok((ad, bd, x_next))
}
