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
//! | `implicit-euler` | 1 | backward Euler `q̇ ← q̇ + Δt f(q_new, q̇_new)`, `q ← q + Δt q̇_new` (`q ⊕ Δt q̇_new` on the manifold), Newton on the analytical Jacobian (stiff systems) |
//! | `dopri5` | 5(4) | Dormand–Prince with error control on q and q̇ (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.4–5) |
//!
//! For the fixed-step methods `dt` is the step. For `dopri5` `dt` is the output interval: steps
//! are chosen by the error estimate `‖e‖ = √(mean (e_i / (atol + rtol max(|y_i|, |y_new_i|)))²) ≤ 1`
//! and shortened to land exactly on each output time ("step to sample", no interpolation), so
//! no step is longer than `dt`.
//!
//! ## On the configuration manifold (nq ≠ nv)
//!
//! On a model with free-flyer, spherical or planar joints the explicit methods step in the
//! tangent space at the step's start q_n (Runge–Kutta–Munthe-Kaas, module `manifold`): y holds
//! the displacement δ ∈ ℝ^nv instead of q, every stage is evaluated at `q_s = q_n ⊕ δ_s`
//! ([`Model::integrate`], the exponential map), the rate of δ is `dexp⁻¹_{−δ}(q̇)` (the series
//! to ad⁴, exact for one-axis joints), and the step ends with `q_{n+1} = q_n ⊕ δ_{n+1}`. Each
//! method keeps its order (Euler and semi-implicit Euler 1, RK4 4, Dormand–Prince 5, whose
//! error estimate measures δ); without the `dexp⁻¹` correction the plain
//! `q_s = q_n ⊕ h Σ a_sj q̇_j` would be order 2 on a rotating body. Quaternions stay unit.
//! `q`, `Sample::q` have nq entries, q̇ nv. The joint-limit stops act on the one-axis joints
//! (a multi-dof joint's limits bound [`crate::random_configuration`] only, as Pinocchio's).
//! Implicit Euler steps `q_{n+1} = q_n ⊕ Δt q̇_{n+1}`, its Newton matrix in the tangent space
//! (module `implicit`). The controllers take the position error on the manifold, `q* ⊖ q`
//! ([`Model::difference`], nv entries) to a setpoint configuration, and the model's actuators
//! drive its one-axis joints (see [`Controller`]); computed torque with a time-varying reference
//! and the task-space controller refuse such a model with
//! [`AlgorithmError::Unsupported`](crate::AlgorithmError::Unsupported). [`BatchSimulator`] steps
//! it on the manifold too.
//!
//! ## External wrench ([`Settings::wrench`])
//!
//! A wrench on a named frame, constant or a CSV time series ([`WrenchSeries`]), in world-aligned
//! axes at the frame's origin, enters as the joint torques `τ_ext = Jᵀ (n + p × f, f)` (the same
//! as [`crate::aba_with_forces`] with the wrench in the joint's frame; tested); its power
//! `q̇ᵀ τ_ext` is counted in `W_τ`, so the energy balance closes.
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
//! A joint the impact leaves on its limit and still (`q_k` on the limit, `q̇_k = 0`) rests
//! there: the right-hand side holds it (`q̈_k = 0`) by hybrid dynamics
//! ([`crate::hybrid_dynamics`], ABA with that joint's acceleration given) while the torque that
//! holds it, `λ_k`, pushes into the range (`λ_k ≥ 0` at a lower limit, `≤ 0` at an upper one),
//! and releases it, the worst first, where it would pull: the acceleration-level
//! complementarity of the impact's. A held joint's velocity stays exactly zero through the
//! stages, so the step leaves it exactly on its limit, the limit does no work (`λ_k q̇_k = 0`),
//! and no impact is needed; one evaluation costs one hybrid pass, as dear as ABA, and one more
//! per joint released. (Without holding, a joint resting under gravity was pushed past its
//! limit by every step and stopped again: an ABA factorisation and two energy passes per
//! step.) [`Stats::held_evaluations`] counts the evaluations with a joint held. Every
//! integrator holds: `implicit-euler` keeps the joints that the right-hand side at the step's
//! start holds at `q̇_k = 0` through its Newton iterations.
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

mod actuation;
mod batch;
pub mod excitation;
mod explicit;
mod guard;
mod impacts;
mod implicit;
mod input;
pub(crate) mod manifold;
mod rhs;
mod series;
mod settings;
mod sink;
pub mod task_space;
mod wrench;

pub use actuation::Controls;
pub(crate) use actuation::PassiveWork;
pub use batch::BatchSimulator;
pub use input::{Controller, Gains, Input, Reference};
pub use series::{SplineReference, TorqueSeries};
pub use settings::{default_start, effort_limits, Integrator, JointLimits, Settings};
pub use sink::{coordinate_names, Decimate, Sample, Sink, Trajectory};
pub use wrench::{Wrench, WrenchSeries, WrenchSource, WRENCH_COLUMNS};

use crate::algorithms::energy::kinetic_energy;
use crate::algorithms::gravity::potential_energy;
use crate::data::Data;
use crate::error::{Error, Requirement, Result, SimulationError};
use crate::model::Model;
use explicit::Stages;
use impacts::{ImpactWork, RestingWork};
use nalgebra::DVector;
use rhs::Rhs;

/// Counters of a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps (dopri5 only).
    pub rejected: u64,
    /// Evaluations of q̈ (forward dynamics calls).
    pub evaluations: u64,
    /// Evaluations of q̈ with a joint held resting on its limit (hybrid dynamics, see the
    /// joint limits section of [`crate::simulate`]).
    pub held_evaluations: u64,
    /// Inelastic joint-limit stops.
    pub limit_stops: u64,
}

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
    /// Stage buffers of the explicit methods.
    stages: Stages,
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

impl<'m> Simulator<'m> {
    /// Sets up a simulation of `model` from `(q0, q̇0)` at t = 0. Allocates all buffers.
    ///
    /// # Errors
    /// [`AlgorithmError::Dimension`](crate::AlgorithmError::Dimension) /
    /// [`AlgorithmError::NonFinite`](crate::AlgorithmError::NonFinite) for `q0`, `qd0`;
    /// [`Error::Simulation`] for a non-positive or non-finite `dt`, tolerance or bound, torque limits of the wrong length or
    /// negative, input vectors of the wrong length, or (with inelastic stops) a `q0` outside a
    /// joint's limits.
    pub fn new(model: &'m Model, settings: Settings, input: Input, q0: &[f64], qd0: &[f64]) -> Result<Self> {
        let n = model.nv();
        model.check_configuration("q0", q0)?;
        model.check_vectors(&[("qd0", qd0)])?;
        settings.check(model)?;
        let multi = !model.is_one_axis();
        let wrench = settings.wrench.as_ref().map(|w| wrench::WrenchWork::new(model, w)).transpose()?;
        if settings.joint_limits == JointLimits::InelasticStop {
            // (the stops act on the one-axis joints, see `impacts`)
            for j in model.joints().iter().filter(|j| j.kind.nq() == 1) {
                let (lo, hi) = model.limits_in_q(j);
                if q0[j.idx_q] < lo || q0[j.idx_q] > hi {
                    // (a coupled joint: reported with its own position and limits)
                    let (k, c) = model.coupling_of(&j.name).map_or((1.0, 0.0), |c| (c.multiplier, c.offset));
                    let joint = j.name.clone();
                    let (q0, lower, upper) = (k * q0[j.idx_q] + c, j.limits.lower, j.limits.upper);
                    let (lower, upper) = (lower.unwrap_or(f64::NEG_INFINITY), upper.unwrap_or(f64::INFINITY));
                    return Err(SimulationError::OutsideLimits { joint, q0, lower, upper }.into());
                }
            }
        }
        input.check(model)?;
        let mut y = DVector::zeros(2 * n + 2);
        if !multi {
            // (on the manifold y starts with δ = 0 and q0 lives in the right-hand side)
            y.as_mut_slice()[..n].copy_from_slice(q0);
        }
        y.as_mut_slice()[n..2 * n].copy_from_slice(qd0);
        let settings_integrator = settings.integrator;
        let implicit = (settings_integrator == Integrator::ImplicitEuler)
            .then(|| implicit::ImplicitWork::new(model))
            .transpose()?;
        let mut rhs = Rhs::new(
            model,
            input,
            settings.friction,
            settings.torque_limits.clone(),
            (settings.joint_limits == JointLimits::InelasticStop).then(|| RestingWork::new(model)),
        );
        rhs.manifold = multi.then(|| manifold::ManifoldWork::new(q0));
        rhs.wrench = wrench;
        if implicit.is_some() {
            // implicit Euler's Newton matrix needs M
            rhs.data.reserve_mass_matrix()?;
        }
        if model.is_coupled() && settings.joint_limits == JointLimits::InelasticStop {
            // the reduced M's factors of the held joints' hybrid dynamics (first needed at a stop)
            rhs.data.reserve_all()?;
        }
        Ok(Self {
            rhs,
            h: settings.dt,
            settings,
            t: 0.0,
            grid_t0: 0.0,
            grid_k: 0,
            y,
            stages: Stages::new(2 * n + 2),
            fsal: false,
            stats: Stats::default(),
            sample_tau: DVector::zeros(n),
            impact: ImpactWork::new(model),
            impact_work: 0.0,
            implicit,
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
    /// The current configuration (nq entries: joint positions, and the multi-dof joints'
    /// coordinates with their unit quaternions).
    pub fn q(&self) -> &[f64] {
        match &self.rhs.manifold {
            Some(m) => &m.q,
            None => &self.y.as_slice()[..self.nv()],
        }
    }
    /// The current joint velocities.
    pub fn qd(&self) -> &[f64] {
        let n = self.nv();
        &self.y.as_slice()[n..2 * n]
    }
    /// The counters so far.
    pub fn stats(&self) -> Stats {
        Stats { evaluations: self.rhs.evaluations, held_evaluations: self.rhs.held_evaluations, ..self.stats }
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
    /// If the state is not finite (prevented by the divergence guard), or the input's torque
    /// fails (the task-space controller's, on a singular mass matrix).
    pub fn sample(&mut self) -> Result<Sample<'_>> {
        let n = self.nv();
        // (on the manifold q_n is taken out of the right-hand side while it computes)
        let taken = self.rhs.manifold.as_mut().map(|m| std::mem::take(&mut m.q));
        let r = self.sample_values(taken.as_deref());
        if let (Some(m), Some(q)) = (&mut self.rhs.manifold, taken) {
            m.q = q;
        }
        let [kinetic, potential] = r?;
        let q = match &self.rhs.manifold {
            Some(m) => m.q.as_slice(),
            None => &self.y.as_slice()[..n],
        };
        Ok(Sample {
            t: self.t,
            step: self.stats.steps,
            q,
            qd: &self.y.as_slice()[n..2 * n],
            tau: self.sample_tau.as_slice(),
            kinetic_energy: kinetic,
            potential_energy: potential,
            actuator_work: self.y[2 * n],
            friction_work: self.y[2 * n + 1],
            impact_work: self.impact_work,
        })
    }

    /// The torque (into `sample_tau`) and the energies `[T, V]` of the current state, `q` the
    /// manifold's q_n (else y's).
    fn sample_values(&mut self, q: Option<&[f64]>) -> Result<[f64; 2]> {
        let n = self.nv();
        let (q, qd) = (q.unwrap_or(&self.y.as_slice()[..n]), &self.y.as_slice()[n..2 * n]);
        self.rhs.torque(self.t, q, qd)?;
        self.sample_tau.copy_from(&self.rhs.tau);
        let model = self.rhs.model;
        let kinetic = kinetic_energy(model, &mut self.rhs.data, q, qd)?;
        // gravity, and the springs' and gravity compensation's potentials (the simulator applies them)
        let potential = potential_energy(model, &mut self.rhs.data, q)?
            + actuation::passive_energy(model, &mut self.rhs.data, q)?;
        // The divergence guard on every output column: no sample with a non-finite value.
        let work = [self.y[2 * n], self.y[2 * n + 1]];
        let tau = self.sample_tau.as_slice();
        guard::check_outputs(model, tau, [kinetic, potential], work, self.stats.steps, self.t)?;
        Ok([kinetic, potential])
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
    /// step size underflows;
    /// [`AlgorithmError::SingularMassMatrix`](crate::AlgorithmError::SingularMassMatrix) from forward dynamics.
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
        use explicit::{explicit_step, EULER};
        let at = (self.t, h, self.stats.steps + 1);
        match method {
            // q̈ᵗ = f(qᵗ, q̇ᵗ);  yᵗ⁺¹ = yᵗ + Δt ẏᵗ  (q advances with the old q̇)
            Integrator::Euler => explicit_step(&mut self.rhs, &mut self.stages, &EULER, &mut self.y, at),
            Integrator::SemiImplicitEuler => {
                explicit::semi_implicit_euler_step(&mut self.rhs, &mut self.stages, &mut self.y, at)
            }
            Integrator::Rk4 => explicit::rk4_step(&mut self.rhs, &mut self.stages, &mut self.y, at),
            Integrator::ImplicitEuler => {
                let w = self.implicit.as_mut().expect("implicit work allocated for implicit-euler");
                implicit::implicit_euler_step(&mut self.rhs, w, &mut self.y, at.0, h, at.2)
            }
            Integrator::Dopri5 => unreachable!("dopri5 is not a fixed-step method"),
        }?;
        self.commit();
        Ok(())
    }

    /// On the manifold, ends a step: `q_n ← q_n ⊕ δ`, `δ ← 0` (nothing on one-axis models).
    fn commit(&mut self) {
        if let Some(m) = &mut self.rhs.manifold {
            m.commit(self.rhs.model, &mut self.y.as_mut_slice()[..self.rhs.model.nv()]);
        }
    }

    /// Applies the joint limits and the divergence guard to the new state. Returns whether the
    /// state was changed by a stop.
    fn after_step(&mut self) -> Result<bool> {
        let mut changed = false;
        if self.settings.joint_limits == JointLimits::InelasticStop {
            let model = self.rhs.model;
            let n = model.nv();
            // q is y's first nv entries, or on the manifold the step's committed q_n (y holds δ = 0)
            let (head, tail) = self.y.as_mut_slice().split_at_mut(n);
            let q = match &mut self.rhs.manifold {
                Some(m) => m.q.as_mut_slice(),
                None => head,
            };
            let stops =
                impacts::apply_joint_limits(model, &mut self.rhs.data, q, &mut tail[..n], &mut self.impact)?;
            self.stats.limit_stops += stops.stops;
            self.impact_work += stops.energy_removed;
            changed = stops.changed;
        }
        if let Some(m) = &self.rhs.manifold {
            guard::check_configuration(
                self.rhs.model,
                &m.q,
                self.settings.max_state,
                self.stats.steps,
                self.t,
            )?;
        }
        guard::check_state(
            self.rhs.model,
            self.y.as_slice(),
            self.settings.max_state,
            self.stats.steps,
            self.t,
        )?;
        Ok(changed)
    }

    /// Adaptive Dormand–Prince steps until `t_end` (see [`explicit::dopri5`]).
    fn advance_dopri5(&mut self, t_end: f64) -> Result<()> {
        use explicit::dopri5;
        let tol = (self.settings.atol, self.settings.rtol);
        while self.t < t_end {
            let t = self.t;
            let step = self.stats.steps + 1;
            if !self.fsal {
                dopri5::first_stage(&mut self.rhs, &mut self.stages, &self.y, (t, step))?;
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
                let (atol, rtol) = tol;
                return Err(SimulationError::StepUnderflow { h, t, step, atol, rtol }.into());
            }
            let err = dopri5::attempt(&mut self.rhs, &mut self.stages, &self.y, (t, h, step), tol)?;
            // h_new = h · clamp(0.9 err^(−1/5), 0.2, 5)
            let factor = if err == 0.0 { 5.0 } else { (0.9 * err.powf(-0.2)).clamp(0.2, 5.0) };
            if err <= 1.0 {
                dopri5::accept(&mut self.stages, &mut self.y);
                if self.rhs.manifold.is_some() {
                    self.commit();
                    // k_7 was the rate at δ⁺ from the old q_n; from the new one δ = 0 and δ̇ = q̇
                    self.stages.rebase_first_stage(self.rhs.model.nv(), &self.y);
                }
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

    /// Runs like [`Simulator::run`], passing every sample to `sink` (see [`Sink`]).
    ///
    /// # Errors
    /// As [`Simulator::run`], or the sink's error.
    pub fn run_into<E: From<Error>>(
        &mut self,
        duration: f64,
        sink: &mut impl Sink<E>,
    ) -> std::result::Result<Stats, E> {
        self.run(duration, |s| sink.record(s))
    }

    /// Runs like [`Simulator::run`] and collects every sample into a [`Trajectory`]
    /// (allocates). The trajectory is returned even when the run fails, holding the samples
    /// computed before the failure.
    pub fn run_collect(&mut self, duration: f64) -> (Trajectory, Result<Stats>) {
        let mut traj = Trajectory::with_sizes(self.rhs.model.nq(), self.nv());
        let r = self.run_into(duration, &mut traj);
        (traj, r)
    }
}

/// The number of output samples after t = 0 of a run of `duration` with interval `dt`:
/// `⌈duration / dt⌉`, ignoring a remainder below 1e-9 of an interval.
pub fn output_intervals(duration: f64, dt: f64) -> u64 {
    (duration / dt - 1e-9).ceil().max(0.0) as u64
}
