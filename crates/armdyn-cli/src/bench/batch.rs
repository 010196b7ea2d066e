//! The `batch` section of `armdyn bench`: ns per state of the batch functions
//! (`armdyn::batch::kernel`) on the f64 path and on the lane path, one thread, and with
//! `--threads K` the lane path on K threads.
//!
//! Method: the bench's random states as row-major arrays; each repetition times, interleaved,
//! `kernel::fill(.., Path::Scalar)` and `kernel::fill(.., Path::Lanes)` over all of them on the
//! calling thread (and `kernel::par_fill(.., Path::Lanes)` in a K-thread pool), each as wall
//! time divided by the number of states; the report gives the median over the repetitions. The
//! transposes into and out of lanes are inside the timing.

use anyhow::Context;
use armdyn::batch::kernel::{
    fill, par_fill, ForwardDynamics, GravityTorque, InverseDynamics, Kernel, KineticEnergy, MassMatrix, Path,
};
use armdyn::batch::task_kernel::{FrameClassicalAcceleration, FrameJacobianDot};
use armdyn::testing::Sample;
use armdyn::{Friction, Model, ReferenceFrame, TaskFrame};
use serde_json::{json, Map, Value};
use std::hint::black_box;
use std::time::Instant;

use super::Alg;

/// Median ns per state of one algorithm on each path.
pub struct BatchTiming {
    pub name: &'static str,
    pub scalar_ns: f64,
    pub lanes_ns: f64,
    /// (K, ns per state on K threads), with `--threads K`, K > 1.
    pub threads_ns: Option<(usize, f64)>,
}

/// The states as the kernels take them: q, q̇, q̈, τ each N × nv, row-major.
struct Arrays {
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    tau: Vec<f64>,
}

impl Arrays {
    fn new(states: &[Sample]) -> Self {
        let cat = |f: fn(&Sample) -> &Vec<f64>| states.iter().flat_map(|s| f(s).iter().copied()).collect();
        Self { q: cat(|s| &s.q), qd: cat(|s| &s.qd), qdd: cat(|s| &s.qdd), tau: cat(|s| &s.tau) }
    }
}

/// Wall ns per state of one fill (or par_fill in `pool`) of `kernel` over `n` states.
fn time_fill<K: Kernel>(
    model: &Model,
    kernel: &K,
    inputs: &[&[f64]],
    out: &mut [f64],
    path: Path,
    pool: Option<&rayon::ThreadPool>,
) -> anyhow::Result<f64> {
    let n = out.len() / kernel.width(model).max(1);
    let t0 = Instant::now();
    let r = match pool {
        None => fill(model, kernel, inputs, out, path),
        Some(pool) => pool.install(|| par_fill(model, kernel, inputs, out, path)),
    };
    let ns = t0.elapsed().as_nanos() as f64 / n.max(1) as f64;
    r.map_err(|(k, e)| anyhow::anyhow!("batch: random state {k} failed: {e}"))?;
    black_box(&out);
    Ok(ns)
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    let m = x.len();
    if m % 2 == 1 {
        x[m / 2]
    } else {
        0.5 * (x[m / 2 - 1] + x[m / 2])
    }
}

/// Times `kernel` on both paths (and on K threads) over `reps` interleaved repetitions.
fn time_kernel<K: Kernel>(
    name: &'static str,
    model: &Model,
    kernel: &K,
    inputs: &[&[f64]],
    n: usize,
    reps: usize,
    pool: Option<&rayon::ThreadPool>,
) -> anyhow::Result<BatchTiming> {
    let mut out = vec![0.0; n * kernel.width(model)];
    // warm-up
    time_fill(model, kernel, inputs, &mut out, Path::Lanes, None)?;
    let (mut scalar, mut lanes, mut threads) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..reps {
        scalar.push(time_fill(model, kernel, inputs, &mut out, Path::Scalar, None)?);
        lanes.push(time_fill(model, kernel, inputs, &mut out, Path::Lanes, None)?);
        if let Some(p) = pool {
            threads.push(time_fill(model, kernel, inputs, &mut out, Path::Lanes, Some(p))?);
        }
    }
    let threads_ns = pool.map(|p| (p.current_num_threads(), median(threads)));
    Ok(BatchTiming { name, scalar_ns: median(scalar), lanes_ns: median(lanes), threads_ns })
}

/// The batch timings of the algorithms of `algs` that have a batch kernel: rnea, crba, aba,
/// gravity, bias, inverse_dynamics and forward_dynamics (these two with friction),
/// kinetic_energy, classical_acceleration and jacobian_time_variation (the task-space
/// kernels; osim_inverse has none: its factorisations stay on the f64 path). `states` is already cut to the work budget of one timing.
pub fn measure(
    model: &Model,
    algs: &[Alg],
    states: &[Sample],
    reps: usize,
    threads: Option<usize>,
) -> anyhow::Result<Vec<BatchTiming>> {
    let a = Arrays::new(states);
    let n = states.len();
    let pool = match threads {
        Some(k) if k > 1 => Some(
            rayon::ThreadPoolBuilder::new()
                .num_threads(k)
                .build()
                .with_context(|| format!("cannot start {k} threads"))?,
        ),
        _ => None,
    };
    let pool = pool.as_ref();
    let (q, qd, qdd, tau) = (&a.q[..], &a.qd[..], &a.qdd[..], &a.tau[..]);
    let mut out = Vec::new();
    for &alg in algs {
        let name = alg.name();
        let t = match alg {
            Alg::Rnea => {
                time_kernel(name, model, &InverseDynamics(Friction::None), &[q, qd, qdd], n, reps, pool)?
            }
            Alg::Crba => time_kernel(name, model, &MassMatrix, &[q], n, reps, pool)?,
            Alg::Aba => {
                time_kernel(name, model, &ForwardDynamics(Friction::None), &[q, qd, tau], n, reps, pool)?
            }
            Alg::Gravity => time_kernel(name, model, &GravityTorque, &[q], n, reps, pool)?,
            Alg::Bias => time_kernel(name, model, &armdyn::batch::kernel::Bias, &[q, qd], n, reps, pool)?,
            Alg::InverseDynamics => {
                time_kernel(name, model, &InverseDynamics(Friction::Full), &[q, qd, qdd], n, reps, pool)?
            }
            Alg::ForwardDynamics => {
                time_kernel(name, model, &ForwardDynamics(Friction::Full), &[q, qd, tau], n, reps, pool)?
            }
            Alg::KineticEnergy => time_kernel(name, model, &KineticEnergy, &[q, qd], n, reps, pool)?,
            Alg::ClassicalAcceleration => {
                let kernel = FrameClassicalAcceleration(last_joint(model), ReferenceFrame::LocalWorldAligned);
                time_kernel(name, model, &kernel, &[q, qd, qdd], n, reps, pool)?
            }
            Alg::JacobianTimeVariation => {
                let kernel = FrameJacobianDot(last_joint(model), ReferenceFrame::LocalWorldAligned);
                time_kernel(name, model, &kernel, &[q, qd], n, reps, pool)?
            }
            _ => continue,
        };
        out.push(t);
    }
    Ok(out)
}

/// The frame of the last moving joint (every model has one), as `bench_task`'s tip.
fn last_joint(model: &Model) -> TaskFrame {
    TaskFrame::of_joint(model, model.joints().len() - 1).expect("a moving joint")
}

/// The JSON `batch` section: `{"lanes": L, "wide_lanes": W, "states": N, "algorithms": {name: {...}}}`.
pub fn to_json(timings: &[BatchTiming], states: usize) -> Value {
    let mut algorithms = Map::new();
    for t in timings {
        let mut entry = json!({
            "scalar_ns_per_state": t.scalar_ns,
            "simd_ns_per_state": t.lanes_ns,
            "simd_over_scalar": t.lanes_ns / t.scalar_ns,
        });
        if let Some((k, ns)) = t.threads_ns {
            entry["threads"] = json!(k);
            entry["simd_threads_ns_per_state"] = json!(ns);
        }
        algorithms.insert(t.name.to_string(), entry);
    }
    json!({
        "lanes": armdyn::scalar::LANES,
        "wide_lanes": armdyn::scalar::WIDE_LANES,
        "states": states,
        "algorithms": algorithms,
    })
}

/// The table of the batch section.
pub fn print(timings: &[BatchTiming], states: usize, reps: usize) {
    crate::outln!();
    let (lanes, wide) = (armdyn::scalar::LANES, armdyn::scalar::WIDE_LANES);
    let groups = if wide == lanes {
        format!("{lanes} lanes per SIMD group")
    } else {
        format!("{lanes} lanes per SIMD group, {wide} for rnea, aba and their friction forms")
    };
    crate::outln!("batch, ns per state over {states} states ({groups}; median of {reps} runs)");
    let k = timings.iter().find_map(|t| t.threads_ns.map(|(k, _)| k));
    let extra = k.map_or(String::new(), |k| format!(" {:>14}", format!("simd {k} threads")));
    crate::outln!("{:<26} {:>10} {:>10} {:>8}{extra}", "algorithm", "scalar", "simd", "ratio");
    for t in timings {
        let cell = t.threads_ns.map_or(String::new(), |(_, ns)| format!(" {ns:>14.1}"));
        crate::outln!(
            "{:<26} {:>10.1} {:>10.1} {:>8.3}{cell}",
            t.name,
            t.scalar_ns,
            t.lanes_ns,
            t.lanes_ns / t.scalar_ns
        );
    }
}
