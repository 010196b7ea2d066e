//! `armdyn bench`: ns per call of the core algorithms on pre-generated random states, measured
//! like Pinocchio's `bench_pin.cpp` (`../shared/peer/`), and batch throughput with rayon.
//!
//! Method: N random states (`armdyn::random::random_state`: q uniform within the limits or
//! [−π, π], q̇, q̈ ~ N(0, 1), τ ~ N(0, 10²)) are generated first. After a warm-up pass of every
//! algorithm over min(N, 2000) states, each of R repetitions runs every algorithm once over all
//! N states, interleaving the algorithms so that a slow phase of a shared machine hits all of
//! them. One repetition gives the mean ns per call; the report gives the median, min and max
//! over the repetitions. Inputs and results pass through `std::hint::black_box`.
//!
//! `rk4_step` is one step of the simulator (`armdyn::simulate`, classic RK4, Δt = 1 ms, zero
//! torque, full friction, joint limits and divergence guard on): four forward-dynamics
//! evaluations plus the state update. It runs a passive simulation for N steps from the first
//! random state, so it is timed per step and left out of the batch throughput.
//!
//! `batch` (`bench_batch`): the algorithms with a batch kernel (rnea, crba, aba, gravity, bias,
//! inverse_dynamics, forward_dynamics, kinetic_energy) timed per state over all N states on the
//! f64 path and on the SIMD lane path, one thread (and K threads with `--threads K`).
//!
//! Large models: one timing of an algorithm covers at most [`WORK_PER_TIMING`] units of work
//! (≈ flops: n per call for the O(n) algorithms, n² for CRBA, the Coriolis matrix and the
//! Jacobian, n³ for the dense Cholesky route), so a 10,000-joint chain times each algorithm
//! over a few states instead of running for hours; an algorithm of more than
//! [`MAX_WORK_PER_CALL`] per call is refused with the estimate.

use crate::bench_task::Tip;
use anyhow::{bail, Context};
use armdyn::error::ModelSpecError;
use armdyn::loaders::ModelSpec;
use armdyn::random::{random_sample, Sample, SplitMix64};
use armdyn::{Data, Friction, Model, ReferenceFrame};
use rayon::prelude::*;
use serde_json::{json, Map, Value};
use std::hint::black_box;
use std::time::Instant;

/// The algorithms `armdyn bench` can time.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Alg {
    Rnea,
    Crba,
    Coriolis,
    Gravity,
    Bias,
    Aba,
    ForwardKinematics,
    InverseDynamics,
    ForwardDynamics,
    ForwardDynamicsCholesky,
    FrameJacobian,
    KineticEnergy,
    Rk4Step,
    Rk4StepFree,
    Rk4StepBatch,
    RneaDerivatives,
    AbaDerivatives,
    GravityDerivatives,
    OsimInverse,
    ClassicalAcceleration,
    JacobianTimeVariation,
}

/// Every algorithm with its name, in report order. The first eleven are the default.
const KNOWN: [(Alg, &str); 21] = [
    (Alg::Rnea, "rnea"),
    (Alg::Crba, "crba"),
    (Alg::Coriolis, "coriolis"),
    (Alg::Gravity, "gravity"),
    (Alg::Bias, "bias"),
    (Alg::Aba, "aba"),
    (Alg::ForwardKinematics, "forward_kinematics"),
    (Alg::Rk4Step, "rk4_step"),
    (Alg::RneaDerivatives, "rnea_derivatives"),
    (Alg::AbaDerivatives, "aba_derivatives"),
    (Alg::GravityDerivatives, "gravity_derivatives"),
    (Alg::InverseDynamics, "inverse_dynamics"),
    (Alg::ForwardDynamics, "forward_dynamics"),
    (Alg::ForwardDynamicsCholesky, "forward_dynamics_cholesky"),
    (Alg::FrameJacobian, "frame_jacobian"),
    (Alg::KineticEnergy, "kinetic_energy"),
    (Alg::Rk4StepFree, "rk4_step_free"),
    (Alg::Rk4StepBatch, "rk4_step_batch"),
    (Alg::OsimInverse, "osim_inverse"),
    (Alg::ClassicalAcceleration, "classical_acceleration"),
    (Alg::JacobianTimeVariation, "jacobian_time_variation"),
];
const DEFAULT_ALGS: usize = 11;

impl Alg {
    /// A simulator step (timed per step, not per state, and left out of the throughput).
    fn is_simulation(self) -> bool {
        matches!(self, Alg::Rk4Step | Alg::Rk4StepFree | Alg::Rk4StepBatch)
    }
    pub fn name(self) -> &'static str {
        KNOWN.iter().find(|(a, _)| *a == self).map_or("?", |(_, n)| n)
    }
}

/// Arguments of `armdyn bench`.
#[derive(clap::Args)]
pub struct Args {
    /// The model: a .urdf or .toml path, a built-in name, or a random model `random:N[:SEED]`
    /// (serial chain of N revolute joints with random axes) or `random-tree:N[:SEED]` (tree with
    /// every joint kind).
    #[arg(long, default_value = "planar2")]
    pub model: String,
    /// Number of pre-generated random states N.
    #[arg(long, default_value_t = 100_000)]
    pub states: usize,
    /// Repetitions R (each runs every algorithm over all N states).
    #[arg(long, default_value_t = 5)]
    pub reps: usize,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also measure batch throughput (evaluations per second) with 1 and K threads.
    #[arg(long, value_name = "K")]
    pub threads: Option<usize>,
    /// Comma-separated algorithms (default: rnea,crba,coriolis,gravity,bias,aba,forward_kinematics,rk4_step,
    /// rnea_derivatives,aba_derivatives,gravity_derivatives;
    /// also inverse_dynamics, forward_dynamics, forward_dynamics_cholesky (these three with
    /// friction), frame_jacobian (forward kinematics + Jacobian of the last frame),
    /// kinetic_energy, rk4_step_free (rk4_step without joint limits), rk4_step_batch (64
    /// passive simulations without joint limits stepped together in SIMD lanes, ns per
    /// simulation step), and the task-space algorithms on the last joint's frame in
    /// LOCAL_WORLD_ALIGNED as the Pinocchio harness's opt-ins: osim_inverse (Λ⁻¹ = J M⁻¹ Jᵀ,
    /// 6 × 6), classical_acceleration (J q̈ + J̇ q̇), jacobian_time_variation (J̇); `nle` means
    /// bias). crba fills the full symmetric M; bias = C q̇ + g.
    #[arg(long, value_delimiter = ',')]
    pub algs: Option<Vec<String>>,
    /// Seed of the random states (and of a random model without its own seed).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Leave out the batch section (ns per state of the batch functions, f64 and SIMD lanes).
    #[arg(long)]
    pub no_batch: bool,
    /// States of the batch section (at most N). The default keeps a batch's inputs and results in
    /// the core's L2 cache, so the section times the arithmetic (as the criterion benches' 256-state
    /// groups do); far larger batches of M are bound by writing nv² results per state to memory.
    #[arg(long, value_name = "B", default_value_t = 4096)]
    pub batch_states: usize,
}

/// One state (q, q̇, q̈, τ).
/// ns per call over the repetitions of one algorithm.
struct Timing {
    alg: Alg,
    reps_ns: Vec<f64>,
}

impl Timing {
    fn sorted(&self) -> Vec<f64> {
        let mut x = self.reps_ns.clone();
        x.sort_by(f64::total_cmp);
        x
    }
    fn median(&self) -> f64 {
        median(&self.sorted())
    }
    fn min(&self) -> f64 {
        self.sorted()[0]
    }
    fn max(&self) -> f64 {
        *self.sorted().last().expect("at least one repetition")
    }
}

fn median(sorted: &[f64]) -> f64 {
    let m = sorted.len();
    if m % 2 == 1 {
        sorted[m / 2]
    } else {
        0.5 * (sorted[m / 2 - 1] + sorted[m / 2])
    }
}

/// Resolves `random:N[:SEED]` and `random-tree:N[:SEED]`, then everything `load_model` knows.
fn load(spec: &str, seed: u64) -> anyhow::Result<Model> {
    let model_spec = ModelSpec::parse(spec).map_err(|e| match &e {
        // a malformed random spec is a usage error of the bench's own option
        armdyn::Error::UnknownModel(why) if is_random_spec_error(why) => {
            crate::Usage(format!("--model {e}")).into()
        }
        _ => anyhow::Error::from(e),
    })?;
    if let ModelSpec::Random { joints: n, .. } = model_spec {
        crate::memory::ensure_fits(
            &format!("--model {spec} (a model and its workspace of {n} joints)"),
            crate::memory::data_bytes(n) + 4096.0 * n as f64,
        )?;
    }
    Ok(model_spec.load_with_seed(seed)?)
}

fn is_random_spec_error(e: &ModelSpecError) -> bool {
    matches!(
        e,
        ModelSpecError::RandomCount { .. }
            | ModelSpecError::RandomCountTooLarge { .. }
            | ModelSpecError::RandomSeed { .. }
            | ModelSpecError::RandomExtra { .. }
    )
}

/// Parses `--algs` (in the order given, without repeats), mapping `nle` to `bias`.
fn algorithms(algs: &Option<Vec<String>>) -> anyhow::Result<Vec<Alg>> {
    let Some(list) = algs else {
        return Ok(KNOWN[..DEFAULT_ALGS].iter().map(|(a, _)| *a).collect());
    };
    let mut out = Vec::new();
    for a in list {
        let a = a.trim();
        let a = if a == "nle" { "bias" } else { a };
        let Some((alg, _)) = KNOWN.iter().find(|(_, n)| *n == a) else {
            let names: Vec<_> = KNOWN.iter().map(|(_, n)| *n).collect();
            crate::usage!("--algs: unknown algorithm '{a}'; known: {} (and nle = bias)", names.join(", "));
        };
        if !out.contains(alg) {
            out.push(*alg);
        }
    }
    if out.is_empty() {
        crate::usage!("--algs: no algorithm given");
    }
    Ok(out)
}

/// Runs `alg` once on state `s` and returns one entry of its result (for the sink). Inlined with
/// a constant `alg` into each timed loop, so the dispatch costs nothing there.
#[inline(always)]
fn call(alg: Alg, model: &Model, data: &mut Data, s: &Sample, tip: &mut Tip) -> armdyn::Result<f64> {
    let (q, qd) = (black_box(s.q.as_slice()), black_box(s.qd.as_slice()));
    Ok(match alg {
        Alg::Rnea => black_box(armdyn::rnea(model, data, q, qd, black_box(&s.qdd))?)[0],
        Alg::Crba => black_box(armdyn::crba(model, data, q)?)[(0, 0)],
        Alg::Coriolis => black_box(armdyn::coriolis(model, data, q, qd)?)[(0, 0)],
        Alg::Gravity => black_box(armdyn::gravity(model, data, q)?)[0],
        Alg::Bias => black_box(armdyn::bias(model, data, q, qd)?)[0],
        Alg::Aba => black_box(armdyn::aba(model, data, q, qd, black_box(&s.tau))?)[0],
        Alg::ForwardKinematics => {
            armdyn::forward_kinematics(model, data, q)?;
            black_box(&data.o_m_i).last().map_or(0.0, |x| x.trans[0])
        }
        Alg::InverseDynamics => {
            black_box(armdyn::inverse_dynamics(model, data, q, qd, black_box(&s.qdd), Friction::Full)?)[0]
        }
        Alg::ForwardDynamics => {
            black_box(armdyn::forward_dynamics(model, data, q, qd, black_box(&s.tau), Friction::Full)?)[0]
        }
        Alg::ForwardDynamicsCholesky => black_box(armdyn::forward_dynamics_cholesky(
            model,
            data,
            q,
            qd,
            black_box(&s.tau),
            Friction::Full,
        )?)[0],
        Alg::FrameJacobian => {
            black_box(armdyn::frame_jacobian(model, data, q, tip.frame, ReferenceFrame::LocalWorldAligned)?)
                [(0, 0)]
        }
        Alg::KineticEnergy => black_box(armdyn::kinetic_energy(model, data, q, qd)?),
        Alg::RneaDerivatives => {
            black_box(armdyn::rnea_derivatives(model, data, q, qd, black_box(&s.qdd))?).0[(0, 0)]
        }
        Alg::AbaDerivatives => {
            black_box(armdyn::aba_derivatives(model, data, q, qd, black_box(&s.tau))?).0[(0, 0)]
        }
        Alg::GravityDerivatives => black_box(armdyn::gravity_derivatives(model, data, q)?)[(0, 0)],
        Alg::OsimInverse => crate::bench_task::osim_inverse(model, data, s, tip)?,
        Alg::ClassicalAcceleration => crate::bench_task::classical_acceleration(model, data, s, tip)?,
        Alg::JacobianTimeVariation => crate::bench_task::jacobian_time_variation(model, data, s, tip)?,
        Alg::Rk4Step | Alg::Rk4StepFree | Alg::Rk4StepBatch => {
            unreachable!("rk4 steps are timed by time_rk4_steps")
        }
    })
}

/// Mean ns per step of a passive RK4 simulation (Δt = 1 ms) run for `steps` steps from `start`,
/// with the joint limits as inelastic stops (`rk4_step`) or ignored (`rk4_step_free`).
fn time_rk4_steps(model: &Model, start: &Sample, steps: usize, limits: bool) -> anyhow::Result<f64> {
    use armdyn::simulate::{Input, Integrator, JointLimits, Settings, Simulator};
    let joint_limits = if limits { JointLimits::InelasticStop } else { JointLimits::Ignore };
    let settings = Settings { integrator: Integrator::Rk4, dt: 1e-3, joint_limits, ..Settings::default() };
    let dt = settings.dt;
    let mut sim = Simulator::new(model, settings, Input::Zero, &start.q, &start.qd)?;
    let t0 = Instant::now();
    for k in 1..=steps {
        sim.advance_to(black_box(k as f64 * dt)).context("rk4_step: the passive simulation failed")?;
    }
    let ns = t0.elapsed().as_nanos() as f64 / steps as f64;
    black_box(sim.q());
    Ok(ns)
}

/// What one step of `rk4_step` (`limits`) or `rk4_step_free` does, from the simulator's counters
/// over the same passive run as the timing, per step: forward dynamics calls, those of them with
/// a joint held resting on its limit (one hybrid-dynamics pass, as dear as ABA), and joints put
/// back on a limit (each step with any takes one more ABA factorisation, the M⁻¹ columns of
/// those joints and two energy passes).
fn rk4_split(model: &Model, start: &Sample, steps: usize, limits: bool) -> anyhow::Result<Split> {
    use armdyn::simulate::{Input, Integrator, JointLimits, Settings, Simulator};
    let joint_limits = if limits { JointLimits::InelasticStop } else { JointLimits::Ignore };
    let settings = Settings { integrator: Integrator::Rk4, dt: 1e-3, joint_limits, ..Settings::default() };
    let dt = settings.dt;
    let mut sim = Simulator::new(model, settings, Input::Zero, &start.q, &start.qd)?;
    sim.advance_to(steps as f64 * dt).context("rk4_step: the passive simulation failed")?;
    let s = sim.stats();
    let per = |x: u64| x as f64 / s.steps.max(1) as f64;
    Ok(Split { evaluations: per(s.evaluations), held: per(s.held_evaluations), stops: per(s.limit_stops) })
}

/// The counters of a simulator step, per step (see [`rk4_split`]).
#[derive(Clone, Copy)]
struct Split {
    evaluations: f64,
    held: f64,
    stops: f64,
}

/// Simulations stepped together by `rk4_step_batch`.
const BATCH_SIMULATIONS: usize = 64;

/// Mean ns per simulation step of [`BATCH_SIMULATIONS`] passive RK4 simulations (Δt = 1 ms, no
/// joint limits) stepped together in SIMD lanes by `BatchSimulator`, from the first random
/// states, for `states.len()` simulation steps in all.
fn time_batch_rk4_steps(model: &Model, states: &[Sample]) -> anyhow::Result<f64> {
    use armdyn::simulate::{BatchSimulator, Integrator, JointLimits, Settings};
    let k = BATCH_SIMULATIONS.min(states.len());
    let settings = Settings {
        integrator: Integrator::Rk4,
        dt: 1e-3,
        joint_limits: JointLimits::Ignore,
        ..Settings::default()
    };
    let q0: Vec<f64> = states[..k].iter().flat_map(|s| s.q.iter().copied()).collect();
    let qd0: Vec<f64> = states[..k].iter().flat_map(|s| s.qd.iter().copied()).collect();
    let mut sims = BatchSimulator::new(model, settings, &q0, &qd0, None)?;
    let steps = (states.len() / k).max(1) as u64;
    let t0 = Instant::now();
    sims.advance(black_box(steps));
    let ns = t0.elapsed().as_nanos() as f64 / (steps as f64 * k as f64);
    if let Some(e) = (0..k).find_map(|s| sims.error(s)) {
        bail!("rk4_step_batch: a passive simulation failed: {e}");
    }
    black_box(sims.q(0));
    Ok(ns)
}

/// Work units (≈ floating-point operations) one timing of an algorithm may cost.
const WORK_PER_TIMING: f64 = 2e9;
/// Work units of one call past which an algorithm is refused (minutes per call).
const MAX_WORK_PER_CALL: f64 = 1e11;

/// Estimated work units of one call of `alg` on an `n`-joint model.
fn work(alg: Alg, n: usize) -> f64 {
    let n = n as f64;
    match alg {
        Alg::Crba | Alg::Coriolis | Alg::FrameJacobian => 40.0 * n * n + 200.0 * n,
        Alg::ForwardDynamicsCholesky => n * n * n / 3.0 + 40.0 * n * n,
        // world-frame chain rule: O(n²) entries, each a few dot products
        Alg::RneaDerivatives => 60.0 * n * n + 300.0 * n,
        Alg::GravityDerivatives => 20.0 * n * n + 300.0 * n,
        // CRBA, the dense factor of a chain (n³/6) and six triangular solves
        Alg::OsimInverse => n * n * n / 6.0 + 60.0 * n * n + 300.0 * n,
        // RNEA derivatives, then a dense Cholesky of M (n³/3), M⁻¹ (n³) and two n×n products
        // with it (2 n³)
        Alg::AbaDerivatives => 3.4 * n * n * n + 100.0 * n * n,
        Alg::Rk4Step | Alg::Rk4StepFree | Alg::Rk4StepBatch => 4.0 * 300.0 * n,
        _ => 300.0 * n,
    }
}

/// The first states of `states` that one timing of `alg` covers (at least one).
fn budget(alg: Alg, n: usize, states: &[Sample]) -> &[Sample] {
    let k = (WORK_PER_TIMING / work(alg, n)) as usize;
    &states[..k.clamp(1, states.len())]
}

/// Mean ns per call of `alg` over `states` (the first of them, see [`budget`]).
fn time_one(
    alg: Alg,
    model: &Model,
    data: &mut Data,
    states: &[Sample],
    tip: &mut Tip,
) -> anyhow::Result<f64> {
    let states = budget(alg, model.nv(), states);
    if alg == Alg::Rk4StepBatch {
        return time_batch_rk4_steps(model, states);
    }
    if matches!(alg, Alg::Rk4Step | Alg::Rk4StepFree) {
        return time_rk4_steps(model, &states[0], states.len(), alg == Alg::Rk4Step);
    }
    // One loop per algorithm, with the algorithm a constant inside it.
    macro_rules! timed {
        ($alg:expr) => {{
            let mut sink = 0.0;
            let t0 = Instant::now();
            for (k, s) in states.iter().enumerate() {
                match call($alg, model, data, s, tip) {
                    Ok(x) => sink += x,
                    Err(e) => bail!("{} failed on random state {k}: {e}", $alg.name()),
                }
            }
            let ns = t0.elapsed().as_nanos() as f64 / states.len() as f64;
            black_box(sink);
            ns
        }};
    }
    Ok(match alg {
        Alg::Rnea => timed!(Alg::Rnea),
        Alg::Crba => timed!(Alg::Crba),
        Alg::Coriolis => timed!(Alg::Coriolis),
        Alg::Gravity => timed!(Alg::Gravity),
        Alg::Bias => timed!(Alg::Bias),
        Alg::Aba => timed!(Alg::Aba),
        Alg::ForwardKinematics => timed!(Alg::ForwardKinematics),
        Alg::InverseDynamics => timed!(Alg::InverseDynamics),
        Alg::ForwardDynamics => timed!(Alg::ForwardDynamics),
        Alg::ForwardDynamicsCholesky => timed!(Alg::ForwardDynamicsCholesky),
        Alg::FrameJacobian => timed!(Alg::FrameJacobian),
        Alg::KineticEnergy => timed!(Alg::KineticEnergy),
        Alg::RneaDerivatives => timed!(Alg::RneaDerivatives),
        Alg::AbaDerivatives => timed!(Alg::AbaDerivatives),
        Alg::GravityDerivatives => timed!(Alg::GravityDerivatives),
        Alg::OsimInverse => timed!(Alg::OsimInverse),
        Alg::ClassicalAcceleration => timed!(Alg::ClassicalAcceleration),
        Alg::JacobianTimeVariation => timed!(Alg::JacobianTimeVariation),
        Alg::Rk4Step | Alg::Rk4StepFree | Alg::Rk4StepBatch => unreachable!("handled above"),
    })
}

/// Batch throughput of `alg` over `states` with `threads` rayon threads, one `Data` per thread
/// (the states are split into one contiguous chunk per thread). Evaluations per second.
fn throughput(
    alg: Alg,
    model: &Model,
    states: &[Sample],
    tip: &Tip,
    pool: &rayon::ThreadPool,
) -> anyhow::Result<f64> {
    let threads = pool.current_num_threads();
    let states = budget(alg, model.nv(), states);
    let chunk = states.len().div_ceil(threads);
    let t0 = Instant::now();
    let sink: anyhow::Result<f64> = pool.install(|| {
        states
            .par_chunks(chunk)
            .map(|part| {
                let (mut data, mut tip) = (Data::new(model), tip.clone());
                let mut sink = 0.0;
                for s in part {
                    sink += call(alg, model, &mut data, s, &mut tip)
                        .with_context(|| format!("{} failed", alg.name()))?;
                }
                Ok(sink)
            })
            .sum()
    });
    let secs = t0.elapsed().as_secs_f64();
    black_box(sink?);
    Ok(states.len() as f64 / secs)
}

/// Runs `armdyn bench`.
pub fn run(args: Args) -> anyhow::Result<()> {
    if args.states == 0 {
        crate::usage!("--states must be at least 1");
    }
    if args.reps == 0 {
        crate::usage!("--reps must be at least 1");
    }
    if args.threads == Some(0) {
        crate::usage!("--threads must be at least 1");
    }
    let model = load(&args.model, args.seed)?;
    let algs = algorithms(&args.algs)?;
    let n = model.nv();
    if let Some(&a) = algs.iter().find(|&&a| work(a, n) > MAX_WORK_PER_CALL) {
        bail!(
            "--algs: {} on a {n}-joint model costs about {:.0e} operations per call (minutes each); \
             leave it out of --algs",
            a.name(),
            work(a, n)
        );
    }
    let threads = args.threads.unwrap_or(1) as f64;
    let state_bytes = (4 * 8 * n + 4 * 24) as f64;
    crate::memory::ensure_fits(
        &format!("--states {} of a {n}-joint model (fewer states will do)", args.states),
        args.states as f64 * state_bytes + (1.0 + threads) * crate::memory::data_bytes(n),
    )?;
    let mut rng = SplitMix64::new(args.seed);
    let states: Vec<Sample> = (0..args.states).map(|_| random_sample(&model, &mut rng)).collect();
    let mut tip = Tip::new(&model);
    let mut data = Data::new(&model);

    // Warm-up, then R repetitions with the algorithms interleaved.
    let warm = &states[..states.len().min(2000)];
    for &a in &algs {
        time_one(a, &model, &mut data, warm, &mut tip)?;
    }
    let mut timings: Vec<Timing> = algs.iter().map(|&alg| Timing { alg, reps_ns: Vec::new() }).collect();
    for _ in 0..args.reps {
        for t in &mut timings {
            let ns = time_one(t.alg, &model, &mut data, &states, &mut tip)?;
            t.reps_ns.push(ns);
        }
    }

    // What a simulator step is made of (not timed).
    let mut splits = Vec::new();
    for t in timings.iter().filter(|t| matches!(t.alg, Alg::Rk4Step | Alg::Rk4StepFree)) {
        let steps = budget(t.alg, n, &states).len();
        splits.push((t.alg, rk4_split(&model, &states[0], steps, t.alg == Alg::Rk4Step)?));
    }
    let split_of = |alg: Alg| splits.iter().find(|(a, _)| *a == alg).map(|(_, s)| *s);

    // Batch throughput: median over the repetitions, for 1 and K threads.
    let mut batch: Vec<(usize, Vec<f64>)> = Vec::new();
    if let Some(k) = args.threads {
        let counts: Vec<usize> = if k == 1 { vec![1] } else { vec![1, k] };
        for threads in counts {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .with_context(|| format!("cannot start {threads} threads"))?;
            let mut per_alg = Vec::new();
            for &a in algs.iter().filter(|&&a| !a.is_simulation()) {
                let mut reps = (0..args.reps)
                    .map(|_| throughput(a, &model, &states, &tip, &pool))
                    .collect::<anyhow::Result<Vec<f64>>>()?;
                reps.sort_by(f64::total_cmp);
                per_alg.push(median(&reps));
            }
            batch.push((threads, per_alg));
        }
    }

    // The batch section: f64 and SIMD lanes per state, one thread (and K threads).
    let lane_work = algs.iter().map(|&a| work(a, n)).fold(0.0, f64::max);
    let lane_cap = ((WORK_PER_TIMING / lane_work.max(1.0)) as usize).min(args.batch_states.max(1));
    let lane_states = &states[..lane_cap.clamp(1, states.len())];
    let lanes = if args.no_batch {
        Vec::new()
    } else {
        crate::bench_batch::measure(&model, &algs, lane_states, args.reps, args.threads)?
    };

    if args.json {
        let mut algorithms = Map::new();
        for t in &timings {
            let mut entry =
                json!({"median_ns": t.median(), "min_ns": t.min(), "max_ns": t.max(), "reps_ns": t.reps_ns});
            if t.alg.is_simulation() {
                entry["steps_per_s"] = json!(1e9 / t.median());
            }
            if let Some(split) = split_of(t.alg) {
                entry["forward_dynamics_per_step"] = json!(split.evaluations);
                entry["held_per_step"] = json!(split.held);
                entry["limit_stops_per_step"] = json!(split.stops);
            }
            algorithms.insert(t.alg.name().into(), entry);
        }
        let mut out = json!({
            "model": args.model,
            "name": model.name,
            "nv": model.nv(),
            "states": args.states,
            "reps": args.reps,
            "algorithms": algorithms,
        });
        if !batch.is_empty() {
            let rows: Vec<Value> = batch
                .iter()
                .map(|(threads, per_alg)| {
                    let evals: Map<String, Value> = algs
                        .iter()
                        .filter(|&&a| !a.is_simulation())
                        .zip(per_alg)
                        .map(|(a, e)| (a.name().to_string(), json!(e)))
                        .collect();
                    json!({"threads": threads, "evals_per_s": evals})
                })
                .collect();
            out["throughput"] = Value::Array(rows);
        }
        if !lanes.is_empty() {
            out["batch"] = crate::bench_batch::to_json(&lanes, lane_states.len());
        }
        crate::outln!("{}", serde_json::to_string_pretty(&out)?);
        return Ok(());
    }

    crate::outln!(
        "model {} ({}), nv = {}, {} states, {} repetitions: ns per call",
        args.model,
        model.name,
        model.nv(),
        args.states,
        args.reps
    );
    crate::outln!("{:<26} {:>10} {:>10} {:>10}", "algorithm", "median", "min", "max");
    for t in &timings {
        crate::outln!("{:<26} {:>10.1} {:>10.1} {:>10.1}", t.alg.name(), t.median(), t.min(), t.max());
    }
    let aba = timings.iter().find(|t| t.alg == Alg::Aba).map(Timing::median);
    for t in timings.iter().filter(|t| t.alg.is_simulation()) {
        let per_aba = aba.map_or(String::new(), |a| format!(", {:.2} aba calls", t.median() / a));
        let split = split_of(t.alg).map_or(String::new(), |Split { evaluations, held, stops }| {
            let limits = if t.alg == Alg::Rk4Step {
                format!(
                    " ({held:.2} with a joint held on its limit, one hybrid-dynamics pass each), \
                     {stops:.2} joints put back on a limit (a step with any takes one more ABA \
                     factorisation, the M⁻¹ columns of those joints and two energy passes)"
                )
            } else {
                String::new()
            };
            format!("; per step {evaluations:.2} forward dynamics calls{limits}")
        });
        crate::outln!(
            "{}: {:.0} simulator steps per second (median){per_aba}{split}",
            t.alg.name(),
            1e9 / t.median()
        );
    }
    if !lanes.is_empty() {
        crate::bench_batch::print(&lanes, lane_states.len(), args.reps);
    }
    if let Some((_, single)) = batch.first() {
        crate::outln!();
        crate::outln!(
            "batch throughput (evaluations per second, one Data per thread, median of {} runs)",
            args.reps
        );
        let header: String =
            batch.iter().map(|(t, _)| format!(" {:>14}", format!("{t} thread(s)"))).collect();
        crate::outln!("{:<26}{header} {:>9}", "algorithm", "scaling");
        for (i, a) in algs.iter().filter(|&&a| !a.is_simulation()).enumerate() {
            let cells: String = batch.iter().map(|(_, per_alg)| format!(" {:>14.0}", per_alg[i])).collect();
            let last = batch.last().map_or(single[i], |(_, p)| p[i]);
            crate::outln!("{:<26}{cells} {:>8.2}x", a.name(), last / single[i]);
        }
    }
    Ok(())
}
