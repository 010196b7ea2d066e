//! The simulator with coupled joints: the state is the independent joints' (q, q̇), every other
//! joint follows exactly, the limits of a follower stop its primary, and the energy balance
//! closes.
//!
//! - the Panda's hand closing under a constant finger torque (panda_finger_joint2 = 1 ·
//!   panda_finger_joint1 + 0): both fingers at the same opening at every sample, driven onto
//!   their closed stop (0 m) and held there, within [0, 0.04] m throughout, the energy balance
//!   E − E₀ = W_τ − W_f − W_stops closed;
//! - random coupled trees (followers in other branches, negative multipliers) in gravity without
//!   friction or limits: energy conserved by RK4 (the reduced M, bias and g consistent);
//! - a follower's limits with a multiplier ≠ 1 and an offset: the follower stops on its own
//!   limit, its primary within the bounds that implies.

use armdyn::model::{Inertial, JointKind, JointSpec, ModelBuilder};
use armdyn::simulate::{Input, Integrator, JointLimits, Settings, Simulator};
use armdyn::spatial::{Mat3, Se3, Vec3};
use armdyn::testing::{random_model, random_state, RandomModelOptions, SplitMix64};
use armdyn::{load_model, Friction};

fn settings(integrator: Integrator, dt: f64, limits: JointLimits) -> Settings {
    Settings { integrator, dt, friction: Friction::Full, joint_limits: limits, ..Default::default() }
}

/// The Panda with its hand; the primary finger's (`panda_finger_joint1`) coordinate and rate
/// (idx_q, idx_v), and both fingers' coordinates in the full tree.
fn panda_with_hand() -> (armdyn::Model, (usize, usize), (usize, usize)) {
    let model = load_model("panda_with_hand").unwrap();
    let finger = model.joint_index("panda_finger_joint1").unwrap();
    let follower = model.joint_index("panda_finger_joint2").unwrap();
    let (iq, iv) = (model.joints()[finger].idx_q, model.joints()[finger].idx_v);
    let ((fq1, _), (fq2, _)) = (model.full_index(finger), model.full_index(follower));
    (model, (iq, iv), (fq1, fq2))
}

#[test]
fn the_panda_hand_closes_with_both_fingers_symmetric_and_its_energy_balance_closes() {
    let (model, (iq, iv), (fq1, fq2)) = panda_with_hand();
    assert_eq!(model.nv(), 8);
    // the arm at a typical pose, the hand open (4 cm per finger is its upper limit: 3 cm), closing
    // with 2 N on the primary finger's coordinate (each finger's own share through Gᵀ)
    let mut q0 = vec![0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8, 0.03];
    q0[iq] = 0.03;
    let v0 = vec![0.0; 8];
    let mut tau = vec![0.0; 8];
    tau[iv] = -2.0;
    let s = settings(Integrator::Rk4, 2.5e-4, JointLimits::InelasticStop);
    let mut sim = Simulator::new(&model, s, Input::Constant(tau), &q0, &v0).unwrap();
    let (mut asymmetry, mut outside, mut balance, mut scale) = (0.0f64, 0.0f64, 0.0f64, 1.0f64);
    let (mut e0, mut last) = (None, 1.0);
    sim.run(1.0, |s| -> armdyn::Result<()> {
        let e0 = *e0.get_or_insert(s.energy());
        let full = model.full_configuration(s.q)?;
        asymmetry = asymmetry.max((full[fq2] - full[fq1]).abs());
        for x in [full[fq1], full[fq2]] {
            outside = outside.max(0.0 - x).max(x - 0.04);
        }
        last = full[fq1];
        balance = balance.max((s.energy() - e0 - (s.actuator_work - s.friction_work - s.impact_work)).abs());
        scale = scale.max(s.actuator_work.abs()).max(s.energy().abs());
        Ok(())
    })
    .unwrap();
    let stats = sim.stats();
    assert_eq!(asymmetry, 0.0, "the fingers parted by {asymmetry:e} m");
    assert!(outside <= 0.0, "a finger {outside:e} m past its limits");
    assert_eq!(last, 0.0, "the hand did not close onto its stop");
    assert!(stats.limit_stops >= 1 && stats.held_evaluations > 0, "{stats:?}");
    assert!(balance < 1e-8 * scale, "energy balance {balance:e} (scale {scale} J)");
}

#[test]
fn a_random_coupled_tree_conserves_its_energy() {
    for seed in [3u64, 5, 9] {
        let model =
            random_model(&RandomModelOptions { friction: false, ..RandomModelOptions::coupled(9, seed) })
                .unwrap();
        assert!(model.is_coupled(), "seed {seed}");
        let (q0, v0, ..) = random_state(&model, &mut SplitMix64::new(seed));
        let s =
            Settings { friction: Friction::None, ..settings(Integrator::Rk4, 2.5e-4, JointLimits::Ignore) };
        let mut sim = Simulator::new(&model, s, Input::Zero, &q0, &v0).unwrap();
        let (mut e0, mut drift, mut scale) = (None, 0.0f64, 1.0f64);
        sim.run(0.5, |s| -> armdyn::Result<()> {
            let e0 = *e0.get_or_insert(s.energy());
            drift = drift.max((s.energy() - e0).abs());
            scale = scale.max(s.kinetic_energy.abs());
            Ok(())
        })
        .unwrap();
        assert!(drift < 1e-7 * scale, "seed {seed}: energy drifted {drift:e} (scale {scale})");
    }
}

#[test]
fn a_followers_limits_stop_its_primary() {
    // a pendulum j1 with a second link j2 = −2 j1 + 0.1, j2 limited to [−0.5, 0.5]: j1 may move
    // within [(0.1 − 0.5)/2, (0.1 + 0.5)/2] = [−0.2, 0.3] only
    let mut b = ModelBuilder::new("coupled pendulum");
    let body = Inertial { mass: 1.0, com: Vec3::new(0.0, 0.0, -0.5), inertia: Mat3::identity() * 0.01 };
    b.add_link("base", None).add_link("l1", Some(body)).add_link("l2", Some(body));
    b.add_joint(
        JointSpec::new("j1", JointKind::Revolute, "base", "l1", Vec3::y()).position_limits(-3.0, 3.0),
    );
    let x = Se3::from_translation(Vec3::new(0.0, 0.0, -1.0));
    b.add_joint(
        JointSpec::new("j2", JointKind::Revolute, "l1", "l2", Vec3::y()).origin(x).position_limits(-0.5, 0.5),
    );
    b.couple("j2", "j1", -2.0, 0.1);
    let model = b.build().unwrap();
    assert_eq!(model.nv(), 1);
    let s = settings(Integrator::Rk4, 1e-3, JointLimits::InelasticStop);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut sim = Simulator::new(&model, s.clone(), Input::Constant(vec![30.0]), &[0.0], &[0.0]).unwrap();
    sim.run(1.0, |s| -> armdyn::Result<()> {
        (lo, hi) = (lo.min(s.q[0]), hi.max(s.q[0]));
        Ok(())
    })
    .unwrap();
    assert!(hi <= 0.3 && hi > 0.3 - 1e-12, "j1 stopped at {hi}, not at 0.3 (j2 at −0.5)");
    assert!(lo >= -0.2, "{lo}");
    assert!(sim.stats().limit_stops >= 1);
    // a start whose follower is outside its limits is refused, naming the follower
    let e = Simulator::new(&model, s, Input::Zero, &[0.35], &[0.0]).err().unwrap().to_string();
    assert!(e.contains("j2"), "{e}");
}

#[test]
fn every_joint_of_the_hand_on_its_limit_at_once_is_stopped() {
    // more finite bounds act than there are dofs (the follower's act on its primary's rate): all
    // nine joints driven into their upper limits together, in zero gravity
    let model = load_model("panda_with_hand").unwrap().with_gravity(Vec3::zeros()).unwrap();
    let mut q0: Vec<f64> = model.joints().iter().take(7).map(|j| j.limits.upper.unwrap() - 0.01).collect();
    q0.push(0.039);
    let s = settings(Integrator::Rk4, 5e-4, JointLimits::InelasticStop);
    let mut sim = Simulator::new(&model, s, Input::Constant(vec![5.0; 8]), &q0, &[0.0; 8]).unwrap();
    let mut outside = 0.0f64;
    sim.run(0.5, |s| -> armdyn::Result<()> {
        let full = model.full_configuration(s.q)?;
        for (k, j) in model.joints().iter().enumerate() {
            let x = full[model.full_index(k).0];
            outside = outside.max(x - j.limits.upper.unwrap()).max(j.limits.lower.unwrap() - x);
        }
        Ok(())
    })
    .unwrap();
    assert!(outside <= 0.0, "a joint {outside:e} past its limit");
    assert!(sim.stats().limit_stops >= 8, "{:?}", sim.stats());
}

/// `‖q_a − q_b‖∞` after `t` s from the same state, friction (viscous and Coulomb) on.
fn gap(model: &armdyn::Model, a: Settings, b: Settings, q0: &[f64], v0: &[f64], t: f64) -> f64 {
    let end = |s: Settings| {
        let mut sim = Simulator::new(model, s, Input::Zero, q0, v0).unwrap();
        sim.run(t, |_| -> armdyn::Result<()> { Ok(()) }).unwrap();
        sim.q().to_vec()
    };
    end(a).iter().zip(end(b)).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

#[test]
fn implicit_euler_on_a_coupled_tree_converges_to_rk4_with_order_one() {
    // the Newton matrix with the reduced M and the projected derivatives, Coulomb friction
    // Gᵀ τ_c(G q̇) at the step's start: the error against a fine RK4 halves with the step (a
    // follower's friction taken at its primary's rate, or unprojected, would leave an O(1) gap)
    let model =
        random_model(&RandomModelOptions { friction: true, ..RandomModelOptions::coupled(9, 5) }).unwrap();
    assert!(model.is_coupled());
    let (q0, v0, ..) = random_state(&model, &mut SplitMix64::new(21));
    let rk4 = settings(Integrator::Rk4, 1e-4, JointLimits::Ignore);
    let errors: Vec<f64> = [2e-3, 1e-3, 5e-4]
        .iter()
        .map(|&dt| {
            gap(
                &model,
                settings(Integrator::ImplicitEuler, dt, JointLimits::Ignore),
                rk4.clone(),
                &q0,
                &v0,
                0.2,
            )
        })
        .collect();
    assert!(errors[2] < 5e-3, "{errors:?}");
    for w in errors.windows(2) {
        let ratio = w[0] / w[1];
        assert!((1.6..2.5).contains(&ratio), "not order one: {errors:?}");
    }
}

#[test]
fn implicit_euler_closes_the_panda_hand_with_both_fingers_symmetric() {
    let (model, (iq, iv), (fq1, fq2)) = panda_with_hand();
    let mut q0 = vec![0.0, -0.3, 0.0, -2.0, 0.0, 1.8, 0.8, 0.0];
    q0[iq] = 0.03;
    let mut tau = vec![0.0; 8];
    tau[iv] = -2.0;
    let s = settings(Integrator::ImplicitEuler, 1e-3, JointLimits::InelasticStop);
    let mut sim = Simulator::new(&model, s, Input::Constant(tau), &q0, &[0.0; 8]).unwrap();
    let (mut asymmetry, mut outside, mut last) = (0.0f64, 0.0f64, 1.0);
    sim.run(1.0, |s| -> armdyn::Result<()> {
        let full = model.full_configuration(s.q)?;
        asymmetry = asymmetry.max((full[fq2] - full[fq1]).abs());
        outside = outside.max(-full[fq1]).max(full[fq1] - 0.04);
        last = full[fq1];
        Ok(())
    })
    .unwrap();
    assert_eq!(asymmetry, 0.0, "the fingers parted by {asymmetry:e} m");
    assert!(outside <= 1e-12, "a finger {outside:e} m past its limits");
    assert!(last.abs() < 1e-6, "the hand did not close onto its stop: {last}");
}

#[test]
fn the_implicit_euler_step_jacobian_of_a_coupled_tree_is_its_finite_difference() {
    let model =
        random_model(&RandomModelOptions { friction: true, ..RandomModelOptions::coupled(7, 9) }).unwrap();
    assert!(model.is_coupled());
    let (q, qd, _, tau) = random_state(&model, &mut SplitMix64::new(4));
    let (h, eps) = (1e-3, 1e-6);
    let step = Some((Integrator::ImplicitEuler, h));
    let worst = step_jacobian_error(&model, (&q, &qd, &tau), Friction::Full, step, eps);
    assert!(worst < 1e-6, "A_d against central differences: {worst:e}");
}

/// `max |A_d − ∂x⁺/∂x| / (1 + |A_d|)` of `linearize`'s step Jacobian at (q, q̇, τ) against
/// central differences (step `eps`) of the step's x⁺, which the simulator computes.
fn step_jacobian_error(
    model: &armdyn::Model,
    (q, qd, tau): (&[f64], &[f64], &[f64]),
    friction: Friction,
    step: Option<(Integrator, f64)>,
    eps: f64,
) -> f64 {
    use armdyn::linearize::{linearize, Point};
    let n = model.nv();
    let x_next = |x: &[f64]| {
        let l = linearize(model, &x[..n], &x[n..], Point::Torque(tau), friction, step).unwrap();
        l.step.unwrap().x_next
    };
    let ad = linearize(model, q, qd, Point::Torque(tau), friction, step).unwrap().step.unwrap().ad;
    let x: Vec<f64> = q.iter().chain(qd).copied().collect();
    let mut worst = 0.0f64;
    for j in 0..2 * n {
        let (mut xp, mut xm) = (x.clone(), x.clone());
        xp[j] += eps;
        xm[j] -= eps;
        let (p, m) = (x_next(&xp), x_next(&xm));
        for i in 0..2 * n {
            let fd = (p[i] - m[i]) / (2.0 * eps);
            worst = worst.max((fd - ad[(i, j)]).abs() / (1.0 + ad[(i, j)].abs()));
        }
    }
    worst
}

#[test]
fn implicit_euler_drives_a_coupled_mjcf_gripper_by_its_actuators_with_newton_quadratic() {
    // synthetic/gripper.xml: an actuator on the follower among them; the actuators' Jacobian on
    // the Newton matrix at each joint's own position (q_j = k q_r + c), k² on its primary's
    // diagonal. A wrong one converges linearly; the trajectory converges to RK4's with order one.
    // (the same gripper with its equality not applied, as an uncoupled model: implicit Euler
    // left the springs and gravity compensation out of every model before)
    use armdyn::loaders::urdf::{LoadOptions, Mimic};
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/mujoco/synthetic/gripper.xml");
    let ignore = LoadOptions { mimic: Mimic::Ignore, ..Default::default() };
    for model in [load_model(path).unwrap(), armdyn::spec::load_model_with(path, &ignore).unwrap()] {
        implicit_euler_on_the_gripper(&model);
    }
}

fn implicit_euler_on_the_gripper(model: &armdyn::Model) {
    use armdyn::simulate::Controls;
    assert!(!model.actuators().is_empty() && !model.springs().is_empty());
    let key = model.keyframe("open").unwrap();
    let input = Input::Actuators(Controls::Constant(vec![0.0, 0.2, 0.01, 0.0]));
    let end = |integrator, dt| {
        let s = Settings {
            integrator,
            dt,
            friction: Friction::Full,
            joint_limits: JointLimits::Ignore,
            ..Default::default()
        };
        let mut sim = Simulator::new(model, s, input.clone(), &key.q, &key.qd).unwrap();
        sim.advance_to(0.1).unwrap();
        (sim.q().to_vec(), sim.stats())
    };
    let (reference, _) = end(Integrator::Rk4, 2e-5);
    let mut errors = Vec::new();
    for dt in [1e-3, 5e-4] {
        let (q, stats) = end(Integrator::ImplicitEuler, dt);
        assert!(stats.evaluations <= 5 * stats.steps, "dt {dt}: {stats:?}");
        errors.push(q.iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max));
    }
    let ratio = errors[0] / errors[1];
    assert!((1.6..2.5).contains(&ratio), "{} not order one: {errors:?}", model.name);
}

#[test]
fn the_step_jacobians_of_a_gripper_with_springs_are_the_simulators_finite_differences() {
    // f holds the passive torques (springs, gravity compensation) the simulator adds: A_d of rk4
    // and implicit Euler against central differences of the simulator's step, coupled or not;
    // the acceleration point's τ gives back its q̈
    use armdyn::linearize::{linearize, Point};
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/mujoco/synthetic/gripper.xml");
    let ignore = armdyn::loaders::urdf::LoadOptions {
        mimic: armdyn::loaders::urdf::Mimic::Ignore,
        ..Default::default()
    };
    for model in [load_model(path).unwrap(), armdyn::spec::load_model_with(path, &ignore).unwrap()] {
        assert!(!model.springs().is_empty());
        let (q, qd, qdd, tau) = random_state(&model, &mut SplitMix64::new(8));
        let lin = linearize(&model, &q, &qd, Point::Acceleration(&qdd), Friction::Viscous, None).unwrap();
        for (a, b) in lin.qdd.iter().zip(&qdd) {
            assert!((a - b).abs() < 1e-9 * (1.0 + b.abs()), "{}: q̈ {a} vs {b}", model.name);
        }
        for integrator in [Integrator::Rk4, Integrator::ImplicitEuler] {
            let (h, eps) = (1e-2, 1e-6);
            let step = Some((integrator, h));
            let worst = step_jacobian_error(&model, (&q, &qd, &tau), Friction::Viscous, step, eps);
            assert!(worst < 1e-5, "{} {integrator:?}: A_d against central differences {worst:e}", model.name);
        }
    }
}
