//! The Euler–Lagrange route (`armdyn::lagrange`): the textbook two-link closed forms, agreement
//! with the recursive algorithms on random chains and trees, Ṁ = C + Cᵀ with Ṁ by dual numbers,
//! the Christoffel symbols, the derivatives against finite differences, Pinocchio's reference
//! robots (built from the reference JSON) and input errors.
#![allow(non_snake_case)]

use armdyn::builtin::planar2;
use armdyn::model::{Inertial, JointKind, JointSpec, ModelBuilder};
use armdyn::spatial::{Mat3, Vec3};
use armdyn::testing::{random_model, RandomModelOptions};
use armdyn::{lagrange, AlgorithmError, Error, Friction, Model};
use nalgebra::DMatrix;

mod common;
mod lagrange_support;
use common::{assert_close_mat, assert_close_vec, central_gradient, for_random_states, tol};
use lagrange_support::assert_close;

/// Random chains and trees of every joint kind, up to 15 joints (kept small: this route is
/// O(n⁴) and the tests run in debug builds).
fn models() -> Vec<Model> {
    let mut out = Vec::new();
    for (k, n) in [1usize, 2, 3, 5, 7, 12, 15].into_iter().enumerate() {
        out.push(random_model(&RandomModelOptions::chain(n, 1100 + k as u64)).unwrap());
        out.push(random_model(&RandomModelOptions::everything(n, 1200 + k as u64)).unwrap());
        let mut aligned = RandomModelOptions::everything(n, 1300 + k as u64);
        aligned.aligned_axes = true;
        out.push(random_model(&aligned).unwrap());
    }
    out
}

#[test]
fn planar2_matches_closed_form() {
    for (case, model) in common::planar2::cases(17, 200) {
        let (q, qd, h) = (case.q, case.qd, case.h);
        // c_ijk (0-based): c_010 = c_100 = c_110 = −h, c_001 = h, the others zero.
        let mut gamma_expected = [[[0.0; 2]; 2]; 2];
        gamma_expected[0][1][0] = -h;
        gamma_expected[1][0][0] = -h;
        gamma_expected[1][1][0] = -h;
        gamma_expected[0][0][1] = h;

        let m = lagrange::mass_matrix(&model, &q).unwrap();
        let c = lagrange::coriolis(&model, &q, &qd).unwrap();
        let gv = lagrange::gravity(&model, &q).unwrap();
        let p = lagrange::potential_energy(&model, &q).unwrap();
        let gamma = lagrange::christoffel(&model, &q).unwrap();
        case.assert_closed_forms(&m, &c, &gv, p);
        for r in 0..2 {
            for k in 0..2 {
                for i in 0..2 {
                    let (got, want) = (gamma[k][(r, i)], gamma_expected[r][i][k]);
                    assert!((got - want).abs() < tol::CLOSED_FORM, "c_{r}{i}{k} {got} vs {want}");
                }
            }
        }
        let k = lagrange::kinetic_energy(&model, &q, &qd).unwrap();
        let m_expected = case.m;
        let k_expected = 0.5
            * (m_expected[0][0] * qd[0] * qd[0]
                + 2.0 * m_expected[0][1] * qd[0] * qd[1]
                + m_expected[1][1] * qd[1] * qd[1]);
        assert!((k - k_expected).abs() < tol::CLOSED_FORM, "K {k} vs {k_expected}");
    }
}

/// M, C, g, C q̇ + g, q̈ (every friction mode), K and P: Euler–Lagrange vs recursive.
#[test]
fn routes_agree_on_random_chains_and_trees() {
    for_random_states(&models(), 21, 3, |model, data, (q, qd, _, tau)| {
        let name = &model.name;
        let m = lagrange::mass_matrix(model, &q).unwrap();
        assert_close_mat(&m, armdyn::crba(model, data, &q).unwrap(), tol::TWO_ROUTES, &format!("{name}: M"));
        let c = lagrange::coriolis(model, &q, &qd).unwrap();
        let c_rec = armdyn::coriolis(model, data, &q, &qd).unwrap();
        assert_close_mat(&c, c_rec, tol::TWO_ROUTES, &format!("{name}: C"));
        let g = lagrange::gravity(model, &q).unwrap();
        let g_rec = armdyn::gravity(model, data, &q).unwrap();
        assert_close_vec(&g, g_rec, tol::TWO_ROUTES, &format!("{name}: g"));
        let b = lagrange::bias(model, &q, &qd).unwrap();
        let b_rec = armdyn::bias(model, data, &q, &qd).unwrap();
        assert_close_vec(&b, b_rec, tol::TWO_ROUTES, &format!("{name}: bias"));
        for friction in [Friction::None, Friction::Viscous, Friction::Full] {
            let a = lagrange::forward_dynamics(model, &q, &qd, &tau, friction).unwrap();
            let a_rec = armdyn::aba(model, data, &q, &qd, &tau, friction).unwrap();
            assert_close_vec(&a, a_rec, tol::TWO_ROUTES, &format!("{name}: forward dynamics, {friction:?}"));
        }
        let k = lagrange::kinetic_energy(model, &q, &qd).unwrap();
        let k_rec = armdyn::kinetic_energy(model, data, &q, &qd).unwrap();
        assert_close(k, k_rec, tol::TWO_ROUTES, &format!("{name}: kinetic energy"));
        let p = lagrange::potential_energy(model, &q).unwrap();
        let p_rec = armdyn::potential_energy(model, data, &q).unwrap();
        assert_close(p, p_rec, tol::TWO_ROUTES, &format!("{name}: potential energy"));
    });
}

/// Ṁ from one dual-number directional derivative along q̇ equals C + Cᵀ, and Σ_k ∂M/∂q_k q̇_k.
#[test]
fn mdot_by_dual_numbers_equals_c_plus_c_transpose() {
    for_random_states(&models(), 22, 3, |model, _, (q, qd, ..)| {
        let what = |s: &str| format!("{}: {s}", model.name);
        let mdot = lagrange::mass_matrix_dot(model, &q, &qd).unwrap();
        let c = lagrange::coriolis(model, &q, &qd).unwrap();
        assert_close_mat(&mdot, &(&c + c.transpose()), tol::ALGEBRAIC, &what("Mdot = C + C^T"));
        let dm = lagrange::mass_matrix_derivatives(model, &q).unwrap();
        let sum = dm.iter().zip(&qd).fold(DMatrix::zeros(q.len(), q.len()), |s, (d, v)| s + d * *v);
        assert_close_mat(&mdot, &sum, tol::ALGEBRAIC, &what("Mdot = sum dM/dq_k qd_k"));
        let skew = &mdot - &c * 2.0;
        assert_close_mat(&skew, &(-skew.transpose()), tol::ALGEBRAIC, &what("Mdot - 2C skew"));
    });
}

/// c_ijk = c_jik, and C_kj = Σ_i c_ijk q̇_i reproduces `lagrange::coriolis` (and so `coriolis`).
#[test]
fn christoffel_symbols_are_symmetric_and_contract_to_coriolis() {
    for_random_states(&models(), 23, 1, |model, data, (q, qd, ..)| {
        let n = model.nv();
        let what = |s: &str| format!("{}: {s}", model.name);
        let gamma = lagrange::christoffel(model, &q).unwrap();
        assert_eq!(gamma.len(), n);
        for (k, g) in gamma.iter().enumerate() {
            assert_eq!(g.shape(), (n, n));
            assert_close_mat(g, &g.transpose(), 0.0, &what(&format!("c_ijk = c_jik, k = {k}")));
        }
        let contracted = DMatrix::from_fn(n, n, |k, j| (0..n).map(|i| gamma[k][(i, j)] * qd[i]).sum::<f64>());
        let c = lagrange::coriolis(model, &q, &qd).unwrap();
        assert_close_mat(&contracted, &c, tol::ALGEBRAIC, &what("Σ_i c_ijk qd_i = C"));
        let c_rec = armdyn::coriolis(model, data, &q, &qd).unwrap();
        assert_close_mat(&contracted, c_rec, tol::TWO_ROUTES, &what("Σ_i c_ijk qd_i = coriolis"));
    });
}

/// The dual-number derivatives ∂M/∂q_k and g = ∂P/∂q against central differences
/// (h = 1e-5) of the route's own M and P.
#[test]
fn derivatives_match_central_differences() {
    for_random_states(&models(), 24, 1, |model, _, (q, ..)| {
        let dm = lagrange::mass_matrix_derivatives(model, &q).unwrap();
        let g = lagrange::gravity(model, &q).unwrap();
        let h = 1e-5;
        for k in 0..model.nv() {
            let (mut qp, mut qm) = (q.clone(), q.clone());
            qp[k] += h;
            qm[k] -= h;
            let fd = (lagrange::mass_matrix(model, &qp).unwrap()
                - lagrange::mass_matrix(model, &qm).unwrap())
                / (2.0 * h);
            assert_close_mat(&dm[k], &fd, tol::FINITE_DIFFERENCE, &format!("{}: dM/dq_{k}", model.name));
        }
        let grad = central_gradient(&q, h, |x| lagrange::potential_energy(model, x).unwrap());
        assert_close_vec(&g, &grad, tol::FINITE_DIFFERENCE, &format!("{}: g = dP/dq", model.name));
    });
}

/// Pinocchio's ten reference robots, each built from the joint data in its JSON (so this runs
/// without the URDF loader; `tests/lagrange_reference.rs` loads the URDFs themselves).
#[test]
fn pinocchio_reference_robots_built_from_json() {
    let robots = lagrange_support::robots();
    let mut cases = 0;
    for (_, _, json) in &robots {
        let model = lagrange_support::model_from_json(json);
        cases += lagrange_support::check_lagrange_against_reference(&model, json);
    }
    assert!(cases >= 200, "only {cases} reference cases checked");
}

#[test]
fn bad_inputs_name_the_argument() {
    let model = planar2(&Default::default()).unwrap();
    let ok = [0.1, 0.2];
    match lagrange::mass_matrix(&model, &[0.1]) {
        Err(Error::Algorithm(AlgorithmError::Dimension { arg: "q", expected: 2, got: 1 })) => {}
        other => panic!("expected a dimension error on q, got {other:?}"),
    }
    match lagrange::coriolis(&model, &ok, &[0.0, f64::NAN]) {
        Err(Error::Algorithm(AlgorithmError::NonFinite { arg: "qd", index: 1, ref joint, .. }))
            if joint == "joint2" => {}
        other => panic!("expected a non-finite error on qd[1], got {other:?}"),
    }
    match lagrange::forward_dynamics(&model, &ok, &ok, &[1.0, 2.0, 3.0], Friction::Full) {
        Err(Error::Algorithm(AlgorithmError::Dimension { arg: "tau", expected: 2, got: 3 })) => {}
        other => panic!("expected a dimension error on tau, got {other:?}"),
    }
    match lagrange::forward_dynamics(&model, &ok, &ok, &[f64::INFINITY, 0.0], Friction::Full) {
        Err(Error::Algorithm(AlgorithmError::NonFinite { arg: "tau", index: 0, .. })) => {}
        other => panic!("expected a non-finite error on tau[0], got {other:?}"),
    }
    for r in [
        lagrange::gravity(&model, &[f64::NAN, 0.0]).map(|_| ()),
        lagrange::christoffel(&model, &[f64::NAN, 0.0]).map(|_| ()),
        lagrange::mass_matrix_derivatives(&model, &[f64::NAN, 0.0]).map(|_| ()),
        lagrange::potential_energy(&model, &[f64::NAN, 0.0]).map(|_| ()),
        lagrange::kinetic_energy(&model, &[f64::NAN, 0.0], &ok).map(|_| ()),
        lagrange::bias(&model, &[f64::NAN, 0.0], &ok).map(|_| ()),
    ] {
        assert!(
            matches!(r, Err(Error::Algorithm(AlgorithmError::NonFinite { arg: "q", index: 0, .. }))),
            "{r:?}"
        );
    }
    match lagrange::mass_matrix_dot(&model, &ok, &[0.0]) {
        Err(Error::Algorithm(AlgorithmError::Dimension { arg: "qd", expected: 2, got: 1 })) => {}
        other => panic!("expected a dimension error on qd, got {other:?}"),
    }
}

/// A second joint that carries a point mass on its own axis moves nothing: M is singular there.
#[test]
fn singular_mass_matrix_names_the_joint() {
    let mut b = ModelBuilder::new("singular");
    b.add_link("base", None);
    let body = |c: Vec3| Some(Inertial { mass: 1.0, com: c, inertia: Mat3::zeros() });
    b.add_link("arm", body(Vec3::new(1.0, 0.0, 0.0)));
    b.add_link("spinner", body(Vec3::zeros()));
    b.add_joint(JointSpec::new("shoulder", JointKind::Continuous, "base", "arm", Vec3::z()));
    b.add_joint(
        JointSpec::new("idle", JointKind::Continuous, "arm", "spinner", Vec3::z())
            .origin(armdyn::spatial::Se3::from_translation(Vec3::new(1.0, 0.0, 0.0))),
    );
    let model = b.build().unwrap();
    match lagrange::forward_dynamics(&model, &[0.3, 0.1], &[0.0, 0.0], &[1.0, 1.0], Friction::Full) {
        Err(Error::Algorithm(AlgorithmError::SingularMassMatrix { joint, pivot })) => {
            assert_eq!(joint, "idle");
            assert!(pivot.abs() < 1e-12, "pivot {pivot}");
        }
        other => panic!("expected a singular mass matrix at joint 'idle', got {other:?}"),
    }
}
