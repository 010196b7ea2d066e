//! The analytical derivatives on random chains and trees (every joint kind: revolute,
//! continuous, prismatic, fixed links merged, friction, armature) against two other routes:
//! forward-mode dual numbers through a textbook RNEA written here, generic over the scalar, in
//! the description's frames, and central differences of the library's own τ and q̈.
#![allow(non_snake_case)]

use armdyn::testing::{random_model, random_state, RandomModelOptions};
use armdyn::*;
use nalgebra::{DMatrix, DVector, Matrix3, RealField, Vector3};
use num_dual::{Dual64, DualNum};

mod common;
use common::{tol, Rng};

trait Real: RealField + Copy + From<f64> + DualNum<Primitive = f64> {}
impl<T: RealField + Copy + From<f64> + DualNum<Primitive = f64>> Real for T {}

fn lift3<T: Real>(v: &Vector3<f64>) -> Vector3<T> {
    v.map(T::from)
}

/// `τ = M q̈ + C q̇ + g + B q̇ + τ_c(q̇)` (friction per `friction`) by the textbook RNEA in the
/// description's joint frames (Featherstone Table 5.1), for any scalar.
fn rnea_generic<T: Real>(model: &Model, q: &[T], qd: &[T], qdd: &[T], friction: Friction) -> Vec<T> {
    let n = model.nv();
    let (mut v, mut a, mut f) = (Vec::new(), Vec::new(), Vec::new());
    let mut x = Vec::new();
    let g: Vector3<T> = lift3(&model.gravity());
    for (i, j) in model.joints().iter().enumerate() {
        // λ_M_i = placement · X_J(q_i)
        let axis: Vector3<T> = lift3(&j.axis);
        let r0 = j.placement.rot.map(T::from);
        let t0: Vector3<T> = lift3(&j.placement.trans);
        let (rot, trans) = if j.kind == model::JointKind::Prismatic {
            (r0, t0 + r0 * axis * q[i])
        } else {
            let k = axis.cross_matrix();
            let (s, c) = q[i].sin_cos();
            (r0 * (Matrix3::identity() + k * s + k * k * (T::one() - c)), t0)
        };
        let (vp, ap) = match j.parent {
            Some(p) => (v[p], a[p]),
            None => ((Vector3::zeros(), Vector3::zeros()), (Vector3::zeros(), -g)),
        };
        let inv = |m: (Vector3<T>, Vector3<T>)| (rot.tr_mul(&m.0), rot.tr_mul(&(m.1 - trans.cross(&m.0))));
        let cross = |m: &(Vector3<T>, Vector3<T>), s: &(Vector3<T>, Vector3<T>)| {
            (m.0.cross(&s.0), m.0.cross(&s.1) + m.1.cross(&s.0))
        };
        let s = if j.kind == model::JointKind::Prismatic {
            (Vector3::zeros(), axis)
        } else {
            (axis, Vector3::zeros())
        };
        let scale = |m: &(Vector3<T>, Vector3<T>), k: T| (m.0 * k, m.1 * k);
        let add = |p: (Vector3<T>, Vector3<T>), q: (Vector3<T>, Vector3<T>)| (p.0 + q.0, p.1 + q.1);
        let vi = add(inv(vp), scale(&s, qd[i]));
        let ai = add(add(inv(ap), scale(&s, qdd[i])), scale(&cross(&vi, &s), qd[i]));
        let (m, h, io) = (T::from(j.body.mass), lift3::<T>(&j.body.h), j.body.i_o.map(T::from));
        let inertia = |m_: &(Vector3<T>, Vector3<T>)| (io * m_.0 + h.cross(&m_.1), m_.1 * m - h.cross(&m_.0));
        let hv = inertia(&vi);
        let ia = inertia(&ai);
        // f = I a + v ×* I v
        let fi = (ia.0 + vi.0.cross(&hv.0) + vi.1.cross(&hv.1), ia.1 + vi.0.cross(&hv.1));
        v.push(vi);
        a.push(ai);
        f.push(fi);
        x.push((rot, trans, s));
    }
    let mut tau = vec![T::zero(); n];
    for i in (0..n).rev() {
        let (rot, trans, s) = &x[i];
        let fi = f[i];
        tau[i] = s.0.dot(&fi.0) + s.1.dot(&fi.1) + qdd[i] * model.joints()[i].armature;
        let j = &model.joints()[i];
        let coulomb = if qd[i].re() > 0.0 {
            j.friction
        } else if qd[i].re() < 0.0 {
            -j.friction_negative
        } else {
            0.0
        };
        tau[i] += match friction {
            Friction::None => T::zero(),
            Friction::Viscous => qd[i] * j.damping,
            Friction::Full => qd[i] * j.damping + T::from(coulomb),
            other => panic!("no reference for {other:?}"),
        };
        if let Some(p) = j.parent {
            let ff = rot * fi.1;
            let up = (rot * fi.0 + trans.cross(&ff), ff);
            f[p] = (f[p].0 + up.0, f[p].1 + up.1);
        }
    }
    tau
}

/// `q̈ = M⁻¹ (τ − τ_rnea(q, q̇, 0))` for any scalar: M by unit accelerations, solved by Cholesky.
fn forward_generic<T: Real>(model: &Model, q: &[T], qd: &[T], tau: &[f64], friction: Friction) -> Vec<T> {
    let n = model.nv();
    let zero = vec![T::zero(); n];
    let bias = rnea_generic(model, q, qd, &zero, friction);
    let gq = rnea_generic(model, q, &zero, &zero, Friction::None);
    let mut m = DMatrix::from_element(n, n, T::zero());
    for k in 0..n {
        let mut e = zero.clone();
        e[k] = T::one();
        let col = rnea_generic(model, q, &zero, &e, Friction::None);
        for i in 0..n {
            m[(i, k)] = col[i] - gq[i];
        }
    }
    let b = DVector::from_iterator(n, (0..n).map(|i| T::from(tau[i]) - bias[i]));
    m.cholesky().expect("M is symmetric positive definite").solve(&b).as_slice().to_vec()
}

/// The Jacobian of `f` at `x` by dual numbers, one seeded direction per column.
fn dual_jacobian(n: usize, x: &[f64], mut f: impl FnMut(&[Dual64]) -> Vec<Dual64>) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(n, n);
    for k in 0..n {
        let xd: Vec<Dual64> =
            x.iter().enumerate().map(|(l, &v)| Dual64::new(v, if l == k { 1.0 } else { 0.0 })).collect();
        for (i, y) in f(&xd).iter().enumerate() {
            out[(i, k)] = y.eps;
        }
    }
    out
}

/// The Jacobian of `f` at `x` by central differences with step h.
fn central_jacobian(n: usize, x: &[f64], h: f64, mut f: impl FnMut(&[f64]) -> DVector<f64>) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(n, n);
    for k in 0..n {
        let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
        xp[k] += h;
        xm[k] -= h;
        let d = (f(&xp) - f(&xm)) / (2.0 * h);
        out.set_column(k, &d);
    }
    out
}

fn lift(x: &[f64]) -> Vec<Dual64> {
    x.iter().map(|&v| Dual64::from(v)).collect()
}

fn assert_close(got: &DMatrix<f64>, expected: &DMatrix<f64>, tol: f64, what: &str) {
    let scale = 1.0 + expected.abs().max();
    let err = (got - expected).abs().max();
    assert!(
        err <= tol * scale,
        "{what}: error {err:e} > {tol:e} × {scale:e}\n got {got}\n expected {expected}"
    );
}

fn models() -> Vec<Model> {
    let mut out = Vec::new();
    for (n, seed) in [(1usize, 31u64), (3, 32), (7, 33), (12, 34)] {
        out.push(random_model(&RandomModelOptions::everything(n, seed)).unwrap());
        let mut chain = RandomModelOptions::everything(n, seed + 100);
        chain.tree = false;
        out.push(random_model(&chain).unwrap());
        let mut aligned = chain.clone();
        aligned.aligned_axes = true;
        out.push(random_model(&aligned).unwrap());
    }
    out
}

/// Runs `check` on three random states of each of [`models`], all drawn in turn from one
/// `Rng::new(seed)`, with a `Data` and a `Derivatives` workspace per model.
fn for_each_state(seed: u64, mut check: impl FnMut(&Model, &mut Data, &mut Derivatives, common::State)) {
    let mut rng = Rng::new(seed);
    for model in models() {
        let (mut data, mut dv_ws) = (Data::new(&model), Derivatives::new(&model));
        for _ in 0..3 {
            check(&model, &mut data, &mut dv_ws, random_state(&model, &mut rng));
        }
    }
}

#[test]
fn inverse_dynamics_derivatives_equal_dual_numbers_and_central_differences() {
    for_each_state(41, |model, data, dv_ws, (q, qd, qdd, _)| {
        let n = model.nv();
        for friction in [Friction::None, Friction::Viscous, Friction::Full] {
            let d = rnea_derivatives(model, data, dv_ws, &q, &qd, &qdd, friction).unwrap();
            let (dq, dv) = (d.dtau_dq.clone(), d.dtau_dqd.clone());
            let what = |s: &str| format!("{} ({friction:?}): {s}", model.name);
            let dual_q = dual_jacobian(n, &q, |x| rnea_generic(model, x, &lift(&qd), &lift(&qdd), friction));
            let dual_v = dual_jacobian(n, &qd, |x| rnea_generic(model, &lift(&q), x, &lift(&qdd), friction));
            assert_close(&dq, &dual_q, tol::TWO_ROUTES, &what("dtau_dq vs dual"));
            assert_close(&dv, &dual_v, tol::TWO_ROUTES, &what("dtau_dqd vs dual"));
            let mut d2 = Data::new(model);
            let fd_q = central_jacobian(n, &q, 1e-5, |x| {
                rnea(model, &mut d2, x, &qd, &qdd, friction).unwrap().clone()
            });
            assert_close(&dq, &fd_q, tol::FINITE_DIFFERENCE, &what("dtau_dq vs central differences"));
            // (central differences in q̇ cross no Coulomb jump: |q̇| ≫ h for these states)
            let fd_v = central_jacobian(n, &qd, 1e-5, |x| {
                rnea(model, &mut d2, &q, x, &qdd, friction).unwrap().clone()
            });
            assert_close(&dv, &fd_v, tol::FINITE_DIFFERENCE, &what("dtau_dqd vs central differences"));
            // ∂τ/∂q̈ = M, and τ itself, on the way
            let m = crba(model, &mut d2, &q).unwrap().clone();
            assert_close(&data.mass_matrix, &m, tol::ALGEBRAIC, &what("M"));
            let tau = rnea(model, &mut d2, &q, &qd, &qdd, Friction::None).unwrap().clone();
            rnea_derivatives(model, data, dv_ws, &q, &qd, &qdd, Friction::None).unwrap();
            assert!((&data.tau - tau).abs().max() <= tol::ALGEBRAIC * (1.0 + data.tau.abs().max()));
        }
    });
}

#[test]
fn forward_dynamics_derivatives_equal_dual_numbers_and_central_differences() {
    for_each_state(42, |model, data, dv_ws, (q, qd, _, tau)| {
        let n = model.nv();
        for friction in [Friction::None, Friction::Viscous, Friction::Full] {
            let d = aba_derivatives(model, data, dv_ws, &q, &qd, &tau, friction).unwrap();
            let (dq, dv, minv) = (d.dqdd_dq.clone(), d.dqdd_dqd.clone(), d.minv.clone());
            let what = |s: &str| format!("{} ({friction:?}): {s}", model.name);
            let dual_q = dual_jacobian(n, &q, |x| forward_generic(model, x, &lift(&qd), &tau, friction));
            let dual_v = dual_jacobian(n, &qd, |x| forward_generic(model, &lift(&q), x, &tau, friction));
            assert_close(&dq, &dual_q, tol::SOLVE, &what("dqdd_dq vs dual"));
            assert_close(&dv, &dual_v, tol::SOLVE, &what("dqdd_dqd vs dual"));
            let mut d2 = Data::new(model);
            let fd_q = central_jacobian(n, &q, 1e-5, |x| {
                aba(model, &mut d2, x, &qd, &tau, friction).unwrap().clone()
            });
            let fd_tau = central_jacobian(n, &tau, 1e-3, |x| {
                aba(model, &mut d2, &q, &qd, x, friction).unwrap().clone()
            });
            assert_close(&dq, &fd_q, tol::FINITE_DIFFERENCE, &what("dqdd_dq vs central differences"));
            assert_close(&minv, &fd_tau, tol::FINITE_DIFFERENCE, &what("dqdd_dtau vs central differences"));
            let m = crba(model, &mut d2, &q).unwrap().clone();
            assert_close(&(m * &minv), &DMatrix::identity(n, n), tol::SOLVE, &what("M M⁻¹ = 1"));
            let qdd = aba(model, &mut d2, &q, &qd, &tau, friction).unwrap().clone();
            assert!((&data.qdd - qdd).abs().max() <= tol::ALGEBRAIC * (1.0 + data.qdd.abs().max()));
        }
    });
}

#[test]
fn gravity_and_coriolis_derivatives_split_the_inverse_dynamics_derivatives() {
    for_each_state(43, |model, data, dv_ws, (q, qd, qdd, _)| {
        let n = model.nv();
        let what = |s: &str| format!("{}: {s}", model.name);
        let dg = gravity_derivatives(model, data, dv_ws, &q).unwrap().clone();
        let zero = vec![0.0; n];
        let dual_g =
            dual_jacobian(n, &q, |x| rnea_generic(model, x, &lift(&zero), &lift(&zero), Friction::None));
        assert_close(&dg, &dual_g, tol::TWO_ROUTES, &what("dg_dq vs dual"));
        let mut d2 = Data::new(model);
        assert_close(
            &DMatrix::from_column_slice(n, 1, data.gravity_torque.as_slice()),
            &DMatrix::from_column_slice(n, 1, gravity(model, &mut d2, &q).unwrap().as_slice()),
            tol::ALGEBRAIC,
            &what("g"),
        );
        // ∂τ/∂q = ∂(M q̈)/∂q + ∂(C q̇)/∂q + ∂g/∂q with ∂M/∂q_k from the Euler–Lagrange route
        let d = coriolis_derivatives(model, data, dv_ws, &q, &qd).unwrap();
        let (dc_q, dc_v) = (d.dtau_dq.clone(), d.dtau_dqd.clone());
        let d = rnea_derivatives(model, data, dv_ws, &q, &qd, &qdd, Friction::None).unwrap();
        let (dt_q, dt_v) = (d.dtau_dq, d.dtau_dqd);
        let dm = lagrange::mass_matrix_derivatives(model, &q).unwrap();
        let qdd_v = DVector::from_column_slice(&qdd);
        let mut dmq = DMatrix::zeros(n, n);
        for k in 0..n {
            dmq.set_column(k, &(&dm[k] * &qdd_v));
        }
        assert_close(dt_q, &(dmq + &dc_q + &dg), tol::TWO_ROUTES, &what("dtau_dq split"));
        assert_close(dt_v, &dc_v, tol::ALGEBRAIC, &what("dtau_dqd = d(C qd)/dqd"));
        // ∂(C q̇)/∂q̇ by dual numbers through the Christoffel-consistent C of the library
        let dual_cv = dual_jacobian(n, &qd, |x| {
            let g0 = rnea_generic(model, &lift(&q), &lift(&zero), &lift(&zero), Friction::None);
            let b = rnea_generic(model, &lift(&q), x, &lift(&zero), Friction::None);
            b.iter().zip(&g0).map(|(b, g)| *b - *g).collect()
        });
        assert_close(&dc_v, &dual_cv, tol::TWO_ROUTES, &what("d(C qd)/dqd vs dual"));
        let c = coriolis(model, &mut d2, &q, &qd).unwrap().clone();
        // C q̇ is quadratic in q̇: ∂(C q̇)/∂q̇ · q̇ = 2 C q̇
        let qd_v = DVector::from_column_slice(&qd);
        let lhs = &dc_v * &qd_v;
        let rhs = (&c * &qd_v) * 2.0;
        assert!((&lhs - &rhs).abs().max() <= tol::ALGEBRAIC * (1.0 + rhs.abs().max()), "{}", what("Euler"));
    });
}

/// Coulomb friction has zero derivative away from q̇ = 0, and zero is returned at q̇ = 0 too.
#[test]
fn coulomb_friction_adds_nothing_to_the_velocity_derivative() {
    let model = random_model(&RandomModelOptions::everything(6, 51)).unwrap();
    assert!(model.joints().iter().any(|j| j.friction > 0.0));
    let (mut data, mut dv_ws) = (Data::new(&model), Derivatives::new(&model));
    let mut rng = Rng::new(52);
    let (q, mut qd, qdd, _) = random_state(&model, &mut rng);
    qd[2] = 0.0;
    let mut dtau_dqd = |friction| {
        rnea_derivatives(&model, &mut data, &mut dv_ws, &q, &qd, &qdd, friction).unwrap().dtau_dqd.clone()
    };
    let viscous = dtau_dqd(Friction::Viscous);
    let full = dtau_dqd(Friction::Full);
    assert_eq!(viscous, full);
    let none = dtau_dqd(Friction::None);
    for (k, j) in model.joints().iter().enumerate() {
        assert_eq!(full[(k, k)] - none[(k, k)], j.damping, "joint {k}");
    }
}

#[test]
fn entry_checks_name_the_argument() {
    let model = builtin::planar2(&Default::default()).unwrap();
    let (mut data, mut dv) = (Data::new(&model), Derivatives::new(&model));
    let e = rnea_derivatives(&model, &mut data, &mut dv, &[0.0], &[0.0, 0.0], &[0.0, 0.0], Friction::None)
        .unwrap_err();
    assert!(e.to_string().contains("q"), "{e}");
    let e = aba_derivatives(
        &model,
        &mut data,
        &mut dv,
        &[0.0, 0.0],
        &[0.0, f64::NAN],
        &[0.0, 0.0],
        Friction::None,
    )
    .unwrap_err();
    assert!(e.to_string().contains("qd"), "{e}");
    let e = gravity_derivatives(&model, &mut data, &mut dv, &[0.0, 0.0, 0.0]).unwrap_err();
    assert!(matches!(e, AlgorithmError::Dimension { arg: "q", expected: 2, got: 3 }), "{e}");
}

/// Random external forces, one per joint (joint frame, about its origin).
fn random_forces(model: &Model, rng: &mut Rng) -> Vec<spatial::Force> {
    let mut v3 = || Vector3::new(rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0));
    (0..model.joints().len()).map(|_| spatial::Force::new(v3(), v3())).collect()
}

fn lift_forces(f: &[spatial::Force]) -> Vec<spatial::Force<Dual64>> {
    f.iter().map(|f| spatial::Force::new(f.n.map(Dual64::from), f.f.map(Dual64::from))).collect()
}

/// With external forces (constant in their joint frames): the derivatives of
/// `rnea_with_forces` and `aba_with_forces` against dual numbers through the library's own
/// generic algorithms and against central differences, with every friction setting.
#[test]
fn derivatives_with_external_forces_equal_dual_numbers_and_central_differences() {
    let mut rng = Rng::new(44);
    for_each_state(45, |model, data, dv_ws, (q, qd, qdd, tau)| {
        let n = model.nv();
        let fext = random_forces(model, &mut rng);
        let fd_ext = lift_forces(&fext);
        for friction in [Friction::None, Friction::Viscous, Friction::Full] {
            let what = |s: &str| format!("{} ({friction:?}): {s}", model.name);
            let d = rnea_derivatives_with_forces(model, data, dv_ws, &q, &qd, &qdd, &fext, friction).unwrap();
            let (dq, dv) = (d.dtau_dq.clone(), d.dtau_dqd.clone());
            let mut dd = Data::<Dual64>::with_scalar(model);
            let dual_q = dual_jacobian(n, &q, |x| {
                rnea_with_forces(model, &mut dd, x, &lift(&qd), &lift(&qdd), &fd_ext, friction)
                    .unwrap()
                    .as_slice()
                    .to_vec()
            });
            let dual_v = dual_jacobian(n, &qd, |x| {
                rnea_with_forces(model, &mut dd, &lift(&q), x, &lift(&qdd), &fd_ext, friction)
                    .unwrap()
                    .as_slice()
                    .to_vec()
            });
            assert_close(&dq, &dual_q, tol::TWO_ROUTES, &what("dtau_dq with forces vs dual"));
            assert_close(&dv, &dual_v, tol::TWO_ROUTES, &what("dtau_dqd with forces vs dual"));
            let mut d2 = Data::new(model);
            let fd_q = central_jacobian(n, &q, 1e-5, |x| {
                rnea_with_forces(model, &mut d2, x, &qd, &qdd, &fext, friction).unwrap().clone()
            });
            assert_close(
                &dq,
                &fd_q,
                tol::FINITE_DIFFERENCE,
                &what("dtau_dq with forces vs central differences"),
            );
            let t = rnea_with_forces(model, &mut d2, &q, &qd, &qdd, &fext, Friction::None).unwrap().clone();
            rnea_derivatives_with_forces(model, data, dv_ws, &q, &qd, &qdd, &fext, friction).unwrap();
            assert!((&data.tau - t).abs().max() <= tol::ALGEBRAIC * (1.0 + data.tau.abs().max()));
            let d = aba_derivatives_with_forces(model, data, dv_ws, &q, &qd, &tau, &fext, friction).unwrap();
            let (aq, av, minv) = (d.dqdd_dq.clone(), d.dqdd_dqd.clone(), d.minv.clone());
            let tau_d = lift(&tau);
            let dual_q = dual_jacobian(n, &q, |x| {
                aba_with_forces(model, &mut dd, x, &lift(&qd), &tau_d, &fd_ext, friction)
                    .unwrap()
                    .as_slice()
                    .to_vec()
            });
            let dual_v = dual_jacobian(n, &qd, |x| {
                aba_with_forces(model, &mut dd, &lift(&q), x, &tau_d, &fd_ext, friction)
                    .unwrap()
                    .as_slice()
                    .to_vec()
            });
            assert_close(&aq, &dual_q, tol::SOLVE, &what("dqdd_dq with forces vs dual"));
            assert_close(&av, &dual_v, tol::SOLVE, &what("dqdd_dqd with forces vs dual"));
            let fd_tau = central_jacobian(n, &tau, 1e-3, |x| {
                aba_with_forces(model, &mut d2, &q, &qd, x, &fext, friction).unwrap().clone()
            });
            assert_close(
                &minv,
                &fd_tau,
                tol::FINITE_DIFFERENCE,
                &what("M⁻¹ with forces vs central differences"),
            );
            let a = aba_with_forces(model, &mut d2, &q, &qd, &tau, &fext, friction).unwrap().clone();
            assert!((&data.qdd - a).abs().max() <= tol::SOLVE * (1.0 + data.qdd.abs().max()));
        }
    });
}
