//! The linearisation on the configuration manifold (nq ≠ nv), in the tangent space: the state's
//! perturbation δx = (δq, δq̇) has 2 nv entries, `q ⊕ δq` at the start and `q⁺ ⊖ q⁺_ref` at the
//! end of a step.
//!
//! - the step Jacobians A_d, B_d of euler, semi-implicit-euler, rk4 and implicit-euler on solo12,
//!   b1-z1 and a random tree with spherical, planar and free-flyer joints, against central
//!   differences of the simulator's own step (perturbed with `integrate`, measured with
//!   `difference`): relative error ≤ 1e-6;
//! - the continuous A, B against central differences of the flow's rate: the tangent error's
//!   rate `d/dt (q_ε(t) ⊖ q(t))` at t = 0 (central in t along `q ⊕ t q̇`) and q̈ of forward
//!   dynamics: relative error ≤ 1e-6 (the upper-left block is `−ad_q̇`, zero at rest).

use armdyn::linearize::{linearize, Point};
use armdyn::loaders::urdf;
use armdyn::model::JointKind;
use armdyn::simulate::{Input, Integrator, JointLimits, Settings, Simulator};
use armdyn::testing::{random_model, random_state, RandomModelOptions, SplitMix64};
use armdyn::{aba, Data, Friction, Model};
use nalgebra::DMatrix;

fn b1_z1() -> Model {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/pinocchio-floating/urdf");
    let options = urdf::LoadOptions { root: JointKind::FreeFlyer, ..Default::default() };
    urdf::from_file_with(dir.join("b1-z1.urdf"), &options).unwrap()
}

/// A model with its state (q, q̇) and torque τ.
type Case = (Model, Vec<f64>, Vec<f64>, Vec<f64>);

/// The models: solo12, b1-z1 (free-flyer roots) and a random tree with multi-dof joints; a state with every velocity non-zero, and a torque.
fn cases() -> Vec<Case> {
    let tree = random_model(&RandomModelOptions::multi_dof(12, 7)).unwrap();
    assert!(!tree.is_one_axis());
    [armdyn::load_model("solo12").unwrap(), b1_z1(), tree]
        .into_iter()
        .enumerate()
        .map(|(i, model)| {
            let (q, _, _, _) = random_state(&model, &mut SplitMix64::new(3 + i as u64));
            let n = model.nv();
            let qd: Vec<f64> = (0..n).map(|k| 0.8 * ((k as f64) * 1.3 + 0.4).sin()).collect();
            let tau: Vec<f64> = (0..n).map(|k| 0.3 * ((k as f64) * 0.7).cos()).collect();
            (model, q, qd, tau)
        })
        .collect()
}

/// One step of the simulator (joint limits ignored, τ held).
fn step(
    model: &Model,
    integrator: Integrator,
    h: f64,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> (Vec<f64>, Vec<f64>) {
    let settings = Settings {
        integrator,
        dt: h,
        friction: Friction::Full,
        joint_limits: JointLimits::Ignore,
        ..Default::default()
    };
    let mut sim = Simulator::new(model, settings, Input::Constant(tau.to_vec()), q, qd).unwrap();
    sim.advance_to(h).unwrap();
    (sim.q().to_vec(), sim.qd().to_vec())
}

/// `max |a − b| / max |b|`.
fn relative(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax()
}

/// The state `(q ⊕ δq, q̇ + δq̇)` for `dx = (δq, δq̇)`.
fn perturbed(model: &Model, q: &[f64], qd: &[f64], dx: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = model.nv();
    let mut qp = vec![0.0; model.nq()];
    model.integrate(q, &dx[..n], &mut qp).unwrap();
    (qp, qd.iter().zip(&dx[n..]).map(|(a, b)| a + b).collect())
}

/// The tangent difference `(q1 ⊖ q0, q̇1 − q̇0)`.
fn tangent(model: &Model, x0: &(Vec<f64>, Vec<f64>), x1: &(Vec<f64>, Vec<f64>)) -> Vec<f64> {
    let mut d = vec![0.0; model.nv()];
    model.difference(&x0.0, &x1.0, &mut d).unwrap();
    d.extend(x1.1.iter().zip(&x0.1).map(|(a, b)| a - b));
    d
}

#[test]
fn step_jacobians_match_central_differences_of_the_simulators_step_on_the_manifold() {
    let (h, eps) = (2e-3, 1e-6);
    // and a floating model with passive torques (a hinge spring, gravity compensation: their
    // ∂/∂q taken at q ⊕ ±ε e_k), from its key
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/mujoco/synthetic/floating_actuated.xml");
    let sprung = armdyn::load_model(path).unwrap();
    assert!(!sprung.springs().is_empty() && !sprung.gravity_compensation().is_empty());
    let key = sprung.keyframe("crouch").unwrap();
    let (q, qd) = (key.q.clone(), key.qd.clone());
    let tau: Vec<f64> = (0..sprung.nv()).map(|k| 0.2 * ((k as f64) * 0.9).sin()).collect();
    for (model, q, qd, tau) in cases().into_iter().chain([(sprung, q, qd, tau)]) {
        let n = model.nv();
        for integrator in
            [Integrator::Euler, Integrator::SemiImplicitEuler, Integrator::Rk4, Integrator::ImplicitEuler]
        {
            let lin = linearize(&model, &q, &qd, Point::Torque(&tau), Friction::Full, Some((integrator, h)))
                .unwrap();
            let s = lin.step.unwrap();
            assert_eq!(
                (s.ad.shape(), s.bd.shape(), s.x_next.len()),
                ((2 * n, 2 * n), (2 * n, n), model.nq() + n)
            );
            let reference = step(&model, integrator, h, &q, &qd, &tau);
            assert_eq!(
                s.x_next,
                [reference.0.clone(), reference.1.clone()].concat(),
                "x_next is the simulator's"
            );
            let (mut ad, mut bd) = (DMatrix::zeros(2 * n, 2 * n), DMatrix::zeros(2 * n, n));
            for k in 0..2 * n {
                let side = |sign: f64| {
                    let mut dx = vec![0.0; 2 * n];
                    dx[k] = sign * eps;
                    let (qp, qdp) = perturbed(&model, &q, &qd, &dx);
                    tangent(&model, &reference, &step(&model, integrator, h, &qp, &qdp, &tau))
                };
                let (plus, minus) = (side(1.0), side(-1.0));
                for i in 0..2 * n {
                    ad[(i, k)] = (plus[i] - minus[i]) / (2.0 * eps);
                }
            }
            for k in 0..n {
                let side = |sign: f64| {
                    let mut t = tau.clone();
                    t[k] += sign * eps;
                    tangent(&model, &reference, &step(&model, integrator, h, &q, &qd, &t))
                };
                let (plus, minus) = (side(1.0), side(-1.0));
                for i in 0..2 * n {
                    bd[(i, k)] = (plus[i] - minus[i]) / (2.0 * eps);
                }
            }
            let (ea, eb) = (relative(&s.ad, &ad), relative(&s.bd, &bd));
            eprintln!("{} {}: A_d {ea:.1e}, B_d {eb:.1e}", model.name, integrator.name());
            assert!(
                ea <= 1e-6 && eb <= 1e-6,
                "{} {}: A_d off by {ea:e}, B_d by {eb:e}",
                model.name,
                integrator.name()
            );
        }
    }
}

#[test]
fn continuous_a_and_b_match_central_differences_of_the_flow_on_the_manifold() {
    let eps = 1e-6;
    for (model, q, qd, tau) in cases() {
        let n = model.nv();
        let lin = linearize(&model, &q, &qd, Point::Torque(&tau), Friction::Full, None).unwrap();
        assert_eq!((lin.a.shape(), lin.b.shape()), ((2 * n, 2 * n), (2 * n, n)));
        let mut data = Data::new(&model);
        let mut qdd = |q: &[f64], qd: &[f64], tau: &[f64]| {
            aba(&model, &mut data, q, qd, tau, Friction::Full).unwrap().as_slice().to_vec()
        };
        // the rate at t = 0 of g(t) = (q ⊕ t q̇) ⊖ (q_ε ⊕ t q̇_ε), central in t
        let rate = |qe: &[f64], qde: &[f64]| {
            let t = 1e-4;
            let at = |s: f64| {
                let (mut a, mut b) = (vec![0.0; model.nq()], vec![0.0; model.nq()]);
                let (v, ve): (Vec<f64>, Vec<f64>) =
                    (qd.iter().map(|x| s * x).collect(), qde.iter().map(|x| s * x).collect());
                model.integrate(&q, &v, &mut a).unwrap();
                model.integrate(qe, &ve, &mut b).unwrap();
                let mut d = vec![0.0; n];
                model.difference(&a, &b, &mut d).unwrap();
                d
            };
            let (p, m) = (at(t), at(-t));
            p.iter().zip(&m).map(|(a, b)| (a - b) / (2.0 * t)).collect::<Vec<f64>>()
        };
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        for k in 0..2 * n {
            let mut side = |sign: f64| {
                let mut dx = vec![0.0; 2 * n];
                dx[k] = sign * eps;
                let (qp, qdp) = perturbed(&model, &q, &qd, &dx);
                let mut r = rate(&qp, &qdp);
                r.extend(qdd(&qp, &qdp, &tau));
                r
            };
            let (plus, minus) = (side(1.0), side(-1.0));
            for i in 0..2 * n {
                a[(i, k)] = (plus[i] - minus[i]) / (2.0 * eps);
            }
        }
        let mut b = DMatrix::zeros(2 * n, n);
        for k in 0..n {
            let mut side = |sign: f64| {
                let mut t = tau.clone();
                t[k] += sign * eps;
                qdd(&q, &qd, &t)
            };
            let (plus, minus) = (side(1.0), side(-1.0));
            for i in 0..n {
                b[(n + i, k)] = (plus[i] - minus[i]) / (2.0 * eps);
            }
        }
        let (ea, eb) = (relative(&lin.a, &a), relative(&lin.b, &b));
        eprintln!("{}: A {ea:.1e}, B {eb:.1e}", model.name);
        assert!(ea <= 1e-6 && eb <= 1e-6, "{}: A off by {ea:e}, B by {eb:e}", model.name);
        // at rest the rate of δq is δq̇: A = [[0, 1], [∂q̈/∂q, ∂q̈/∂q̇]]
        let rest = linearize(&model, &q, &vec![0.0; n], Point::Torque(&tau), Friction::Full, None).unwrap();
        assert_eq!(rest.a.view((0, 0), (n, n)).amax(), 0.0);
        assert_eq!(rest.a.view((0, n), (n, n)), DMatrix::<f64>::identity(n, n));
    }
}
