//! The algorithms `armdyn bench` times: their names, the call of each on one state, the work
//! each costs (for the budget of one timing), the timed loops and the simulator steps.

use anyhow::{bail, Context};
use armdyn::testing::Sample;
use armdyn::{Friction, Model, ReferenceFrame};
use rayon::prelude::*;
use std::hint::black_box;
use std::time::Instant;

use super::task::{self, Tip};
use crate::workspace::Workspace;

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
pub(super) const KNOWN: [(Alg, &str); 21] = [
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
pub(super) const DEFAULT_ALGS: usize = 11;

impl Alg {
    /// A simulator step (timed per step, not per state, and left out of the throughput).
    pub(super) fn is_simulation(self) -> bool {
        matches!(self, Alg::Rk4Step | Alg::Rk4StepFree | Alg::Rk4StepBatch)
    }
    pub fn name(self) -> &'static str {
        KNOWN.iter().find(|(a, _)| *a == self).map_or("?", |(_, n)| n)
    }
}

/// Parses `--algs` (in the order given, without repeats), mapping `nle` to `bias`.
pub(super) fn algorithms(algs: &Option<Vec<String>>) -> anyhow::Result<Vec<Alg>> {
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
fn call(alg: Alg, model: &Model, ws: &mut Workspace, s: &Sample, tip: &mut Tip) -> armdyn::Result<f64> {
    let (q, qd) = (black_box(s.q.as_slice()), black_box(s.qd.as_slice()));
    Ok(match alg {
        Alg::Rnea => {
            black_box(armdyn::rnea(model, &mut ws.data, q, qd, black_box(&s.qdd), Friction::None)?)[0]
        }
        Alg::Crba => black_box(armdyn::crba(model, &mut ws.data, q)?)[(0, 0)],
        Alg::Coriolis => black_box(armdyn::coriolis(model, &mut ws.data, q, qd)?)[(0, 0)],
        Alg::Gravity => black_box(armdyn::gravity(model, &mut ws.data, q)?)[0],
        Alg::Bias => black_box(armdyn::bias(model, &mut ws.data, q, qd)?)[0],
        Alg::Aba => black_box(armdyn::aba(model, &mut ws.data, q, qd, black_box(&s.tau), Friction::None)?)[0],
        Alg::ForwardKinematics => {
            armdyn::forward_kinematics(model, &mut ws.data, q)?;
            black_box(&ws.data.o_m_i).last().map_or(0.0, |x| x.trans[0])
        }
        Alg::InverseDynamics => {
            black_box(armdyn::rnea(model, &mut ws.data, q, qd, black_box(&s.qdd), Friction::Full)?)[0]
        }
        Alg::ForwardDynamics => {
            black_box(armdyn::aba(model, &mut ws.data, q, qd, black_box(&s.tau), Friction::Full)?)[0]
        }
        Alg::ForwardDynamicsCholesky => black_box(armdyn::algorithms::cholesky::forward_dynamics_cholesky(
            model,
            &mut ws.data,
            q,
            qd,
            black_box(&s.tau),
            Friction::Full,
        )?)[0],
        Alg::FrameJacobian => {
            let rf = ReferenceFrame::LocalWorldAligned;
            black_box(armdyn::frame_jacobian(model, &mut ws.data, q, tip.frame, rf)?)[(0, 0)]
        }
        Alg::KineticEnergy => black_box(armdyn::kinetic_energy(model, &mut ws.data, q, qd)?),
        Alg::RneaDerivatives => {
            let (data, dv) = ws.with_derivatives(model);
            black_box(armdyn::rnea_derivatives(model, data, dv, q, qd, black_box(&s.qdd), Friction::None)?)
                .dtau_dq[(0, 0)]
        }
        Alg::AbaDerivatives => {
            let (data, dv) = ws.with_derivatives(model);
            black_box(armdyn::aba_derivatives(model, data, dv, q, qd, black_box(&s.tau), Friction::None)?)
                .dqdd_dq[(0, 0)]
        }
        Alg::GravityDerivatives => {
            let (data, dv) = ws.with_derivatives(model);
            black_box(armdyn::gravity_derivatives(model, data, dv, q)?)[(0, 0)]
        }
        Alg::OsimInverse => task::osim_inverse(model, &mut ws.data, s, tip)?,
        Alg::ClassicalAcceleration => task::classical_acceleration(model, &mut ws.data, s, tip)?,
        Alg::JacobianTimeVariation => task::jacobian_time_variation(model, &mut ws.data, s, tip)?,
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
pub(super) fn rk4_split(model: &Model, start: &Sample, steps: usize, limits: bool) -> anyhow::Result<Split> {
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
pub(super) struct Split {
    pub(super) evaluations: f64,
    pub(super) held: f64,
    pub(super) stops: f64,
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
pub(super) const WORK_PER_TIMING: f64 = 2e9;
/// Work units of one call past which an algorithm is refused (minutes per call).
pub(super) const MAX_WORK_PER_CALL: f64 = 1e11;

/// Estimated work units of one call of `alg` on an `n`-joint model.
pub(super) fn work(alg: Alg, n: usize) -> f64 {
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
pub(super) fn budget(alg: Alg, n: usize, states: &[Sample]) -> &[Sample] {
    let k = (WORK_PER_TIMING / work(alg, n)) as usize;
    &states[..k.clamp(1, states.len())]
}

/// Mean ns per call of `alg` over `states` (the first of them, see [`budget`]).
pub(super) fn time_one(
    alg: Alg,
    model: &Model,
    data: &mut Workspace,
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
pub(super) fn throughput(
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
                let (mut data, mut tip) = (Workspace::new(model), tip.clone());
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
