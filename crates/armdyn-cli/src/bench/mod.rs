//! `armdyn bench`: ns per call of the core algorithms on pre-generated random states, measured
//! like Pinocchio's `bench_pin.cpp` (`../shared/peer/`), and batch throughput with rayon.
//!
//! Method: N random states (`armdyn::testing::random_state`: q uniform within the limits or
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
//! inverse_dynamics, forward_dynamics, kinetic_energy, classical_acceleration,
//! jacobian_time_variation) timed per state over all N states on the
//! f64 path and on the SIMD lane path, one thread (and K threads with `--threads K`).
//!
//! Large models: one timing of an algorithm covers at most [`WORK_PER_TIMING`] units of work
//! (≈ flops: n per call for the O(n) algorithms, n² for CRBA, the Coriolis matrix and the
//! Jacobian, n³ for the dense Cholesky route), so a 10,000-joint chain times each algorithm
//! over a few states instead of running for hours; an algorithm of more than
//! [`MAX_WORK_PER_CALL`] per call is refused with the estimate.

mod algs;
mod batch;
mod report;
mod task;

use anyhow::{bail, Context};
use armdyn::error::ModelSpecError;
use armdyn::testing::{random_sample, Sample, SplitMix64};
use armdyn::{Model, ModelSpec};

use crate::workspace::Workspace;
pub use algs::Alg;
use algs::{
    algorithms, budget, rk4_split, throughput, time_one, work, Split, MAX_WORK_PER_CALL, WORK_PER_TIMING,
};

/// Arguments of `armdyn bench`.
#[derive(clap::Args)]
pub struct Args {
    /// The model: a .urdf, .toml or .xml (MJCF) path, a built-in name, or a random model `random:N[:SEED]`
    /// (serial chain of N revolute joints with random axes) or `random-tree:N[:SEED]` (tree with
    /// every joint kind).
    #[arg(long, default_value = "planar2")]
    pub model: String,
    #[command(flatten)]
    pub root: crate::args::RootArg,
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
fn load(spec: &str, seed: u64, root: crate::args::RootArg) -> anyhow::Result<Model> {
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
            crate::memory::data_bytes(n, true) + 4096.0 * n as f64,
        )?;
    }
    let model = match root.root {
        crate::args::Root::Fixed => model_spec.load_with_seed(seed)?,
        _ => model_spec.load_with_root(root.root.kind())?,
    };
    Ok(model)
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

/// Runs `armdyn bench`: the arguments checked, the random states made, every algorithm timed
/// (R repetitions, interleaved), what a simulator step is made of, the batch throughput and the
/// lane section measured, then the report.
pub fn run(args: Args) -> anyhow::Result<()> {
    check(&args)?;
    let model = load(&args.model, args.seed, args.root)?;
    let algs = algorithms(&args.algs)?;
    let states = random_states(&model, &algs, &args)?;
    let mut tip = task::Tip::new(&model);
    let timings = time_all(&model, &algs, &states, &mut tip, args.reps)?;
    let splits = step_splits(&model, &timings, &states)?;
    let throughput = throughput_table(&model, &algs, &states, &tip, &args)?;
    let lane_states = lane_states(&model, &algs, &states, &args);
    let lanes = match args.no_batch {
        true => Vec::new(),
        false => batch::measure(&model, &algs, lane_states, args.reps, args.threads)?,
    };
    let results =
        report::Results { algs, timings, splits, throughput, lanes, lane_states: lane_states.len() };
    match args.json {
        true => report::json(&args, &model, &results),
        false => report::text(&args, &model, &results),
    }
}

/// The counts of the command line: at least one state, repetition and thread.
fn check(args: &Args) -> anyhow::Result<()> {
    if args.states == 0 {
        crate::usage!("--states must be at least 1");
    }
    if args.reps == 0 {
        crate::usage!("--reps must be at least 1");
    }
    if args.threads == Some(0) {
        crate::usage!("--threads must be at least 1");
    }
    Ok(())
}

/// The N random states, once every algorithm is known to be affordable on the model and the
/// states and workspaces to fit in memory.
fn random_states(model: &Model, algs: &[Alg], args: &Args) -> anyhow::Result<Vec<Sample>> {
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
        args.states as f64 * state_bytes + (1.0 + threads) * crate::memory::data_bytes(n, true),
    )?;
    let mut rng = SplitMix64::new(args.seed);
    Ok((0..args.states).map(|_| random_sample(model, &mut rng)).collect())
}

/// A warm-up pass, then `reps` repetitions with the algorithms interleaved.
fn time_all(
    model: &Model,
    algs: &[Alg],
    states: &[Sample],
    tip: &mut task::Tip,
    reps: usize,
) -> anyhow::Result<Vec<Timing>> {
    let mut ws = Workspace::new(model);
    let warm = &states[..states.len().min(2000)];
    for &a in algs {
        time_one(a, model, &mut ws, warm, tip)?;
    }
    let mut timings: Vec<Timing> = algs.iter().map(|&alg| Timing { alg, reps_ns: Vec::new() }).collect();
    for _ in 0..reps {
        for t in &mut timings {
            let ns = time_one(t.alg, model, &mut ws, states, tip)?;
            t.reps_ns.push(ns);
        }
    }
    Ok(timings)
}

/// What a simulator step is made of (counted, not timed), for the timed steps.
fn step_splits(model: &Model, timings: &[Timing], states: &[Sample]) -> anyhow::Result<Vec<(Alg, Split)>> {
    let mut splits = Vec::new();
    for t in timings.iter().filter(|t| matches!(t.alg, Alg::Rk4Step | Alg::Rk4StepFree)) {
        let steps = budget(t.alg, model.nv(), states).len();
        splits.push((t.alg, rk4_split(model, &states[0], steps, t.alg == Alg::Rk4Step)?));
    }
    Ok(splits)
}

/// Batch throughput with `--threads K`: per algorithm, the median over the repetitions of the
/// evaluations per second with 1 and K threads.
fn throughput_table(
    model: &Model,
    algs: &[Alg],
    states: &[Sample],
    tip: &task::Tip,
    args: &Args,
) -> anyhow::Result<Vec<(usize, Vec<f64>)>> {
    let Some(k) = args.threads else { return Ok(Vec::new()) };
    let mut table = Vec::new();
    for threads in if k == 1 { vec![1] } else { vec![1, k] } {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .with_context(|| format!("cannot start {threads} threads"))?;
        let mut per_alg = Vec::new();
        for &a in algs.iter().filter(|&&a| !a.is_simulation()) {
            let mut reps = (0..args.reps)
                .map(|_| throughput(a, model, states, tip, &pool))
                .collect::<anyhow::Result<Vec<f64>>>()?;
            reps.sort_by(f64::total_cmp);
            per_alg.push(median(&reps));
        }
        table.push((threads, per_alg));
    }
    Ok(table)
}

/// The states of the batch section: at most `--batch-states`, and no more than one timing's
/// budget of the dearest algorithm.
fn lane_states<'s>(model: &Model, algs: &[Alg], states: &'s [Sample], args: &Args) -> &'s [Sample] {
    let lane_work = algs.iter().map(|&a| work(a, model.nv())).fold(0.0, f64::max);
    let cap = ((WORK_PER_TIMING / lane_work.max(1.0)) as usize).min(args.batch_states.max(1));
    &states[..cap.clamp(1, states.len())]
}
