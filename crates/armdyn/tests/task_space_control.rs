//! The task-space controller (`simulate::task_space`): the Panda's hand driven to a reachable
//! pose from a distant start converges without touching a joint limit; it follows a circle
//! while the posture moves the elbow in the null space; the null-space torque changes nothing
//! at the hand; every integrator (implicit Euler with the law's own derivatives) runs it; the
//! rotation error is the log map; bad settings and pose tables are errors naming the culprit.

use armdyn::simulate::task_space::{rotation_vector, PoseTarget, PoseTrajectory, TaskSpaceController};
use armdyn::simulate::{Controller, Input, Integrator, Settings, Simulator};
use armdyn::spatial::{axis_angle, Se3, Vec3};
use armdyn::*;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

mod common;
use common::panda_hand::{self, controller};

/// The Panda's "ready" posture: the hand at (0.307, 0, 0.487) pointing down.
const READY: [f64; 7] = [0.0, -FRAC_PI_4, 0.0, -3.0 * FRAC_PI_4, 0.0, FRAC_PI_2, FRAC_PI_4];

fn pose_at(model: &Model, frame: &TaskFrame, q: &[f64]) -> Se3 {
    let mut data = Data::new(model);
    forward_kinematics(model, &mut data, q).unwrap();
    frame.placement(&data)
}

/// What [`run`] measures: the largest pose errors (m, rad) after the settling time, the final
/// ones, the smallest distance of any joint to its limits, the stats, the final q.
type Outcome = ((f64, f64), (f64, f64), f64, simulate::Stats, Vec<f64>);

/// Runs the controller for `duration` (errors counted from `settle` s on).
fn run(
    model: &Model,
    c: &TaskSpaceController,
    q0: &[f64],
    integrator: Integrator,
    (duration, settle): (f64, f64),
) -> Outcome {
    let input = Input::Controller(Controller::TaskSpace(Box::new(c.clone())));
    let settings = Settings { integrator, ..Settings::default() };
    let mut sim = Simulator::new(model, settings, input, q0, &vec![0.0; model.nv()]).unwrap();
    let mut data = Data::new(model);
    let (mut worst, mut last, mut margin) = ((0.0f64, 0.0f64), (0.0, 0.0), f64::INFINITY);
    let mut q_end = Vec::new();
    let stats = sim
        .run(duration, |s| -> Result<()> {
            for (k, j) in model.joints().iter().enumerate() {
                let (lo, hi) = (j.limits.lower.unwrap(), j.limits.upper.unwrap());
                margin = margin.min((s.q[k] - lo).min(hi - s.q[k]));
            }
            last = c.pose_error(model, &mut data, s.t, s.q)?;
            if s.t >= settle {
                worst = (worst.0.max(last.0), worst.1.max(last.1));
            }
            q_end = s.q.to_vec();
            Ok(())
        })
        .unwrap();
    (worst, last, margin, stats, q_end)
}

#[test]
fn converges_on_a_reachable_pose_from_a_distant_start_within_the_joint_limits() {
    let (model, hand) = panda_hand::model();
    // the target: the hand's pose at a far posture (0.58 m and 100° away from the start)
    let far = [1.2, 0.3, -0.4, -1.6, 0.5, 2.2, -0.3];
    let target = pose_at(&model, &hand, &far);
    let start = pose_at(&model, &hand, &READY);
    assert!((target.trans - start.trans).norm() > 0.5);
    assert!(rotation_vector(&(target.rot * start.rot.transpose())).norm() > 1.5);
    let c = controller(hand, PoseTarget::Fixed(target), &READY);
    let ((e_pos, e_rot), (f_pos, f_rot), margin, stats, _) =
        run(&model, &c, &READY, Integrator::Rk4, (4.0, 2.0));
    // to the steady-state error of the damping δ = 1e-3 (about 5e-7 m here; it scales as δ²)
    assert!(e_pos < 2e-6 && e_rot < 2e-6, "after 2 s: {e_pos:e} m, {e_rot:e} rad");
    assert!(f_pos < 1e-6 && f_rot < 1e-6, "at 4 s: {f_pos:e} m, {f_rot:e} rad");
    // no joint touched its limits: no stop, no joint held, half a radian to spare
    assert_eq!((stats.limit_stops, stats.held_evaluations), (0, 0), "{stats:?}");
    assert!(margin > 0.5, "closest approach to a limit: {margin} rad");
}

#[test]
fn follows_a_circle_while_the_posture_moves_the_elbow_in_the_null_space() {
    let (model, hand) = panda_hand::model();
    let path = PoseTrajectory::from_csv_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/panda_circle.csv"
    ))
    .unwrap();
    assert_eq!(path.span(), (0.0, 5.0));
    let mut posture = READY;
    posture[2] = 0.8;
    let c = controller(hand, PoseTarget::Path(path), &posture);
    let ((e_pos, e_rot), _, margin, stats, q) = run(&model, &c, &READY, Integrator::Rk4, (5.0, 0.0));
    assert!(e_pos < 1e-5 && e_rot < 1e-5, "tracking error {e_pos:e} m, {e_rot:e} rad");
    assert_eq!((stats.limit_stops, stats.held_evaluations), (0, 0), "{stats:?}");
    assert!(margin > 0.1, "{margin}");
    // the elbow (joint 3) moved by the posture, not by the path: without it, it stays nearer 0
    let c0 = controller(hand, c.target.clone(), &READY);
    let (.., q0) = run(&model, &c0, &READY, Integrator::Rk4, (5.0, 0.0));
    assert!(q[2] - q0[2] > 0.2, "joint 3 at the end: {} with the posture, {} without", q[2], q0[2]);
}

#[test]
fn the_null_space_torque_changes_nothing_at_the_hand() {
    // τ = Jᵀ F + Nᵀ τ_0: the hand's acceleration does not depend on τ_0 (J M⁻¹ Nᵀ = 0), here
    // through the forward dynamics of two controllers that differ in their posture only
    let (model, hand) = panda_hand::model();
    let q = [0.3, -0.5, 0.2, -2.0, 0.4, 1.8, 0.1];
    let qd = [0.2, -0.1, 0.3, 0.1, -0.2, 0.4, 0.1];
    let target = PoseTarget::Fixed(pose_at(&model, &hand, &READY));
    let mut accel = Vec::new();
    for posture in [READY, [1.0, 0.2, -1.0, -1.5, 1.0, 1.0, -1.0]] {
        let mut c = controller(hand, target.clone(), &posture);
        c.damping = 1e-9;
        let input = Input::Controller(Controller::TaskSpace(Box::new(c)));
        let settings = Settings { friction: Friction::None, ..Settings::default() };
        let mut sim = Simulator::new(&model, settings, input, &q, &qd).unwrap();
        let tau = sim.sample().unwrap().tau.to_vec();
        let mut data = Data::new(&model);
        let qdd = aba(&model, &mut data, &q, &qd, &tau, Friction::None).unwrap().clone();
        let a = frame_classical_acceleration(
            &model,
            &mut data,
            &q,
            &qd,
            qdd.as_slice(),
            &hand,
            ReferenceFrame::LocalWorldAligned,
        )
        .unwrap();
        accel.push((a, tau));
    }
    let (a, b) = (&accel[0], &accel[1]);
    assert!((a.1[0] - b.1[0]).abs() > 1.0, "the postures differ in torque: {:?} vs {:?}", a.1, b.1);
    let d = (a.0.w - b.0.w).norm() + (a.0.v - b.0.v).norm();
    assert!(d < 1e-8, "the hand's acceleration changed by {d:e}");
}

#[test]
fn every_integrator_runs_the_controller() {
    let (model, hand) = panda_hand::model();
    let target = Se3::new(pose_at(&model, &hand, &READY).rot, Vec3::new(0.4, 0.2, 0.4));
    let c = controller(hand, PoseTarget::Fixed(target), &READY);
    for integrator in Integrator::ALL {
        let ((e_pos, e_rot), ..) = run(&model, &c, &READY, integrator, (3.0, 2.5));
        // implicit Euler (first order, Δt = 1 ms) converges too, the law's Jacobian by differences
        assert!(e_pos < 1e-4 && e_rot < 1e-4, "{}: {e_pos:e} m, {e_rot:e} rad", integrator.name());
    }
}

#[test]
fn the_rotation_error_is_the_log_map() {
    let mut rng = testing::SplitMix64::new(3);
    for _ in 0..200 {
        let axis = rng.unit_vector();
        let angle = rng.uniform(0.0, std::f64::consts::PI);
        let r = axis_angle(&axis, angle);
        let v = rotation_vector(&r);
        assert!((v - axis * angle).norm() < 1e-10, "{axis:?} {angle}: {v:?}");
        // through a base rotation: log(R_d Rᵀ) for R = R_0, R_d = exp(v) R_0
        let r0 = rng.rotation();
        assert!((rotation_vector(&(r * r0 * r0.transpose())) - v).norm() < 1e-10);
    }
    // half a turn: the angle is π, the axis up to sign
    let half = rotation_vector(&axis_angle(&Vec3::new(0.0, 0.6, 0.8), std::f64::consts::PI));
    assert!(
        (half.norm() - std::f64::consts::PI).abs() < 1e-12
            && (half.normalize().dot(&Vec3::new(0.0, 0.6, 0.8)).abs() - 1.0).abs() < 1e-12
    );
}

#[test]
fn bad_settings_and_pose_tables_are_errors_naming_the_culprit() {
    let (model, hand) = panda_hand::model();
    let good = controller(hand, PoseTarget::Fixed(Se3::identity()), &READY);
    let start = |c: TaskSpaceController| {
        Simulator::new(
            &model,
            Settings::default(),
            Input::Controller(Controller::TaskSpace(Box::new(c))),
            &READY,
            &[0.0; 7],
        )
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default()
    };
    let cases: Vec<(TaskSpaceController, &str)> = vec![
        (TaskSpaceController { posture: vec![0.0; 6], ..good.clone() }, "posture has 6 entries"),
        (TaskSpaceController { damping: 0.0, ..good.clone() }, "osim damping = 0 must be finite and > 0"),
        (TaskSpaceController { kp: [1.0, 1.0, f64::NAN, 1.0, 1.0, 1.0], ..good.clone() }, "task kp = NaN"),
        (TaskSpaceController { kd: [-1.0; 6], ..good.clone() }, "task kd = -1"),
        (TaskSpaceController { posture_kd: vec![f64::INFINITY; 7], ..good.clone() }, "posture kd[0] = inf"),
    ];
    for (c, needle) in cases {
        let message = start(c);
        assert!(message.contains(needle), "{message:?} should contain {needle:?}");
    }
    // a frame handle of a model with more frames (TALOS's arm: 26, the Panda: 18)
    let big = load_model("talos_left_arm").unwrap();
    let e = start(TaskSpaceController { frame: TaskFrame::of_frame(&big, 25).unwrap(), ..good });
    assert!(e.contains("frame handle 25 is not one of this model's (18 frames)"), "{e}");
    for (csv, needle) in [
        ("t,x,y,z\n0,1,2,3\n", ":1: the header must be t,x,y,z,qw,qx,qy,qz"),
        ("t,x,y,z,qw,qx,qy,qz\n0,1,2,3,1,0,0,0\n", "at least two rows"),
        (
            "t,x,y,z,qw,qx,qy,qz\n0,1,2,3,1,0,0,0\n0,1,2,3,1,0,0,0\n",
            ":3: time 0 is not after the previous time 0",
        ),
        (
            "t,x,y,z,qw,qx,qy,qz\n0,1,2,3,2,0,0,0\n1,1,2,3,1,0,0,0\n",
            ":2: the quaternion (qw, qx, qy, qz) has length 2",
        ),
        (
            "t,x,y,z,qw,qx,qy,qz\n0,1,2,nan,1,0,0,0\n1,1,2,3,1,0,0,0\n",
            ":2: column 'z': 'nan' is not a finite number",
        ),
        ("t,x,y,z,qw,qx,qy,qz\n0,1,2,3,1,0,0\n", ":2: 7 fields, but the header has 8"),
        ("", "the file is empty"),
    ] {
        let e = PoseTrajectory::from_csv(csv, "poses.csv").unwrap_err().to_string();
        assert!(e.contains(needle) && e.starts_with("poses.csv"), "{e:?} should contain {needle:?}");
    }
    let e = PoseTrajectory::from_csv_file("/no/such/poses.csv").unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e}");
}
