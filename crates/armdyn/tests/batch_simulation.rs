//! `BatchSimulator` (K simulations in SIMD lanes) against `Simulator`, simulation by simulation:
//! the same bits on the Panda and a random tree with friction, a diverging simulation stopped
//! with the simulator's error while its lane neighbours go on, and the settings it refuses.

use armdyn::scalar::LANES;
use armdyn::simulate::{BatchSimulator, Input, Integrator, JointLimits, Settings, Simulator};
use armdyn::testing::{random_model, random_state, RandomModelOptions, SplitMix64};
use armdyn::{AlgorithmError, Error, Friction, Model};

fn settings(integrator: Integrator) -> Settings {
    Settings {
        integrator,
        dt: 1e-3,
        friction: Friction::Full,
        joint_limits: JointLimits::Ignore,
        ..Settings::default()
    }
}

/// K initial states and constant torques (K × nv each).
fn cases(model: &Model, k: usize, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut rng = SplitMix64::new(seed);
    let (mut q0, mut qd0, mut tau) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..k {
        let (q, qd, _, t) = random_state(model, &mut rng);
        q0.extend(q);
        qd0.extend(qd.iter().map(|v| 0.3 * v));
        tau.extend(t.iter().map(|v| 0.2 * v));
    }
    (q0, qd0, tau)
}

/// The `Simulator` of simulation `s` of a batch (rows s of `q0`, `qd0` and `tau`).
fn one_simulator<'m>(
    model: &'m Model,
    integrator: Integrator,
    (q0, qd0, tau): (&[f64], &[f64], &[f64]),
    s: usize,
) -> Simulator<'m> {
    let r = s * model.nv()..(s + 1) * model.nv();
    let input = Input::Constant(tau[r.clone()].to_vec());
    Simulator::new(model, settings(integrator), input, &q0[r.clone()], &qd0[r]).unwrap()
}

#[test]
fn every_simulation_follows_the_simulator_bit_for_bit() {
    let models = [
        armdyn::load_model("panda").unwrap(),
        random_model(&RandomModelOptions { friction: true, ..RandomModelOptions::everything(6, 3) }).unwrap(),
    ];
    for model in &models {
        for integrator in [Integrator::Rk4, Integrator::Euler] {
            let k = 2 * LANES + 3; // two full groups and a partial one
            let (q0, qd0, tau) = cases(model, k, 5);
            let mut batch = BatchSimulator::new(model, settings(integrator), &q0, &qd0, Some(&tau)).unwrap();
            batch.advance(150);
            assert_eq!((batch.len(), batch.running(), batch.steps()), (k, k, 150));
            for s in 0..k {
                let mut sim = one_simulator(model, integrator, (&q0, &qd0, &tau), s);
                sim.advance_to(150.0 * 1e-3).unwrap();
                assert_eq!(batch.q(s), sim.q(), "{} {integrator:?}: simulation {s}, q", model.name);
                assert_eq!(batch.qd(s), sim.qd(), "{} {integrator:?}: simulation {s}, q̇", model.name);
            }
        }
    }
}

#[test]
fn a_diverging_simulation_stops_with_the_simulators_error_and_the_others_go_on() {
    let model = armdyn::load_model("ur5").unwrap();
    let n = model.nv();
    let k = LANES + 2;
    let (q0, qd0, mut tau) = cases(&model, k, 9);
    let bad = 3;
    for t in &mut tau[bad * n..(bad + 1) * n] {
        *t = 1e9; // accelerates past max_state within a few steps
    }
    let mut batch = BatchSimulator::new(&model, settings(Integrator::Rk4), &q0, &qd0, Some(&tau)).unwrap();
    batch.advance(100);
    assert_eq!(batch.running(), k - 1);
    let mut sim = one_simulator(&model, Integrator::Rk4, (&q0, &qd0, &tau), bad);
    let expected = sim.advance_to(0.1).unwrap_err();
    let got = batch.error(bad).expect("the diverging simulation stopped");
    assert_eq!(got.to_string(), expected.to_string());
    assert!(matches!(got, Error::Simulation(_)), "{got}");
    for s in (0..k).filter(|s| *s != bad) {
        let mut sim = one_simulator(&model, Integrator::Rk4, (&q0, &qd0, &tau), s);
        sim.advance_to(0.1).unwrap();
        assert_eq!(batch.q(s), sim.q(), "simulation {s} beside the diverging one");
    }
}

#[test]
fn unsupported_settings_and_bad_inputs_are_named() {
    let model = armdyn::load_model("ur5").unwrap();
    let (q0, qd0, _) = cases(&model, 3, 1);
    let with_limits = Settings { joint_limits: JointLimits::InelasticStop, ..settings(Integrator::Rk4) };
    let e = BatchSimulator::new(&model, with_limits, &q0, &qd0, None).err().unwrap();
    assert!(e.to_string().contains("joint_limits"), "{e}");
    let e = BatchSimulator::new(&model, settings(Integrator::Dopri5), &q0, &qd0, None).err().unwrap();
    assert!(e.to_string().contains("integrators other than euler and rk4"), "{e}");
    let e = BatchSimulator::new(&model, settings(Integrator::Rk4), &q0, &qd0[..12], None).err().unwrap();
    assert!(
        matches!(e, Error::Algorithm(AlgorithmError::Dimension { arg: "qd0", expected: 18, got: 12 })),
        "{e}"
    );
    let mut bad = q0.clone();
    bad[8] = f64::NAN;
    let e = BatchSimulator::new(&model, settings(Integrator::Rk4), &bad, &qd0, None).err().unwrap();
    assert!(matches!(e, Error::Algorithm(AlgorithmError::NonFinite { arg: "q0", index: 2, .. })), "{e}");
    let zero_dt = Settings { dt: 0.0, ..settings(Integrator::Rk4) };
    assert!(BatchSimulator::new(&model, zero_dt, &q0, &qd0, None).is_err());
}
