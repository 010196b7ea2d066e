//! Actuators, springs, gravity compensation, keyframes, the controllers and the batch simulator
//! on floating-base models (solo12: a free-flyer root and 12 revolute joints; nq = 19, nv = 18):
//!
//! - the per-joint terms act on the one-axis joints through their `idx_q`/`idx_v`: springs are
//!   the negative gradient of their potential (central differences through `integrate`), full
//!   gravity compensation is g(q) itself and its potential is −V_g; a multi-dof joint's actuator
//!   or stiffness is refused by name;
//! - in zero gravity, with internal torques only, the centroidal momentum is conserved while PD
//!   (base gains 0) or position actuators bring the legs to their targets; both give the same
//!   motion (a position actuator is a PD); the energy balance closes;
//! - PD + gravity with gains on the base brings the whole robot, base pose included, to a
//!   setpoint configuration (the error `q* ⊖ q` on SE(3));
//! - computed torque: every one-axis error follows `ë + K_d ė + K_p e = 0` exactly
//!   (`e(t) = e₀ (1 + ω t) e^{−ω t}` critically damped);
//! - the batch simulator steps on the manifold bit for bit as the simulator does.

use armdyn::model::{Actuator, GravityCompensation, JointSpring, Keyframe};
use armdyn::scalar::LANES;
use armdyn::simulate::{
    BatchSimulator, Controller, Controls, Gains, Input, Integrator, JointLimits, Reference, Settings,
    Simulator,
};
use armdyn::spatial::Vec3;
use armdyn::testing::{random_state, SplitMix64};
use armdyn::{
    centroidal_momentum, gravity, potential_energy, AlgorithmError, Centroidal, Data, Error, Friction, Model,
};

fn solo12() -> Model {
    armdyn::load_model("solo12").unwrap()
}

fn weightless(model: Model) -> Model {
    model.with_gravity(Vec3::zeros()).unwrap()
}

fn settings(dt: f64) -> Settings {
    Settings { dt, friction: Friction::None, joint_limits: JointLimits::Ignore, ..Settings::default() }
}

/// Leg targets and a start: the base at the neutral pose, each leg joint at `start`, the target
/// `target` (per joint kind of the leg: HAA, HFE, KFE).
fn leg_configuration(model: &Model, angles: [f64; 3]) -> Vec<f64> {
    let mut q = model.neutral();
    for (k, j) in model.joints().iter().skip(1).enumerate() {
        q[j.idx_q] = angles[k % 3] * if k >= 6 { -1.0 } else { 1.0 };
    }
    q
}

/// PD gains: `kp`, `kd` on every one-axis joint, `base` (kp, kd) on the free-flyer's six dofs.
fn leg_gains(model: &Model, kp: f64, kd: f64, base: (f64, f64)) -> Gains {
    let mut g = Gains::uniform(model.nv(), kp, kd);
    g.kp[..6].fill(base.0);
    g.kd[..6].fill(base.1);
    g
}

/// The largest |q_j − q*_j| over the one-axis joints.
fn leg_error(model: &Model, q: &[f64], target: &[f64]) -> f64 {
    model.joints().iter().skip(1).map(|j| (q[j.idx_q] - target[j.idx_q]).abs()).fold(0.0, f64::max)
}

#[test]
fn per_joint_terms_act_on_the_one_axis_joints_of_a_floating_base() {
    let model = solo12();
    let (n, joints) = (model.nv(), model.joints().len());
    let unsupported = |e: Error, what: &str| match e {
        Error::Algorithm(AlgorithmError::Unsupported { module, joint, kind }) => {
            assert_eq!((module, joint.as_str(), kind), (what, "root_joint", "floating"))
        }
        other => panic!("{what}: {other}"),
    };
    let motor = |joint: usize| Actuator {
        name: format!("m{joint}"),
        joint,
        gear: 2.0,
        gain: [1.0, 0.0, 0.0],
        bias: [0.0; 3],
        ctrl_range: None,
        force_range: None,
    };
    unsupported(model.clone().with_actuators(vec![motor(0)], vec![]).unwrap_err(), "an actuator");
    let mut ranges = vec![None; joints];
    ranges[0] = Some([-1.0, 1.0]);
    unsupported(model.clone().with_actuators(vec![motor(3)], ranges).unwrap_err(), "an actuator force range");
    let mut springs = vec![JointSpring::default(); joints];
    springs[0].stiffness = 1.0;
    unsupported(model.clone().with_springs(&springs).unwrap_err(), "a joint spring (a non-zero stiffness)");
    // a motor on FR_KFE (joint 6: q index 12, velocity index 11) pushes that rate only
    let actuated = model.clone().with_actuators(vec![motor(6)], vec![]).unwrap();
    let (q, qd, _, _) = random_state(&model, &mut SplitMix64::new(4));
    let mut tau = vec![0.0; n];
    actuated.actuator_torque(&[0.7], &q, &qd, &mut tau);
    let expected: Vec<f64> = (0..n).map(|k| if k == 11 { 1.4 } else { 0.0 }).collect();
    assert_eq!(tau, expected);

    // springs on every leg joint: τ_s = −∂V_s/∂q in the tangent space (zero on the base)
    let springs: Vec<JointSpring> = (0..joints)
        .map(|j| JointSpring {
            stiffness: if j == 0 { 0.0 } else { 0.5 + j as f64 },
            reference: 0.1 * j as f64,
        })
        .collect();
    let sprung = model.clone().with_springs(&springs).unwrap();
    let (h, mut moved) = (1e-6, vec![0.0; model.nq()]);
    sprung.spring_torque(&q, &mut tau);
    for k in 0..n {
        let mut v = vec![0.0; n];
        let mut energy = |s: f64| {
            v[k] = s;
            sprung.integrate(&q, &v, &mut moved).unwrap();
            sprung.spring_energy(&moved)
        };
        let gradient = (energy(h) - energy(-h)) / (2.0 * h);
        assert!(
            (tau[k] + gradient).abs() < 1e-7 * (1.0 + gradient.abs()),
            "dof {k}: {} vs {gradient}",
            tau[k]
        );
    }
    assert!(tau[..6].iter().all(|t| *t == 0.0) && tau[6..].iter().any(|t| *t != 0.0));

    // every body compensated (γ = 1): τ_gc = g(q), its potential −V_g (the free body's weight included)
    let full: Vec<GravityCompensation> =
        model.joints().iter().map(|j| GravityCompensation { mass: j.body.mass, com: j.body.com() }).collect();
    let compensated = model.clone().with_gravity_compensation(&full).unwrap();
    let mut data = Data::new(&compensated);
    let mut forces = vec![[0.0; 6]; compensated.nv_full()];
    for seed in 0..5 {
        let (q, _, _, _) = random_state(&model, &mut SplitMix64::new(40 + seed));
        armdyn::algorithms::passive::gravity_compensation(&compensated, &mut data, &q, &mut tau, &mut forces)
            .unwrap();
        let g = gravity(&compensated, &mut data, &q).unwrap().clone();
        let worst = tau.iter().zip(g.iter()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-12, "τ_gc − g: {worst:e}");
        // the base's force entries (its body frame) hold the whole weight
        let weight = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        assert!((weight - model.total_mass() * 9.81).abs() < 1e-12, "{weight} N");
        let p =
            armdyn::algorithms::passive::gravity_compensation_energy(&compensated, &mut data, &q).unwrap();
        let v = potential_energy(&compensated, &mut data, &q).unwrap();
        assert!((p + v).abs() < 1e-12, "P_gc = {p}, V_g = {v}");
    }

    // keyframes: q a configuration (nq, unit quaternions), q̇ nv
    let key = |q: Vec<f64>, qd: Vec<f64>| Keyframe { name: "k".into(), q, qd, ctrl: vec![] };
    assert!(model.clone().with_keyframes(vec![key(model.neutral(), vec![0.0; n])]).is_ok());
    let e = model.clone().with_keyframes(vec![key(vec![0.0; n], vec![0.0; n])]).unwrap_err().to_string();
    assert!(e.contains("keyframe q") && e.contains("19"), "{e}");
    let mut half = model.neutral();
    half[6] = 0.5;
    let e = model.clone().with_keyframes(vec![key(half, vec![0.0; n])]).unwrap_err().to_string();
    assert!(e.contains("keyframe q") && e.contains("root_joint"), "{e}");
    let mut nan = vec![0.0; n];
    nan[8] = f64::NAN;
    let e = model.clone().with_keyframes(vec![key(model.neutral(), nan)]).unwrap_err().to_string();
    assert!(e.contains("keyframe qd") && e.contains("FL_KFE"), "{e}");
}

/// The centroidal momentum `(k_G, l)` at the simulator's state.
fn momentum(model: &Model, data: &mut Data, cm: &mut Centroidal, q: &[f64], qd: &[f64]) -> [f64; 6] {
    let h = centroidal_momentum(model, data, cm, q, qd).unwrap();
    [h.n.x, h.n.y, h.n.z, h.f.x, h.f.y, h.f.z]
}

/// Runs `input` for `duration` from (q0, q̇0); returns the final q, the largest change of the
/// centroidal momentum from its start (relative to 1 + |h(0)|), the worst energy-balance error,
/// and the trajectory of q.
fn run(
    model: &Model,
    input: Input,
    (q0, qd0): (&[f64], &[f64]),
    duration: f64,
    dt: f64,
) -> (Vec<f64>, f64, f64, Vec<Vec<f64>>) {
    let (mut data, mut cm) = (Data::new(model), Centroidal::new(model));
    let h0 = momentum(model, &mut data, &mut cm, q0, qd0);
    let scale = 1.0 + h0.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let mut sim = Simulator::new(model, settings(dt), input, q0, qd0).unwrap();
    let (mut drift, mut balance, mut e0, mut path) = (0.0_f64, 0.0_f64, None, Vec::new());
    sim.run(duration, |s| -> armdyn::Result<()> {
        let h = momentum(model, &mut data, &mut cm, s.q, s.qd);
        drift = drift.max(h.iter().zip(&h0).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max) / scale);
        let e0 = *e0.get_or_insert(s.energy());
        balance = balance.max((s.energy() - e0 - (s.actuator_work - s.friction_work)).abs());
        path.push(s.q.to_vec());
        Ok(())
    })
    .unwrap();
    (sim.q().to_vec(), drift, balance, path)
}

#[test]
fn pd_and_position_actuators_bring_the_legs_to_their_targets_conserving_the_centroidal_momentum() {
    let model = weightless(solo12());
    let (start, target) =
        (leg_configuration(&model, [0.2, 0.6, -1.2]), leg_configuration(&model, [-0.1, 0.9, -1.6]));
    let zero = vec![0.0; model.nv()];
    let (kp, kd) = (1.0, 0.08);
    let pd = Input::Controller(Controller::Pd {
        gains: leg_gains(&model, kp, kd, (0.0, 0.0)),
        setpoint: target.clone(),
    });
    let (q, drift, balance, pd_path) = run(&model, pd.clone(), (&start, &zero), 2.0, 2.5e-4);
    // the momentum and energy are conserved up to RK4's truncation: halving Δt divides the
    // drift by about 2⁴
    let (_, drift_half, balance_half, _) = run(&model, pd, (&start, &zero), 2.0, 1.25e-4);
    println!(
        "PD from rest: leg error {:.1e}; momentum drift {drift:.1e} (Δt/2: {drift_half:.1e}), balance \
         {balance:.1e} J (Δt/2: {balance_half:.1e} J)",
        leg_error(&model, &q, &target)
    );
    assert!(leg_error(&model, &q, &target) < 1e-6);
    assert!(drift < 1e-9 && drift_half < drift / 10.0, "momentum {drift:e}, {drift_half:e}");
    assert!(balance < 1e-7 && balance_half < balance / 10.0, "energy balance {balance:e}, {balance_half:e}");
    // the base moved (the legs' reaction) while the momentum stayed zero
    assert!((q[0] - start[0]).abs() + (q[1] - start[1]).abs() + (q[2] - start[2]).abs() > 1e-3);

    // the same with a position actuator per leg joint (kp, kv): the same motion
    let servo = |joint: usize| Actuator {
        name: model.joints()[joint].name.clone(),
        joint,
        gear: 1.0,
        gain: [kp, 0.0, 0.0],
        bias: [0.0, -kp, -kd],
        ctrl_range: None,
        force_range: None,
    };
    let actuated = model.clone().with_actuators((1..13).map(servo).collect(), vec![]).unwrap();
    let ctrl: Vec<f64> = actuated.joints().iter().skip(1).map(|j| target[j.idx_q]).collect();
    let input = Input::Actuators(Controls::Constant(ctrl.clone()));
    let (q, drift, balance, path) = run(&actuated, input, (&start, &zero), 2.0, 2.5e-4);
    assert!(leg_error(&actuated, &q, &target) < 1e-6 && drift < 1e-9 && balance < 1e-7);
    let apart = path
        .iter()
        .zip(&pd_path)
        .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max);
    assert!(apart < 1e-12, "actuators vs PD: {apart:e}");

    // with a spinning, drifting base the momentum is still conserved
    let mut twist = zero.clone();
    twist[..6].copy_from_slice(&[0.3, -0.2, 0.1, 0.5, -0.4, 0.8]);
    let (_, drift, balance, _) =
        run(&actuated, Input::Actuators(Controls::Constant(ctrl)), (&start, &twist), 2.0, 2.5e-4);
    println!("actuators, spinning base: momentum drift {drift:.1e}, balance {balance:.1e} J");
    assert!(drift < 1e-8 && balance < 1e-7, "momentum {drift:e}, balance {balance:e}");
}

#[test]
fn pd_gravity_brings_the_whole_robot_to_a_setpoint_pose() {
    let model = solo12();
    let mut setpoint = leg_configuration(&model, [0.1, 0.7, -1.4]);
    setpoint[..3].copy_from_slice(&[0.2, -0.1, 0.4]);
    // start displaced and turned by 0.6 rad about (1, 2, 2)/3
    let mut q0 = leg_configuration(&model, [-0.2, 0.3, -0.8]);
    let (s, c) = (0.3f64.sin(), 0.3f64.cos());
    q0[3..7].copy_from_slice(&[s / 3.0, 2.0 * s / 3.0, 2.0 * s / 3.0, c]);
    let mut gains = leg_gains(&model, 1.0, 0.08, (100.0, 32.0));
    gains.kp[3..6].fill(3.0);
    gains.kd[3..6].fill(0.5);
    let input = Input::Controller(Controller::PdGravity { gains, setpoint: setpoint.clone() });
    let (q, _, balance, _) = run(&model, input, (&q0, &vec![0.0; model.nv()]), 4.0, 2.5e-4);
    let mut e = vec![0.0; model.nv()];
    model.difference(&q, &setpoint, &mut e).unwrap();
    let worst = e.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    println!("PD + gravity: |q* ⊖ q| = {worst:.1e} after 4 s, balance {balance:.1e} J");
    assert!(worst < 1e-6, "{e:?}");
    assert!(balance < 1e-7, "energy balance {balance:e}");
}

#[test]
fn computed_torque_errors_follow_the_linear_law() {
    let model = solo12();
    let omega = 8.0;
    let gains = Gains::uniform(model.nv(), omega * omega, 2.0 * omega);
    let target = leg_configuration(&model, [-0.1, 0.9, -1.6]);
    let start = leg_configuration(&model, [0.2, 0.6, -1.2]);
    let input = Input::Controller(Controller::ComputedTorque {
        gains,
        reference: Reference::Setpoint(target.clone()),
    });
    let mut sim = Simulator::new(&model, settings(1e-3), input, &start, &vec![0.0; model.nv()]).unwrap();
    let mut worst = 0.0_f64;
    sim.run(1.0, |s| -> armdyn::Result<()> {
        let decay = (1.0 + omega * s.t) * (-omega * s.t).exp();
        for j in model.joints().iter().skip(1) {
            let law = target[j.idx_q] + (start[j.idx_q] - target[j.idx_q]) * decay;
            worst = worst.max((s.q[j.idx_q] - law).abs());
        }
        Ok(())
    })
    .unwrap();
    let mut e = vec![0.0; model.nv()];
    model.difference(sim.q(), &target, &mut e).unwrap();
    println!(
        "computed torque: worst departure from e₀ (1 + ωt) e^(−ωt): {worst:.1e}; base error after 1 s {:.1e}",
        e[..6].iter().fold(0.0_f64, |m, x| m.max(x.abs()))
    );
    assert!(worst < 1e-9, "{worst:e}");
    assert!(e.iter().all(|x| x.abs() < 1e-2), "{e:?}");
}

#[test]
fn the_batch_simulator_steps_a_floating_base_bit_for_bit_as_the_simulator() {
    let model = solo12();
    let (nq, nv) = (model.nq(), model.nv());
    let k = 2 * LANES + 1;
    let mut rng = SplitMix64::new(17);
    let (mut q0, mut qd0, mut tau) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..k {
        let (q, qd, _, t) = random_state(&model, &mut rng);
        q0.extend(q);
        qd0.extend(qd.iter().map(|v| 0.5 * v));
        tau.extend(t.iter().map(|v| 0.05 * v));
    }
    for integrator in [Integrator::Rk4, Integrator::Euler] {
        let s = Settings { integrator, friction: Friction::Full, ..settings(1e-3) };
        let mut batch = BatchSimulator::new(&model, s.clone(), &q0, &qd0, Some(&tau)).unwrap();
        batch.advance(200);
        assert_eq!(batch.running(), k);
        for i in 0..k {
            let input = Input::Constant(tau[i * nv..(i + 1) * nv].to_vec());
            let mut sim = Simulator::new(
                &model,
                s.clone(),
                input,
                &q0[i * nq..(i + 1) * nq],
                &qd0[i * nv..(i + 1) * nv],
            )
            .unwrap();
            sim.advance_to(200.0 * 1e-3).unwrap();
            assert_eq!(batch.q(i), sim.q(), "{integrator:?}: simulation {i}, q");
            assert_eq!(batch.qd(i), sim.qd(), "{integrator:?}: simulation {i}, q̇");
            let state = batch.state(i);
            assert_eq!(state.len(), nq + nv + 2);
            assert!((state[3..7].iter().map(|x| x * x).sum::<f64>() - 1.0).abs() < 1e-14, "unit quaternion");
        }
    }
    // a diverging simulation stops with the simulator's error; its neighbours go on
    let bad = 2;
    let mut tau_bad = tau.clone();
    tau_bad[bad * nv + 8] = 1e9;
    let mut batch = BatchSimulator::new(&model, settings(1e-3), &q0, &qd0, Some(&tau_bad)).unwrap();
    batch.advance(50);
    assert_eq!(batch.running(), k - 1);
    let input = Input::Constant(tau_bad[bad * nv..(bad + 1) * nv].to_vec());
    let mut sim = Simulator::new(
        &model,
        settings(1e-3),
        input,
        &q0[bad * nq..(bad + 1) * nq],
        &qd0[bad * nv..(bad + 1) * nv],
    )
    .unwrap();
    let e = sim.advance_to(50.0 * 1e-3).unwrap_err().to_string();
    assert_eq!(batch.error(bad).unwrap().to_string(), e);
    // q0 of nv entries per simulation, or a quaternion that is not unit: typed errors
    let e = BatchSimulator::new(&model, settings(1e-3), &qd0, &qd0, None).err().unwrap().to_string();
    assert!(e.contains("q0"), "{e}");
    let mut half = q0.clone();
    half[nq + 6] = 0.5;
    let e = BatchSimulator::new(&model, settings(1e-3), &half, &qd0, None).err().unwrap().to_string();
    assert!(e.contains("q0") && e.contains("root_joint"), "{e}");
}
