//! Criterion benchmarks of the core algorithms, ns per call on seeded random states.
//!
//! Models: the Panda, UR5 and Kinova URDFs of `crates/armdyn/robots/` (the same files
//! Pinocchio's numbers come from) and random serial chains of 7, 14 and 30 revolute joints with
//! random axes, the analytical derivatives (`rnea_derivatives`, `aba_derivatives`,
//! `gravity_derivatives`), one simulator step (`rk4_step`), and the batch kernels on the f64 and
//! the SIMD lane path (`batch_f64/rnea/panda`, `batch_lanes/rnea/panda`, …: one `kernel::fill`
//! over the 256 states, criterion's time divided by 256 is ns per state). Each benchmark cycles through `STATES` pre-generated states
//! (`armdyn::testing::random_state`, seed 1), so no single state's branch pattern is learnt.
//!
//! ```text
//! cargo bench -p armdyn --bench dynamics                  # everything
//! cargo bench -p armdyn --bench dynamics -- rnea/panda     # one cell (criterion filter)
//! ```
//!
//! A URDF that `armdyn::load_model` cannot load is skipped with a note on stderr.

use armdyn::testing::{random_model, random_state, RandomModelOptions, SplitMix64};
use armdyn::{Data, Derivatives, Friction, Model, ReferenceFrame};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;

/// Number of pre-generated states each benchmark cycles through.
const STATES: usize = 256;

const URDF_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/robots");

/// (label, URDF file, tip frame for the Jacobian), as in `reference/index.json`.
const URDFS: [(&str, &str, &str); 3] = [
    ("panda", "panda_fixed_fingers.urdf", "panda_hand_tcp"),
    ("ur5", "ur5_robot.urdf", "tool0"),
    ("kinova", "kinova.urdf", "j2s6s200_end_effector"),
];

/// Random chains: (number of joints, seed).
const CHAINS: [(usize, u64); 3] = [(7, 7), (14, 14), (30, 30)];

/// One input state `(q, q̇, q̈, τ)`, as `random_state` returns it.
type State = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

struct Case {
    label: String,
    model: Model,
    /// Frame whose Jacobian is timed.
    tip: usize,
    states: Vec<State>,
}

fn case(label: String, model: Model, tip: Option<&str>) -> Case {
    let mut rng = SplitMix64::new(1);
    let states = (0..STATES).map(|_| random_state(&model, &mut rng)).collect();
    let last = model.frames().len().saturating_sub(1);
    let tip = tip.and_then(|name| model.frame_index(name)).unwrap_or(last);
    Case { label, model, tip, states }
}

fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    for (label, file, tip) in URDFS {
        let path = format!("{URDF_DIR}/{file}");
        match armdyn::load_model(&path) {
            Ok(model) => out.push(case(label.to_string(), model, Some(tip))),
            Err(e) => eprintln!("note: skipping {label} ({path}): {e}"),
        }
    }
    for (n, seed) in CHAINS {
        let model = random_model(&RandomModelOptions::chain(n, seed)).expect("a random chain builds");
        out.push(case(format!("chain{n}"), model, None));
    }
    out
}

/// Times `f(model, data, derivatives, state)` per call, cycling through the case's states.
fn bench_alg<F>(c: &mut Criterion, name: &str, cases: &[Case], mut f: F)
where
    F: FnMut(&Model, &mut Data, &mut Derivatives, &State, usize) -> f64,
{
    let mut group = c.benchmark_group(name);
    for case in cases {
        let (mut data, mut derivatives) = (Data::new(&case.model), Derivatives::new(&case.model));
        let mut k = 0;
        group.bench_function(BenchmarkId::from_parameter(&case.label), |b| {
            b.iter(|| {
                k = (k + 1) % case.states.len();
                let state = black_box(&case.states[k]);
                black_box(f(black_box(&case.model), &mut data, &mut derivatives, state, case.tip))
            })
        });
    }
    group.finish();
}

fn benches(c: &mut Criterion) {
    let cases = cases();
    bench_alg(c, "rnea", &cases, |m, d, _, (q, qd, qdd, _), _| {
        armdyn::rnea(m, d, q, qd, qdd, Friction::None).unwrap()[0]
    });
    bench_alg(c, "crba", &cases, |m, d, _, (q, ..), _| armdyn::crba(m, d, q).unwrap()[(0, 0)]);
    bench_alg(c, "coriolis", &cases, |m, d, _, (q, qd, ..), _| {
        armdyn::coriolis(m, d, q, qd).unwrap()[(0, 0)]
    });
    bench_alg(c, "gravity", &cases, |m, d, _, (q, ..), _| armdyn::gravity(m, d, q).unwrap()[0]);
    bench_alg(c, "bias", &cases, |m, d, _, (q, qd, ..), _| armdyn::bias(m, d, q, qd).unwrap()[0]);
    bench_alg(c, "aba", &cases, |m, d, _, (q, qd, _, tau), _| {
        armdyn::aba(m, d, q, qd, tau, Friction::None).unwrap()[0]
    });
    bench_alg(c, "forward_dynamics_cholesky", &cases, |m, d, _, (q, qd, _, tau), _| {
        armdyn::algorithms::cholesky::forward_dynamics_cholesky(m, d, q, qd, tau, Friction::None).unwrap()[0]
    });
    bench_alg(c, "forward_kinematics", &cases, |m, d, _, (q, ..), _| {
        armdyn::forward_kinematics(m, d, q).unwrap();
        d.o_m_i[m.nv() - 1].trans[0]
    });
    // Forward kinematics plus the tip frame's Jacobian (Pinocchio's computeFrameJacobian).
    bench_alg(c, "frame_jacobian", &cases, |m, d, _, (q, ..), tip| {
        armdyn::frame_jacobian(m, d, q, tip, ReferenceFrame::LocalWorldAligned).unwrap()[(0, 0)]
    });
    // The analytical derivatives (Pinocchio's computeRNEADerivatives, computeABADerivatives,
    // computeGeneralizedGravityDerivatives).
    bench_alg(c, "rnea_derivatives", &cases, |m, d, dv, (q, qd, qdd, _), _| {
        armdyn::rnea_derivatives(m, d, dv, q, qd, qdd, Friction::None).unwrap().dtau_dq[(0, 0)]
    });
    bench_alg(c, "aba_derivatives", &cases, |m, d, dv, (q, qd, _, tau), _| {
        armdyn::aba_derivatives(m, d, dv, q, qd, tau, Friction::None).unwrap().dqdd_dq[(0, 0)]
    });
    bench_alg(c, "gravity_derivatives", &cases, |m, d, dv, (q, ..), _| {
        armdyn::gravity_derivatives(m, d, dv, q).unwrap()[(0, 0)]
    });
    bench_rk4_step(c, &cases);
    bench_batches(c, &cases);
}

/// `kernel::fill` over all of a case's states, on the f64 path (`batch_f64/…`) and in SIMD
/// lanes (`batch_lanes/…`), for RNEA, CRBA, ABA and the gravity torque. One iteration is the
/// whole batch of `STATES` states.
fn bench_batches(c: &mut Criterion, cases: &[Case]) {
    use armdyn::batch::kernel::{
        fill, ForwardDynamics, GravityTorque, InverseDynamics, Kernel, MassMatrix, Path,
    };
    fn one<K: Kernel>(c: &mut Criterion, alg: &str, kernel: K, cases: &[Case], pick: &[usize]) {
        for (path, prefix) in [(Path::Scalar, "batch_f64"), (Path::Lanes, "batch_lanes")] {
            let mut group = c.benchmark_group(format!("{prefix}/{alg}"));
            for case in cases {
                let cat = |i: usize| -> Vec<f64> {
                    case.states.iter().flat_map(|s| [&s.0, &s.1, &s.2, &s.3][i].iter().copied()).collect()
                };
                let inputs: Vec<Vec<f64>> = pick.iter().map(|&i| cat(i)).collect();
                let x: Vec<&[f64]> = inputs.iter().map(|v| &v[..]).collect();
                let mut out = vec![0.0; case.states.len() * kernel.width(&case.model)];
                group.bench_function(BenchmarkId::from_parameter(&case.label), |b| {
                    b.iter(|| {
                        fill(&case.model, &kernel, black_box(&x), &mut out, path).expect("a batch");
                        out[0]
                    })
                });
            }
            group.finish();
        }
    }
    one(c, "rnea", InverseDynamics(Friction::None), cases, &[0, 1, 2]);
    one(c, "crba", MassMatrix, cases, &[0]);
    one(c, "aba", ForwardDynamics(Friction::None), cases, &[0, 1, 3]);
    one(c, "gravity", GravityTorque, cases, &[0]);
}

/// One step of the simulator (classic RK4, Δt = 1 ms, zero torque, the model's friction, joint
/// limits and divergence guard on): four forward-dynamics evaluations and the state update, as
/// `armdyn bench` reports `rk4_step`. The passive run falls from rest at the case's first q
/// (the random velocities of the states make the light 30-link chain too fast for a 1 ms step)
/// and is restarted every 10 s of simulated time.
fn bench_rk4_step(c: &mut Criterion, cases: &[Case]) {
    use armdyn::simulate::{Input, Integrator, Settings, Simulator};
    let settings = Settings { integrator: Integrator::Rk4, dt: 1e-3, ..Settings::default() };
    let mut group = c.benchmark_group("rk4_step");
    for case in cases {
        let (q0, qd0) = (&case.states[0].0, vec![0.0; case.model.nv()]);
        let start =
            || Simulator::new(&case.model, settings.clone(), Input::Zero, q0, &qd0).expect("a simulator");
        let mut sim = start();
        let mut steps = 0u64;
        group.bench_function(BenchmarkId::from_parameter(&case.label), |b| {
            b.iter(|| {
                steps += 1;
                if steps == 10_000 {
                    steps = 1;
                    sim = start();
                }
                sim.advance_to(black_box(steps as f64 * settings.dt)).expect("a passive step");
                sim.q()[0]
            })
        });
    }
    group.finish();
}

criterion_group!(dynamics, benches);
criterion_main!(dynamics);
