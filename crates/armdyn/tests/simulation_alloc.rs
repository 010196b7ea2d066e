//! A simulation step performs no heap allocation after `Simulator::new`: a counting global
//! allocator (per thread, so parallel tests do not disturb each other) checks every integrator
//! and every kind of input.
#![allow(unsafe_code)]

use armdyn::builtin::parse_planar;
use armdyn::simulate::{
    Controller, Gains, Input, Integrator, Reference, Settings, Simulator, SplineReference, TorqueSeries,
    Wrench, WrenchSource,
};
use armdyn::Friction;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

mod common;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

// SAFETY: forwards to the system allocator; only counts.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        System.alloc(layout)
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
        System.realloc(ptr, layout, new_size)
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> u64 {
    ALLOCATIONS.with(|c| c.get())
}

#[test]
fn the_counter_counts() {
    let before = allocations();
    let v = std::hint::black_box(vec![1u8; 16]);
    assert!(allocations() > before && v.len() == 16);
}

#[test]
fn steps_and_samples_allocate_nothing() {
    let model = parse_planar("planar3:b=0.1,fc=0.05").unwrap().unwrap();
    let names = ["joint1", "joint2", "joint3"];
    let tau_csv =
        format!("t,{}\n0,1,2,3\n0.5,0,1,-1\n1,2,2,2\n", names.map(|j| format!("tau_{j}")).join(","));
    let q_csv = format!(
        "t,{}\n0,0,0,0\n0.3,0.2,0.1,0\n0.6,0.1,0.3,0.2\n1,0,0,0\n",
        names.map(|j| format!("q_{j}")).join(",")
    );
    let gains = Gains::uniform(3, 50.0, 10.0);
    let inputs = [
        Input::Zero,
        Input::Constant(vec![1.0, -1.0, 0.5]),
        Input::Series(TorqueSeries::from_csv(&tau_csv, "tau", &model).unwrap()),
        Input::Controller(Controller::Pd { gains: gains.clone(), setpoint: vec![0.1; 3] }),
        Input::Controller(Controller::PdGravity { gains: gains.clone(), setpoint: vec![0.1; 3] }),
        Input::Controller(Controller::ComputedTorque {
            gains: gains.clone(),
            reference: Reference::Sinusoid {
                offset: vec![0.0; 3],
                amplitude: vec![0.2; 3],
                frequency: vec![1.0; 3],
                phase: vec![0.0; 3],
            },
        }),
        Input::Controller(Controller::ComputedTorque {
            gains,
            reference: Reference::Spline(SplineReference::from_csv(&q_csv, "q", &model).unwrap()),
        }),
    ];
    for integrator in Integrator::ALL {
        for input in &inputs {
            let s = Settings {
                integrator,
                dt: 0.01,
                friction: Friction::Full,
                torque_limits: Some(vec![5.0; 3]),
                ..Settings::default()
            };
            let mut sim = Simulator::new(&model, s, input.clone(), &[0.3, -0.2, 0.1], &[0.0; 3]).unwrap();
            let before = allocations();
            let mut energy = 0.0;
            let stats = sim
                .run(0.5, |s| -> armdyn::Result<()> {
                    energy += s.energy();
                    Ok(())
                })
                .unwrap();
            sim.advance_to(0.7).unwrap();
            let allocated = allocations() - before;
            assert!(energy.is_finite() && stats.steps > 0);
            assert_eq!(allocated, 0, "{} with {input:?}: {allocated} allocations", integrator.name());
        }
    }
}

/// The joint limits allocate nothing either: the Panda released at the middle of its ranges
/// falls onto its limits (impacts) and rests on them (held by hybrid dynamics, joints released
/// where their limit would pull), with every integrator.
#[test]
fn joint_limit_stops_and_held_joints_allocate_nothing() {
    let model = armdyn::load_model("panda").unwrap();
    let q0: Vec<f64> =
        model.joints().iter().map(|j| 0.5 * (j.limits.lower.unwrap() + j.limits.upper.unwrap())).collect();
    for integrator in Integrator::ALL {
        let s = Settings { integrator, dt: 1e-3, ..Settings::default() };
        let mut sim = Simulator::new(&model, s, Input::Zero, &q0, &[0.0; 7]).unwrap();
        sim.advance_to(0.01).unwrap();
        let before = allocations();
        sim.advance_to(2.0).unwrap();
        let allocated = allocations() - before;
        let stats = sim.stats();
        assert!(stats.limit_stops > 0, "{}: {stats:?}", integrator.name());
        assert!(stats.held_evaluations > 0, "{}: {stats:?}", integrator.name());
        assert_eq!(allocated, 0, "{}: {allocated} allocations", integrator.name());
    }
}

/// A coupled MJCF gripper (its follower with a spring, gravity compensation, friction, a range
/// and actuators) driven by its actuators allocates nothing while it steps (RK4), onto its finger's
/// limit and resting there (the reduced M's factors of the held dynamics were reserved up front).
#[test]
fn a_coupled_gripper_with_passive_forces_and_actuators_allocates_nothing() {
    use armdyn::simulate::Controls;
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/mujoco/synthetic/gripper.xml");
    let model = armdyn::load_model(path).unwrap();
    assert!(model.is_coupled() && !model.springs().is_empty() && !model.gravity_compensation().is_empty());
    let key = model.keyframe("open").unwrap();
    // the allocations from 0.01 s to 0.2 s, and the run's statistics
    let run = |integrator, dt| {
        let s = Settings { integrator, dt, ..Settings::default() };
        let input = Input::Actuators(Controls::Constant(vec![0.0, 0.2, 0.01, 0.0]));
        let mut sim = Simulator::new(&model, s, input, &key.q, &key.qd).unwrap();
        sim.advance_to(0.01).unwrap();
        let before = allocations();
        sim.advance_to(0.2).unwrap();
        (allocations() - before, sim.stats())
    };
    let (allocated, stats) = run(Integrator::Rk4, 2e-4);
    // the left finger reaches its lower bound (its own, or the follower's mapped onto it) and rests there
    assert!(stats.limit_stops > 0 && stats.held_evaluations > 0, "{stats:?}");
    assert_eq!(allocated, 0);
    // implicit Euler too: the passive torques and their Jacobian on the Newton matrix
    let (allocated, _) = run(Integrator::ImplicitEuler, 1e-3);
    assert_eq!(allocated, 0, "implicit Euler on the coupled gripper allocated");
}

/// The task-space controller allocates nothing while it steps, with every integrator (implicit
/// Euler's finite-difference Jacobian of the law included), on a path and on a fixed pose.
#[test]
fn the_task_space_controller_allocates_nothing() {
    use armdyn::simulate::task_space::{PoseTarget, PoseTrajectory};
    let (model, hand) = common::panda_hand::model();
    let q0 = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
    let csv =
        "t,x,y,z,qw,qx,qy,qz\n0,0.307,0,0.487,0,1,0,0\n0.5,0.35,0.05,0.45,0,1,0,0\n1,0.3,0.1,0.5,0,1,0,0\n";
    for target in [
        PoseTarget::Path(PoseTrajectory::from_csv(csv, "path").unwrap()),
        PoseTarget::Fixed(armdyn::spatial::Se3::identity()),
    ] {
        let c = common::panda_hand::controller(hand, target, &q0);
        for integrator in Integrator::ALL {
            let s = Settings { integrator, dt: 1e-3, ..Settings::default() };
            let input = Input::Controller(Controller::TaskSpace(Box::new(c.clone())));
            let mut sim = Simulator::new(&model, s, input, &q0, &[0.0; 7]).unwrap();
            sim.advance_to(0.002).unwrap();
            let before = allocations();
            sim.run(0.05, |_| -> armdyn::Result<()> { Ok(()) }).unwrap();
            let allocated = allocations() - before;
            assert_eq!(allocated, 0, "{}: {allocated} allocations", integrator.name());
        }
    }
}

/// On the configuration manifold nothing allocates either: solo12 (a free-flyer) dropped with its
/// legs driven into their limits (stops and held joints on the one-axis joints) and a constant
/// wrench on a foot, with every integrator (implicit Euler's Newton on `q ⊕ Δt u` with J_v and
/// the wrench torques' ∂/∂q on the manifold included).
#[test]
fn the_manifold_simulator_allocates_nothing() {
    use armdyn::spatial::{Force, Vec3};
    let (model, q0, tau) = common::solo12_dropped_into_its_limits();
    let wrench = Wrench {
        frame: "FL_FOOT".into(),
        source: WrenchSource::Constant(Force::new(Vec3::new(0.0, 0.1, 0.0), Vec3::new(1.0, 0.0, 5.0))),
    };
    for integrator in Integrator::ALL {
        let s = Settings { integrator, dt: 1e-3, wrench: Some(wrench.clone()), ..Settings::default() };
        let mut sim =
            Simulator::new(&model, s, Input::Constant(tau.clone()), &q0, &vec![0.0; model.nv()]).unwrap();
        sim.advance_to(0.01).unwrap();
        let before = allocations();
        sim.run(0.5, |_| -> armdyn::Result<()> { Ok(()) }).unwrap();
        let allocated = allocations() - before;
        let stats = sim.stats();
        assert!(stats.limit_stops > 0 && stats.held_evaluations > 0, "{}: {stats:?}", integrator.name());
        assert_eq!(allocated, 0, "{}: {allocated} allocations", integrator.name());
    }
}

/// The controllers and actuators on the configuration manifold allocate nothing either: PD,
/// PD + gravity and computed torque on solo12 (the error `q* ⊖ q` into the work's buffer), and
/// MuJoCo Menagerie's Go2 driven by its motors from its keyframe, with the explicit integrators
/// and implicit Euler.
#[test]
fn controllers_and_actuators_on_the_manifold_allocate_nothing() {
    use armdyn::simulate::Controls;
    let model = armdyn::load_model("solo12").unwrap();
    let mut setpoint = model.neutral();
    setpoint[7..].iter_mut().enumerate().for_each(|(k, q)| *q = 0.1 * (k % 3) as f64);
    let gains = Gains::uniform(model.nv(), 2.0, 0.1);
    let controllers = [
        Controller::Pd { gains: gains.clone(), setpoint: setpoint.clone() },
        Controller::PdGravity { gains: gains.clone(), setpoint: setpoint.clone() },
        Controller::ComputedTorque { gains, reference: Reference::Setpoint(setpoint) },
    ];
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/mujoco/menagerie/unitree_go2/go2.xml");
    let go2 = armdyn::load_model(path).unwrap();
    let key = go2.keyframe("home").unwrap();
    for integrator in [Integrator::Euler, Integrator::Rk4, Integrator::Dopri5, Integrator::ImplicitEuler] {
        let s = Settings { integrator, dt: 1e-3, ..Settings::default() };
        for c in &controllers {
            let (q0, qd0) = (model.neutral(), vec![0.0; model.nv()]);
            let mut sim = Simulator::new(&model, s.clone(), Input::Controller(c.clone()), &q0, &qd0).unwrap();
            sim.advance_to(0.01).unwrap();
            let before = allocations();
            sim.run(0.1, |_| -> armdyn::Result<()> { Ok(()) }).unwrap();
            assert_eq!(allocations() - before, 0, "{}: {c:?}", integrator.name());
        }
        let input = Input::Actuators(Controls::Constant(key.ctrl.clone()));
        let mut sim = Simulator::new(&go2, s, input, &key.q, &key.qd).unwrap();
        sim.advance_to(0.01).unwrap();
        let before = allocations();
        sim.run(0.1, |_| -> armdyn::Result<()> { Ok(()) }).unwrap();
        assert_eq!(allocations() - before, 0, "{}: Go2's actuators", integrator.name());
    }
}
