//! Joints of several degrees of freedom (spherical, free-flyer, planar) on random trees: the
//! physics invariants of the recursive algorithms in the tangent space, the configuration
//! manifold (integrate, difference, their Jacobians), bad input, and the modules that refuse
//! such joints with a typed error. Pinocchio's own numbers are `floating_reference.rs`.
#![allow(non_snake_case)]

use armdyn::model::{IntegrateArgument, JointKind};
use armdyn::testing::{random_configuration, random_model, random_state, RandomModelOptions, SplitMix64};
use armdyn::*;
use nalgebra::{DMatrix, DVector};

mod common;
use common::tol;

/// Random trees on a free-flyer root with spherical, planar, prismatic, revolute and continuous
/// joints, fixed links, friction and armature.
fn models() -> Vec<Model> {
    let mut out: Vec<Model> = [(1usize, 1u64), (2, 2), (4, 3), (7, 4), (12, 5), (20, 6)]
        .into_iter()
        .map(|(n, seed)| random_model(&RandomModelOptions::multi_dof(n, seed)).unwrap())
        .collect();
    // more trees of eight joints, and aligned axes (quarter-turn origins)
    for seed in 7..10 {
        let mut opts = RandomModelOptions::multi_dof(8, seed);
        opts.aligned_axes = seed % 2 == 0;
        out.push(random_model(&opts).unwrap());
    }
    let kinds: Vec<JointKind> = out.iter().flat_map(|m| m.joints().iter().map(|j| j.kind)).collect();
    for k in [JointKind::FreeFlyer, JointKind::Spherical, JointKind::Planar] {
        assert!(kinds.contains(&k), "the random models have no {k:?} joint");
    }
    out
}

fn scale(m: &[f64]) -> f64 {
    1.0 + m.iter().fold(0.0f64, |a, x| a.max(x.abs()))
}

fn close(a: &[f64], b: &[f64], rel: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let s = scale(a).max(scale(b));
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!((x - y).abs() <= rel * s, "{what}[{k}]: {x:e} vs {y:e} (scale {s:e})");
    }
}

/// `q ⊕ h v`.
fn moved(model: &Model, q: &[f64], v: &[f64], h: f64) -> Vec<f64> {
    let dv: Vec<f64> = v.iter().map(|x| x * h).collect();
    let mut out = vec![0.0; model.nq()];
    model.integrate(q, &dv, &mut out).unwrap();
    out
}

#[test]
fn sizes_and_indices_follow_the_joint_kinds() {
    for model in models() {
        let (mut nq, mut nv) = (0, 0);
        for j in model.joints() {
            assert_eq!((j.idx_q, j.idx_v), (nq, nv), "{}: {}", model.name, j.name);
            nq += j.kind.nq();
            nv += j.kind.nv();
        }
        assert_eq!((model.nq(), model.nv()), (nq, nv));
        assert!(!model.is_one_axis());
        assert_eq!(model.joints()[0].kind, JointKind::FreeFlyer);
    }
}

/// M symmetric positive definite; its columns are RNEA's (M e_k = τ(q, 0, e_k) − τ(q, 0, 0));
/// ABA undoes RNEA; C q̇ + g = bias; the energies are ½ q̇ᵀ M q̇ and −Σ m gᵀ c.
#[test]
fn the_recursive_algorithms_agree_with_each_other() {
    for model in models() {
        let mut data = Data::new(&model);
        let mut rng = SplitMix64::new(11);
        let n = model.nv();
        for _ in 0..5 {
            let (q, qd, qdd, _) = random_state(&model, &mut rng);
            let m = crba(&model, &mut data, &q).unwrap().clone();
            close(m.as_slice(), m.transpose().as_slice(), tol::ALGEBRAIC, "M symmetric");
            assert!(m.clone().cholesky().is_some(), "{}: M not positive definite", model.name);
            let zero = vec![0.0; n];
            let g = rnea(&model, &mut data, &q, &zero, &zero, Friction::None).unwrap().clone();
            for k in 0..n {
                let mut e = zero.clone();
                e[k] = 1.0;
                let t = rnea(&model, &mut data, &q, &zero, &e, Friction::None).unwrap().clone();
                close((t - &g).as_slice(), m.column(k).as_slice(), tol::ALGEBRAIC, "M column vs RNEA");
            }
            let g2 = gravity(&model, &mut data, &q).unwrap().clone();
            close(g2.as_slice(), g.as_slice(), tol::ALGEBRAIC, "g vs RNEA at rest");
            let tau = rnea(&model, &mut data, &q, &qd, &qdd, Friction::Full).unwrap().clone();
            let back = aba(&model, &mut data, &q, &qd, tau.as_slice(), Friction::Full).unwrap().clone();
            close(back.as_slice(), &qdd, tol::SOLVE, "ABA(RNEA)");
            let c = coriolis(&model, &mut data, &q, &qd).unwrap().clone();
            let b = bias(&model, &mut data, &q, &qd).unwrap().clone();
            let cv = &c * DVector::from_column_slice(&qd) + &g;
            close(cv.as_slice(), b.as_slice(), tol::ALGEBRAIC, "C q̇ + g vs bias");
            let mc = data.mass_matrix.clone();
            close(mc.as_slice(), m.as_slice(), tol::ALGEBRAIC, "coriolis's M vs CRBA");
            let t = kinetic_energy(&model, &mut data, &q, &qd).unwrap();
            let v = DVector::from_column_slice(&qd);
            let half = 0.5 * v.dot(&(&m * &v));
            assert!((t - half).abs() <= tol::ALGEBRAIC * (1.0 + half.abs()), "T {t} vs ½ q̇ᵀ M q̇ {half}");
            all_terms(&model, &mut data, &q, &qd).unwrap();
            close(data.bias.as_slice(), b.as_slice(), tol::ALGEBRAIC, "all_terms bias");
            // hybrid dynamics: prescribe every other dof's acceleration, give the rest's torque
            let prescribed: Vec<bool> = (0..n).map(|k| k % 2 == 0).collect();
            let t0 = rnea(&model, &mut data, &q, &qd, &qdd, Friction::None).unwrap().clone();
            let (a, tt) =
                hybrid_dynamics(&model, &mut data, &q, &qd, &qdd, t0.as_slice(), &prescribed).unwrap();
            close(a.as_slice(), &qdd, tol::SOLVE, "hybrid q̈");
            close(tt.as_slice(), t0.as_slice(), tol::SOLVE, "hybrid τ");
        }
    }
}

/// Along q(t) = q ⊕ t q̇: Ṁ = C + Cᵀ (central differences), and g = ∂P/∂q through integrate.
#[test]
fn mdot_is_c_plus_c_transpose_and_g_is_the_gradient_of_p_in_the_tangent_space() {
    let h = 1e-5;
    for model in models() {
        let mut data = Data::new(&model);
        let mut rng = SplitMix64::new(12);
        let n = model.nv();
        for _ in 0..3 {
            let (q, qd, ..) = random_state(&model, &mut rng);
            let c = coriolis(&model, &mut data, &q, &qd).unwrap().clone();
            let mp = crba(&model, &mut data, &moved(&model, &q, &qd, h)).unwrap().clone();
            let mm = crba(&model, &mut data, &moved(&model, &q, &qd, -h)).unwrap().clone();
            let mdot = (mp - mm) / (2.0 * h);
            close(mdot.as_slice(), (&c + c.transpose()).as_slice(), tol::FINITE_DIFFERENCE, "Ṁ vs C + Cᵀ");
            let g = gravity(&model, &mut data, &q).unwrap().clone();
            for k in 0..n {
                let mut e = vec![0.0; n];
                e[k] = 1.0;
                let pp = potential_energy(&model, &mut data, &moved(&model, &q, &e, h)).unwrap();
                let pm = potential_energy(&model, &mut data, &moved(&model, &q, &e, -h)).unwrap();
                let d = (pp - pm) / (2.0 * h);
                assert!(
                    (d - g[k]).abs() <= tol::FINITE_DIFFERENCE * (1.0 + g.amax()),
                    "{}: ∂P/∂q_{k} {d} vs g {}",
                    model.name,
                    g[k]
                );
            }
        }
    }
}

/// dE/dt = q̇ᵀ τ without friction, along the motion ABA gives: E at q ⊕ (±h q̇ + ½ h² q̈),
/// q̇ ± h q̈.
#[test]
fn the_energy_balance_closes() {
    let h = 1e-5;
    for model in models() {
        let mut data = Data::new(&model);
        let mut rng = SplitMix64::new(13);
        for _ in 0..3 {
            let (q, qd, _, tau) = random_state(&model, &mut rng);
            let a = aba(&model, &mut data, &q, &qd, &tau, Friction::None).unwrap().clone();
            let energy = |sign: f64, data: &mut Data| {
                let step: Vec<f64> =
                    qd.iter().zip(a.iter()).map(|(v, a)| sign * h * v + 0.5 * h * h * a).collect();
                let qn = moved(&model, &q, &step, 1.0);
                let vn: Vec<f64> = qd.iter().zip(a.iter()).map(|(v, a)| v + sign * h * a).collect();
                mechanical_energy(&model, data, &qn, &vn).unwrap()
            };
            let de = (energy(1.0, &mut data) - energy(-1.0, &mut data)) / (2.0 * h);
            let power: f64 = qd.iter().zip(&tau).map(|(v, t)| v * t).sum();
            assert!(
                (de - power).abs() <= 1e-5 * (1.0 + power.abs()),
                "{}: dE/dt {de} vs q̇ᵀτ {power}",
                model.name
            );
        }
    }
}

/// The Jacobians against the motion: J q̇ is the time derivative of the frame's pose and of the
/// body's centre of mass along q ⊕ t q̇.
#[test]
fn jacobians_give_the_velocities_along_the_manifold() {
    let h = 1e-6;
    for model in models() {
        let mut data = Data::new(&model);
        let mut rng = SplitMix64::new(14);
        let (q, qd, ..) = random_state(&model, &mut rng);
        let frame = model.frames().len() - 1;
        let j =
            frame_jacobian(&model, &mut data, &q, frame, ReferenceFrame::LocalWorldAligned).unwrap().clone();
        let v = &j * DVector::from_column_slice(&qd);
        forward_kinematics(&model, &mut data, &moved(&model, &q, &qd, h)).unwrap();
        let p = frame_placement(&model, &data, frame).unwrap();
        forward_kinematics(&model, &mut data, &moved(&model, &q, &qd, -h)).unwrap();
        let m = frame_placement(&model, &data, frame).unwrap();
        let lin = (p.trans - m.trans) / (2.0 * h);
        let w = p.rot * m.rot.transpose();
        let ang = nalgebra::Vector3::new(w[(2, 1)] - w[(1, 2)], w[(0, 2)] - w[(2, 0)], w[(1, 0)] - w[(0, 1)])
            / (4.0 * h);
        close(
            &[v[0], v[1], v[2], v[3], v[4], v[5]],
            &[ang.x, ang.y, ang.z, lin.x, lin.y, lin.z],
            1e-6,
            "frame velocity",
        );
        let last = model.joints().len() - 1;
        let jc = body_com_jacobian(&model, &mut data, &q, last).unwrap().clone();
        let vc = &jc * DVector::from_column_slice(&qd);
        let com = |q: &[f64], data: &mut Data| {
            forward_kinematics(&model, data, q).unwrap();
            let pose = joint_placement(&model, data, last).unwrap();
            pose.act_point(&model.joints()[last].body.com())
        };
        let d = (com(&moved(&model, &q, &qd, h), &mut data) - com(&moved(&model, &q, &qd, -h), &mut data))
            / (2.0 * h);
        close(vc.as_slice(), d.as_slice(), 1e-6, "centre-of-mass velocity");
    }
}

#[test]
fn integrate_and_difference_are_inverse_and_their_jacobians_match_differences() {
    let h = 1e-6;
    for model in models() {
        let mut rng = SplitMix64::new(15);
        let (n, nq) = (model.nv(), model.nq());
        for _ in 0..4 {
            let q = random_configuration(&model, &mut rng);
            let q2 = random_configuration(&model, &mut rng);
            let v: Vec<f64> = (0..n).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let q1 = moved(&model, &q, &v, 1.0);
            let mut d = vec![0.0; n];
            model.difference(&q, &q1, &mut d).unwrap();
            close(&d, &v, tol::ALGEBRAIC, "difference(q, q ⊕ v)");
            model.difference(&q, &q2, &mut d).unwrap();
            let back = moved(&model, &q, &d, 1.0);
            let mut e = vec![0.0; n];
            model.difference(&q2, &back, &mut e).unwrap();
            close(&e, &vec![0.0; n], tol::ALGEBRAIC, "q ⊕ (q2 ⊖ q) = q2");
            let mut mid = vec![0.0; nq];
            model.interpolate(&q, &q2, 0.5, &mut mid).unwrap();
            let (mut a, mut b) = (vec![0.0; n], vec![0.0; n]);
            model.difference(&q, &mid, &mut a).unwrap();
            model.difference(&mid, &q2, &mut b).unwrap();
            close(&a, &b, 1e-9, "interpolate halfway");
            // the Jacobians: columns by central differences of difference(q ⊕ v, ·)
            for (argument, what) in
                [(IntegrateArgument::Velocity, "∂/∂v"), (IntegrateArgument::Configuration, "∂/∂q")]
            {
                let mut jac = DMatrix::zeros(0, 0);
                model.integrate_jacobian(&q, &v, argument, &mut jac).unwrap();
                for k in 0..n {
                    let mut dk = vec![0.0; n];
                    let moved_k = |s: f64| match argument {
                        IntegrateArgument::Velocity => {
                            let mut w = v.clone();
                            w[k] += s * h;
                            moved(&model, &q, &w, 1.0)
                        }
                        IntegrateArgument::Configuration => {
                            let mut e = vec![0.0; n];
                            e[k] = s * h;
                            moved(&model, &moved(&model, &q, &e, 1.0), &v, 1.0)
                        }
                    };
                    let (p, m) = (moved_k(1.0), moved_k(-1.0));
                    model.difference(&m, &p, &mut dk).unwrap();
                    let col: Vec<f64> = dk.iter().map(|x| x / (2.0 * h)).collect();
                    close(jac.column(k).as_slice(), &col, 1e-7, what);
                }
            }
        }
    }
}

#[test]
fn bad_configurations_are_refused_naming_the_joint() {
    let model = random_model(&RandomModelOptions::multi_dof(4, 3)).unwrap();
    let mut data = Data::new(&model);
    let (q, qd, qdd, _) = random_state(&model, &mut SplitMix64::new(1));
    let e = rnea(&model, &mut data, &qd, &qd, &qdd, Friction::None).unwrap_err();
    assert!(
        matches!(e, AlgorithmError::ConfigurationDimension { arg: "q", got, .. } if got == model.nv()),
        "{e}"
    );
    assert!(e.to_string().contains(&format!("nq = {}", model.nq())), "{e}");
    let e = rnea(&model, &mut data, &q, &q, &qdd, Friction::None).unwrap_err();
    assert!(matches!(e, AlgorithmError::Dimension { arg: "qd", .. }), "{e}");
    let mut bad = q.clone();
    bad[3] *= 1.01; // the free-flyer's quaternion
    let e = crba(&model, &mut data, &bad).unwrap_err();
    assert!(matches!(&e, AlgorithmError::NotUnit { index: 3, joint, .. } if joint == "j0"), "{e}");
    model.normalize(&mut bad).unwrap();
    assert!(crba(&model, &mut data, &bad).is_ok());
    bad[5] = f64::NAN;
    let e = aba(&model, &mut data, &bad, &qd, &qdd, Friction::None).unwrap_err();
    assert!(matches!(&e, AlgorithmError::NonFinite { index: 5, joint, .. } if joint == "j0"), "{e}");
    let mut zero = q.clone();
    zero[3..7].fill(0.0);
    assert!(matches!(model.normalize(&mut zero), Err(AlgorithmError::NotUnit { .. })));
}

/// The modules that handle one-axis joints only refuse a multi-dof model with an error naming the
/// module and the joint, never a panic or a wrong answer.
#[test]
fn one_axis_modules_refuse_multi_dof_joints_by_name() {
    let model = random_model(&RandomModelOptions::multi_dof(4, 3)).unwrap();
    let (q, qd, qdd, tau) = random_state(&model, &mut SplitMix64::new(1));
    let (mut data, mut dv) = (Data::new(&model), Derivatives::new(&model));
    let unsupported = |e: Error, module: &str| match e {
        Error::Algorithm(AlgorithmError::Unsupported { module: m, joint, kind }) => {
            assert_eq!((m, joint.as_str(), kind), (module, "j0", "floating"))
        }
        other => panic!("{module}: {other}"),
    };
    let alg = |e: AlgorithmError, module: &str| unsupported(e.into(), module);
    alg(
        rnea_derivatives(&model, &mut data, &mut dv, &q, &qd, &qdd, Friction::None).unwrap_err(),
        "the analytical derivatives",
    );
    alg(
        aba_derivatives(&model, &mut data, &mut dv, &q, &qd, &tau, Friction::None).unwrap_err(),
        "the analytical derivatives",
    );
    alg(gravity_derivatives(&model, &mut data, &mut dv, &q).unwrap_err(), "the analytical derivatives");
    unsupported(lagrange::mass_matrix(&model, &q).unwrap_err(), "the Euler–Lagrange route");
    let sym = symbolic::sym_model(&model, &symbolic::Symbols::Numeric, false);
    unsupported(symbolic::closed_form(&sym, Friction::None).err().unwrap(), "the symbolic closed forms");
    let settings = simulate::Settings::default();
    let e = simulate::Simulator::new(&model, settings, simulate::Input::Zero, &q, &qd).err().unwrap();
    unsupported(e, "the simulator");
}

/// The joint-torque regressor on multi-dof trees: one 10-column block per joint (its body),
/// rows per dof; `Y π = rnea` for the model's own π and for other bodies put in by
/// `with_bodies` (Y does not depend on π); block j is zero in the rows of dofs that do not carry
/// joint j's body; bad input is refused naming the argument.
#[test]
fn the_regressor_has_one_block_per_joint_and_y_pi_is_the_rnea_torque() {
    use armdyn::algorithms::regressor::{
        body_from_parameters, joint_torque_regressor, parameters, Regressor,
    };
    for (m, model) in models().into_iter().enumerate() {
        let joints = model.joints().len();
        let model = model.with_armature(&vec![0.0; joints]).unwrap();
        let (mut data, mut reg) = (Data::new(&model), Regressor::new(&model));
        assert_eq!(reg.y.shape(), (model.nv(), 10 * joints), "model {m}");
        let pi = parameters(&model);
        assert_eq!(pi.len(), 10 * joints);
        // the same bodies back through with_bodies: the same π
        let bodies: Vec<_> =
            (0..joints).map(|j| body_from_parameters(&pi.as_slice()[10 * j..10 * j + 10])).collect();
        let again = model.clone().with_bodies(&bodies, None, None, None).unwrap();
        assert_eq!(parameters(&again), pi, "model {m}");
        // other bodies: every joint's body shifted and scaled
        let other: Vec<_> = model
            .joints()
            .iter()
            .enumerate()
            .map(|(j, joint)| {
                let mut b = joint.body;
                b.mass *= 1.5 + 0.1 * j as f64;
                b.h *= 1.5 + 0.1 * j as f64;
                b.i_o *= 1.5 + 0.1 * j as f64;
                b
            })
            .collect();
        let heavier = model.clone().with_bodies(&other, None, None, None).unwrap();
        let mut rng = SplitMix64::new(40 + m as u64);
        for _ in 0..4 {
            let (q, qd, qdd, _) = random_state(&model, &mut rng);
            let y = joint_torque_regressor(&model, &mut data, &mut reg, &q, &qd, &qdd).unwrap().clone();
            for (what, mdl) in [("own", &model), ("heavier", &heavier)] {
                let tau = rnea(mdl, &mut data, &q, &qd, &qdd, Friction::None).unwrap().clone();
                let y_pi = &y * parameters(mdl);
                close(
                    y_pi.as_slice(),
                    tau.as_slice(),
                    tol::ALGEBRAIC,
                    &format!("model {m} ({what}): Y π vs rnea"),
                );
            }
            for j in 0..joints {
                let b = model.joints()[j].idx_v + model.joints()[j].kind.nv() - 1;
                for i in 0..model.nv() {
                    if !model.is_ancestor(i, b) {
                        assert!(
                            y.view((i, 10 * j), (1, 10)).iter().all(|&x| x == 0.0),
                            "model {m}: Y[{i}, block {j}]"
                        );
                    }
                }
            }
        }
        // q of length nv, a non-unit quaternion: refused by name
        let (q, qd, qdd, _) = random_state(&model, &mut rng);
        let e = joint_torque_regressor(&model, &mut data, &mut reg, &qd, &qd, &qdd).unwrap_err();
        assert!(matches!(e, AlgorithmError::ConfigurationDimension { arg: "q", .. }), "model {m}: {e}");
        if let Some(j) =
            model.joints().iter().find(|j| j.kind == JointKind::Spherical || j.kind == JointKind::FreeFlyer)
        {
            let mut bad = q.clone();
            bad[j.idx_q + if j.kind == JointKind::FreeFlyer { 3 } else { 0 }] += 0.1;
            let e = joint_torque_regressor(&model, &mut data, &mut reg, &bad, &qd, &qdd).unwrap_err();
            match e {
                AlgorithmError::NotUnit { arg: "q", joint, .. } => assert_eq!(joint, j.name),
                other => panic!("model {m}: {other}"),
            }
        }
        // a regressor made for another model: other rows, or a block per dof instead of per joint
        let mut small = Regressor::new(&load_model("planar2").unwrap());
        let e = joint_torque_regressor(&model, &mut data, &mut small, &q, &qd, &qdd).unwrap_err();
        assert!(matches!(e, AlgorithmError::Dimension { arg: "regressor", .. }), "model {m}: {e}");
        let mut per_dof = Regressor::new(&model);
        per_dof.y = DMatrix::zeros(model.nv(), 10 * model.nv());
        let e = joint_torque_regressor(&model, &mut data, &mut per_dof, &q, &qd, &qdd).unwrap_err();
        assert!(
            matches!(e, AlgorithmError::JointCount { arg: "regressor", expected, got } if expected == joints && got == model.nv()),
            "model {m}: {e}"
        );
    }
}
