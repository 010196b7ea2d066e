//! Implicit Euler on the configuration manifold (nq ≠ nv): `qᵗ⁺¹ = qᵗ ⊕ Δt q̇ᵗ⁺¹`, Newton on the
//! tangent-space Newton matrix `K = M + Δt ∂τ/∂q̇ + Δt² ∂τ/∂q J_v`.
//!
//! - a free body (free-flyer) and solo12 (free-flyer + 12 revolute joints) in zero gravity
//!   converge to RK4 with order one as Δt halves; quaternions stay unit;
//! - Newton converges in few iterations per step (quadratic: the exact J_v);
//! - a spherical pendulum (spherical joint) and a planar joint: the same order one;
//! - the joint-limit holds act on the one-axis joints of solo12;
//! - an external wrench (on a free body, on solo12's foot, on a one-axis arm) enters the step
//!   with its ∂/∂q: order one against RK4 with the same wrench, the energy balance closes.

use armdyn::model::{Inertial, JointKind, JointSpec, ModelBuilder};
use armdyn::simulate::{Input, Integrator, JointLimits, Settings, Simulator, Wrench, WrenchSource};
use armdyn::spatial::{Force, Mat3, Se3, Vec3};
use armdyn::Model;

mod common;
use common::free_run_settings as settings;

/// One body (2 kg, principal inertias 1, 2, 3 kg m² about its centre of mass at (0.1, 0, −0.2)
/// in its frame) on a joint of `kind` at the world; gravity `g`.
fn one_body(kind: JointKind, g: Vec3) -> Model {
    let mut b = ModelBuilder::new("one_body");
    let inertia = Mat3::from_diagonal(&Vec3::new(1.0, 2.0, 3.0));
    b.add_link("base", None);
    b.add_link("body", Some(Inertial { mass: 2.0, com: Vec3::new(0.1, 0.0, -0.2), inertia }));
    let mut j = JointSpec::new("ball", kind, "base", "body", Vec3::z());
    j.origin = Se3::from_translation(Vec3::new(0.0, 0.0, 1.0));
    b.add_joint(j);
    b.gravity(g);
    b.build().unwrap()
}

fn solo12_zero_gravity() -> Model {
    armdyn::load_model("solo12").unwrap().with_gravity(Vec3::zeros()).unwrap()
}

/// The end state of a run of `integrator` at step `dt` to time `t_end`, and the largest
/// deviation of any quaternion's norm from 1 at the samples.
fn run(
    model: &Model,
    integrator: Integrator,
    dt: f64,
    x0: (&[f64], &[f64]),
    input: &Input,
    t_end: f64,
    wrench: Option<&Wrench>,
) -> (Vec<f64>, Vec<f64>, f64, armdyn::simulate::Stats) {
    let s = Settings { wrench: wrench.cloned(), ..settings(integrator, dt) };
    let mut sim = Simulator::new(model, s, input.clone(), x0.0, x0.1).unwrap();
    let mut norm = 0.0f64;
    let stats = sim
        .run(t_end, |s| -> armdyn::Result<()> {
            for j in model
                .joints()
                .iter()
                .filter(|j| matches!(j.kind, JointKind::FreeFlyer | JointKind::Spherical))
            {
                let at = j.idx_q + if j.kind == JointKind::FreeFlyer { 3 } else { 0 };
                norm = norm.max((s.q[at..at + 4].iter().map(|x| x * x).sum::<f64>().sqrt() - 1.0).abs());
            }
            Ok(())
        })
        .unwrap();
    (sim.q().to_vec(), sim.qd().to_vec(), norm, stats)
}

/// The tangent distance `|(q ⊖ q_ref, q̇ − q̇_ref)|₂` of an end state to a reference.
fn distance(model: &Model, a: &(Vec<f64>, Vec<f64>), reference: &(Vec<f64>, Vec<f64>)) -> f64 {
    let mut d = vec![0.0; model.nv()];
    model.difference(&reference.0, &a.0, &mut d).unwrap();
    let dv: f64 = a.1.iter().zip(&reference.1).map(|(x, y)| (x - y).powi(2)).sum();
    (d.iter().map(|x| x * x).sum::<f64>() + dv).sqrt()
}

/// Order one against a fine RK4 run: the errors at Δt and Δt/2 and Δt/4 halve (log₂ ratio
/// within 0.15 of 1), quaternions unit within 1e-12, and Newton's iterations per step (the
/// evaluations over the steps) at most `iterations`. Returns the ratios and iterations.
fn check_order_one(
    model: &Model,
    x0: (&[f64], &[f64]),
    input: &Input,
    t_end: f64,
    dt: f64,
    iterations: f64,
    wrench: Option<&Wrench>,
) -> ([f64; 2], f64) {
    let fine = run(model, Integrator::Rk4, dt / 64.0, x0, input, t_end, wrench);
    let reference = (fine.0, fine.1);
    let mut errors = [0.0; 3];
    let mut worst = 0.0f64;
    for (k, e) in errors.iter_mut().enumerate() {
        let (q, v, norm, stats) =
            run(model, Integrator::ImplicitEuler, dt / f64::powi(2.0, k as i32), x0, input, t_end, wrench);
        assert!(norm <= 1e-12, "{}: quaternion norm off by {norm:e}", model.name);
        *e = distance(model, &(q, v), &reference);
        worst = worst.max(stats.evaluations as f64 / stats.steps as f64);
    }
    let ratios = [errors[0] / errors[1], errors[1] / errors[2]];
    for r in ratios {
        assert!((r.log2() - 1.0).abs() < 0.15, "{}: ratios {ratios:?} (errors {errors:?})", model.name);
    }
    assert!(worst <= iterations, "{}: {worst} Newton iterations per step", model.name);
    eprintln!("{}: error ratios {ratios:?}, errors {errors:?}, ≤ {worst} iterations per step", model.name);
    (ratios, worst)
}

/// A free body tumbling (2 rad/s about its intermediate axis and more) in zero gravity.
#[test]
fn a_free_body_converges_to_rk4_with_order_one() {
    let model = one_body(JointKind::FreeFlyer, Vec3::zeros());
    let q0 = model.neutral();
    let v0 = [0.3, -0.1, 0.2, 0.4, 2.0, -0.7];
    check_order_one(&model, (&q0, &v0), &Input::Constant([0.0; 6].to_vec()), 1.0, 4e-3, 3.0, None);
}

/// solo12 in zero gravity, its trunk spinning and its legs driven by constant torques.
#[test]
fn solo12_in_zero_gravity_converges_to_rk4_with_order_one() {
    let model = solo12_zero_gravity();
    let mut q0 = model.neutral();
    q0[2] = 0.5;
    let v0: Vec<f64> =
        (0..model.nv()).map(|k| if k < 6 { 0.5 * ((k as f64) * 0.7).sin() } else { 0.0 }).collect();
    let tau: Vec<f64> =
        (0..model.nv()).map(|k| if k < 6 { 0.0 } else { 0.01 * ((k % 3) as f64 - 1.0) }).collect();
    check_order_one(&model, (&q0, &v0), &Input::Constant(tau.clone()), 0.5, 1e-3, 3.0, None);
}

/// A spherical pendulum (SO(3)) and a body on a planar joint (SE(2)) under gravity.
#[test]
fn spherical_and_planar_joints_converge_with_order_one() {
    let g = Vec3::new(0.0, 0.0, -9.81);
    let ball = one_body(JointKind::Spherical, g);
    let q0 = ball.neutral();
    check_order_one(
        &ball,
        (&q0, &[1.0, -0.5, 2.0]),
        &Input::Constant([0.0; 3].to_vec()),
        1.0,
        4e-3,
        3.0,
        None,
    );
    let planar = one_body(JointKind::Planar, g);
    let q0 = planar.neutral();
    check_order_one(
        &planar,
        (&q0, &[0.4, -0.3, 3.0]),
        &Input::Constant([0.1, 0.0, 0.2].to_vec()),
        1.0,
        4e-3,
        3.0,
        None,
    );
}

/// solo12 dropped in gravity with its legs driven into their limits: the one-axis joints stop
/// and are held (never past a limit, exactly), Newton takes few iterations, and the centre of
/// mass falls freely to the method's first order: nothing but gravity acts on the whole robot
/// (the stops' impulses are internal), so its distance to `c₀ − ½ g t²` shrinks with Δt
/// (measured 2.0e-2 m at 1 ms, 1.5e-3 m at 0.1 ms: the light legs swing hard; bound: a tenth
/// of Δt's error within 20 %).
#[test]
fn implicit_euler_holds_one_axis_joints_on_their_limits_on_a_floating_base() {
    let (model, q0, tau) = common::solo12_dropped_into_its_limits();
    let mut data = armdyn::Data::new(&model);
    let c0 = armdyn::center_of_mass(&model, &mut data, &q0).unwrap();
    let mut fall = |dt: f64| {
        let s =
            Settings { joint_limits: JointLimits::InelasticStop, ..settings(Integrator::ImplicitEuler, dt) };
        let mut sim =
            Simulator::new(&model, s, Input::Constant(tau.clone()), &q0, &vec![0.0; model.nv()]).unwrap();
        let (mut outside, mut fall) = (0.0f64, 0.0f64);
        sim.run(0.3, |s| -> armdyn::Result<()> {
            for j in model.joints().iter().filter(|j| j.kind.nq() == 1) {
                let x = s.q[j.idx_q];
                let (lo, hi) =
                    (j.limits.lower.unwrap_or(f64::NEG_INFINITY), j.limits.upper.unwrap_or(f64::INFINITY));
                outside = outside.max(lo - x).max(x - hi);
            }
            let c = armdyn::center_of_mass(&model, &mut data, s.q).unwrap();
            fall = fall.max((c - (c0 - Vec3::z() * (0.5 * 9.81 * s.t * s.t))).norm());
            Ok(())
        })
        .unwrap();
        let stats = sim.stats();
        assert!(outside <= 0.0, "a joint {outside:e} past its limit");
        assert!(stats.limit_stops > 0 && stats.held_evaluations > 0, "{stats:?}");
        assert!(stats.evaluations <= 4 * stats.steps, "{stats:?}");
        eprintln!("Δt {dt}: centre of mass off free fall by {fall:e} m; {stats:?}");
        fall
    };
    let (coarse, fine) = (fall(1e-3), fall(1e-4));
    assert!(fine < 0.12 * coarse, "centre of mass off free fall by {coarse:e} m, then {fine:e} m");
}

/// At long steps J_v matters (`Δt |ω|` ≈ 0.5): a spherical pendulum spinning at 8 rad/s under
/// gravity, 50 ms steps. With the exact Newton matrix the iterations stay few per step (measured
/// 3.55 on average; with J_v replaced by the identity Newton converges only linearly: 4.35).
#[test]
fn newton_stays_quadratic_at_long_steps_on_so3() {
    let ball = one_body(JointKind::Spherical, Vec3::new(0.0, 0.0, -9.81));
    let q0 = ball.neutral();
    let mut sim =
        Simulator::new(&ball, settings(Integrator::ImplicitEuler, 0.05), Input::Zero, &q0, &[3.0, -2.0, 8.0])
            .unwrap();
    sim.advance_to(2.0).unwrap();
    let stats = sim.stats();
    let per_step = stats.evaluations as f64 / stats.steps as f64;
    eprintln!("{per_step} Newton iterations per step ({stats:?})");
    assert!(per_step <= 3.8, "{per_step} Newton iterations per step ({stats:?})");
}

/// A wrench in world axes: `(f, n)`.
fn wrench(frame: &str, f: [f64; 3], n: [f64; 3]) -> Wrench {
    let force = Force::new(Vec3::from(n), Vec3::from(f));
    Wrench { frame: frame.into(), source: WrenchSource::Constant(force) }
}

/// A constant wrench drives the free body, solo12 (on a foot, zero gravity) and the UR5 (on its
/// tool, a one-axis model): implicit Euler converges to RK4 with the same wrench at order one
/// (before, implicit Euler left the wrench out: its error did not shrink), and the energy balance
/// `E(t) − E(0) = W_τ − W_f` closes to the method's first order (its power in W_τ).
#[test]
fn an_external_wrench_enters_the_implicit_step() {
    let body = one_body(JointKind::FreeFlyer, Vec3::zeros());
    let q0 = body.neutral();
    let w = wrench("body", [0.5, -1.0, 2.0], [0.3, 0.0, -0.4]);
    check_order_one(
        &body,
        (&q0, &[0.3, -0.1, 0.2, 0.4, 2.0, -0.7]),
        &Input::Constant([0.0; 6].to_vec()),
        1.0,
        4e-3,
        3.0,
        Some(&w),
    );
    let solo = solo12_zero_gravity();
    let mut q0 = solo.neutral();
    q0[2] = 0.5;
    let w = wrench("FL_FOOT", [0.0, 0.1, 0.0], [0.02, 0.0, 0.05]);
    check_order_one(&solo, (&q0, &[0.0; 18]), &Input::Constant([0.0; 18].to_vec()), 0.5, 1e-3, 3.0, Some(&w));
    let ur5 = armdyn::load_model("ur5").unwrap();
    let q0 = [0.0, -1.0, 1.0, 0.0, 0.5, 0.0];
    let w = wrench("tool0", [5.0, 0.0, -3.0], [0.0, 1.0, 0.0]);
    check_order_one(&ur5, (&q0, &[0.0; 6]), &Input::Constant([0.0; 6].to_vec()), 0.5, 2e-3, 3.0, Some(&w));
    // the energy balance with the wrench's work, at 1 ms and 0.5 ms: first order
    let balance = |dt: f64| {
        let s = Settings { wrench: Some(w.clone()), ..settings(Integrator::ImplicitEuler, dt) };
        let mut sim = Simulator::new(&ur5, s, Input::Zero, &q0, &[0.0; 6]).unwrap();
        let (mut e0, mut worst, mut work) = (None, 0.0f64, 0.0f64);
        sim.run(0.5, |s| -> armdyn::Result<()> {
            let e0 = *e0.get_or_insert(s.energy());
            worst = worst.max((s.energy() - e0 - (s.actuator_work - s.friction_work)).abs());
            work = work.max(s.actuator_work.abs());
            Ok(())
        })
        .unwrap();
        assert!(work > 1.0, "the wrench did {work} J");
        worst / work
    };
    let (coarse, fine) = (balance(1e-3), balance(5e-4));
    eprintln!("energy balance of the wrench's work: {coarse:e}, {fine:e}");
    assert!(fine < 0.6 * coarse && coarse < 0.1, "energy balance {coarse:e}, then {fine:e}");
}

/// Implicit Euler with the inputs that act through the one-axis joints of a floating model:
/// armdyn's own MJCF model of a free torso with a ball joint (`floating_actuated.xml`: position,
/// velocity, affine and motor actuators, a hinge spring and gravity compensation, all checked
/// against MuJoCo in `mjcf_floating.rs`) driven by its actuators from its `crouch` key under
/// gravity, and solo12 held by PD and by computed torque (base gains zero) to a bent-leg setpoint
/// in zero gravity. The
/// Newton matrix takes the actuators', the springs' and the gravity compensation's ∂/∂q at
/// `q ⊕ ±ε e_k`: both converge to RK4 with order one, in few iterations.
#[test]
fn actuators_springs_and_pd_on_a_floating_base_converge_with_order_one() {
    use armdyn::simulate::{Controller, Controls, Gains};
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/mujoco/synthetic/floating_actuated.xml");
    let model = armdyn::load_model(path).unwrap();
    assert!(!model.springs().is_empty() && !model.gravity_compensation().is_empty());
    let key = model.keyframe("crouch").unwrap();
    let input = Input::Actuators(Controls::Constant(key.ctrl.clone()));
    check_order_one(&model, (&key.q, &key.qd), &input, 0.1, 2.5e-4, 3.5, None);

    let solo = solo12_zero_gravity();
    let mut setpoint = solo.neutral();
    setpoint[7..].iter_mut().enumerate().for_each(|(k, q)| *q = [0.1, 0.8, -1.6][k % 3]);
    let n = solo.nv();
    let gains = Gains {
        kp: (0..n).map(|k| if k < 6 { 0.0 } else { 3.0 }).collect(),
        kd: (0..n).map(|k| if k < 6 { 0.0 } else { 0.2 }).collect(),
    };
    let pd = Input::Controller(Controller::Pd { gains: gains.clone(), setpoint: setpoint.clone() });
    let mut q0 = solo.neutral();
    q0[2] = 0.5;
    check_order_one(&solo, (&q0, &vec![0.0; n]), &pd, 0.5, 1e-3, 3.0, None);
    // computed torque to the setpoint (the error q* ⊖ q; base gains zero)
    let reference = armdyn::simulate::Reference::Setpoint(setpoint);
    let ct = Input::Controller(Controller::ComputedTorque { gains, reference });
    check_order_one(&solo, (&q0, &vec![0.0; n]), &ct, 0.5, 1e-3, 3.0, None);
}
