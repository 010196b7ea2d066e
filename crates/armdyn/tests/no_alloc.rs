//! Zero heap allocations after `Data::new`: a counting global allocator (per thread, so the
//! test harness's other threads do not disturb the count) around every public algorithm, on
//! random trees with every joint kind and on a random chain.
//!
//! Unsafe code is needed (and allowed) here only to implement [`GlobalAlloc`] by forwarding to
//! [`System`].
#![allow(unsafe_code)]

use armdyn::{Data, Model};
use armdyn::{Derivatives, Friction, ReferenceFrame};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

mod hygiene;
use hygiene::{call, models_with_couplings, states, State, Workspace, ALGORITHMS};

thread_local! {
    /// Allocations (alloc, alloc_zeroed, realloc) made by the current thread.
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

/// The system allocator, counting this thread's allocations.
struct Counting;

fn count() {
    // `try_with`: the thread-local may already be gone while a thread shuts down.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        System.alloc(layout)
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        System.alloc_zeroed(layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        System.realloc(ptr, layout, new_size)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(Cell::get)
}

/// The allocations of the algorithm `name` over `inputs`, on a fresh workspace with its results
/// reserved (`reserve_all`: the first call must not allocate either); every call must succeed.
fn allocations_of(name: &str, model: &Model, inputs: &[State]) -> u64 {
    let mut data = Workspace::new(model);
    let before = allocations();
    for s in inputs {
        let out = call(name, model, &mut data, s);
        assert!(out.is_ok(), "{name} on {}: {:?}", model.name, out.err());
        std::hint::black_box(out.ok());
    }
    allocations() - before
}

#[test]
fn the_counter_sees_allocations() {
    let before = allocations();
    let v = std::hint::black_box(vec![1.0f64; 16]);
    assert_eq!(allocations() - before, 1, "a Vec allocation was not counted");
    drop(v);
}

#[test]
fn no_algorithm_allocates_after_data_new() {
    let mut failures = Vec::new();
    for model in models_with_couplings() {
        let inputs = states(&model, 7, 4);
        for name in ALGORITHMS {
            let n = allocations_of(name, &model, &inputs);
            if n > 0 {
                failures.push(format!("{name} on {} (nv = {}): {n} allocations", model.name, model.nv()));
            }
        }
    }
    assert!(failures.is_empty(), "algorithms that allocate after Data::new:\n{}", failures.join("\n"));
}

/// Models with joints of several degrees of freedom (free-flyer root, spherical, planar):
/// every algorithm of the table (the analytical derivatives included), the external-force
/// variants (their derivatives and hybrid dynamics too), the kinematic Hessian, J̇ and the
/// configuration operations allocate nothing after `Data::new` either.
#[test]
fn no_multi_dof_algorithm_allocates_after_data_new() {
    use armdyn::testing::{random_model, RandomModelOptions};
    for (n, seed) in [(1usize, 21u64), (5, 22), (12, 23)] {
        let model = random_model(&RandomModelOptions::multi_dof(n, seed)).unwrap();
        let inputs = states(&model, 7, 4);
        let fext = vec![
            armdyn::spatial::Force::new([0.1, 0.2, 0.3].into(), [1.0, -2.0, 0.5].into());
            model.joints().len()
        ];
        for name in ALGORITHMS {
            assert_eq!(allocations_of(name, &model, &inputs), 0, "{name} allocated on {}", model.name);
        }
        let mut data = Data::new(&model);
        data.reserve_all().unwrap();
        let mut derivatives = Derivatives::new(&model);
        derivatives.reserve_all().unwrap();
        let frame = armdyn::TaskFrame::of_joint(&model, model.joints().len() - 1).unwrap();
        let mut hess = armdyn::KinematicHessian::new(&model);
        let mut jac = armdyn::FrameJacobians::new(&model);
        let prescribed: Vec<bool> = (0..model.nv()).map(|k| k % 2 == 0).collect();
        let (mut q1, mut dv) = (vec![0.0; model.nq()], vec![0.0; model.nv()]);
        let mut centroidal = armdyn::Centroidal::new(&model);
        let before = allocations();
        for s in &inputs {
            let f = Friction::Full;
            let d = &mut derivatives;
            std::hint::black_box(
                armdyn::rnea_derivatives_with_forces(&model, &mut data, d, &s.q, &s.qd, &s.qdd, &fext, f)
                    .is_ok(),
            );
            std::hint::black_box(
                armdyn::aba_derivatives_with_forces(&model, &mut data, d, &s.q, &s.qd, &s.tau, &fext, f)
                    .is_ok(),
            );
            std::hint::black_box(
                armdyn::hybrid_dynamics_with_forces(
                    &model,
                    &mut data,
                    &s.q,
                    &s.qd,
                    &s.qdd,
                    &s.tau,
                    &prescribed,
                    &fext,
                )
                .is_ok(),
            );
            for rf in [ReferenceFrame::World, ReferenceFrame::Local] {
                std::hint::black_box(
                    armdyn::kinematic_hessian(&model, &mut data, &mut hess, &s.q, &frame, rf).is_ok(),
                );
                std::hint::black_box(
                    armdyn::frame_jacobian_time_variation(
                        &model, &mut data, &mut jac, &s.q, &s.qd, &frame, rf,
                    )
                    .is_ok(),
                );
            }
            std::hint::black_box(
                armdyn::rnea_with_forces(&model, &mut data, &s.q, &s.qd, &s.qdd, &fext, f).is_ok(),
            );
            std::hint::black_box(
                armdyn::aba_with_forces(&model, &mut data, &s.q, &s.qd, &s.tau, &fext, f).is_ok(),
            );
            std::hint::black_box(armdyn::center_of_mass(&model, &mut data, &s.q).is_ok());
            std::hint::black_box(armdyn::centroidal_map(&model, &mut data, &mut centroidal, &s.q).is_ok());
            std::hint::black_box(
                armdyn::centroidal_momentum(&model, &mut data, &mut centroidal, &s.q, &s.qd).is_ok(),
            );
            model.integrate(&s.q, &s.qd, &mut q1).unwrap();
            model.difference(&s.q, &q1, &mut dv).unwrap();
        }
        assert_eq!(
            allocations() - before,
            0,
            "the external forces, their derivatives, the Hessian, the centroidal quantities or the configuration operations allocated on {}",
            model.name
        );
    }
}

/// The joint-torque regressor allocates nothing after `Regressor::new` (its nv × 10·nv result
/// lives in its own workspace, not in `Data`).
#[test]
fn the_regressor_does_not_allocate_after_its_workspace_exists() {
    use armdyn::algorithms::regressor::{joint_torque_regressor, Regressor};
    for model in models_with_couplings() {
        let inputs = states(&model, 7, 4);
        let (mut data, mut reg) = (Data::new(&model), Regressor::new(&model));
        let before = allocations();
        for s in &inputs {
            let y = joint_torque_regressor(&model, &mut data, &mut reg, &s.q, &s.qd, &s.qdd);
            assert!(y.is_ok(), "{}: {:?}", model.name, y.err());
        }
        assert_eq!(allocations() - before, 0, "the regressor allocated on {}", model.name);
    }
}

/// The task-space algorithms allocate nothing after their workspaces exist (`Data` with its
/// results reserved, `FrameJacobians`, `KinematicHessian`, `OperationalSpace`, `Centroidal`), on
/// every frame reference, on models with coupled joints too (gravity compensation on the random
/// coupled tree), on the f64 path and on the lane path (Λ damped, so that no state is refused: an error allocates
/// the names its message gives, as every error does).
#[test]
fn the_task_space_algorithms_do_not_allocate_after_their_workspaces_exist() {
    use armdyn::scalar::{F64x, Lanes};
    use armdyn::*;
    for model in models_with_couplings() {
        let n = model.nv();
        let inputs = states(&model, 5, 4);
        let last = model.joints().len() - 1;
        let frames =
            [TaskFrame::of_joint(&model, last).unwrap(), TaskFrame::of_joint(&model, last / 2).unwrap()];
        let mut data = Data::new(&model);
        // M and its factor (Λ⁻¹ needs both) now, not on the first call
        data.reserve_all().unwrap();
        let mut jac = FrameJacobians::new(&model);
        let mut hess = KinematicHessian::new(&model);
        let mut pose = OperationalSpace::new(&model, Task::Pose);
        let mut position = OperationalSpace::new(&model, Task::Position);
        position.set_damping(0.05).unwrap();
        let mut damped = OperationalSpace::new(&model, Task::Pose);
        damped.set_damping(0.05).unwrap();
        let pack = |f: fn(&hygiene::State) -> &Vec<f64>| -> Vec<F64x> {
            (0..n).map(|j| Lanes::from_fn(|l| f(&inputs[l % inputs.len()])[j])).collect()
        };
        let (lq, lqd, lqdd) = (pack(|s| &s.q), pack(|s| &s.qd), pack(|s| &s.qdd));
        let mut lane_data = Data::<F64x>::with_scalar(&model);
        let mut lane_jac = FrameJacobians::<F64x>::with_scalar(&model);
        let mut lane_hess = KinematicHessian::<F64x>::with_scalar(&model);
        let mut centroidal = Centroidal::new(&model);
        let (mut tau_gc, mut forces) = (vec![0.0; n], vec![[0.0; 6]; model.nv_full()]);
        let before = allocations();
        for s in &inputs {
            for frame in &frames {
                for rf in [ReferenceFrame::World, ReferenceFrame::LocalWorldAligned, ReferenceFrame::Local] {
                    let (q, qd, qdd) = (&s.q, &s.qd, &s.qdd);
                    std::hint::black_box(frame_velocity(&model, &mut data, q, qd, frame, rf).unwrap());
                    std::hint::black_box(
                        frame_acceleration(&model, &mut data, q, qd, qdd, frame, rf).unwrap(),
                    );
                    std::hint::black_box(
                        frame_classical_acceleration(&model, &mut data, q, qd, qdd, frame, rf).unwrap(),
                    );
                    std::hint::black_box(
                        frame_bias_acceleration(&model, &mut data, q, qd, frame, rf).unwrap(),
                    );
                    std::hint::black_box(
                        frame_jacobian_time_variation(&model, &mut data, &mut jac, q, qd, frame, rf).is_ok(),
                    );
                    std::hint::black_box(
                        kinematic_hessian(&model, &mut data, &mut hess, q, frame, rf).is_ok(),
                    );
                    std::hint::black_box(
                        osim_inertia_inverse(&model, &mut data, &mut pose, q, frame, rf).is_ok(),
                    );
                    assert!(operational_space(&model, &mut data, &mut damped, q, qd, frame, rf).is_ok());
                    assert!(operational_space(&model, &mut data, &mut position, q, qd, frame, rf).is_ok());
                    std::hint::black_box(
                        frame_classical_acceleration(&model, &mut lane_data, &lq, &lqd, &lqdd, frame, rf)
                            .unwrap(),
                    );
                    std::hint::black_box(
                        frame_jacobian_time_variation(
                            &model,
                            &mut lane_data,
                            &mut lane_jac,
                            &lq,
                            &lqd,
                            frame,
                            rf,
                        )
                        .is_ok(),
                    );
                    std::hint::black_box(
                        kinematic_hessian(&model, &mut lane_data, &mut lane_hess, &lq, frame, rf).is_ok(),
                    );
                }
            }
            let (q, qd) = (&s.q, &s.qd);
            assert!(centroidal_map(&model, &mut data, &mut centroidal, q).is_ok());
            assert!(centroidal_momentum(&model, &mut data, &mut centroidal, q, qd).is_ok());
            let gc =
                algorithms::passive::gravity_compensation(&model, &mut data, q, &mut tau_gc, &mut forces);
            assert!(gc.is_ok());
            assert!(algorithms::passive::gravity_compensation_energy(&model, &mut data, q).is_ok());
        }
        assert_eq!(allocations() - before, 0, "a task-space algorithm allocated on {}", model.name);
    }
}

/// The lane path: every scalar-generic algorithm on `Data<F64x>` (L states per call) allocates
/// nothing after `Data::with_scalar` and `reserve_all`.
#[test]
fn the_lane_algorithms_do_not_allocate_after_their_workspace_exists() {
    use armdyn::scalar::{F64x, Lanes, LANES};
    for model in models_with_couplings() {
        let n = model.nv();
        let inputs = states(&model, 3, LANES);
        let pack = |f: fn(&hygiene::State) -> &Vec<f64>| -> Vec<F64x> {
            (0..n).map(|j| Lanes::from_fn(|l| f(&inputs[l])[j])).collect()
        };
        let (q, qd, qdd, tau) = (pack(|s| &s.q), pack(|s| &s.qd), pack(|s| &s.qdd), pack(|s| &s.tau));
        let mut d = Data::<F64x>::with_scalar(&model);
        d.reserve_all().unwrap();
        let before = allocations();
        for _ in 0..3 {
            std::hint::black_box(armdyn::rnea(&model, &mut d, &q, &qd, &qdd, Friction::None).is_ok());
            std::hint::black_box(armdyn::rnea(&model, &mut d, &q, &qd, &qdd, armdyn::Friction::Full).is_ok());
            std::hint::black_box(armdyn::crba(&model, &mut d, &q).is_ok());
            std::hint::black_box(armdyn::coriolis(&model, &mut d, &q, &qd).is_ok());
            std::hint::black_box(armdyn::gravity(&model, &mut d, &q).is_ok());
            std::hint::black_box(armdyn::bias(&model, &mut d, &q, &qd).is_ok());
            std::hint::black_box(armdyn::aba(&model, &mut d, &q, &qd, &tau, Friction::None).is_ok());
            std::hint::black_box(armdyn::aba(&model, &mut d, &q, &qd, &tau, armdyn::Friction::Full).is_ok());
            std::hint::black_box(armdyn::kinetic_energy(&model, &mut d, &q, &qd).is_ok());
            std::hint::black_box(armdyn::potential_energy(&model, &mut d, &q).is_ok());
            std::hint::black_box(armdyn::all_terms(&model, &mut d, &q, &qd).is_ok());
        }
        assert_eq!(allocations() - before, 0, "a lane algorithm allocated on {}", model.name);
    }
}

/// The batch functions allocate their small workspaces once per call, whatever the number of
/// states (the `Data` they keep between calls on a thread are made by the first call):
/// evaluating a lane group allocates nothing.
#[test]
fn a_batch_allocates_the_same_for_few_and_for_many_states() {
    use armdyn::batch::kernel::{fill, InverseDynamics, MassMatrix, Path};
    use armdyn::scalar::WIDE_LANES;
    for model in models_with_couplings() {
        let n = model.nv();
        let count = |states: usize| {
            let q = vec![0.1; states * n];
            let mut out = vec![0.0; states * n];
            let mut m = vec![0.0; states * n * n];
            let before = allocations();
            fill(&model, &InverseDynamics(armdyn::Friction::Full), &[&q, &q, &q], &mut out, Path::Lanes)
                .unwrap();
            fill(&model, &MassMatrix, &[&q], &mut m, Path::Lanes).unwrap();
            allocations() - before
        };
        // (a full group of each width: RNEA runs in groups of WIDE_LANES, CRBA of LANES)
        let first = count(WIDE_LANES);
        let (few, many) = (count(2 * WIDE_LANES), count(40 * WIDE_LANES));
        assert_eq!(few, many, "on {}", model.name);
        // the first call made the `Data` the later ones reused
        assert!(few < first, "on {}: {few} allocations per call, {first} on the first", model.name);
    }
}

/// `BatchSimulator::advance` allocates nothing while every simulation runs.
#[test]
fn the_batch_simulator_does_not_allocate_while_it_steps() {
    use armdyn::simulate::{BatchSimulator, Integrator, JointLimits, Settings};
    let model = armdyn::load_model("panda").unwrap();
    let settings = Settings {
        integrator: Integrator::Rk4,
        joint_limits: JointLimits::Ignore,
        dt: 1e-3,
        ..Settings::default()
    };
    let k = 13;
    let q0 = vec![0.2; k * 7];
    let mut sims = BatchSimulator::new(&model, settings.clone(), &q0, &vec![0.0; k * 7], None).unwrap();
    sims.advance(2);
    let before = allocations();
    sims.advance(50);
    assert_eq!(allocations() - before, 0);
    assert_eq!(sims.running(), k);
    // on the configuration manifold (solo12's free-flyer) too
    let model = armdyn::load_model("solo12").unwrap();
    let mut q0 = Vec::new();
    for _ in 0..k {
        q0.extend(model.neutral());
    }
    let qd0: Vec<f64> = (0..k * model.nv()).map(|i| 0.01 * (i % 7) as f64).collect();
    let mut sims = BatchSimulator::new(&model, settings, &q0, &qd0, None).unwrap();
    sims.advance(2);
    let before = allocations();
    sims.advance(50);
    assert_eq!(allocations() - before, 0, "the batch simulator on a floating base allocated");
    assert_eq!(sims.running(), k);
}
