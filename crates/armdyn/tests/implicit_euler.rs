//! The implicit (backward) Euler integrator: stiff control where RK4 diverges, first-order
//! convergence, and every input's Jacobian (Newton converges in few iterations).

use armdyn::simulate::{Controller, Gains, Input, Integrator, Reference, Settings, Simulator};
use armdyn::{builtin, load_model, Error, Friction};

/// The example: the UR5 under PD + gravity compensation with K_p = 1e6, K_d = 2e3.
fn stiff_ur5(integrator: Integrator) -> (Vec<f64>, armdyn::Result<Simulator<'static>>) {
    let model: &'static armdyn::Model = Box::leak(Box::new(load_model("ur5").unwrap()));
    let setpoint = vec![0.0, -1.0, 1.0, 0.0, 0.3, 0.0];
    let input = Input::Controller(Controller::PdGravity {
        gains: Gains::uniform(6, 1e6, 2e3),
        setpoint: setpoint.clone(),
    });
    let settings = Settings { integrator, dt: 0.01, ..Settings::default() };
    (setpoint, Simulator::new(model, settings, input, &[0.5; 6], &[0.0; 6]))
}

#[test]
fn implicit_euler_settles_the_stiff_ur5_where_rk4_diverges() {
    let (setpoint, sim) = stiff_ur5(Integrator::ImplicitEuler);
    let mut sim = sim.unwrap();
    sim.advance_to(2.0).unwrap();
    for (k, (q, s)) in sim.q().iter().zip(&setpoint).enumerate() {
        assert!((q - s).abs() < 1e-8, "joint {k}: q = {q}, setpoint {s}");
    }
    assert!(sim.qd().iter().all(|v| v.abs() < 1e-8), "{:?}", sim.qd());
    // Newton on the exact Jacobian: few iterations per step
    let stats = sim.stats();
    assert!(stats.evaluations <= 4 * stats.steps, "{stats:?}");

    let (_, sim) = stiff_ur5(Integrator::Rk4);
    let err = sim.unwrap().advance_to(2.0).unwrap_err();
    assert!(matches!(&err, Error::Simulation(m) if m.to_string().contains("diverged")), "{err}");
}

#[test]
fn implicit_euler_converges_with_order_one() {
    let model = builtin::planar2(&Default::default()).unwrap();
    let run = |integrator, dt| {
        let settings = Settings { integrator, dt, ..Settings::default() };
        let mut sim = Simulator::new(&model, settings, Input::Zero, &[0.5, 0.5], &[0.0, 0.0]).unwrap();
        sim.advance_to(0.5).unwrap();
        sim.q().to_vec()
    };
    let exact = run(Integrator::Rk4, 1e-4);
    let err = |dt| {
        let q = run(Integrator::ImplicitEuler, dt);
        q.iter().zip(&exact).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max)
    };
    let (e1, e2) = (err(2e-3), err(1e-3));
    let order = (e1 / e2).log2();
    assert!((order - 1.0).abs() < 0.15, "order {order} (errors {e1:e}, {e2:e})");
}

#[test]
fn every_input_keeps_newton_quadratic() {
    // random tree with prismatic joints and friction, every kind of input, torque limits
    let model =
        armdyn::testing::random_model(&armdyn::testing::RandomModelOptions::everything(5, 61)).unwrap();
    let n = model.nv();
    let gains = Gains::uniform(n, 400.0, 40.0);
    let inputs = [
        Input::Zero,
        Input::Constant(vec![0.5; n]),
        Input::Controller(Controller::Pd { gains: gains.clone(), setpoint: vec![0.2; n] }),
        Input::Controller(Controller::PdGravity { gains: gains.clone(), setpoint: vec![0.2; n] }),
        Input::Controller(Controller::ComputedTorque {
            gains,
            reference: Reference::Sinusoid {
                offset: vec![0.0; n],
                amplitude: vec![0.2; n],
                frequency: vec![1.0; n],
                phase: vec![0.0; n],
            },
        }),
    ];
    for input in inputs {
        for limits in [None, Some(vec![2.0; n])] {
            let settings = Settings {
                integrator: Integrator::ImplicitEuler,
                dt: 5e-3,
                friction: Friction::Viscous,
                torque_limits: limits.clone(),
                joint_limits: armdyn::simulate::JointLimits::Ignore,
                ..Settings::default()
            };
            let mut sim =
                Simulator::new(&model, settings, input.clone(), &vec![0.1; n], &vec![0.0; n]).unwrap();
            sim.advance_to(0.5).unwrap();
            let s = sim.stats();
            // (a wrong Jacobian converges linearly, if at all: many more iterations)
            assert!(s.evaluations <= 5 * s.steps, "{input:?}, limits {limits:?}: {s:?}");
        }
    }
}
