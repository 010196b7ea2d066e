//! Simulation: convergence order of each integrator, energy conservation and dissipation,
//! controllers (gravity compensation, PD offset, computed torque against closed forms),
//! joint limits, the divergence guard and the CSV inputs.

use armdyn::builtin::{parse_planar, planar2, PlanarParams};
use armdyn::model::{Inertial, JointKind, JointSpec, ModelBuilder};
use armdyn::simulate::{
    Controller, Gains, Input, Integrator, JointLimits, Reference, Settings, Simulator, SplineReference,
    Stats, TorqueSeries, Trajectory,
};
use armdyn::spatial::{Mat3, Vec3};
use armdyn::{gravity, Data, Error, Friction, Model};

/// Tolerances of the simulation tests, in one place.
mod tol {
    /// Measured order of accuracy `log2(e(Δt) / e(Δt/2))` may differ from p by this much
    /// (the asymptotic regime is reached only approximately at test step sizes).
    pub const ORDER: f64 = 0.25;
    /// A dopri5 reference with tolerances 1e-13 is accurate to about this (rad, rad/s).
    pub const REFERENCE: f64 = 1e-10;
    /// Round-off allowance per sample in "energy never increases" (J).
    pub const MONOTONE: f64 = 1e-12;
    /// Deviations that rk4 with Δt = 1 ms keeps below on these smooth problems.
    pub const RK4_MS: f64 = 1e-9;
    /// Energy balance of rk4 with Δt = 1 ms over seconds of fast motion of the point-mass arm (J).
    pub const RK4_MS_ENERGY: f64 = 2e-8;
}

fn arm() -> Model {
    planar2(&PlanarParams::default()).unwrap()
}

fn settings(integrator: Integrator, dt: f64) -> Settings {
    Settings { integrator, dt, friction: Friction::None, ..Settings::default() }
}

fn run(
    model: &Model,
    s: Settings,
    input: Input,
    q0: &[f64],
    qd0: &[f64],
    duration: f64,
) -> (Trajectory, Stats) {
    let mut sim = Simulator::new(model, s, input, q0, qd0).unwrap();
    let (traj, r) = sim.run_collect(duration);
    (traj, r.unwrap())
}

/// Final state (q, q̇) of a run.
fn final_state(model: &Model, s: Settings, input: Input, q0: &[f64], qd0: &[f64], duration: f64) -> Vec<f64> {
    let mut sim = Simulator::new(model, s, input, q0, qd0).unwrap();
    sim.advance_to(duration).unwrap();
    sim.q().iter().chain(sim.qd()).copied().collect()
}

fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max)
}

const Q0: [f64; 2] = [0.5, 0.5];
const QD0: [f64; 2] = [0.3, -0.7];

fn reference_final(model: &Model, duration: f64) -> Vec<f64> {
    let s = Settings { atol: 1e-13, rtol: 1e-13, ..settings(Integrator::Dopri5, duration) };
    final_state(model, s, Input::Zero, &Q0, &QD0, duration)
}

#[test]
fn dopri5_reference_agrees_with_tiny_step_rk4() {
    let model = arm();
    let reference = reference_final(&model, 1.0);
    let rk4 = final_state(&model, settings(Integrator::Rk4, 1e-4), Input::Zero, &Q0, &QD0, 1.0);
    let d = max_diff(&reference, &rk4);
    assert!(d < tol::REFERENCE, "dopri5(1e-13) vs rk4(Δt = 1e-4): {d:e}");
}

#[test]
fn fixed_step_methods_converge_at_their_order() {
    let model = arm();
    let duration = 1.0;
    let reference = reference_final(&model, duration);
    let tiny = final_state(&model, settings(Integrator::Rk4, 1e-4), Input::Zero, &Q0, &QD0, duration);
    let reference_error = max_diff(&reference, &tiny);
    for (method, dt0) in
        [(Integrator::Euler, 1e-3), (Integrator::SemiImplicitEuler, 1e-3), (Integrator::Rk4, 5e-3)]
    {
        let errors: Vec<f64> = (0..3)
            .map(|k| {
                let dt = dt0 / f64::powi(2.0, k);
                max_diff(
                    &final_state(&model, settings(method, dt), Input::Zero, &Q0, &QD0, duration),
                    &reference,
                )
            })
            .collect();
        let p = method.order() as f64;
        for w in errors.windows(2) {
            let measured = (w[0] / w[1]).log2();
            assert!(
                (measured - p).abs() < tol::ORDER,
                "{}: errors {errors:?}, measured order {measured}",
                method.name()
            );
        }
        assert!(
            errors[2] > 100.0 * reference_error,
            "{}: error {:e} too close to the reference's",
            method.name(),
            errors[2]
        );
    }
}

#[test]
fn dopri5_error_follows_its_tolerance_and_counts_steps() {
    let model = arm();
    let reference = reference_final(&model, 1.0);
    let mut last_error = f64::INFINITY;
    for tolerance in [1e-6, 1e-8, 1e-10] {
        // Output interval = the whole run, so the steps are chosen by the error control alone.
        let s = Settings { atol: tolerance, rtol: tolerance, ..settings(Integrator::Dopri5, 1.0) };
        let mut sim = Simulator::new(&model, s, Input::Zero, &Q0, &QD0).unwrap();
        sim.advance_to(1.0).unwrap();
        let stats = sim.stats();
        let state: Vec<f64> = sim.q().iter().chain(sim.qd()).copied().collect();
        let e = max_diff(&state, &reference);
        assert!(e < 1e3 * tolerance, "tolerance {tolerance:e}: error {e:e}");
        assert!(e < last_error, "tolerance {tolerance:e}: error {e:e} did not decrease from {last_error:e}");
        last_error = e;
        // The first trial step of 1 s is far too long: it must be rejected.
        assert!(stats.rejected >= 1 && stats.steps >= 5, "{stats:?}");
        // FSAL: 6 new evaluations per trial step, plus the first.
        assert_eq!(stats.evaluations, 6 * (stats.steps + stats.rejected) + 1, "{stats:?}");
    }
}

#[test]
fn dopri5_samples_land_on_the_output_times() {
    let model = arm();
    let (traj, _) = run(&model, settings(Integrator::Dopri5, 0.01), Input::Zero, &Q0, &QD0, 0.255);
    assert_eq!(traj.len(), 27, "t = 0, 0.01, ..., 0.25, 0.255");
    for (r, t) in traj.t.iter().enumerate().take(26) {
        assert!((t - 0.01 * r as f64).abs() < 1e-15, "sample {r} at t = {t}");
    }
    assert_eq!(*traj.t.last().unwrap(), 0.255);
}

#[test]
fn euler_is_the_textbook_form_and_semi_implicit_uses_the_new_velocity() {
    let model = arm();
    let h = 0.01;
    let mut data = Data::new(&model);
    let qdd = armdyn::aba(&model, &mut data, &Q0, &QD0, &[0.0, 0.0], Friction::None).unwrap().clone();
    for method in [Integrator::Euler, Integrator::SemiImplicitEuler] {
        let mut sim = Simulator::new(&model, settings(method, h), Input::Zero, &Q0, &QD0).unwrap();
        sim.advance_to(h).unwrap();
        for j in 0..2 {
            let qd1 = QD0[j] + h * qdd[j];
            let q1 = if method == Integrator::Euler { Q0[j] + h * QD0[j] } else { Q0[j] + h * qd1 };
            assert_eq!(sim.qd()[j], qd1, "{}", method.name());
            assert_eq!(sim.q()[j], q1, "{}", method.name());
        }
    }
}

/// Largest |E(t) − E(0)| over the samples of a passive, frictionless run.
fn energy_drift(model: &Model, method: Integrator, dt: f64, duration: f64) -> f64 {
    let (traj, _) = run(model, settings(method, dt), Input::Zero, &Q0, &QD0, duration);
    (0..traj.len()).map(|r| (traj.energy(r) - traj.energy(0)).abs()).fold(0.0, f64::max)
}

#[test]
fn passive_arm_conserves_energy_within_a_bound_of_the_methods_order() {
    let model = arm();
    let duration = 2.0;
    for (method, dt0) in
        [(Integrator::Euler, 2e-4), (Integrator::SemiImplicitEuler, 2e-3), (Integrator::Rk4, 1e-2)]
    {
        let drifts: Vec<f64> =
            (0..3).map(|k| energy_drift(&model, method, dt0 / f64::powi(2.0, k), duration)).collect();
        let p = method.order() as f64;
        for w in drifts.windows(2) {
            let measured = (w[0] / w[1]).log2();
            assert!(
                (measured - p).abs() < 2.0 * tol::ORDER,
                "{}: drifts {drifts:?}, order {measured}",
                method.name()
            );
        }
        // The bound itself: drift ≤ K Δtᵖ with the constant K of the coarsest step (×1.5 slack).
        let k = drifts[0] / dt0.powf(p);
        assert!(drifts[2] <= 1.5 * k * (dt0 / 4.0).powf(p), "{}: {drifts:?}", method.name());
    }
    // RK4 with the main job's Δt = 1 ms.
    let d = energy_drift(&model, Integrator::Rk4, 1e-3, duration);
    assert!(d < tol::RK4_MS_ENERGY, "rk4 Δt = 1 ms: drift {d:e} J");
    let s = Settings { atol: 1e-10, rtol: 1e-10, ..settings(Integrator::Dopri5, 0.05) };
    let (traj, _) = run(&model, s, Input::Zero, &Q0, &QD0, duration);
    let d = (0..traj.len()).map(|r| (traj.energy(r) - traj.energy(0)).abs()).fold(0.0, f64::max);
    assert!(d < 1e-7, "dopri5 tol 1e-10: drift {d:e} J");
}

#[test]
fn viscous_friction_dissipates_exactly_the_friction_work() {
    let model = parse_planar("planar2:b1=0.4,b2=0.2").unwrap().unwrap();
    let b = [0.4, 0.2];
    let dt = 1e-3;
    let s = Settings { friction: Friction::Viscous, ..settings(Integrator::Rk4, dt) };
    let (traj, _) = run(&model, s, Input::Zero, &Q0, &QD0, 3.0);
    let mut trapezoid = 0.0;
    for r in 1..traj.len() {
        assert!(traj.energy(r) <= traj.energy(r - 1) + tol::MONOTONE, "energy rose at t = {}", traj.t[r]);
        // ∫ q̇ᵀ B q̇ dt by the trapezoidal rule over the samples (an independent route).
        let power = |k: usize| (0..2).map(|j| b[j] * traj.qd_at(k)[j].powi(2)).sum::<f64>();
        trapezoid += 0.5 * dt * (power(r - 1) + power(r));
    }
    let last = traj.len() - 1;
    let lost = traj.energy(0) - traj.energy(last);
    assert!(lost > 1.0, "the arm should lose energy: {lost}");
    // The work integrated with the state (rk4 accuracy) balances the energy.
    assert!(
        (lost - traj.friction_work[last]).abs() < tol::RK4_MS_ENERGY,
        "{lost} vs W_f {}",
        traj.friction_work[last]
    );
    // The trapezoid has error O(Δt²) · max |d²P/dt²| · T / 12 — well below 1e-5 here.
    assert!((lost - trapezoid).abs() < 1e-5, "{lost} vs trapezoid {trapezoid}");
    assert_eq!(traj.actuator_work[last], 0.0);
}

#[test]
fn coulomb_friction_only_dissipates() {
    let model = parse_planar("planar2:fc=0.3,b=0.05").unwrap().unwrap();
    let s = Settings { friction: Friction::Full, ..settings(Integrator::Rk4, 1e-3) };
    let (traj, _) = run(&model, s, Input::Zero, &Q0, &QD0, 1.0);
    let last = traj.len() - 1;
    assert!(traj.friction_work[last] > 0.0);
    let balance = traj.energy(0) - traj.energy(last) - traj.friction_work[last];
    // sign(q̇) jumps when a velocity crosses zero: RK4 then loses its order; the balance still
    // holds to O(Δt) per crossing.
    assert!(balance.abs() < 1e-4, "energy balance {balance:e}");
}

/// Direction-dependent Coulomb friction (the Puma 560's, 13.6 N·m forwards and 7.7 N·m backwards
/// on joint 2) only removes energy, and the friction work closes the balance at first order in
/// Δt: the friction torque jumps where a velocity changes sign (joints that come to rest chatter
/// about q̇ = 0, as there is no stiction), so RK4 is first-order there.
#[test]
fn direction_dependent_coulomb_friction_only_dissipates_and_balances() {
    let model = armdyn::load_model("puma560").unwrap();
    assert!(model.joints().iter().any(|j| j.friction != j.friction_negative));
    let q0 = [0.0, 0.8, -0.5, 0.2, 0.3, 0.0];
    let qd0 = [1.0, -1.5, 2.0, -1.0, 1.0, 2.0];
    let balance = |dt: f64| {
        let s = Settings { friction: Friction::Full, ..settings(Integrator::Rk4, dt) };
        let (traj, _) = run(&model, s, Input::Zero, &q0, &qd0, 0.3);
        let last = traj.len() - 1;
        assert!(traj.friction_work[last] > 10.0, "W_f = {}", traj.friction_work[last]);
        for r in 1..traj.len() {
            let step = traj.friction_work[r] - traj.friction_work[r - 1];
            assert!(step >= -tol::MONOTONE, "friction did work {step:e} J at t = {}", traj.t[r]);
        }
        traj.energy(0) - traj.energy(last) - traj.friction_work[last]
    };
    let (coarse, fine) = (balance(1e-4), balance(1e-5));
    // measured: −2.0e-3 J and −2.0e-4 J of 15 J dissipated
    assert!(fine.abs() < 5e-4, "energy balance {fine:e} J at Δt = 1e-5");
    let order = (coarse / fine).log10();
    assert!((order - 1.0).abs() < 0.25, "balance error {coarse:e} → {fine:e}: order {order}, not 1");
}

#[test]
fn gravity_compensated_arm_holds_its_pose() {
    let model = arm();
    let gains = Gains::uniform(2, 50.0, 10.0);
    let input = Input::Controller(Controller::PdGravity { gains, setpoint: Q0.to_vec() });
    let (traj, _) = run(&model, settings(Integrator::Rk4, 1e-3), input, &Q0, &[0.0, 0.0], 2.0);
    for r in 0..traj.len() {
        let d = max_diff(traj.q_at(r), &Q0);
        assert!(d < 1e-12, "moved by {d:e} at t = {}", traj.t[r]);
    }
    // The passive arm released from the same pose falls.
    let (passive, _) = run(&model, settings(Integrator::Rk4, 1e-3), Input::Zero, &Q0, &[0.0, 0.0], 0.2);
    assert!(max_diff(passive.q_at(passive.len() - 1), &Q0) > 0.1);
}

#[test]
fn pd_settles_with_the_gravity_offset_and_pd_gravity_without() {
    let model = arm();
    let (kp, kd) = (200.0, 40.0);
    let setpoint = [0.2, -0.3];
    let mut data = Data::new(&model);
    for gravity_compensation in [false, true] {
        let gains = Gains::uniform(2, kp, kd);
        let c = if gravity_compensation {
            Controller::PdGravity { gains, setpoint: setpoint.to_vec() }
        } else {
            Controller::Pd { gains, setpoint: setpoint.to_vec() }
        };
        let end = final_state(
            &model,
            settings(Integrator::Rk4, 1e-3),
            Input::Controller(c),
            &Q0,
            &[0.0, 0.0],
            15.0,
        );
        let (q, qd) = (&end[..2], &end[2..]);
        assert!(qd.iter().all(|v| v.abs() < 1e-6), "not at rest: {qd:?}");
        let g = gravity(&model, &mut data, q).unwrap().clone();
        for j in 0..2 {
            if gravity_compensation {
                assert!((q[j] - setpoint[j]).abs() < 1e-6, "PD+g offset at joint {j}: {q:?}");
            } else {
                // At rest K_p (q* − q) = g(q): the steady-state offset of plain PD.
                assert!((kp * (setpoint[j] - q[j]) - g[j]).abs() < 1e-4, "PD balance at joint {j}");
                assert!((q[j] - setpoint[j]).abs() > 1e-3, "PD should settle off the setpoint");
            }
        }
    }
}

#[test]
fn computed_torque_tracks_a_sinusoid_to_integration_accuracy() {
    let model = parse_planar("planar2:b=0.1").unwrap().unwrap();
    let (offset, amplitude, frequency, phase) =
        (vec![0.3, -0.2], vec![0.5, 0.8], vec![0.5, 1.0], vec![0.0, 1.0]);
    let reference = Reference::Sinusoid {
        offset: offset.clone(),
        amplitude: amplitude.clone(),
        frequency: frequency.clone(),
        phase: phase.clone(),
    };
    let (mut q0, mut qd0, mut qdd0) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    reference.eval(0.0, &mut q0, &mut qd0, &mut qdd0);
    let input = Input::Controller(Controller::ComputedTorque {
        gains: Gains::uniform(2, 100.0, 20.0),
        reference: reference.clone(),
    });
    let s = Settings { friction: Friction::Full, ..settings(Integrator::Rk4, 1e-3) };
    let (traj, _) = run(&model, s, input, &q0, &qd0, 3.0);
    let (mut qr, mut qdr, mut qddr) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    let mut worst = 0.0f64;
    for r in 0..traj.len() {
        reference.eval(traj.t[r], &mut qr, &mut qdr, &mut qddr);
        worst = worst.max(max_diff(traj.q_at(r), &qr)).max(max_diff(traj.qd_at(r), &qdr));
    }
    assert!(worst < tol::RK4_MS, "tracking error {worst:e}");
}

#[test]
fn computed_torque_error_follows_the_closed_form_of_critical_damping() {
    // ë + 2ω ė + ω² e = 0, e(0) = e0, ė(0) = 0  ⇒  e(t) = e0 (1 + ω t) e^{−ω t}.
    let model = arm();
    let w = 6.0;
    let setpoint = [0.1, 0.9];
    let input = Input::Controller(Controller::ComputedTorque {
        gains: Gains::uniform(2, w * w, 2.0 * w),
        reference: Reference::Setpoint(setpoint.to_vec()),
    });
    let (traj, _) = run(&model, settings(Integrator::Rk4, 1e-3), input, &Q0, &[0.0, 0.0], 2.0);
    for r in 0..traj.len() {
        let t = traj.t[r];
        for j in 0..2 {
            let e0 = setpoint[j] - Q0[j];
            let expected = setpoint[j] - e0 * (1.0 + w * t) * (-w * t).exp();
            assert!((traj.q_at(r)[j] - expected).abs() < tol::RK4_MS, "t = {t}, joint {j}");
        }
    }
}

#[test]
fn computed_torque_tracks_a_csv_reference_through_the_spline() {
    let model = arm();
    // Samples of q_ref = (0.5 + 0.3 sin t, 0.5 − 0.2 t²) every 50 ms.
    let mut csv = String::from("t,q_joint1,q_joint2\n");
    for k in 0..=60 {
        let t = 0.05 * k as f64;
        csv += &format!("{t},{},{}\n", 0.5 + 0.3 * t.sin(), 0.5 - 0.2 * t * t);
    }
    let spline = SplineReference::from_csv(&csv, "ref.csv", &model).unwrap();
    let (mut q, mut qd, mut qdd) = ([0.0; 2], [0.0; 2], [0.0; 2]);
    // Knots are interpolated exactly; away from the natural ends the derivatives are close.
    spline.eval(1.0, &mut q, &mut qd, &mut qdd);
    assert!((q[0] - (0.5 + 0.3 * 1f64.sin())).abs() < 1e-14 && (q[1] - 0.3).abs() < 1e-14);
    assert!((qd[0] - 0.3 * 1f64.cos()).abs() < 1e-4 && (qd[1] + 0.4).abs() < 1e-4, "{qd:?}");
    assert!((qdd[0] + 0.3 * 1f64.sin()).abs() < 1e-2 && (qdd[1] + 0.4).abs() < 1e-2, "{qdd:?}");
    let reference = Reference::Spline(spline.clone());
    reference.eval(0.0, &mut q, &mut qd, &mut qdd);
    let input =
        Input::Controller(Controller::ComputedTorque { gains: Gains::uniform(2, 400.0, 40.0), reference });
    let (traj, _) = run(&model, settings(Integrator::Rk4, 1e-3), input, &q, &qd, 3.0);
    let mut worst = 0.0f64;
    for r in 0..traj.len() {
        spline.eval(traj.t[r], &mut q, &mut qd, &mut qdd);
        worst = worst.max(max_diff(traj.q_at(r), &q));
    }
    // The spline's q̈_ref jumps in slope at the knots, not in value: rk4 stays accurate.
    assert!(worst < 1e-8, "tracking error {worst:e}");
}

#[test]
fn torque_series_is_interpolated_and_checked() {
    let model = arm();
    let s = TorqueSeries::from_csv(
        "# a comment\nt, tau_joint1, tau_joint2\n0,0,10\n\n1,2,0\n3,2,4\n",
        "tau.csv",
        &model,
    )
    .unwrap();
    let mut tau = [0.0; 2];
    for (t, expected) in [(-1.0, [0.0, 10.0]), (0.25, [0.5, 7.5]), (2.0, [2.0, 2.0]), (9.0, [2.0, 4.0])] {
        s.eval(t, &mut tau);
        assert!(max_diff(&tau, &expected) < 1e-15, "t = {t}: {tau:?}");
    }
    let err = |text: &str| TorqueSeries::from_csv(text, "tau.csv", &model).unwrap_err().to_string();
    let e = err("t,tau_joint1\n0,1\n");
    assert!(e.contains("tau.csv:1") && e.contains("joint2"), "{e}");
    let e = err("t,tau_joint1,tau_elbow\n0,1,2\n");
    assert!(e.contains("tau_elbow") && e.contains("names no joint"), "{e}");
    let e = err("t,tau_joint1,tau_joint2\n0,1,2\n0,1,2\n");
    assert!(e.contains("tau.csv:3") && e.contains("not after"), "{e}");
    let e = err("t,tau_joint1,tau_joint2\n0,1,x\n");
    assert!(e.contains("tau.csv:2") && e.contains("'x'"), "{e}");
    let e = err("t,tau_joint1,tau_joint2\n0,1\n");
    assert!(e.contains("tau.csv:2") && e.contains("2 fields"), "{e}");
    let e = err("time,tau_joint1,tau_joint2\n");
    assert!(e.contains("first column must be 't'"), "{e}");
    let e = TorqueSeries::from_csv_file("/nonexistent/tau.csv", &model).unwrap_err().to_string();
    assert!(e.contains("/nonexistent/tau.csv"), "{e}");
}

#[test]
fn torque_series_drives_the_arm_like_the_constant_it_equals() {
    let model = arm();
    let series = TorqueSeries::from_csv("t,tau_joint1,tau_joint2\n0,5,-1\n10,5,-1\n", "mem", &model).unwrap();
    let a = final_state(&model, settings(Integrator::Rk4, 1e-3), Input::Series(series), &Q0, &QD0, 0.5);
    let b = final_state(
        &model,
        settings(Integrator::Rk4, 1e-3),
        Input::Constant(vec![5.0, -1.0]),
        &Q0,
        &QD0,
        0.5,
    );
    assert_eq!(a, b);
}

#[test]
fn torque_limits_clamp_the_input() {
    let model = arm();
    let s = Settings { torque_limits: Some(vec![1.0, 0.5]), ..settings(Integrator::Rk4, 1e-3) };
    let (traj, _) = run(&model, s, Input::Constant(vec![10.0, -10.0]), &Q0, &QD0, 0.01);
    assert!(traj.tau.chunks(2).all(|t| t == [1.0, -0.5]));
}

/// A pendulum on one revolute joint about z with limits [lo, hi], gravity along −y, the bob at
/// 1 m along x: it hangs at q = −π/2.
fn limited_pendulum(lo: f64, hi: f64) -> Model {
    let mut b = ModelBuilder::new("pendulum");
    b.gravity(Vec3::new(0.0, -9.81, 0.0));
    b.add_link("base", None);
    b.add_link("bob", Some(Inertial { mass: 1.0, com: Vec3::new(1.0, 0.0, 0.0), inertia: Mat3::zeros() }));
    b.add_joint(
        JointSpec::new("hinge", JointKind::Revolute, "base", "bob", Vec3::z()).position_limits(lo, hi),
    );
    b.build().unwrap()
}

#[test]
fn joint_limits_stop_inelastically() {
    let hang = -std::f64::consts::FRAC_PI_2;
    let (lo, hi) = (hang - 0.2, hang + 0.6);
    let model = limited_pendulum(lo, hi);
    let q0 = [hang + 0.4];
    let (traj, stats) = run(&model, settings(Integrator::Rk4, 1e-3), Input::Zero, &q0, &[0.0], 3.0);
    assert!(stats.limit_stops >= 1, "{stats:?}");
    let hit = traj.q.iter().position(|&q| q == lo).expect("the pendulum should reach its lower limit");
    assert!(traj.q.iter().all(|&q| q >= lo && q <= hi));
    // The stop (for one joint, the impulse simply zeroes its velocity) loses the kinetic energy.
    assert_eq!(traj.qd[hit], 0.0);
    assert!(traj.energy(hit) < traj.energy(0) - 0.1);
    // Afterwards it swings between ±0.2 around the bottom and never touches the limit again.
    let after = &traj.q[hit + 1..];
    let top = after.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    assert!((top - (hang + 0.2)).abs() < 1e-3, "swings back to {top}");
    // Ignoring the limits, it swings through them to −0.4.
    let s = Settings { joint_limits: JointLimits::Ignore, ..settings(Integrator::Rk4, 1e-3) };
    let (free, _) = run(&model, s, Input::Zero, &q0, &[0.0], 3.0);
    let bottom = free.q.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!((bottom - (hang - 0.4)).abs() < 1e-3, "free swing to {bottom}");
}

#[test]
fn a_joint_pushed_into_its_limit_rests_on_it() {
    let model = limited_pendulum(-1.0, 0.3);
    let (traj, stats) =
        run(&model, settings(Integrator::Rk4, 1e-3), Input::Constant(vec![30.0]), &[0.0], &[0.0], 1.0);
    // One impact, then held on the limit (hybrid dynamics, q̈ = 0): exactly on it and still at
    // every sample after, with no stop after the first, and no work done (E stays put).
    assert_eq!(stats.limit_stops, 1, "one impact, then held: {stats:?}");
    let hit = traj.q.iter().position(|&q| q == 0.3).expect("the pendulum should reach its upper limit");
    for r in hit..traj.len() {
        assert_eq!((traj.q[r], traj.qd[r]), (0.3, 0.0), "row {r}");
        assert_eq!(traj.energy(r), traj.energy(hit), "row {r}");
        assert_eq!(traj.actuator_work[r], traj.actuator_work[hit], "row {r}");
    }
    let e =
        Simulator::new(&model, Settings::default(), Input::Zero, &[0.5], &[0.0]).err().unwrap().to_string();
    assert!(e.contains("hinge") && e.contains("outside its limits"), "{e}");
}

/// A joint resting on a limit is held only while the limit pushes: the pendulum placed still on
/// its upper limit, which gravity pulls it away from, is released at once, falls, is stopped
/// once by its lower limit, and rests there (gravity now pulls it into the limit) to the end;
/// every integrator that evaluates the right-hand side does the same.
#[test]
fn a_resting_joint_is_released_when_its_limit_would_pull() {
    let model = limited_pendulum(-1.0, 0.3);
    for method in Integrator::ALL {
        let (traj, stats) = run(&model, settings(method, 1e-3), Input::Zero, &[0.3], &[0.0], 2.0);
        // (explicit Euler moves q with the old q̇: one step later; implicit Euler moves q̇ by
        // q̈ at the step's end)
        assert!(
            traj.qd[1] < 0.0 && traj.q[2] < 0.3,
            "{method:?}: released at once ({}, {})",
            traj.q[2],
            traj.qd[1]
        );
        assert_eq!(stats.limit_stops, 1, "{method:?}: one stop at the lower limit: {stats:?}");
        let hit = traj.q.iter().position(|&q| q == -1.0).expect("the pendulum should reach its lower limit");
        assert!(traj.t[hit] < 1.0, "{method:?}: fell in {} s", traj.t[hit]);
        for r in hit..traj.len() {
            assert_eq!((traj.q[r], traj.qd[r]), (-1.0, 0.0), "{method:?}: row {r}");
        }
        // the fall conserves energy up to the one stop's loss, which W_s accounts for (to the
        // integrator's error: the first-order methods' is 1e-2 J here)
        let last = traj.len() - 1;
        let balance = traj.energy(last) - traj.energy(0) + traj.impact_work[last];
        let tol = if matches!(method, Integrator::Rk4 | Integrator::Dopri5) { 1e-6 } else { 0.1 };
        assert!(balance.abs() < tol, "{method:?}: balance {balance:e} J");
    }
}

/// A joint held on its limit leaves it when another joint's motion turns its holding torque
/// around: on a passive two-link arm whose first joint rests on a limit the swinging second
/// link pulls it off and back, and the energy balance closes with the stops' loss throughout.
#[test]
fn a_held_joint_follows_the_sign_of_its_holding_torque() {
    let mut b = ModelBuilder::new("two-link");
    b.gravity(Vec3::new(0.0, -9.81, 0.0));
    b.add_link("base", None);
    let bob = |m: f64| Inertial { mass: m, com: Vec3::new(1.0, 0.0, 0.0), inertia: Mat3::identity() * 0.01 };
    b.add_link("upper", Some(bob(1.0)));
    b.add_link("lower", Some(bob(1.0)));
    let hang = -std::f64::consts::FRAC_PI_2;
    b.add_joint(
        JointSpec::new("shoulder", JointKind::Revolute, "base", "upper", Vec3::z())
            .position_limits(hang, 1.0),
    );
    let elbow = JointSpec::new("elbow", JointKind::Revolute, "upper", "lower", Vec3::z())
        .origin(armdyn::spatial::Se3::from_translation(Vec3::new(1.0, 0.0, 0.0)));
    b.add_joint(elbow);
    let model = b.build().unwrap();
    // the shoulder rests on its lower limit, hanging; the elbow starts swinging
    let (traj, stats) =
        run(&model, settings(Integrator::Rk4, 1e-3), Input::Zero, &[hang, 1.2], &[0.0, 0.0], 5.0);
    let held = (0..traj.len()).filter(|&r| traj.q_at(r)[0] == hang && traj.qd_at(r)[0] == 0.0).count();
    let off = (0..traj.len()).filter(|&r| traj.q_at(r)[0] > hang).count();
    assert!(held > 100 && off > 100, "held at {held} samples, off the limit at {off}");
    assert!(stats.limit_stops < stats.steps / 10, "held, not stopped every step: {stats:?}");
    for r in 0..traj.len() {
        assert!(traj.q_at(r)[0] >= hang, "row {r}");
        let balance = traj.energy(r) - traj.energy(0) + traj.impact_work[r];
        assert!(balance.abs() < 1e-6, "row {r}: balance {balance:e} J");
    }
}

#[test]
fn divergence_guard_names_step_time_and_joint_and_keeps_the_samples() {
    let model = arm();
    // Explicit Euler on a stiff undamped PD loop: |1 + iωΔt| > 1, the state grows every step.
    let input =
        Input::Controller(Controller::Pd { gains: Gains::uniform(2, 1e6, 0.0), setpoint: vec![0.0, 0.0] });
    let mut sim = Simulator::new(&model, settings(Integrator::Euler, 0.01), input, &Q0, &[0.0, 0.0]).unwrap();
    let (traj, r) = sim.run_collect(10.0);
    let e = r.unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, Error::Simulation(_)), "{e:?}");
    let step = traj.len(); // samples 0..step−1 were written; step `step` diverged
    assert!(msg.contains(&format!("step {step} ")), "{msg} (samples {step})");
    assert!(msg.contains(&format!("t = {:.6} s", step as f64 * 0.01)), "{msg}");
    assert!(msg.contains("joint 'joint") && msg.contains("exceeds the bound"), "{msg}");
    assert!(traj.len() > 2 && traj.q.iter().chain(&traj.qd).all(|v| v.is_finite() && v.abs() <= 1e6));
}

#[test]
fn divergence_guard_catches_non_finite_states() {
    let model = arm();
    let mut sim = Simulator::new(
        &model,
        settings(Integrator::Rk4, 0.01),
        Input::Constant(vec![1e308, -1e308]),
        &Q0,
        &[0.0, 0.0],
    )
    .unwrap();
    let (traj, r) = sim.run_collect(1.0);
    let msg = r.unwrap_err().to_string();
    assert!(msg.contains("step 1 ") && msg.contains("t = 0.0") && msg.contains("joint 'joint"), "{msg}");
    assert!(msg.contains("not finite"), "{msg}");
    assert_eq!(traj.len(), 1, "only the initial sample");
}

#[test]
fn bad_settings_and_inputs_are_rejected_with_their_names() {
    let model = arm();
    let err = |s: Settings, input: Input, q0: &[f64]| {
        Simulator::new(&model, s, input, q0, &[0.0, 0.0]).err().unwrap().to_string()
    };
    assert!(err(Settings { dt: 0.0, ..Settings::default() }, Input::Zero, &Q0).contains("dt = 0"));
    assert!(err(Settings::default(), Input::Constant(vec![1.0]), &Q0).contains("tau has 1 entries"));
    assert!(err(Settings::default(), Input::Zero, &[0.0]).contains("q0"));
    let pd = Input::Controller(Controller::Pd { gains: Gains::uniform(3, 1.0, 1.0), setpoint: vec![0.0; 2] });
    assert!(err(Settings::default(), pd, &Q0).contains("kp has 3 entries"));
    assert!(err(Settings { torque_limits: Some(vec![1.0, -1.0]), ..Settings::default() }, Input::Zero, &Q0)
        .contains("joint2"));
    assert!("rk5".parse::<Integrator>().unwrap_err().to_string().contains("dopri5"));
    assert_eq!("semi-implicit-euler".parse::<Integrator>().unwrap(), Integrator::SemiImplicitEuler);
}

/// Joint-limit stops on a coupled chain are impacts, not a zeroed velocity component: a passive
/// frictionless 7-link chain that keeps hitting its limits never gains energy (zeroing q̇_k
/// alone pumped it from 12 J to over 700 J in a second and then diverged), and every stopped
/// joint leaves its limit or rests on it.
#[test]
fn limit_impacts_on_a_coupled_chain_never_add_energy() {
    use armdyn::testing::{random_model, random_state, RandomModelOptions, SplitMix64};
    let model = random_model(&RandomModelOptions::chain(7, 7)).unwrap();
    let n = model.nv();
    let model = model.with_friction(&vec![0.0; n], &vec![0.0; n]).unwrap();
    let (q0, ..) = random_state(&model, &mut SplitMix64::new(1));
    for dt in [1e-3, 1e-4] {
        let (traj, stats) = run(&model, settings(Integrator::Rk4, dt), Input::Zero, &q0, &vec![0.0; n], 3.0);
        assert!(stats.limit_stops >= 5, "the chain should keep hitting its limits: {stats:?}");
        let e0 = traj.energy(0);
        let rise = (0..traj.len()).map(|r| traj.energy(r) - e0).fold(f64::NEG_INFINITY, f64::max);
        // rk4's own energy error at this step (see the passive-arm test), not impacts
        assert!(rise <= 1e-6 * (1.0 + e0.abs()), "dt = {dt}: energy rose by {rise:e} J above {e0} J");
        assert!(traj.energy(traj.len() - 1) < e0 - 1.0, "the impacts should dissipate energy");
        for r in 0..traj.len() {
            for (k, j) in model.joints().iter().enumerate() {
                let (q, qd) = (traj.q_at(r)[k], traj.qd_at(r)[k]);
                if j.limits.lower == Some(q) {
                    assert!(qd >= 0.0, "row {r}: joint {k} on its lower limit moving into it ({qd})");
                }
                if j.limits.upper == Some(q) {
                    assert!(qd <= 0.0, "row {r}: joint {k} on its upper limit moving into it ({qd})");
                }
            }
        }
    }
}

/// The joint-limit stops remove energy, and that energy is its own term `W_s`: with it the
/// balance `E(t) − E(0) = W_τ − W_f − W_s` closes to the integrator's error (it used to be
/// reported as a "balance error" of −54 J on the falling Panda).
#[test]
fn the_energy_removed_by_joint_limit_stops_closes_the_balance() {
    let model = armdyn::load_model("panda").unwrap();
    let n = model.nv();
    let q0: Vec<f64> =
        model.joints().iter().map(|j| 0.5 * (j.limits.lower.unwrap() + j.limits.upper.unwrap())).collect();
    let s = Settings { friction: Friction::Viscous, ..settings(Integrator::Rk4, 1e-3) };
    let (traj, stats) = run(&model, s, Input::Zero, &q0, &vec![0.0; n], 2.0);
    assert!(stats.limit_stops >= 5, "the Panda should fall onto its limits: {stats:?}");
    let last = traj.len() - 1;
    let w_s = traj.impact_work[last];
    assert!(w_s > 10.0, "stops removed {w_s} J");
    // The impulses only remove energy; putting a joint that overshot back onto its limit raises
    // P by up to |g_k| |Δq_k| ≤ |g_k| |q̇_k| Δt, which a slow impact's loss may not outweigh. So
    // W_s may fall by at most Σ_k max|g_k| max|q̇_k| Δt in one step.
    let mut data = Data::new(&model);
    let (mut g_max, mut qd_max) = (vec![0.0f64; n], vec![0.0f64; n]);
    for r in 0..traj.len() {
        let g = gravity(&model, &mut data, traj.q_at(r)).unwrap();
        for k in 0..n {
            g_max[k] = g_max[k].max(g[k].abs());
            qd_max[k] = qd_max[k].max(traj.qd_at(r)[k].abs());
        }
    }
    let snap_bound: f64 = (0..n).map(|k| g_max[k] * qd_max[k] * 1e-3).sum();
    for r in 1..traj.len() {
        assert!(
            traj.impact_work[r] >= traj.impact_work[r - 1] - snap_bound,
            "a stop added {:e} J at row {r}, more than the projection's bound {snap_bound:e} J",
            traj.impact_work[r - 1] - traj.impact_work[r]
        );
        let balance = traj.energy(r) - traj.energy(0) - traj.actuator_work[r]
            + traj.friction_work[r]
            + traj.impact_work[r];
        assert!(balance.abs() < 1e-5, "row {r}: balance {balance:e} J with W_s = {} J", traj.impact_work[r]);
    }
}

/// A fixed-step method takes exactly round(T/Δt) steps at t_k = k Δt, however long the run
/// (a 10 s run used to take 10624 steps: time accumulated in floating point split some
/// intervals in two), and explicit Euler is then the textbook scheme, bit for bit.
#[test]
fn fixed_step_methods_take_exactly_duration_over_dt_steps_at_k_dt() {
    let model = arm();
    for method in [Integrator::Euler, Integrator::SemiImplicitEuler, Integrator::Rk4] {
        for (duration, dt) in [(20.0, 1e-3), (7.3, 1e-2), (3.0, 5e-3)] {
            let (traj, stats) = run(&model, settings(method, dt), Input::Zero, &Q0, &QD0, duration);
            let steps = (duration / dt).round() as u64;
            assert_eq!(stats.steps, steps, "{method:?}: T = {duration}, Δt = {dt}");
            assert_eq!(traj.len() as u64, steps + 1);
            for (k, &t) in traj.t.iter().enumerate() {
                assert_eq!(t, k as f64 * dt, "{method:?}: sample {k}");
            }
        }
    }
    // explicit Euler by hand: q ← q + Δt q̇, q̇ ← q̇ + Δt q̈(q, q̇), 25 000 steps
    let dt = 1e-3;
    let (traj, _) = run(&model, settings(Integrator::Euler, dt), Input::Zero, &Q0, &QD0, 25.0);
    let mut data = Data::new(&model);
    let (mut q, mut qd) = (Q0.to_vec(), QD0.to_vec());
    for _ in 0..25_000 {
        let qdd = armdyn::aba(&model, &mut data, &q, &qd, &[0.0, 0.0], Friction::None).unwrap().clone();
        for j in 0..2 {
            q[j] += dt * qd[j];
            qd[j] += dt * qdd[j];
        }
    }
    let last = traj.len() - 1;
    assert_eq!(traj.q_at(last), q.as_slice(), "explicit Euler is the textbook scheme");
    assert_eq!(traj.qd_at(last), qd.as_slice());
}

#[test]
fn a_decimating_sink_keeps_every_kth_sample_and_the_last() {
    use armdyn::simulate::{output_intervals, Decimate, Trajectory};
    let model = arm();
    let new =
        || Simulator::new(&model, settings(Integrator::Rk4, 0.01), Input::Zero, &Q0, &[0.0, 0.0]).unwrap();
    let (all, r) = new().run_collect(1.0);
    r.unwrap();
    let total = output_intervals(1.0, 0.01) + 1;
    assert_eq!(all.len() as u64, total);
    // a pair of sinks: every sample and every 7th (rows 0, 7, …, 98, and the last, 100)
    let mut pair = (Trajectory::new(2), Decimate::new(Trajectory::new(2), total, 7));
    new().run_into::<Error>(1.0, &mut pair).unwrap();
    assert_eq!(pair.0, all, "the same samples as run_collect, bit for bit");
    let kept = pair.1.into_inner();
    let rows: Vec<usize> = (0..all.len()).filter(|r| r % 7 == 0 || r + 1 == all.len()).collect();
    assert_eq!(kept.len(), rows.len());
    for (k, &r) in rows.iter().enumerate() {
        assert_eq!((kept.t[k], kept.q_at(k), kept.tau_at(k)), (all.t[r], all.q_at(r), all.tau_at(r)));
        assert_eq!(kept.energy(k), all.energy(r));
    }
}
