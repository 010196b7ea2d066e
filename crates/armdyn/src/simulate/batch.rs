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
//! On a model with multi-dof joints (a free-flyer base, spherical or planar joints; nq ≠ nv)
//! each lane steps on the configuration manifold as the simulator does (Runge–Kutta–Munthe-Kaas,
//! see `manifold`): y holds the tangent displacement δ from the step's starting configuration
//! q_n, every stage is evaluated at `q_s = q_n ⊕ δ_s` ([`Model::integrate`], lane by lane in f64),
//! the rate of δ is `dexp⁻¹_{−δ}(q̇)`, and the step ends with `q_{n+1} = q_n ⊕ δ_{n+1}`, `δ ← 0`;
//! q0 then has K × nq entries and [`BatchSimulator::q`] nq per simulation.
//!
//! Not offered here (use `Simulator`): joint-limit impacts, adaptive and implicit integrators,
//! time-varying torques and controllers.

use super::explicit::{stage_argument, update, ButcherTableau, EULER, RK4};
use super::guard::{check_configuration, check_state, divergence_of_error};
use super::manifold::tangent_rate;
use super::rhs::power;
use super::settings::{Integrator, JointLimits, Settings};
use crate::algorithms::aba::aba;
use crate::data::Data;
use crate::error::{AlgorithmError, Error, Result, SimulationError};
use crate::model::Model;
use crate::scalar::{F64x, Lanes, Real, LANES};

/// A number type whose lanes can be written one by one (f64: one lane).
trait LaneWise: Real {
    fn set_lane(&mut self, k: usize, v: f64);
}

impl LaneWise for f64 {
    #[inline]
    fn set_lane(&mut self, _k: usize, v: f64) {
        *self = v;
    }
}

impl LaneWise for F64x {
    #[inline]
    fn set_lane(&mut self, k: usize, v: f64) {
        self.0[k] = v;
    }
}

/// On a model with multi-dof joints: the step's starting configurations q_n (nq per lane), the
/// stage's `q_n ⊕ δ_s`, q_n before the last step, and one lane's f64 buffers.
struct ManifoldLanes<S: LaneWise> {
    q: Vec<S>,
    q_prev: Vec<S>,
    q_stage: Vec<S>,
    /// One lane's q_n (nq), δ (nv), `q_n ⊕ δ` (nq) and rate (nv).
    lane: [Vec<f64>; 4],
}

impl<S: LaneWise> ManifoldLanes<S> {
    fn new(model: &Model, q: Vec<S>) -> Self {
        let (nq, nv) = (model.nq(), model.nv());
        let lane = [vec![0.0; nq], vec![0.0; nv], vec![0.0; nq], vec![0.0; nv]];
        Self { q_prev: q.clone(), q_stage: q.clone(), q, lane }
    }

    /// `out = q_n ⊕ δ` lane by lane ([`Model::integrate`] in f64: the simulator's bits).
    fn integrate(model: &Model, q: &[S], delta: &[S], lane: &mut [Vec<f64>; 4], out: &mut [S]) {
        let [q_l, d_l, out_l, _] = lane;
        for l in 0..S::LANES {
            q_l.iter_mut().zip(q).for_each(|(a, b)| *a = b.lane(l));
            d_l.iter_mut().zip(delta).for_each(|(a, b)| *a = b.lane(l));
            model.integrate_unchecked(q_l, d_l, out_l);
            out.iter_mut().zip(out_l.iter()).for_each(|(a, b)| a.set_lane(l, *b));
        }
    }

    /// The stage configuration `q_s = q_n ⊕ δ_s` into `q_stage`.
    fn stage(&mut self, model: &Model, delta: &[S]) {
        Self::integrate(model, &self.q, delta, &mut self.lane, &mut self.q_stage);
    }

    /// `rate ← dexp⁻¹_{−δ}(rate)` lane by lane (`manifold::tangent_rate`).
    fn tangent_rate(&mut self, model: &Model, delta: &[S], rate: &mut [S]) {
        let [_, d_l, _, r_l] = &mut self.lane;
        for l in 0..S::LANES {
            d_l.iter_mut().zip(delta).for_each(|(a, b)| *a = b.lane(l));
            r_l.iter_mut().zip(rate.iter()).for_each(|(a, b)| *a = b.lane(l));
            tangent_rate(model, d_l, r_l);
            rate.iter_mut().zip(r_l.iter()).for_each(|(a, b)| a.set_lane(l, *b));
        }
    }

    /// Ends a step: `q_n ← q_n ⊕ δ`, `δ ← 0`.
    fn commit(&mut self, model: &Model, delta: &mut [S]) {
        Self::integrate(model, &self.q, delta, &mut self.lane, &mut self.q_stage);
        std::mem::swap(&mut self.q, &mut self.q_stage);
        delta.fill(S::zero());
    }
}

/// One state vector of `S` (one simulation for f64, L for lanes) with its stage buffers.
struct Stepper<S: LaneWise> {
    y: Vec<S>,
    /// y before the last step.
    y_prev: Vec<S>,
    tau: Vec<S>,
    k: [Vec<S>; 4],
    arg: Vec<S>,
    data: Data<S>,
    /// On a model with multi-dof joints (y's first nv entries are then δ).
    manifold: Option<ManifoldLanes<S>>,
}

impl<S: LaneWise> Stepper<S> {
    /// `q`: the configurations (nq per lane) of a model with multi-dof joints, whose `y` starts
    /// with δ = 0.
    fn new(model: &Model, y: Vec<S>, tau: Vec<S>, q: Option<Vec<S>>) -> Self {
        let len = y.len();
        let z = || vec![S::zero(); len];
        Self {
            y_prev: y.clone(),
            y,
            tau,
            k: [z(), z(), z(), z()],
            arg: z(),
            data: Data::with_scalar(model),
            manifold: q.map(|q| ManifoldLanes::new(model, q)),
        }
    }

    /// Puts back the state before the last step.
    fn undo(&mut self) {
        self.y.copy_from_slice(&self.y_prev);
        if let Some(m) = &mut self.manifold {
            m.q.copy_from_slice(&m.q_prev);
        }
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
        if let Some(m) = &mut self.manifold {
            m.q_prev.copy_from_slice(&m.q);
        }
        for s in 0..tableau.stages() {
            let (done, rest) = self.k.split_at_mut(s);
            let arg: &[S] = if s == 0 {
                &self.y
            } else {
                let k: [&[S]; 4] = std::array::from_fn(|j| done.get(j).map_or(&[][..], |v| &v[..]));
                stage_argument(tableau, s, &self.y, &k[..s], h, &mut self.arg);
                &self.arg
            };
            // k_s = (q̇, q̈, q̇ᵀ τ, q̇ᵀ τ_f) at the stage argument (q = q_n ⊕ δ on the manifold,
            // with δ̇ = dexp⁻¹_{−δ}(q̇))
            let qd = &arg[n..2 * n];
            let q: &[S] = match &mut self.manifold {
                Some(m) => {
                    m.stage(model, &arg[..n]);
                    &m.q_stage
                }
                None => &arg[..n],
            };
            let qdd = aba(model, &mut self.data, q, qd, &self.tau, settings.friction)
                .map_err(|e| divergence_of_error(e, step, t))?;
            let ks = &mut rest[0];
            ks[..n].copy_from_slice(qd);
            ks[n..2 * n].copy_from_slice(qdd.as_slice());
            ks[2 * n] = power(qd, &self.tau);
            ks[2 * n + 1] = power(qd, self.data.friction_torque.as_slice());
            if let Some(m) = &mut self.manifold {
                m.tangent_rate(model, &arg[..n], &mut ks[..n]);
            }
        }
        let k: [&[S]; 4] = std::array::from_fn(|j| &self.k[j][..]);
        update(tableau, &mut self.y, &k[..tableau.stages()], h);
        if let Some(m) = &mut self.manifold {
            m.commit(model, &mut self.y[..n]);
        }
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
    /// K simulations from `q0` (K × nq, row-major: K configurations), `qd0` (K × nv) under
    /// constant torques `tau` (K × nv; `None`: zero, the passive arm), clamped to
    /// `settings.torque_limits`.
    ///
    /// # Errors
    /// Settings as [`Simulator::new`](super::Simulator::new) checks them; an integrator other
    /// than Euler or RK4 or `JointLimits::InelasticStop` ([`SimulationError::BatchUnsupported`]);
    /// arrays of different lengths or not a multiple of nq and nv ([`AlgorithmError::Dimension`]); a non-finite
    /// entry ([`AlgorithmError::NonFinite`], the argument `q0`/`qd0`/`tau` of simulation 0 … K−1 found by
    /// its joint), a quaternion in `q0` that is not unit.
    pub fn new(
        model: &'m Model,
        settings: Settings,
        q0: &[f64],
        qd0: &[f64],
        tau: Option<&[f64]>,
    ) -> Result<Self> {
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
        let (n, nq) = (model.nv(), model.nq());
        let multi = !model.is_one_axis();
        let sims = q0.len().checked_div(nq).unwrap_or(0);
        let zeros = vec![0.0; sims * n];
        let tau = tau.unwrap_or(&zeros);
        for (arg, x, m) in [("q0", q0, nq), ("qd0", qd0, n), ("tau", tau, n)] {
            if x.len() != sims * m || (m == 0 && !x.is_empty()) {
                return Err(AlgorithmError::Dimension { arg, expected: sims * m, got: x.len() }.into());
            }
            for k in 0..sims {
                let x = &x[k * m..(k + 1) * m];
                if arg == "q0" {
                    model.check_configuration(arg, x)?;
                } else {
                    model.check_vectors(&[(arg, x)])?;
                }
            }
        }
        let clamp = |j: usize, v: f64| settings.torque_limits.as_ref().map_or(v, |l| v.clamp(-l[j], l[j]));
        let groups = (0..sims.div_ceil(LANES))
            .map(|g| {
                // lane l holds simulation min(gL + l, K − 1)
                let sim = |l: usize| (g * LANES + l).min(sims - 1);
                let lanes = |x: &[f64], m: usize, j: usize| Lanes::from_fn(|l| x[sim(l) * m + j]);
                // (on the manifold y starts with δ = 0 and the configurations are q_n)
                let q: Vec<F64x> = (0..nq).map(|j| lanes(q0, nq, j)).collect();
                let (mut y, q) = if multi { (vec![F64x::default(); n], Some(q)) } else { (q, None) };
                y.extend((0..n).map(|j| lanes(qd0, n, j)));
                y.extend([F64x::default(), F64x::default()]);
                let t = (0..n).map(|j| Lanes::from_fn(|l| clamp(j, tau[sim(l) * n + j]))).collect();
                Group::Lanes(Box::new(Stepper::new(model, y, t, q)))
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

    /// Simulation k's state `(q, q̇, W_τ, W_f)` (its last good state if it stopped; q has nq
    /// entries, the configuration on a model with multi-dof joints).
    pub fn state(&self, k: usize) -> Vec<f64> {
        let (g, l) = (k / LANES, k % LANES);
        let n = self.model.nv();
        let of = |y: &[f64], q: Option<Vec<f64>>| match q {
            Some(mut q) => {
                q.extend_from_slice(&y[n..]);
                q
            }
            None => y.to_vec(),
        };
        match &self.groups[g] {
            Group::Lanes(s) => {
                let y: Vec<f64> = s.y.iter().map(|x| x.0[l]).collect();
                of(&y, s.manifold.as_ref().map(|m| m.q.iter().map(|x| x.0[l]).collect()))
            }
            Group::Single(v) => {
                v[l].as_ref().map_or_else(Vec::new, |s| of(&s.y, s.manifold.as_ref().map(|m| m.q.clone())))
            }
        }
    }
    /// Simulation k's configuration q (nq entries).
    pub fn q(&self, k: usize) -> Vec<f64> {
        self.state(k)[..self.model.nq()].to_vec()
    }
    /// Simulation k's joint velocities q̇.
    pub fn qd(&self, k: usize) -> Vec<f64> {
        let (nq, n) = (self.model.nq(), self.model.nv());
        self.state(k)[nq..nq + n].to_vec()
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
            let bad = |x: &F64x| x.any_lane(*x, |v, _| !v.is_finite() || v.abs() > bound);
            let ok = s.step(model, settings, tableau, h, step, t).is_ok()
                && !s.y[..2 * n].iter().any(bad)
                && !s.manifold.as_ref().is_some_and(|m| m.q.iter().any(bad));
            if ok {
                return;
            }
            // Some lane failed: from the state before this step, one f64 stepper per simulation.
            let singles = (0..LANES)
                .map(|l| {
                    let k = g * LANES + l;
                    (k < self.sims).then(|| {
                        let y = s.y_prev.iter().map(|x| x.0[l]).collect();
                        let q = s.manifold.as_ref().map(|m| m.q_prev.iter().map(|x| x.0[l]).collect());
                        Stepper::new(model, y, s.tau.iter().map(|x| x.0[l]).collect(), q)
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
            let r = s.step(model, settings, tableau, h, step, t).and_then(|()| {
                if let Some(m) = &s.manifold {
                    check_configuration(model, &m.q, bound, step, t_end)?;
                }
                check_state(model, &s.y, bound, step, t_end)
            });
            if let Err(e) = r {
                s.undo();
                self.errors[k] = Some(e);
            }
        }
    }
}
