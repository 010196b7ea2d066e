//! Criterion benchmarks of the task-space algorithms, ns per call on seeded random states, on
//! the frame of the last moving joint in LOCAL_WORLD_ALIGNED as Pinocchio's harness times them
//! (`armdyn bench --algs osim_inverse,classical_acceleration,jacobian_time_variation` is the
//! side-by-side comparison): Λ⁻¹ of the 6-D frame (`osim_inverse`), the classical acceleration
//! (`classical_acceleration`), J̇ (`jacobian_time_variation`), the kinematic Hessian, the whole
//! operational-space set (Λ, μ, p, J̄, N), and the SIMD batch kernels (`task_batch_f64/…`,
//! `task_batch_lanes/…`: one `kernel::fill` over `STATES` states).
//!
//! ```text
//! cargo bench -p armdyn --bench task_space
//! cargo bench -p armdyn --bench task_space -- osim_inverse/panda
//! ```

use armdyn::batch::kernel::{fill, Kernel, Path};
use armdyn::batch::task_kernel::{FrameClassicalAcceleration, FrameJacobianDot};
use armdyn::testing::{random_state, SplitMix64};
use armdyn::*;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use std::hint::black_box;

/// States each benchmark cycles through.
const STATES: usize = 256;

const URDF_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/robots");
const URDFS: [(&str, &str); 3] =
    [("panda", "panda_fixed_fingers.urdf"), ("ur5", "ur5_robot.urdf"), ("kinova", "kinova.urdf")];
const LWA: ReferenceFrame = ReferenceFrame::LocalWorldAligned;

/// One input state `(q, q̇, q̈, τ)`, as `random_state` returns it.
type State = (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>);

struct Case {
    label: &'static str,
    model: Model,
    tip: TaskFrame,
    states: Vec<State>,
}

fn cases() -> Vec<Case> {
    URDFS
        .iter()
        .map(|(label, file)| {
            let model = load_model(&format!("{URDF_DIR}/{file}")).expect("a reference arm loads");
            let tip = TaskFrame::of_joint(&model, model.nv() - 1).expect("a moving joint");
            let mut rng = SplitMix64::new(1);
            let states = (0..STATES).map(|_| random_state(&model, &mut rng)).collect();
            Case { label, model, tip, states }
        })
        .collect()
}

fn benches(c: &mut Criterion) {
    let cases = cases();
    group(
        c,
        "osim_inverse",
        &cases,
        |m| OperationalSpace::new(m, Task::Pose),
        |case, data, osim, (q, ..)| {
            osim_inertia_inverse(&case.model, data, osim, q, &case.tip, LWA).unwrap()[(0, 0)]
        },
    );
    group(
        c,
        "classical_acceleration",
        &cases,
        |_| (),
        |case, data, _, (q, qd, qdd, _)| {
            frame_classical_acceleration(&case.model, data, q, qd, qdd, &case.tip, LWA).unwrap().v.x
        },
    );
    group(c, "jacobian_time_variation", &cases, FrameJacobians::new, |case, data, jac, (q, qd, ..)| {
        frame_jacobian_time_variation(&case.model, data, jac, q, qd, &case.tip, LWA).unwrap()[(3, 0)]
    });
    group(c, "kinematic_hessian", &cases, KinematicHessian::new, |case, data, h, (q, ..)| {
        kinematic_hessian(&case.model, data, h, q, &case.tip, LWA).unwrap().get(3, 0, 1)
    });
    let damped = |m: &Model| {
        let mut osim = OperationalSpace::new(m, Task::Pose);
        osim.set_damping(1e-3).unwrap();
        osim
    };
    group(c, "operational_space", &cases, damped, |case, data, osim, (q, qd, ..)| {
        operational_space(&case.model, data, osim, q, qd, &case.tip, LWA).unwrap().mu[0]
    });
    bench_batches(c, &cases);
}

/// One benchmark group: `call` on each case, on the states in turn, with a `Data` and the
/// workspace that `workspace` makes for the case's model.
fn group<W>(
    c: &mut Criterion,
    name: &str,
    cases: &[Case],
    workspace: impl Fn(&Model) -> W,
    mut call: impl FnMut(&Case, &mut Data, &mut W, &State) -> f64,
) {
    let mut group = c.benchmark_group(name);
    for case in cases {
        let (mut data, mut ws) = (Data::new(&case.model), workspace(&case.model));
        let mut k = 0;
        group.bench_function(BenchmarkId::from_parameter(case.label), |b| {
            b.iter(|| {
                k = (k + 1) % STATES;
                black_box(call(case, &mut data, &mut ws, black_box(&case.states[k])))
            })
        });
    }
    group.finish();
}

/// One `kernel::fill` over every state of a case, on the f64 path and in SIMD lanes.
fn bench_batches(c: &mut Criterion, cases: &[Case]) {
    fn one<K: Kernel>(c: &mut Criterion, alg: &str, case: &Case, kernel: K, inputs: &[&[f64]]) {
        let mut out = vec![0.0; STATES * kernel.width(&case.model)];
        for (prefix, path) in [("task_batch_f64", Path::Scalar), ("task_batch_lanes", Path::Lanes)] {
            c.bench_function(&format!("{prefix}/{alg}/{}", case.label), |b| {
                b.iter(|| fill(&case.model, &kernel, black_box(inputs), &mut out, path).unwrap())
            });
        }
    }
    for case in cases {
        let flat = |f: fn(&State) -> &Vec<f64>| -> Vec<f64> {
            case.states.iter().flat_map(|s| f(s).iter().copied()).collect()
        };
        let (q, qd, qdd) = (flat(|s| &s.0), flat(|s| &s.1), flat(|s| &s.2));
        one(c, "classical_acceleration", case, FrameClassicalAcceleration(case.tip, LWA), &[&q, &qd, &qdd]);
        one(c, "jacobian_time_variation", case, FrameJacobianDot(case.tip, LWA), &[&q, &qd]);
    }
}

criterion_group!(task_space, benches);
criterion_main!(task_space);
