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
use common::{for_random_states, tol};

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
    for_random_states(&models(), 11, 5, |model, data, (q, qd, qdd, _)| {
        let n = model.nv();
        let m = crba(model, data, &q).unwrap().clone();
        close(m.as_slice(), m.transpose().as_slice(), tol::ALGEBRAIC, "M symmetric");
        assert!(m.clone().cholesky().is_some(), "{}: M not positive definite", model.name);
        let zero = vec![0.0; n];
        let g = rnea(model, data, &q, &zero, &zero, Friction::None).unwrap().clone();
        for k in 0..n {
            let mut e = zero.clone();
            e[k] = 1.0;
            let t = rnea(model, data, &q, &zero, &e, Friction::None).unwrap().clone();
            close((t - &g).as_slice(), m.column(k).as_slice(), tol::ALGEBRAIC, "M column vs RNEA");
        }
        let g2 = gravity(model, data, &q).unwrap().clone();
        close(g2.as_slice(), g.as_slice(), tol::ALGEBRAIC, "g vs RNEA at rest");
        let tau = rnea(model, data, &q, &qd, &qdd, Friction::Full).unwrap().clone();
        let back = aba(model, data, &q, &qd, tau.as_slice(), Friction::Full).unwrap().clone();
        close(back.as_slice(), &qdd, tol::SOLVE, "ABA(RNEA)");
        let c = coriolis(model, data, &q, &qd).unwrap().clone();
        let b = bias(model, data, &q, &qd).unwrap().clone();
        let cv = &c * DVector::from_column_slice(&qd) + &g;
        close(cv.as_slice(), b.as_slice(), tol::ALGEBRAIC, "C q̇ + g vs bias");
        let mc = data.mass_matrix.clone();
        close(mc.as_slice(), m.as_slice(), tol::ALGEBRAIC, "coriolis's M vs CRBA");
        let t = kinetic_energy(model, data, &q, &qd).unwrap();
        let v = DVector::from_column_slice(&qd);
        let half = 0.5 * v.dot(&(&m * &v));
        assert!((t - half).abs() <= tol::ALGEBRAIC * (1.0 + half.abs()), "T {t} vs ½ q̇ᵀ M q̇ {half}");
        all_terms(model, data, &q, &qd).unwrap();
        close(data.bias.as_slice(), b.as_slice(), tol::ALGEBRAIC, "all_terms bias");
        // hybrid dynamics: prescribe every other dof's acceleration, give the rest's torque
        let prescribed: Vec<bool> = (0..n).map(|k| k % 2 == 0).collect();
        let t0 = rnea(model, data, &q, &qd, &qdd, Friction::None).unwrap().clone();
        let (a, tt) = hybrid_dynamics(model, data, &q, &qd, &qdd, t0.as_slice(), &prescribed).unwrap();
        close(a.as_slice(), &qdd, tol::SOLVE, "hybrid q̈");
        close(tt.as_slice(), t0.as_slice(), tol::SOLVE, "hybrid τ");
    });
}

/// Along q(t) = q ⊕ t q̇: Ṁ = C + Cᵀ (central differences), and g = ∂P/∂q through integrate.
#[test]
fn mdot_is_c_plus_c_transpose_and_g_is_the_gradient_of_p_in_the_tangent_space() {
    let h = 1e-5;
    for_random_states(&models(), 12, 3, |model, data, (q, qd, ..)| {
        let n = model.nv();
        let c = coriolis(model, data, &q, &qd).unwrap().clone();
        let mp = crba(model, data, &moved(model, &q, &qd, h)).unwrap().clone();
        let mm = crba(model, data, &moved(model, &q, &qd, -h)).unwrap().clone();
        let mdot = (mp - mm) / (2.0 * h);
        close(mdot.as_slice(), (&c + c.transpose()).as_slice(), tol::FINITE_DIFFERENCE, "Ṁ vs C + Cᵀ");
        let g = gravity(model, data, &q).unwrap().clone();
        for k in 0..n {
            let mut e = vec![0.0; n];
            e[k] = 1.0;
            let pp = potential_energy(model, data, &moved(model, &q, &e, h)).unwrap();
            let pm = potential_energy(model, data, &moved(model, &q, &e, -h)).unwrap();
            let d = (pp - pm) / (2.0 * h);
            assert!(
                (d - g[k]).abs() <= tol::FINITE_DIFFERENCE * (1.0 + g.amax()),
                "{}: ∂P/∂q_{k} {d} vs g {}",
                model.name,
                g[k]
            );
        }
    });
}

/// dE/dt = q̇ᵀ τ without friction, along the motion ABA gives: E at q ⊕ (±h q̇ + ½ h² q̈),
/// q̇ ± h q̈.
#[test]
fn the_energy_balance_closes() {
    let h = 1e-5;
    for_random_states(&models(), 13, 3, |model, data, (q, qd, _, tau)| {
        let a = aba(model, data, &q, &qd, &tau, Friction::None).unwrap().clone();
        let energy = |sign: f64, data: &mut Data| {
            let step: Vec<f64> =
                qd.iter().zip(a.iter()).map(|(v, a)| sign * h * v + 0.5 * h * h * a).collect();
            let qn = moved(model, &q, &step, 1.0);
            let vn: Vec<f64> = qd.iter().zip(a.iter()).map(|(v, a)| v + sign * h * a).collect();
            mechanical_energy(model, data, &qn, &vn).unwrap()
        };
        let de = (energy(1.0, data) - energy(-1.0, data)) / (2.0 * h);
        let power: f64 = qd.iter().zip(&tau).map(|(v, t)| v * t).sum();
        assert!(
            (de - power).abs() <= 1e-5 * (1.0 + power.abs()),
            "{}: dE/dt {de} vs q̇ᵀτ {power}",
            model.name
        );
    });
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
    // the analytical derivatives, the linearisation and implicit Euler take multi-dof models
    // (tangent space: `floating_linearize.rs`, `floating_implicit_euler.rs`)
    assert!(rnea_derivatives(&model, &mut data, &mut dv, &q, &qd, &qdd, Friction::None).is_ok());
    assert!(aba_derivatives(&model, &mut data, &mut dv, &q, &qd, &tau, Friction::None).is_ok());
    assert!(gravity_derivatives(&model, &mut data, &mut dv, &q).is_ok());
    let point = linearize::Point::Torque(&tau);
    assert!(linearize::linearize(&model, &q, &qd, point, Friction::None, None).is_ok());
    unsupported(lagrange::mass_matrix(&model, &q).unwrap_err(), "the Euler–Lagrange route");
    let sym = symbolic::sym_model(&model, &symbolic::Symbols::Numeric, false);
    unsupported(symbolic::closed_form(&sym, Friction::None).err().unwrap(), "the symbolic closed forms");
    let settings =
        simulate::Settings { integrator: simulate::Integrator::ImplicitEuler, ..Default::default() };
    assert!(simulate::Simulator::new(&model, settings, simulate::Input::Zero, &q, &qd).is_ok());
    // a configuration of nv entries is refused by name
    let e = linearize::linearize(&model, &qd, &qd, point, Friction::None, None).unwrap_err();
    assert!(matches!(e, Error::Algorithm(AlgorithmError::ConfigurationDimension { arg: "q", .. })), "{e}");
}

/// Random external forces, one per joint (joint frame, about its origin).
fn random_forces(model: &Model, rng: &mut SplitMix64) -> Vec<spatial::Force> {
    let mut v3 =
        || spatial::Vec3::new(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
    (0..model.joints().len()).map(|_| spatial::Force::new(v3(), v3())).collect()
}

/// Column k of the tangent-space derivative of `f` at q by central differences through
/// integrate: `(f(q ⊕ h e_k) − f(q ⊕ −h e_k)) / 2h`.
fn tangent_jacobian(
    model: &Model,
    q: &[f64],
    h: f64,
    mut f: impl FnMut(&[f64]) -> DVector<f64>,
) -> DMatrix<f64> {
    let n = model.nv();
    let mut out = DMatrix::zeros(n, n);
    for k in 0..n {
        let mut e = vec![0.0; n];
        e[k] = 1.0;
        let d = (f(&moved(model, q, &e, h)) - f(&moved(model, q, &e, -h))) / (2.0 * h);
        out.set_column(k, &d);
    }
    out
}

/// The derivative of `f` in q̇ (or any velocity-sized argument) by central differences.
fn velocity_jacobian(x: &[f64], h: f64, mut f: impl FnMut(&[f64]) -> DVector<f64>) -> DMatrix<f64> {
    let n = x.len();
    let mut out = DMatrix::zeros(n, n);
    for k in 0..n {
        let (mut p, mut m) = (x.to_vec(), x.to_vec());
        p[k] += h;
        m[k] -= h;
        out.set_column(k, &((f(&p) - f(&m)) / (2.0 * h)));
    }
    out
}

/// `(dq, dv)` against the central differences of `f(q, q̇, data)` in q (through integrate) and in
/// q̇, to [`tol::FINITE_DIFFERENCE`], each named `"{model}: {name}"`.
fn close_to_central_differences(
    model: &Model,
    data: &mut Data,
    (q, qd): (&[f64], &[f64]),
    h: f64,
    (dq, dv): (&DMatrix<f64>, &DMatrix<f64>),
    f: impl Fn(&[f64], &[f64], &mut Data) -> DVector<f64>,
    names: [&str; 2],
) {
    let fd_q = tangent_jacobian(model, q, h, |x| f(x, qd, data));
    close(dq.as_slice(), fd_q.as_slice(), tol::FINITE_DIFFERENCE, &format!("{}: {}", model.name, names[0]));
    let fd_v = velocity_jacobian(qd, h, |x| f(q, x, data));
    close(dv.as_slice(), fd_v.as_slice(), tol::FINITE_DIFFERENCE, &format!("{}: {}", model.name, names[1]));
}

/// The derivative of `f` in q̇ by forward-mode dual numbers through the library's own generic
/// algorithm (exact).
fn dual_velocity_jacobian(
    x: &[f64],
    mut f: impl FnMut(&[num_dual::Dual64]) -> DVector<num_dual::Dual64>,
) -> DMatrix<f64> {
    let n = x.len();
    let mut out = DMatrix::zeros(n, n);
    for k in 0..n {
        let xd: Vec<num_dual::Dual64> = x
            .iter()
            .enumerate()
            .map(|(l, &v)| num_dual::Dual64::new(v, if l == k { 1.0 } else { 0.0 }))
            .collect();
        let y = f(&xd);
        for i in 0..n {
            out[(i, k)] = y[i].eps;
        }
    }
    out
}

fn dual(x: &[f64]) -> Vec<num_dual::Dual64> {
    x.iter().map(|&v| num_dual::Dual64::from(v)).collect()
}

fn dual_forces(f: &[spatial::Force]) -> Vec<spatial::Force<num_dual::Dual64>> {
    f.iter()
        .map(|f| spatial::Force::new(f.n.map(num_dual::Dual64::from), f.f.map(num_dual::Dual64::from)))
        .collect()
}

/// ∂τ/∂q, ∂τ/∂q̇ of `rnea_derivatives` (and `_with_forces`) and ∂q̈/∂q, ∂q̈/∂q̇, M⁻¹ of
/// `aba_derivatives` (and `_with_forces`) in the tangent space: against central differences of
/// `rnea_with_forces`/`aba_with_forces` through `integrate` (the forces constant in their joint
/// frames), against dual numbers in q̇, and M⁻¹ against the inverse of CRBA's M; with viscous
/// friction, ∂τ/∂q̇ gains B. The same-joint blocks (every dof of a joint turns its whole body)
/// are what a one-axis derivation gets wrong.
#[test]
fn analytical_derivatives_match_central_differences_through_integrate() {
    let h = 1e-6;
    for model in models() {
        let (mut data, mut dw) = (Data::new(&model), Derivatives::new(&model));
        let mut rng = SplitMix64::new(21);
        let n = model.nv();
        for trial in 0..3 {
            let (q, qd, qdd, tau) = random_state(&model, &mut rng);
            let fext = if trial == 0 {
                vec![spatial::Force::zero(); model.joints().len()]
            } else {
                random_forces(&model, &mut rng)
            };
            let friction = if trial == 2 { Friction::Viscous } else { Friction::None };
            let d = rnea_derivatives_with_forces(&model, &mut data, &mut dw, &q, &qd, &qdd, &fext, friction)
                .unwrap();
            let (dq, dv) = (d.dtau_dq.clone(), d.dtau_dqd.clone());
            let m_analytic = data.mass_matrix.clone();
            let id = |q: &[f64], qd: &[f64], data: &mut Data| {
                rnea_with_forces(&model, data, q, qd, &qdd, &fext, friction).unwrap().clone()
            };
            close_to_central_differences(&model, &mut data, (&q, &qd), h, (&dq, &dv), id, ["∂τ/∂q", "∂τ/∂q̇"]);
            let mut ddata = Data::<num_dual::Dual64>::with_scalar(&model);
            let (qq, aa, ff) = (dual(&q), dual(&qdd), dual_forces(&fext));
            let exact_v = dual_velocity_jacobian(&qd, |x| {
                rnea_with_forces(&model, &mut ddata, &qq, x, &aa, &ff, friction).unwrap().clone()
            });
            close(
                dv.as_slice(),
                exact_v.as_slice(),
                tol::ALGEBRAIC,
                &format!("{}: ∂τ/∂q̇ vs duals", model.name),
            );
            let m = crba(&model, &mut data, &q).unwrap().clone();
            close(m_analytic.as_slice(), m.as_slice(), tol::ALGEBRAIC, "M of rnea_derivatives");
            // forward dynamics
            let d = aba_derivatives_with_forces(&model, &mut data, &mut dw, &q, &qd, &tau, &fext, friction)
                .unwrap();
            let (aq, av, minv) = (d.dqdd_dq.clone(), d.dqdd_dqd.clone(), d.minv.clone());
            let a0 = aba_with_forces(&model, &mut data, &q, &qd, &tau, &fext, friction).unwrap().clone();
            close(data.qdd.as_slice(), a0.as_slice(), tol::SOLVE, "q̈ of aba_derivatives");
            let _ = aba_derivatives_with_forces(&model, &mut data, &mut dw, &q, &qd, &tau, &fext, friction)
                .unwrap();
            close(data.qdd.as_slice(), a0.as_slice(), tol::SOLVE, "q̈ of aba_derivatives");
            let fd = |q: &[f64], qd: &[f64], data: &mut Data| {
                aba_with_forces(&model, data, q, qd, &tau, &fext, friction).unwrap().clone()
            };
            close_to_central_differences(&model, &mut data, (&q, &qd), h, (&aq, &av), fd, ["∂q̈/∂q", "∂q̈/∂q̇"]);
            let inv = m.clone().try_inverse().unwrap();
            close(minv.as_slice(), inv.as_slice(), tol::SOLVE, "M⁻¹");
            close((&m * &minv).as_slice(), DMatrix::<f64>::identity(n, n).as_slice(), tol::SOLVE, "M M⁻¹");
        }
    }
}

/// ∂g/∂q and ∂(C q̇)/∂q, ∂(C q̇)/∂q̇ in the tangent space against central differences of g and
/// of C q̇ = bias − g; and without forces `_with_forces` is the plain function bit for bit.
#[test]
fn gravity_and_coriolis_derivatives_match_central_differences_through_integrate() {
    let h = 1e-6;
    for model in models() {
        let (mut data, mut dw) = (Data::new(&model), Derivatives::new(&model));
        let mut rng = SplitMix64::new(22);
        for _ in 0..2 {
            let (q, qd, qdd, _) = random_state(&model, &mut rng);
            let dg = gravity_derivatives(&model, &mut data, &mut dw, &q).unwrap().clone();
            let fd = tangent_jacobian(&model, &q, h, |x| gravity(&model, &mut data, x).unwrap().clone());
            close(dg.as_slice(), fd.as_slice(), tol::FINITE_DIFFERENCE, &format!("{}: ∂g/∂q", model.name));
            let c = coriolis_derivatives(&model, &mut data, &mut dw, &q, &qd).unwrap();
            let (cq, cv) = (c.dtau_dq.clone(), c.dtau_dqd.clone());
            let cqd = |q: &[f64], qd: &[f64], data: &mut Data| {
                let b = bias(&model, data, q, qd).unwrap().clone();
                b - gravity(&model, data, q).unwrap()
            };
            let fd_q = tangent_jacobian(&model, &q, h, |x| cqd(x, &qd, &mut data));
            close(cq.as_slice(), fd_q.as_slice(), tol::FINITE_DIFFERENCE, "∂(C q̇)/∂q");
            let fd_v = velocity_jacobian(&qd, h, |x| cqd(&q, x, &mut data));
            close(cv.as_slice(), fd_v.as_slice(), tol::FINITE_DIFFERENCE, "∂(C q̇)/∂q̇");
            let zero = vec![spatial::Force::zero(); model.joints().len()];
            let a = rnea_derivatives(&model, &mut data, &mut dw, &q, &qd, &qdd, Friction::None).unwrap();
            let (a_q, a_v) = (a.dtau_dq.clone(), a.dtau_dqd.clone());
            let b = rnea_derivatives_with_forces(
                &model,
                &mut data,
                &mut dw,
                &q,
                &qd,
                &qdd,
                &zero,
                Friction::None,
            )
            .unwrap();
            assert_eq!((a_q.as_slice(), a_v.as_slice()), (b.dtau_dq.as_slice(), b.dtau_dqd.as_slice()));
        }
    }
}

/// ABA ∘ RNEA with external forces is the identity, and so is hybrid dynamics with forces
/// (every other dof prescribed) against `rnea_with_forces`; its extremes are `aba_with_forces`
/// (nothing prescribed) and `rnea_with_forces` (everything).
#[test]
fn forward_and_hybrid_dynamics_with_forces_undo_rnea_with_forces() {
    for model in models() {
        let mut data = Data::new(&model);
        let mut rng = SplitMix64::new(23);
        let n = model.nv();
        for _ in 0..3 {
            let (q, qd, qdd, _) = random_state(&model, &mut rng);
            let fext = random_forces(&model, &mut rng);
            let tau =
                rnea_with_forces(&model, &mut data, &q, &qd, &qdd, &fext, Friction::None).unwrap().clone();
            let back =
                aba_with_forces(&model, &mut data, &q, &qd, tau.as_slice(), &fext, Friction::None).unwrap();
            close(back.as_slice(), &qdd, tol::SOLVE, "ABA(RNEA) with forces");
            for every in [2, 1, n + 1] {
                let prescribed: Vec<bool> = (0..n).map(|k| k % every == 0 && every <= n).collect();
                let (a, t) = hybrid_dynamics_with_forces(
                    &model,
                    &mut data,
                    &q,
                    &qd,
                    &qdd,
                    tau.as_slice(),
                    &prescribed,
                    &fext,
                )
                .unwrap();
                close(a.as_slice(), &qdd, tol::SOLVE, "hybrid q̈ with forces");
                close(t.as_slice(), tau.as_slice(), tol::SOLVE, "hybrid τ with forces");
            }
        }
    }
    // bad forces are refused by name
    let model = random_model(&RandomModelOptions::multi_dof(4, 3)).unwrap();
    let (q, qd, qdd, tau) = random_state(&model, &mut SplitMix64::new(1));
    let (mut data, mut dw) = (Data::new(&model), Derivatives::new(&model));
    let short = vec![spatial::Force::zero(); model.joints().len() - 1];
    let e = rnea_derivatives_with_forces(&model, &mut data, &mut dw, &q, &qd, &qdd, &short, Friction::None)
        .unwrap_err();
    assert!(matches!(e, AlgorithmError::JointCount { arg: "fext", .. }), "{e}");
    let mut nan = vec![spatial::Force::zero(); model.joints().len()];
    nan[1].f.y = f64::NAN;
    let e = aba_derivatives_with_forces(&model, &mut data, &mut dw, &q, &qd, &tau, &nan, Friction::None)
        .unwrap_err();
    assert!(
        matches!(&e, AlgorithmError::NonFinite { arg: "fext", index: 10, joint, .. } if *joint == model.joints()[1].name),
        "{e}"
    );
    let every = vec![true; model.nv()];
    let e = hybrid_dynamics_with_forces(&model, &mut data, &q, &qd, &qdd, &tau, &every, &short).unwrap_err();
    assert!(matches!(e, AlgorithmError::JointCount { arg: "fext", .. }), "{e}");
}

/// The kinematic Hessian in the three references against central differences of the frame
/// Jacobian through integrate (`H_k = ∂J/∂q_k` in the tangent space), and J̇ against central
/// differences of J along q ⊕ t q̇; d/dt (J q̇) = J q̈ + J̇ q̇ is the frame's acceleration along
/// q ⊕ (t q̇ + ½ t² q̈) with rates q̇ + t q̈ (spatial in World and Local).
#[test]
fn kinematic_hessian_and_jacobian_rate_match_central_differences_through_integrate() {
    use armdyn::algorithms::frame_motion::{
        frame_acceleration, frame_jacobian_time_variation, FrameJacobians, TaskFrame,
    };
    use armdyn::algorithms::hessian::{kinematic_hessian, KinematicHessian};
    let h = 1e-6;
    for model in models() {
        let n = model.nv();
        let mut data = Data::new(&model);
        let (mut hess, mut jac) = (KinematicHessian::new(&model), FrameJacobians::new(&model));
        let mut rng = SplitMix64::new(24);
        // a frame on the last body, and the frames of the multi-dof joints themselves
        let mut frames = vec![TaskFrame::of_frame(&model, model.frames().len() - 1).unwrap()];
        for (j, joint) in model.joints().iter().enumerate() {
            if !joint.kind.is_one_axis() {
                frames.push(TaskFrame::of_joint(&model, j).unwrap());
            }
        }
        for _ in 0..2 {
            let (q, qd, qdd, _) = random_state(&model, &mut rng);
            for frame in &frames {
                for rf in [ReferenceFrame::World, ReferenceFrame::LocalWorldAligned, ReferenceFrame::Local] {
                    let what = format!("{} {} {rf:?}", model.name, frame.name(&model));
                    let j_at = |q: &[f64], data: &mut Data| {
                        let mut w = FrameJacobians::new(&model);
                        frame_jacobian_time_variation(&model, data, &mut w, q, &vec![0.0; n], frame, rf)
                            .unwrap();
                        w.jacobian.clone()
                    };
                    let hk =
                        kinematic_hessian(&model, &mut data, &mut hess, &q, frame, rf).unwrap().h.clone();
                    for k in 0..n {
                        let mut e = vec![0.0; n];
                        e[k] = 1.0;
                        let d = (j_at(&moved(&model, &q, &e, h), &mut data)
                            - j_at(&moved(&model, &q, &e, -h), &mut data))
                            / (2.0 * h);
                        close(
                            hk[k].as_slice(),
                            d.as_slice(),
                            tol::FINITE_DIFFERENCE,
                            &format!("{what}: H_{k}"),
                        );
                    }
                    let jd = frame_jacobian_time_variation(&model, &mut data, &mut jac, &q, &qd, frame, rf)
                        .unwrap()
                        .clone();
                    let d = (j_at(&moved(&model, &q, &qd, h), &mut data)
                        - j_at(&moved(&model, &q, &qd, -h), &mut data))
                        / (2.0 * h);
                    close(jd.as_slice(), d.as_slice(), tol::FINITE_DIFFERENCE, &format!("{what}: J̇"));
                    let sum = hk.iter().zip(&qd).fold(nalgebra::Matrix6xX::zeros(n), |s, (m, v)| s + m * *v);
                    close(jd.as_slice(), sum.as_slice(), tol::ALGEBRAIC, &format!("{what}: J̇ = Σ H_k q̇_k"));
                    if rf != ReferenceFrame::LocalWorldAligned {
                        let j0 = jac.jacobian.clone();
                        let a = frame_acceleration(&model, &mut data, &q, &qd, &qdd, frame, rf).unwrap();
                        let expected =
                            &j0 * DVector::from_column_slice(&qdd) + &jd * DVector::from_column_slice(&qd);
                        close(
                            &a.to_array(),
                            expected.as_slice(),
                            tol::ALGEBRAIC,
                            &format!("{what}: a = J q̈ + J̇ q̇"),
                        );
                    }
                }
            }
        }
    }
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
