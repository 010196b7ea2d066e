//! Many independent simulations stepped together, one per SIMD lane.
//!
//! [`BatchSimulator`] holds K simulations of one model (different initial states and constant
//! torques), cut into groups of [`LANES`]; each group is one state vector of [`F64x`] stepped by
//! the same fixed-step method as [`Simulator`](super::Simulator) — the Butcher-tableau stages
//! (`explicit::stage_argument`, `explicit::update`) and forward dynamics with friction, written
//! once over [`Real`] — so each simulation follows, bit for bit, the trajectory a `Simulator` with
//! the same settings, `JointLimits::Ignore` and `Input::Constant` gives (tested):
//!
//! ```text
//! y = (q, q̇, W_τ, W_f) per lane,   ẏ = (q̇, q̈, q̇ᵀ τ, q̇ᵀ τ_f),   q̈ = forward_dynamics(q, q̇, τ)
//! k_s = f(y + h Σ_{j<s} a_sj k_j),   y⁺ = y + (h/d) Σ_s b_s k_s        (Euler, RK4)
//! ```
//!
//! A last group with fewer than L simulations fills its spare lanes with copies of its last
//! simulation (their results are never read). The divergence guard is the simulator's: a state
//! that is not finite or exceeds `max_state`, or a stage whose forward dynamics fails, stops
//! that simulation with the error a `Simulator` would give (naming step, time and joint); the
//! others go on. A group with a stopped simulation is stepped lane by lane in f64 from then on,
//! which gives the same bits.
//!
//! Not offered here (use `Simulator`): joint-limit impacts, adaptive and implicit integrators,
//! time-varying torques and controllers.

use super::explicit::{stage_argument, update, ButcherTableau, EULER, RK4};
use super::guard::{check_state, divergence_of_error};
use super::rhs::power;
use super::settings::{Integrator, JointLimits, Settings};
use crate::algorithms::aba::aba;
use crate::data::Data;
use crate::error::{AlgorithmError, Error, Result, SimulationError};
use crate::model::Model;
use crate::scalar::{F64x, Lanes, Real, LANES};

/// One state vector of `S` (one simulation for f64, L for lanes) with its stage buffers.
struct Stepper<S: Real> {
    y: Vec<S>,
    /// y before the last step.
    y_prev: Vec<S>,
    tau: Vec<S>,
    k: [Vec<S>; 4],
    arg: Vec<S>,
    data: Data<S>,
}

impl<S: Real> Stepper<S> {
    fn new(model: &Model, y: Vec<S>, tau: Vec<S>) -> Self {
        let len = y.len();
        let z = || vec![S::zero(); len];
        Self { y_prev: y.clone(), y, tau, k: [z(), z(), z(), z()], arg: z(), data: Data::with_scalar(model) }
    }

    /// One step of `tableau` with step h (`step`, `t`: the step's number and start, for errors).
    fn step(
        &mut self,
        model: &Model,
        settings: &Settings,
        tableau: &ButcherTableau,
        h: f64,
        step: u64,
        t: f64,
    ) -> Result<()> {
        let n = model.nv();
        self.y_prev.copy_from_slice(&self.y);
        for s in 0..tableau.stages() {
            let (done, rest) = self.k.split_at_mut(s);
            let arg: &[S] = if s == 0 {
                &self.y
            } else {
                let k: [&[S]; 4] = std::array::from_fn(|j| done.get(j).map_or(&[][..], |v| &v[..]));
                stage_argument(tableau, s, &self.y, &k[..s], h, &mut self.arg);
                &self.arg
            };
            // k_s = (q̇, q̈, q̇ᵀ τ, q̇ᵀ τ_f) at the stage argument
            let (q, qd) = (&arg[..n], &arg[n..2 * n]);
            let qdd = aba(model, &mut self.data, q, qd, &self.tau, settings.friction)
                .map_err(|e| divergence_of_error(e, step, t))?;
            let ks = &mut rest[0];
            ks[..n].copy_from_slice(qd);
            ks[n..2 * n].copy_from_slice(qdd.as_slice());
            ks[2 * n] = power(qd, &self.tau);
            ks[2 * n + 1] = power(qd, self.data.friction_torque.as_slice());
        }
        let k: [&[S]; 4] = std::array::from_fn(|j| &self.k[j][..]);
        update(tableau, &mut self.y, &k[..tableau.stages()], h);
        Ok(())
    }
}

/// A group of L simulations: in lanes while all run, else one f64 stepper per simulation.
enum Group {
    Lanes(Box<Stepper<F64x>>),
    Single(Vec<Option<Stepper<f64>>>),
}

/// K simulations of one model stepped together in SIMD lanes, one per lane, each bit for bit the
/// trajectory of a [`Simulator`](super::Simulator) with the same settings, `JointLimits::Ignore`
/// and `Input::Constant`; Euler or RK4, constant torques, friction; a diverging simulation stops
/// with the simulator's error and the others go on.
pub struct BatchSimulator<'m> {
    model: &'m Model,
    settings: Settings,
    tableau: &'static ButcherTableau,
    sims: usize,
    groups: Vec<Group>,
    errors: Vec<Option<Error>>,
    steps: u64,
}

impl<'m> BatchSimulator<'m> {
    /// K simulations from `q0`, `qd0` (K × nv each, row-major) under constant torques `tau`
    /// (K × nv; `None`: zero, the passive arm), clamped to `settings.torque_limits`.
    ///
    /// # Errors
    /// Settings as [`Simulator::new`](super::Simulator::new) checks them; an integrator other
    /// than Euler or RK4 or `JointLimits::InelasticStop` ([`SimulationError::BatchUnsupported`]);
    /// arrays of different lengths or not a multiple of nv ([`AlgorithmError::Dimension`]); a non-finite
    /// entry ([`AlgorithmError::NonFinite`], the argument `q0`/`qd0`/`tau` of simulation 0 … K−1 found by
    /// its joint).
    pub fn new(
        model: &'m Model,
        settings: Settings,
        q0: &[f64],
        qd0: &[f64],
        tau: Option<&[f64]>,
    ) -> Result<Self> {
        model.require_one_axis("the batch simulator")?;
        settings.check(model)?;
        let tableau = match settings.integrator {
            Integrator::Euler => &EULER,
            Integrator::Rk4 => &RK4,
            _ => {
                return Err(SimulationError::BatchUnsupported {
                    what: "integrators other than euler and rk4",
                }
                .into())
            }
        };
        if settings.joint_limits != JointLimits::Ignore {
            return Err(SimulationError::BatchUnsupported { what: "joint_limits = InelasticStop" }.into());
        }
        if !model.springs().is_empty() || !model.gravity_compensation().is_empty() {
            let what = "joint springs and gravity compensation (an MJCF model's passive forces)";
            return Err(SimulationError::BatchUnsupported { what }.into());
        }
        let n = model.nv();
        let sims = q0.len().checked_div(n).unwrap_or(0);
        let zeros = vec![0.0; sims * n];
        let tau = tau.unwrap_or(&zeros);
        for (arg, x) in [("q0", q0), ("qd0", qd0), ("tau", tau)] {
            if x.len() != sims * n || (n == 0 && !x.is_empty()) {
                return Err(AlgorithmError::Dimension { arg, expected: sims * n, got: x.len() }.into());
            }
            for k in 0..sims {
                model.check_vectors(&[(arg, &x[k * n..(k + 1) * n])])?;
            }
        }
        let clamp = |j: usize, v: f64| settings.torque_limits.as_ref().map_or(v, |l| v.clamp(-l[j], l[j]));
        let groups = (0..sims.div_ceil(LANES))
            .map(|g| {
                // lane l holds simulation min(gL + l, K − 1)
                let sim = |l: usize| (g * LANES + l).min(sims - 1);
                let lanes = |x: &[f64], j: usize| Lanes::from_fn(|l| x[sim(l) * n + j]);
                let mut y: Vec<F64x> = (0..n).map(|j| lanes(q0, j)).collect();
                y.extend((0..n).map(|j| lanes(qd0, j)));
                y.extend([F64x::default(), F64x::default()]);
                let t = (0..n).map(|j| Lanes::from_fn(|l| clamp(j, tau[sim(l) * n + j]))).collect();
                Group::Lanes(Box::new(Stepper::new(model, y, t)))
            })
            .collect();
        Ok(Self {
            model,
            settings,
            tableau,
            sims,
            groups,
            errors: (0..sims).map(|_| None).collect(),
            steps: 0,
        })
    }

    /// The number of simulations K.
    pub fn len(&self) -> usize {
        self.sims
    }
    /// Whether there are no simulations.
    pub fn is_empty(&self) -> bool {
        self.sims == 0
    }
    /// The time of the running simulations, `steps · Δt` (s).
    pub fn t(&self) -> f64 {
        self.steps as f64 * self.settings.dt
    }
    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    /// The error that stopped simulation k, if it stopped.
    pub fn error(&self, k: usize) -> Option<&Error> {
        self.errors.get(k).and_then(Option::as_ref)
    }
    /// How many simulations are still running.
    pub fn running(&self) -> usize {
        self.errors.iter().filter(|e| e.is_none()).count()
    }

    /// Simulation k's state `(q, q̇, W_τ, W_f)` (its last good state if it stopped).
    pub fn state(&self, k: usize) -> Vec<f64> {
        let (g, l) = (k / LANES, k % LANES);
        match &self.groups[g] {
            Group::Lanes(s) => s.y.iter().map(|x| x.0[l]).collect(),
            Group::Single(v) => v[l].as_ref().map_or_else(Vec::new, |s| s.y.clone()),
        }
    }
    /// Simulation k's joint positions q.
    pub fn q(&self, k: usize) -> Vec<f64> {
        self.state(k)[..self.model.nv()].to_vec()
    }
    /// Simulation k's joint velocities q̇.
    pub fn qd(&self, k: usize) -> Vec<f64> {
        let n = self.model.nv();
        self.state(k)[n..2 * n].to_vec()
    }

    /// Advances every running simulation by `steps` steps of Δt. A simulation that diverges
    /// stops with its error ([`BatchSimulator::error`]); the others go on. Allocates nothing
    /// while no simulation stops (a group's first failure allocates its f64 steppers).
    pub fn advance(&mut self, steps: u64) {
        let (h, model) = (self.settings.dt, self.model);
        for _ in 0..steps {
            let (step, t) = (self.steps + 1, self.t());
            for g in 0..self.groups.len() {
                self.step_group(model, g, h, step, t);
            }
            self.steps += 1;
        }
    }

    fn step_group(&mut self, model: &Model, g: usize, h: f64, step: u64, t: f64) {
        let (settings, tableau) = (&self.settings, self.tableau);
        let bound = settings.max_state;
        let n = model.nv();
        if let Group::Lanes(s) = &mut self.groups[g] {
            let ok = s.step(model, settings, tableau, h, step, t).is_ok()
                && !s.y[..2 * n].iter().any(|x| x.any_lane(*x, |v, _| !v.is_finite() || v.abs() > bound));
            if ok {
                return;
            }
            // Some lane failed: from the state before this step, one f64 stepper per simulation.
            let singles = (0..LANES)
                .map(|l| {
                    let k = g * LANES + l;
                    (k < self.sims).then(|| {
                        let y = s.y_prev.iter().map(|x| x.0[l]).collect();
                        Stepper::new(model, y, s.tau.iter().map(|x| x.0[l]).collect())
                    })
                })
                .collect();
            self.groups[g] = Group::Single(singles);
        }
        let Group::Single(singles) = &mut self.groups[g] else { return };
        for (l, slot) in singles.iter_mut().enumerate() {
            let Some(s) = slot else { continue };
            let k = g * LANES + l;
            if self.errors[k].is_some() {
                continue;
            }
            let t_end = step as f64 * h;
            let r = s
                .step(model, settings, tableau, h, step, t)
                .and_then(|()| check_state(model, &s.y, bound, step, t_end));
            if let Err(e) = r {
                s.y.copy_from_slice(&s.y_prev);
                self.errors[k] = Some(e);
            }
        }
    }
}
