//! Simulation: integrate the equation of motion in time.
//!
//! ```text
//! q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − B q̇ − τ_c sign(q̇) − g(q))      (forward_dynamics, ABA)
//! ```
//!
//! A [`Simulator`] holds the model, a [`Data`], the state and every buffer the integrators
//! need; after [`Simulator::new`] a step allocates nothing. The state integrated is
//!
//! ```text
//! y = (q, q̇, W_τ, W_f),   ẏ = (q̇, q̈, q̇ᵀ τ, q̇ᵀ τ_f)
//! ```
//! where `W_τ` is the work done by the applied torque and `W_f` the energy dissipated by friction
//! (integrated by the same method as the motion), so that the energy balance
//! `E(t) − E(0) = W_τ − W_f` can be checked and reported.
//!
//! ## Integrators ([`Integrator`])
//!
//! | name | order | step |
//! |---|---|---|
//! | `euler` | 1 | `q̈ = f(q, q̇)`, `q̇ ← q̇ + Δt q̈`, `q ← q + Δt q̇_old` (textbook explicit Euler) |
//! | `semi-implicit-euler` | 1 | `q̇ ← q̇ + Δt q̈`, `q ← q + Δt q̇_new` (symplectic Euler) |
//! | `rk4` | 4 | classic Runge–Kutta |
//! | `implicit-euler` | 1 | backward Euler `q̇ ← q̇ + Δt f(q_new, q̇_new)`, `q ← q + Δt q̇_new`, Newton on the analytical Jacobian (stiff systems) |
//! | `dopri5` | 5(4) | Dormand–Prince with error control on q and q̇ (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.4–5) |
//!
//! For the fixed-step methods `dt` is the step. For `dopri5` `dt` is the output interval: steps
//! are chosen by the error estimate `‖e‖ = √(mean (e_i / (atol + rtol max(|y_i|, |y_new_i|)))²) ≤ 1`
//! and shortened to land exactly on each output time ("step to sample", no interpolation), so
//! no step is longer than `dt`.
//!
//! ## Joint limits ([`JointLimits`])
//!
//! With [`JointLimits::InelasticStop`] (the default), after every accepted step a joint past its
//! position limit is put back on the limit and stopped by a perfectly inelastic impact: an
//! impulse along that joint, `M Δq̇ = e_k λ_k`, so that its velocity into the limit becomes zero.
//! The impulse changes the other joints' velocities too (they are coupled through M); merely
//! zeroing q̇_k would not, and could *add* kinetic energy. Several joints on their limits at once
//! share one set of impulses, found by projected Gauss–Seidel on the complementarity conditions
//! (lower limit: `q̇⁺_k ≥ 0`, `λ_k ≥ 0`, `q̇⁺_k λ_k = 0`; mirrored at an upper one). Every impact
//! loses kinetic energy, `ΔT = −½ Σ λ_k (q̇_k + q̇⁺_k) ≤ 0`, which is not counted in `W_f`.
//! [`Stats::limit_stops`] counts the joints put back on a limit. Continuous joints and joints
//! without limits are never stopped.
//!
//! ## Divergence guard
//!
//! After every step the state is checked: a NaN or infinite entry, or `|q_i|` or `|q̇_i|` above
//! [`Settings::max_state`], stops the run with [`Error::Simulation`] naming the step, the time
//! and the joint. Samples already passed to the callback of [`Simulator::run`] stay valid.
//!
//! ```
//! use armdyn::{builtin, simulate::{Simulator, Settings, Input}};
//! let model = builtin::planar2(&Default::default()).unwrap();
//! let mut sim = Simulator::new(&model, Settings::default(), Input::Zero, &[0.5, 0.5], &[0.0, 0.0]).unwrap();
//! let mut e0 = None;
//! let mut drift = 0.0f64;
//! sim.run(1.0, |s| -> armdyn::Result<()> {
//!     let e = s.energy();
//!     drift = drift.max((e - *e0.get_or_insert(e)).abs());
//!     Ok(())
//! }).unwrap();
//! assert!(drift < 1e-6); // rk4, Δt = 1 ms, passive arm: energy is conserved
//! ```

pub mod excitation;
mod implicit;
mod input;
mod series;

pub use input::{Controller, Gains, Input, Reference};
pub use series::{SplineReference, TorqueSeries};

use crate::algorithms::aba::forward_dynamics;
use crate::algorithms::energy::kinetic_energy;
use crate::algorithms::gravity::potential_energy;
use crate::algorithms::rnea::Friction;
use crate::data::Data;
use crate::error::{Divergence, Error, OutputQuantity, Requirement, Result, SimulationError};
use crate::model::Model;
use input::InputWork;
use nalgebra::DVector;

/// The time-stepping method.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Integrator {
    /// Explicit Euler, order 1; positions advance with the old velocity.
    Euler,
    /// Semi-implicit (symplectic) Euler, order 1; positions advance with the new velocity.
    SemiImplicitEuler,
    /// Classic fourth-order Runge–Kutta.
    #[default]
    Rk4,
    /// Adaptive Dormand–Prince 5(4).
    Dopri5,
    /// Backward (implicit) Euler, order 1, Newton iterations on the analytical Jacobian
    /// (L-stable: for stiff gains and friction; see `implicit.rs`).
    ImplicitEuler,
}

impl Integrator {
    /// Every integrator, in the order of the docs.
    pub const ALL: [Integrator; 5] = [
        Integrator::Euler,
        Integrator::SemiImplicitEuler,
        Integrator::Rk4,
        Integrator::Dopri5,
        Integrator::ImplicitEuler,
    ];

    /// Returns the command-line name (`euler`, `semi-implicit-euler`, `rk4`, `dopri5`).
    pub fn name(&self) -> &'static str {
        match self {
            Integrator::Euler => "euler",
            Integrator::SemiImplicitEuler => "semi-implicit-euler",
            Integrator::Rk4 => "rk4",
            Integrator::Dopri5 => "dopri5",
            Integrator::ImplicitEuler => "implicit-euler",
        }
    }
    /// Returns the order of accuracy p (global error O(Δtᵖ)).
    pub fn order(&self) -> u32 {
        match self {
            Integrator::Euler | Integrator::SemiImplicitEuler | Integrator::ImplicitEuler => 1,
            Integrator::Rk4 => 4,
            Integrator::Dopri5 => 5,
        }
    }
}

impl std::str::FromStr for Integrator {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Integrator::ALL
            .into_iter()
            .find(|i| i.name() == s)
            .ok_or_else(|| Error::from(SimulationError::UnknownIntegrator { name: s.into() }))
    }
}

/// What happens at a joint's position limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum JointLimits {
    /// Limits are ignored.
    Ignore,
    /// Perfectly inelastic stop: the joint is put back on the limit and an impulse along it
    /// zeroes its velocity into the limit (the other joints' velocities change through M; see
    /// the module documentation).
    #[default]
    InelasticStop,
}

/// Settings of a simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// The method.
    pub integrator: Integrator,
    /// Step (fixed-step methods) or output interval (dopri5), in s.
    pub dt: f64,
    /// Friction terms in the dynamics (and in the computed-torque controller's model).
    pub friction: Friction,
    /// Absolute tolerance of dopri5.
    pub atol: f64,
    /// Relative tolerance of dopri5.
    pub rtol: f64,
    /// Joint-limit behaviour.
    pub joint_limits: JointLimits,
    /// Torque limits `|τ_i| ≤ limit_i` applied to the input (`None`: unlimited); see
    /// [`effort_limits`].
    pub torque_limits: Option<Vec<f64>>,
    /// Divergence bound on every `|q_i|` and `|q̇_i|`.
    pub max_state: f64,
}

impl Default for Settings {
    /// rk4, Δt = 1 ms, full friction, tolerances 1e-8, inelastic stops, no torque limits,
    /// divergence bound 1e6.
    fn default() -> Self {
        Self {
            integrator: Integrator::Rk4,
            dt: 1e-3,
            friction: Friction::Full,
            atol: 1e-8,
            rtol: 1e-8,
            joint_limits: JointLimits::InelasticStop,
            torque_limits: None,
            max_state: 1e6,
        }
    }
}

/// Returns the model's effort limits per joint (∞ where a joint has none), for
/// [`Settings::torque_limits`]. Allocates.
pub fn effort_limits(model: &Model) -> Vec<f64> {
    model.joints().iter().map(|j| j.limits.effort.unwrap_or(f64::INFINITY)).collect()
}

/// Counters of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (dopri5 only).
    pub rejected: u64,
    /// Evaluations of q̈ (forward dynamics calls).
    pub evaluations: u64,
    /// Inelastic joint-limit stops.
    pub limit_stops: u64,
}

/// One output sample: the state, the torque applied at that state and the energies.
#[derive(Clone, Copy, Debug)]
pub struct Sample<'a> {
    /// Time (s).
    pub t: f64,
    /// Accepted steps so far.
    pub step: u64,
    /// Joint positions.
    pub q: &'a [f64],
    /// Joint velocities.
    pub qd: &'a [f64],
    /// The torque the input applies at this state (after torque limits).
    pub tau: &'a [f64],
    /// Kinetic energy T (J).
    pub kinetic_energy: f64,
    /// Potential energy P (J).
    pub potential_energy: f64,
    /// Work done by the applied torque since the start, `W_τ = ∫ q̇ᵀ τ dt` (J).
    pub actuator_work: f64,
    /// Energy dissipated by friction since the start, `W_f = ∫ q̇ᵀ τ_f dt` (J).
    pub friction_work: f64,
    /// Energy removed by the joint-limit stops since the start, `W_s = Σ (E⁻ − E⁺)` over the
    /// stops (J). The impulses only remove energy; putting a joint that overshot back onto its
    /// limit can add up to about |g_k q̇_k| Δt per stop. With it the balance closes:
    /// `E(t) − E(0) = W_τ − W_f − W_s` (up to the integrator's error).
    pub impact_work: f64,
}

impl Sample<'_> {
    /// Returns the mechanical energy `E = T + P` (J).
    pub fn energy(&self) -> f64 {
        self.kinetic_energy + self.potential_energy
    }
}

/// The right-hand side `ẏ = f(t, y)` with its workspace.
struct Rhs<'m> {
    model: &'m Model,
    data: Data,
    input: Input,
    work: InputWork,
    friction: Friction,
    torque_limits: Option<Vec<f64>>,
    tau: DVector<f64>,
    evaluations: u64,
}

impl Rhs<'_> {
    /// Writes the applied torque at (t, q, q̇) into `self.tau`.
    fn torque(&mut self, t: f64, q: &[f64], qd: &[f64]) {
        self.input.torque(
            self.model,
            &mut self.data,
            &mut self.work,
            self.friction,
            t,
            q,
            qd,
            self.tau.as_mut_slice(),
        );
        if let Some(lim) = &self.torque_limits {
            for (tau, l) in self.tau.iter_mut().zip(lim) {
                *tau = tau.clamp(-l, *l);
            }
        }
    }

    /// `dy = f(t, y)`: `(q̇, q̈, q̇ᵀ τ, q̇ᵀ τ_f)`.
    fn eval(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<()> {
        let n = self.model.nv();
        let (q, qd) = (&y[..n], &y[n..2 * n]);
        self.torque(t, q, qd);
        self.evaluations += 1;
        let qdd = forward_dynamics(self.model, &mut self.data, q, qd, self.tau.as_slice(), self.friction)?;
        dy[..n].copy_from_slice(qd);
        dy[n..2 * n].copy_from_slice(qdd.as_slice());
        dy[2 * n] = qd.iter().zip(self.tau.iter()).map(|(a, b)| a * b).sum();
        dy[2 * n + 1] = qd.iter().zip(self.data.friction_torque.iter()).map(|(a, b)| a * b).sum();
        Ok(())
    }
}

// Dormand–Prince 5(4) tableau (Hairer, Nørsett & Wanner, Table II.5.2).
const DP_C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const DP_A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
/// Fifth-order weights minus fourth-order weights: the local error estimate.
const DP_E: [f64; 7] =
    [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0];

/// A simulation in progress: model, workspace, state and integrator buffers.
///
/// Create with [`Simulator::new`] (the only allocation), then either [`Simulator::run`] with a
/// callback per output sample (streaming, nothing collected), or drive it by hand with
/// [`Simulator::advance_to`] and [`Simulator::sample`]. Allocates nothing after `new`.
pub struct Simulator<'m> {
    rhs: Rhs<'m>,
    settings: Settings,
    t: f64,
    /// The fixed-step grid: `t = grid_t0 + grid_k · dt` (times come from the step count, not
    /// from sums of Δt, so a run of duration T takes exactly round(T/Δt) steps at t_k = k Δt).
    grid_t0: f64,
    grid_k: u64,
    /// State `(q, q̇, W_τ, W_f)`.
    y: DVector<f64>,
    /// Stage derivatives k1..k7.
    k: [DVector<f64>; 7],
    y_stage: DVector<f64>,
    /// Whether `k[0]` holds f(t, y) (dopri5's first-same-as-last).
    fsal: bool,
    /// dopri5's proposed next step.
    h: f64,
    stats: Stats,
    sample_tau: DVector<f64>,
    impact: ImpactWork,
    /// Energy removed by the joint-limit stops so far (J), see [`Sample::impact_work`].
    impact_work: f64,
    /// Buffers of the implicit Euler step (`None` for the other methods).
    implicit: Option<implicit::ImplicitWork>,
}

/// Buffers of the joint-limit impacts (see the module documentation).
struct ImpactWork {
    /// Joints on a limit: `(joint, +1 at a lower limit / −1 at an upper one)`.
    active: Vec<(usize, f64)>,
    /// Columns `M⁻¹ e_k` of the active joints, in `active` order.
    w: Vec<DVector<f64>>,
    /// Accumulated impulses, in `active` order.
    lambda: Vec<f64>,
}

impl ImpactWork {
    fn new(n: usize) -> Self {
        Self { active: Vec::with_capacity(n), w: vec![DVector::zeros(n); n], lambda: vec![0.0; n] }
    }
}

impl<'m> Simulator<'m> {
    /// Sets up a simulation of `model` from `(q0, q̇0)` at t = 0. Allocates all buffers.
    ///
    /// # Errors
    /// [`Error::Dimension`] / [`Error::NonFinite`] for `q0`, `qd0`; [`Error::Simulation`] for a
    /// non-positive or non-finite `dt`, tolerance or bound, torque limits of the wrong length or
    /// negative, input vectors of the wrong length, or (with inelastic stops) a `q0` outside a
    /// joint's limits.
    pub fn new(model: &'m Model, settings: Settings, input: Input, q0: &[f64], qd0: &[f64]) -> Result<Self> {
        let n = model.nv();
        model.check_input("q0", q0)?;
        model.check_input("qd0", qd0)?;
        let positive = |name: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(Error::from(SimulationError::Setting { name, value, requirement: Requirement::Positive }))
            }
        };
        positive("dt", settings.dt)?;
        positive("max_state", settings.max_state)?;
        if settings.integrator == Integrator::Dopri5 {
            positive("atol", settings.atol)?;
            positive("rtol", settings.rtol)?;
        }
        if let Some(l) = &settings.torque_limits {
            if l.len() != n {
                return Err(Error::Dimension { arg: "torque_limits", expected: n, got: l.len() });
            }
            if let Some(k) = l.iter().position(|x| x.is_nan() || *x < 0.0) {
                let joint = model.joints()[k].name.clone();
                return Err(SimulationError::TorqueLimit { joint, value: l[k] }.into());
            }
        }
        if settings.joint_limits == JointLimits::InelasticStop {
            for (k, j) in model.joints().iter().enumerate() {
                let (lo, hi) =
                    (j.limits.lower.unwrap_or(f64::NEG_INFINITY), j.limits.upper.unwrap_or(f64::INFINITY));
                if q0[k] < lo || q0[k] > hi {
                    let (joint, q0, lower, upper) = (j.name.clone(), q0[k], lo, hi);
                    return Err(SimulationError::OutsideLimits { joint, q0, lower, upper }.into());
                }
            }
        }
        input.check(model)?;
        let mut y = DVector::zeros(2 * n + 2);
        y.as_mut_slice()[..n].copy_from_slice(q0);
        y.as_mut_slice()[n..2 * n].copy_from_slice(qd0);
        let zeros = || DVector::zeros(2 * n + 2);
        let settings_integrator = settings.integrator;
        Ok(Self {
            rhs: Rhs {
                model,
                data: Data::new(model),
                input,
                work: InputWork::new(n),
                friction: settings.friction,
                torque_limits: settings.torque_limits.clone(),
                tau: DVector::zeros(n),
                evaluations: 0,
            },
            h: settings.dt,
            settings,
            t: 0.0,
            grid_t0: 0.0,
            grid_k: 0,
            y,
            k: [zeros(), zeros(), zeros(), zeros(), zeros(), zeros(), zeros()],
            y_stage: zeros(),
            fsal: false,
            stats: Stats::default(),
            sample_tau: DVector::zeros(n),
            impact: ImpactWork::new(n),
            impact_work: 0.0,
            implicit: (settings_integrator == Integrator::ImplicitEuler)
                .then(|| implicit::ImplicitWork::new(n)),
        })
    }

    /// The model simulated.
    pub fn model(&self) -> &'m Model {
        self.rhs.model
    }
    /// The settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }
    /// The current time (s).
    pub fn time(&self) -> f64 {
        self.t
    }
    /// The current joint positions.
    pub fn q(&self) -> &[f64] {
        &self.y.as_slice()[..self.nv()]
    }
    /// The current joint velocities.
    pub fn qd(&self) -> &[f64] {
        let n = self.nv();
        &self.y.as_slice()[n..2 * n]
    }
    /// The counters so far.
    pub fn stats(&self) -> Stats {
        Stats { evaluations: self.rhs.evaluations, ..self.stats }
    }
    /// The workspace (holds the results of the last evaluation).
    pub fn data(&self) -> &Data {
        &self.rhs.data
    }
    fn nv(&self) -> usize {
        self.rhs.model.nv()
    }

    /// Evaluates the sample at the current state: the torque the input applies now and the
    /// energies. Allocates nothing.
    ///
    /// # Errors
    /// Only if the state is not finite (prevented by the divergence guard).
    pub fn sample(&mut self) -> Result<Sample<'_>> {
        let n = self.nv();
        let (q, qd) = (&self.y.as_slice()[..n], &self.y.as_slice()[n..2 * n]);
        self.rhs.torque(self.t, q, qd);
        self.sample_tau.copy_from(&self.rhs.tau);
        let model = self.rhs.model;
        let kinetic = kinetic_energy(model, &mut self.rhs.data, q, qd)?;
        let potential = potential_energy(model, &mut self.rhs.data, q)?;
        // The divergence guard on every output column: no sample with a non-finite value.
        let tau = self.sample_tau.as_slice();
        let bad = tau
            .iter()
            .position(|v| !v.is_finite())
            .map(|k| (OutputQuantity::Torque { joint: model.joints()[k].name.clone() }, tau[k]))
            .or_else(|| (!kinetic.is_finite()).then_some((OutputQuantity::KineticEnergy, kinetic)))
            .or_else(|| (!potential.is_finite()).then_some((OutputQuantity::PotentialEnergy, potential)))
            .or_else(|| {
                let w = [self.y[2 * n], self.y[2 * n + 1]];
                let k = w.iter().position(|v| !v.is_finite())?;
                Some(([OutputQuantity::ActuatorWork, OutputQuantity::FrictionWork][k].clone(), w[k]))
            });
        if let Some((quantity, value)) = bad {
            let (step, t) = (self.stats.steps, self.t);
            return Err(SimulationError::OutputDiverged { step, t, quantity, value }.into());
        }
        Ok(Sample {
            t: self.t,
            step: self.stats.steps,
            q,
            qd,
            tau: self.sample_tau.as_slice(),
            kinetic_energy: kinetic,
            potential_energy: potential,
            actuator_work: self.y[2 * n],
            friction_work: self.y[2 * n + 1],
            impact_work: self.impact_work,
        })
    }

    /// Advances the state to time `t_end` (≥ the current time). Allocates nothing.
    ///
    /// Fixed-step methods step on the grid `t_k = t_0 + k Δt` with steps of exactly Δt, the time
    /// computed from k (never accumulated): `t_end` within 1e-9 Δt of a grid point is that grid
    /// point. A `t_end` between grid points ends with one shorter step onto it, and the grid
    /// starts again there. dopri5 takes adaptive steps and lands exactly on `t_end`.
    ///
    /// # Errors
    /// [`Error::Simulation`] when the state diverges (naming step, time and joint) or dopri5's
    /// step size underflows; [`Error::SingularMassMatrix`] from forward dynamics.
    pub fn advance_to(&mut self, t_end: f64) -> Result<()> {
        if t_end.is_nan() || t_end < self.t || !t_end.is_finite() {
            return Err(SimulationError::CannotAdvance { from: self.t, to: t_end }.into());
        }
        match self.settings.integrator {
            Integrator::Dopri5 => self.advance_dopri5(t_end),
            method => {
                let dt = self.settings.dt;
                let grid = (t_end - self.grid_t0) / dt;
                let nearest = grid.round();
                let on_grid = (grid - nearest).abs() <= 1e-9;
                let k_end = if on_grid { nearest } else { grid.floor() }.max(self.grid_k as f64) as u64;
                while self.grid_k < k_end {
                    self.fixed_step(method, dt)?;
                    self.grid_k += 1;
                    self.t = self.grid_t0 + self.grid_k as f64 * dt;
                    self.stats.steps += 1;
                    self.after_step()?;
                }
                if on_grid {
                    return Ok(());
                }
                // t_end lies between grid points: one shorter step onto it, and a new grid there
                let h = t_end - self.t;
                if h > 0.0 {
                    self.fixed_step(method, h)?;
                    self.stats.steps += 1;
                }
                self.t = t_end;
                (self.grid_t0, self.grid_k) = (t_end, 0);
                if h > 0.0 {
                    self.after_step()?;
                }
                Ok(())
            }
        }
    }

    /// One step of a fixed-step method from (t, y) with step h.
    fn fixed_step(&mut self, method: Integrator, h: f64) -> Result<()> {
        if method == Integrator::ImplicitEuler {
            return self.implicit_euler_step(h);
        }
        let (t, n) = (self.t, self.nv());
        let [k1, k2, k3, k4, ..] = &mut self.k;
        let step = self.stats.steps + 1;
        let diverged = |e: Error, sim_t: f64| divergence_of_error(e, step, sim_t);
        match method {
            Integrator::Euler => {
                // q̈ᵗ = f(qᵗ, q̇ᵗ);  yᵗ⁺¹ = yᵗ + Δt ẏᵗ  (q advances with the old q̇)
                self.rhs.eval(t, self.y.as_slice(), k1.as_mut_slice()).map_err(|e| diverged(e, t))?;
                self.y.axpy(h, k1, 1.0);
            }
            Integrator::SemiImplicitEuler => {
                // q̇ᵗ⁺¹ = q̇ᵗ + Δt q̈ᵗ;  qᵗ⁺¹ = qᵗ + Δt q̇ᵗ⁺¹;  W += Δt Pᵗ
                self.rhs.eval(t, self.y.as_slice(), k1.as_mut_slice()).map_err(|e| diverged(e, t))?;
                let y = self.y.as_mut_slice();
                for j in 0..n {
                    y[n + j] += h * k1[n + j];
                    y[j] += h * y[n + j];
                }
                y[2 * n] += h * k1[2 * n];
                y[2 * n + 1] += h * k1[2 * n + 1];
            }
            Integrator::Rk4 => {
                let ys = &mut self.y_stage;
                // k1 = f(t, y)
                self.rhs.eval(t, self.y.as_slice(), k1.as_mut_slice()).map_err(|e| diverged(e, t))?;
                // k2 = f(t + h/2, y + h/2 k1)
                ys.copy_from(&self.y);
                ys.axpy(0.5 * h, k1, 1.0);
                self.rhs.eval(t + 0.5 * h, ys.as_slice(), k2.as_mut_slice()).map_err(|e| diverged(e, t))?;
                // k3 = f(t + h/2, y + h/2 k2)
                ys.copy_from(&self.y);
                ys.axpy(0.5 * h, k2, 1.0);
                self.rhs.eval(t + 0.5 * h, ys.as_slice(), k3.as_mut_slice()).map_err(|e| diverged(e, t))?;
                // k4 = f(t + h, y + h k3)
                ys.copy_from(&self.y);
                ys.axpy(h, k3, 1.0);
                self.rhs.eval(t + h, ys.as_slice(), k4.as_mut_slice()).map_err(|e| diverged(e, t))?;
                // y += h/6 (k1 + 2 k2 + 2 k3 + k4)
                for i in 0..self.y.len() {
                    self.y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
            }
            Integrator::Dopri5 => unreachable!("dopri5 is not a fixed-step method"),
            Integrator::ImplicitEuler => unreachable!("handled above"),
        }
        Ok(())
    }

    /// Adaptive Dormand–Prince steps until `t_end`.
    fn advance_dopri5(&mut self, t_end: f64) -> Result<()> {
        let n = self.nv();
        let (atol, rtol) = (self.settings.atol, self.settings.rtol);
        while self.t < t_end {
            let t = self.t;
            let step = self.stats.steps + 1;
            if !self.fsal {
                self.rhs
                    .eval(t, self.y.as_slice(), self.k[0].as_mut_slice())
                    .map_err(|e| divergence_of_error(e, step, t))?;
                self.fsal = true;
            }
            let remaining = t_end - t;
            // Land on t_end; avoid leaving a sliver shorter than 1 % of a step.
            let mut h = self.h.min(self.settings.dt);
            let last = h >= remaining * 0.99;
            if last {
                h = remaining;
            }
            if h <= 1e-14 * t.abs().max(1.0) {
                return Err(SimulationError::StepUnderflow { h, t, step, atol, rtol }.into());
            }
            // Stages 2..7: k_s = f(t + c_s h, y + h Σ_j a_sj k_j); stage 7 gives y_new.
            for s in 1..7 {
                self.y_stage.copy_from(&self.y);
                for (j, a) in DP_A[s].iter().enumerate().take(s) {
                    if *a != 0.0 {
                        self.y_stage.axpy(h * a, &self.k[j], 1.0);
                    }
                }
                let (done, rest) = self.k.split_at_mut(s);
                let _ = done;
                self.rhs
                    .eval(t + DP_C[s] * h, self.y_stage.as_slice(), rest[0].as_mut_slice())
                    .map_err(|e| divergence_of_error(e, step, t))?;
            }
            // err = h Σ e_j k_j, scaled norm over q and q̇.
            let mut sum = 0.0;
            for i in 0..2 * n {
                let e: f64 = h * (0..7).map(|j| DP_E[j] * self.k[j][i]).sum::<f64>();
                let scale = atol + rtol * self.y[i].abs().max(self.y_stage[i].abs());
                sum += (e / scale).powi(2);
            }
            let err = (sum / (2 * n) as f64).sqrt();
            // h_new = h · clamp(0.9 err^(−1/5), 0.2, 5)
            let factor = if err == 0.0 { 5.0 } else { (0.9 * err.powf(-0.2)).clamp(0.2, 5.0) };
            if err <= 1.0 {
                self.y.copy_from(&self.y_stage);
                self.k.swap(0, 6);
                self.t = if last { t_end } else { t + h };
                self.stats.steps += 1;
                if !last || factor < 1.0 {
                    self.h = h * factor;
                }
                if self.after_step()? {
                    self.fsal = false;
                }
            } else {
                if !err.is_finite() {
                    // A non-finite stage: shrink hard; the divergence guard catches a real blow-up.
                    self.h = 0.2 * h;
                } else {
                    self.h = h * factor.min(1.0);
                }
                self.stats.rejected += 1;
            }
        }
        Ok(())
    }

    /// The inelastic impacts of the joints in `impact.active` (on a limit, some moving into it):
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
    fn limit_impacts(&mut self) -> Result<()> {
        use crate::algorithms::aba::{aba_solve_in_place, aba_unchecked};
        let n = self.nv();
        let model = self.rhs.model;
        let data = &mut self.rhs.data;
        let ImpactWork { active, w, lambda } = &mut self.impact;
        let (q, qd) = self.y.as_slice().split_at(n);
        // the factorisation depends on q only: any q̇ and τ will do
        w[0].fill(0.0);
        aba_unchecked(model, data, q, &qd[..n], w[0].as_slice())?;
        for (a, &(k, _)) in active.iter().enumerate() {
            w[a].fill(0.0);
            w[a][k] = 1.0;
            aba_solve_in_place(model, data, w[a].as_mut_slice());
            lambda[a] = 0.0;
        }
        let qd = &mut self.y.as_mut_slice()[n..2 * n];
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
        // the stopped joints' velocities into their limits are now zero up to rounding; make it exact
        for &(k, sigma) in active.iter() {
            if sigma * qd[k] < 0.0 {
                qd[k] = 0.0;
            }
        }
        Ok(())
    }

    /// Whether the joint limits change the current state: a joint past a limit, or on one and
    /// moving into it.
    fn stops_now(&self) -> bool {
        let n = self.nv();
        let y = self.y.as_slice();
        self.rhs.model.joints().iter().enumerate().any(|(k, j)| {
            j.limits.lower.is_some_and(|lo| y[k] < lo || (y[k] <= lo && y[n + k] < 0.0))
                || j.limits.upper.is_some_and(|hi| y[k] > hi || (y[k] >= hi && y[n + k] > 0.0))
        })
    }

    /// The mechanical energy `T + P` of the current state (J).
    fn mechanical_energy(&mut self) -> Result<f64> {
        let n = self.nv();
        let (q, qd) = (&self.y.as_slice()[..n], &self.y.as_slice()[n..2 * n]);
        let model = self.rhs.model;
        Ok(kinetic_energy(model, &mut self.rhs.data, q, qd)?
            + potential_energy(model, &mut self.rhs.data, q)?)
    }

    /// Applies the joint limits and the divergence guard to the new state. Returns whether the
    /// state was changed by a stop.
    fn after_step(&mut self) -> Result<bool> {
        let n = self.nv();
        let model = self.rhs.model;
        let mut stopped = false;
        if self.settings.joint_limits == JointLimits::InelasticStop && self.stops_now() {
            // the energy the stop removes, E⁻ − E⁺, is accounted as W_s
            let energy_before = self.mechanical_energy()?;
            let y = self.y.as_mut_slice();
            let active = &mut self.impact.active;
            active.clear();
            let mut into = false;
            for (k, j) in model.joints().iter().enumerate() {
                if let Some(lo) = j.limits.lower {
                    if y[k] < lo {
                        y[k] = lo;
                        stopped = true;
                        self.stats.limit_stops += 1;
                    }
                    if y[k] <= lo {
                        active.push((k, 1.0));
                        into |= y[n + k] < 0.0;
                    }
                }
                if let Some(hi) = j.limits.upper {
                    if y[k] > hi {
                        y[k] = hi;
                        stopped = true;
                        self.stats.limit_stops += 1;
                    }
                    if y[k] >= hi {
                        active.push((k, -1.0));
                        into |= y[n + k] > 0.0;
                    }
                }
            }
            if into {
                self.limit_impacts()?;
                stopped = true;
            }
            self.impact_work += energy_before - self.mechanical_energy()?;
        }
        let bound = self.settings.max_state;
        for (k, j) in model.joints().iter().enumerate() {
            for (what, v) in [("q", self.y[k]), ("qd", self.y[n + k])] {
                if !v.is_finite() || v.abs() > bound {
                    let cause =
                        if v.is_finite() { Divergence::ExceedsBound(bound) } else { Divergence::NotFinite };
                    let (step, t, joint) = (self.stats.steps, self.t, j.name.clone());
                    return Err(SimulationError::Diverged {
                        step,
                        t,
                        joint,
                        quantity: what,
                        value: v,
                        cause,
                    }
                    .into());
                }
            }
        }
        Ok(stopped)
    }

    /// Runs for `duration` seconds from the current time, calling `on_sample` with the sample at
    /// the start and after every output interval `dt` (the last interval may be shorter so the
    /// run ends exactly at `duration`). Nothing is collected: stream the samples to a file.
    ///
    /// On an error (divergence, or an error from `on_sample`) the run stops; every sample
    /// already passed to `on_sample` is valid. Allocates nothing beyond what `on_sample` does.
    ///
    /// # Errors
    /// As [`Simulator::advance_to`], a negative or non-finite duration, a `dt` longer than a
    /// positive duration, or `on_sample`'s error.
    pub fn run<E: From<Error>>(
        &mut self,
        duration: f64,
        mut on_sample: impl FnMut(&Sample<'_>) -> std::result::Result<(), E>,
    ) -> std::result::Result<Stats, E> {
        if !(duration.is_finite() && duration >= 0.0) {
            let requirement = Requirement::NonNegative;
            return Err(Error::from(SimulationError::Setting {
                name: "duration",
                value: duration,
                requirement,
            })
            .into());
        }
        if duration > 0.0 && self.settings.dt > duration * (1.0 + 1e-9) {
            return Err(Error::from(SimulationError::DtLongerThanDuration {
                dt: self.settings.dt,
                duration,
            })
            .into());
        }
        let intervals = output_intervals(duration, self.settings.dt);
        let t0 = self.t;
        on_sample(&self.sample()?)?;
        for k in 1..=intervals {
            let t_end = if k == intervals { t0 + duration } else { t0 + k as f64 * self.settings.dt };
            self.advance_to(t_end)?;
            on_sample(&self.sample()?)?;
        }
        Ok(self.stats())
    }

    /// Runs like [`Simulator::run`] and collects every sample into a [`Trajectory`]
    /// (allocates). The trajectory is returned even when the run fails, holding the samples
    /// computed before the failure.
    pub fn run_collect(&mut self, duration: f64) -> (Trajectory, Result<Stats>) {
        let mut traj = Trajectory::new(self.nv());
        let r = self.run(duration, |s| -> Result<()> {
            traj.push(s);
            Ok(())
        });
        (traj, r)
    }
}

/// The number of output samples after t = 0 of a run of `duration` with interval `dt`:
/// `⌈duration / dt⌉`, ignoring a remainder below 1e-9 of an interval.
pub fn output_intervals(duration: f64, dt: f64) -> u64 {
    (duration / dt - 1e-9).ceil().max(0.0) as u64
}

/// Turns an error of a right-hand-side evaluation into a divergence error naming the step.
fn divergence_of_error(e: Error, step: u64, t: f64) -> Error {
    match e {
        Error::NonFinite { arg, joint, value, .. } => {
            let cause = Divergence::NotFiniteInStage;
            SimulationError::Diverged { step, t, joint, quantity: arg, value, cause }.into()
        }
        Error::SingularMassMatrix { .. } => SimulationError::Stopped { step, t, cause: Box::new(e) }.into(),
        e => e,
    }
}

/// Every sample of a run, collected by [`Simulator::run_collect`]. Vectors are row-major:
/// `q[r * nv + j]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Trajectory {
    /// Number of joints.
    pub nv: usize,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Joint positions, row-major.
    pub q: Vec<f64>,
    /// Joint velocities, row-major.
    pub qd: Vec<f64>,
    /// Applied torques, row-major.
    pub tau: Vec<f64>,
    /// Kinetic energies (J).
    pub kinetic_energy: Vec<f64>,
    /// Potential energies (J).
    pub potential_energy: Vec<f64>,
    /// Work of the applied torques (J).
    pub actuator_work: Vec<f64>,
    /// Energy dissipated by friction (J).
    pub friction_work: Vec<f64>,
    /// Energy removed by joint-limit stops (J).
    pub impact_work: Vec<f64>,
}

impl Trajectory {
    /// An empty trajectory for `nv` joints.
    pub fn new(nv: usize) -> Self {
        Self { nv, ..Default::default() }
    }
    /// Appends a sample (allocates).
    pub fn push(&mut self, s: &Sample<'_>) {
        self.t.push(s.t);
        self.q.extend_from_slice(s.q);
        self.qd.extend_from_slice(s.qd);
        self.tau.extend_from_slice(s.tau);
        self.kinetic_energy.push(s.kinetic_energy);
        self.potential_energy.push(s.potential_energy);
        self.actuator_work.push(s.actuator_work);
        self.friction_work.push(s.friction_work);
        self.impact_work.push(s.impact_work);
    }
    /// The number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Returns the positions of sample `r`.
    pub fn q_at(&self, r: usize) -> &[f64] {
        &self.q[r * self.nv..(r + 1) * self.nv]
    }
    /// Returns the velocities of sample `r`.
    pub fn qd_at(&self, r: usize) -> &[f64] {
        &self.qd[r * self.nv..(r + 1) * self.nv]
    }
    /// Returns the torques of sample `r`.
    pub fn tau_at(&self, r: usize) -> &[f64] {
        &self.tau[r * self.nv..(r + 1) * self.nv]
    }
    /// Returns the mechanical energy `T + P` of sample `r` (J).
    pub fn energy(&self, r: usize) -> f64 {
        self.kinetic_energy[r] + self.potential_energy[r]
    }
}
