//! The report of `armdyn bench`: a table, or JSON with `--json`.

use serde_json::{json, Map, Value};

use super::algs::{Alg, Split};
use super::batch::{self, BatchTiming};
use super::{Args, Timing};
use armdyn::Model;

/// What `armdyn bench` measured.
pub(super) struct Results {
    /// The algorithms, in report order.
    pub algs: Vec<Alg>,
    /// ns per call of each.
    pub timings: Vec<Timing>,
    /// What a simulator step is made of.
    pub splits: Vec<(Alg, Split)>,
    /// Evaluations per second per thread count, one entry per non-simulation algorithm.
    pub throughput: Vec<(usize, Vec<f64>)>,
    /// The batch section.
    pub lanes: Vec<BatchTiming>,
    /// The states of the batch section.
    pub lane_states: usize,
}

impl Results {
    fn split_of(&self, alg: Alg) -> Option<Split> {
        self.splits.iter().find(|(a, _)| *a == alg).map(|(_, s)| *s)
    }
}

/// The JSON report.
pub(super) fn json(args: &Args, model: &Model, r: &Results) -> anyhow::Result<()> {
    let mut algorithms = Map::new();
    for t in &r.timings {
        let mut entry =
            json!({"median_ns": t.median(), "min_ns": t.min(), "max_ns": t.max(), "reps_ns": t.reps_ns});
        if t.alg.is_simulation() {
            entry["steps_per_s"] = json!(1e9 / t.median());
        }
        if let Some(split) = r.split_of(t.alg) {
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
    if !r.throughput.is_empty() {
        let rows: Vec<Value> = r
            .throughput
            .iter()
            .map(|(threads, per_alg)| {
                let evals: Map<String, Value> = r
                    .algs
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
    if !r.lanes.is_empty() {
        out["batch"] = batch::to_json(&r.lanes, r.lane_states);
    }
    crate::outln!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}

/// The table.
pub(super) fn text(args: &Args, model: &Model, r: &Results) -> anyhow::Result<()> {
    crate::outln!(
        "model {} ({}), nv = {}, {} states, {} repetitions: ns per call",
        args.model,
        model.name,
        model.nv(),
        args.states,
        args.reps
    );
    crate::outln!("{:<26} {:>10} {:>10} {:>10}", "algorithm", "median", "min", "max");
    for t in &r.timings {
        crate::outln!("{:<26} {:>10.1} {:>10.1} {:>10.1}", t.alg.name(), t.median(), t.min(), t.max());
    }
    steps(r);
    if !r.lanes.is_empty() {
        batch::print(&r.lanes, r.lane_states, args.reps);
    }
    throughput(args, r);
    Ok(())
}

/// The simulator steps per second, in ABA calls, and what a step is made of.
fn steps(r: &Results) {
    let aba = r.timings.iter().find(|t| t.alg == Alg::Aba).map(Timing::median);
    for t in r.timings.iter().filter(|t| t.alg.is_simulation()) {
        let per_aba = aba.map_or(String::new(), |a| format!(", {:.2} aba calls", t.median() / a));
        let split = r.split_of(t.alg).map_or(String::new(), |Split { evaluations, held, stops }| {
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
}

/// The batch throughput table.
fn throughput(args: &Args, r: &Results) {
    let Some((_, single)) = r.throughput.first() else { return };
    crate::outln!();
    crate::outln!(
        "batch throughput (evaluations per second, one Data per thread, median of {} runs)",
        args.reps
    );
    let header: String =
        r.throughput.iter().map(|(t, _)| format!(" {:>14}", format!("{t} thread(s)"))).collect();
    crate::outln!("{:<26}{header} {:>9}", "algorithm", "scaling");
    for (i, a) in r.algs.iter().filter(|&&a| !a.is_simulation()).enumerate() {
        let cells: String =
            r.throughput.iter().map(|(_, per_alg)| format!(" {:>14.0}", per_alg[i])).collect();
        let last = r.throughput.last().map_or(single[i], |(_, p)| p[i]);
        crate::outln!("{:<26}{cells} {:>8.2}x", a.name(), last / single[i]);
    }
}
