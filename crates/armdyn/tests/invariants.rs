//! Physics invariants of the recursive algorithms on random chains and trees (fixed seeds).
//!
//! Every model mixes revolute, continuous, prismatic and fixed joints with random axes, origins
//! and full inertias with offset, rotated centres of mass, friction and armature.
#![allow(non_snake_case)]

use armdyn::testing::{random_model, RandomModelOptions};
use armdyn::*;
use nalgebra::DVector;

mod common;
use common::{assert_close_mat, assert_close_vec, central_gradient, central_points, for_random_states, tol};

fn models() -> Vec<Model> {
    let mut out = Vec::new();
    for (k, n) in [1usize, 2, 3, 5, 7, 12, 20, 30].into_iter().enumerate() {
        out.push(random_model(&RandomModelOptions::chain(n, 100 + k as u64)).unwrap());
        out.push(random_model(&RandomModelOptions::everything(n, 200 + k as u64)).unwrap());
        let mut aligned = RandomModelOptions::everything(n, 300 + k as u64);
        aligned.aligned_axes = true;
        out.push(random_model(&aligned).unwrap());
        // Serial chains take their own crba path (DH steps, two columns at a time): with
        // prismatic joints, fixed links and friction, and with axis-aligned axes (every special
        // twist 0, ±π/2, π between consecutive axes).
        let mut chain = RandomModelOptions::everything(n, 400 + k as u64);
        chain.tree = false;
        out.push(random_model(&chain).unwrap());
        chain.aligned_axes = true;
        chain.seed = 500 + k as u64;
        out.push(random_model(&chain).unwrap());
    }
    out
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    for_random_states(&models(), 1, 5, |model, data, (q, ..)| {
        let m = crba(model, data, &q).unwrap().clone();
        assert_close_mat(&m, &m.transpose(), 0.0, "M symmetric");
        let eig = m.clone().symmetric_eigenvalues();
        assert!(eig.min() > 0.0, "{}: M not positive definite, eigenvalues {eig}", model.name);
    });
}

#[test]
fn crba_columns_equal_rnea_differences() {
    for_random_states(&models(), 2, 1, |model, data, (q, ..)| {
        let n = model.nv();
        let m = crba(model, data, &q).unwrap().clone();
        let zero = vec![0.0; n];
        let g = rnea(model, data, &q, &zero, &zero, Friction::None).unwrap().clone();
        for k in 0..n {
            let mut e = vec![0.0; n];
            e[k] = 1.0;
            let col = rnea(model, data, &q, &zero, &e, Friction::None).unwrap() - &g;
            assert_close_vec(&col, &m.column(k).into_owned(), tol::ALGEBRAIC, "CRBA column vs RNEA");
        }
    });
}

#[test]
fn aba_inverts_rnea_and_matches_cholesky() {
    for_random_states(&models(), 3, 5, |model, data, (q, qd, qdd, tau)| {
        let tau_id = rnea(model, data, &q, &qd, &qdd, Friction::None).unwrap().clone();
        let back = aba(model, data, &q, &qd, tau_id.as_slice(), Friction::None).unwrap().clone();
        assert_close_vec(&back, &DVector::from_vec(qdd.clone()), tol::SOLVE, "ABA(RNEA(qdd)) = qdd");
        for friction in [Friction::None, Friction::Viscous, Friction::Full] {
            let a = aba(model, data, &q, &qd, &tau, friction).unwrap().clone();
            let c = algorithms::cholesky::forward_dynamics_cholesky(model, data, &q, &qd, &tau, friction)
                .unwrap()
                .clone();
            assert_close_vec(&a, &c, tol::SOLVE, "ABA = Cholesky");
            let t = rnea(model, data, &q, &qd, a.as_slice(), friction).unwrap().clone();
            assert_close_vec(
                &t,
                &DVector::from_vec(tau.clone()),
                tol::SOLVE,
                "inverse_dynamics(forward_dynamics(τ)) = τ",
            );
        }
    });
}

#[test]
fn coriolis_times_qd_is_bias_minus_gravity() {
    for_random_states(&models(), 4, 5, |model, data, (q, qd, ..)| {
        let c = coriolis(model, data, &q, &qd).unwrap().clone();
        let m_from_c = data.mass_matrix.clone();
        let b = bias(model, data, &q, &qd).unwrap().clone();
        let g = gravity(model, data, &q).unwrap().clone();
        assert_close_vec(&(&c * DVector::from_vec(qd.clone())), &(b - g), tol::ALGEBRAIC, "C qd = bias - g");
        let m = crba(model, data, &q).unwrap().clone();
        assert_close_mat(&m_from_c, &m, tol::ALGEBRAIC, "M from coriolis = crba");
    });
}

/// Ṁ by central differences along q̇: (M(q + h q̇) − M(q − h q̇)) / 2h, error O(h²).
#[test]
fn mdot_equals_c_plus_c_transpose() {
    for_random_states(&models(), 5, 1, |model, data, (q, qd, ..)| {
        let h = 1e-5;
        let (qp, qm) = central_points(&q, &qd, h);
        let mp = crba(model, data, &qp).unwrap().clone();
        let mm = crba(model, data, &qm).unwrap().clone();
        let mdot = (mp - mm) / (2.0 * h);
        let c = coriolis(model, data, &q, &qd).unwrap().clone();
        assert_close_mat(&mdot, &(&c + c.transpose()), tol::FINITE_DIFFERENCE, "Mdot = C + C^T");
    });
}

/// g = ∂P/∂q by central differences.
#[test]
fn gravity_is_gradient_of_potential_energy() {
    for_random_states(&models(), 6, 1, |model, data, (q, ..)| {
        let g = gravity(model, data, &q).unwrap().clone();
        let grad = central_gradient(&q, 1e-5, |x| potential_energy(model, data, x).unwrap());
        assert_close_vec(&g, &grad, tol::FINITE_DIFFERENCE, "g = dP/dq");
    });
}

#[test]
fn kinetic_energy_is_half_qd_m_qd() {
    for_random_states(&models(), 7, 1, |model, data, (q, qd, ..)| {
        let m = crba(model, data, &q).unwrap().clone();
        let v = DVector::from_vec(qd.clone());
        let t = 0.5 * v.dot(&(&m * &v));
        let t2 = kinetic_energy(model, data, &q, &qd).unwrap();
        assert!((t - t2).abs() <= tol::ALGEBRAIC * (1.0 + t.abs()), "{}: {t} vs {t2}", model.name);
    });
}

/// dE/dt = q̇ᵀ (τ − τ_friction): the power of the applied torques minus friction's.
#[test]
fn power_balance() {
    for_random_states(&models(), 8, 1, |model, data, (q, qd, _, tau)| {
        let n = model.nv();
        let qdd = aba(model, data, &q, &qd, &tau, Friction::Full).unwrap().clone();
        let tf = friction_torque(model, data, &qd, Friction::Full).unwrap().clone();
        let h = 1e-4;
        let mut energy_at = |s: f64| {
            let qs: Vec<f64> = (0..n).map(|k| q[k] + s * qd[k] + 0.5 * s * s * qdd[k]).collect();
            let qds: Vec<f64> = (0..n).map(|k| qd[k] + s * qdd[k]).collect();
            mechanical_energy(model, data, &qs, &qds).unwrap()
        };
        // Fourth-order central difference: large random chains have large third derivatives.
        let de =
            (8.0 * (energy_at(h) - energy_at(-h)) - (energy_at(2.0 * h) - energy_at(-2.0 * h))) / (12.0 * h);
        let power: f64 = (0..n).map(|k| qd[k] * (tau[k] - tf[k])).sum();
        assert!(
            (de - power).abs() <= tol::FINITE_DIFFERENCE * (1.0 + power.abs() + de.abs()),
            "{}: dE/dt {de} vs power {power}",
            model.name
        );
    });
}

#[test]
fn rnea_is_m_qdd_plus_c_qd_plus_g_plus_friction() {
    for_random_states(&models(), 9, 1, |model, data, (q, qd, qdd, _)| {
        let m = crba(model, data, &q).unwrap().clone();
        let c = coriolis(model, data, &q, &qd).unwrap().clone();
        let g = gravity(model, data, &q).unwrap().clone();
        let f = friction_torque(model, data, &qd, Friction::Full).unwrap().clone();
        let expected = &m * DVector::from_vec(qdd.clone()) + &c * DVector::from_vec(qd.clone()) + g + f;
        let tau = rnea(model, data, &q, &qd, &qdd, Friction::Full).unwrap().clone();
        assert_close_vec(&tau, &expected, tol::ALGEBRAIC, "RNEA = M qdd + C qd + g + friction");
    });
}
