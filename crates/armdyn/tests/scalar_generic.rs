//! The algorithms are written once, generic over the number type (`armdyn::scalar::Real`).
//! Instantiated with forward-mode dual numbers they give exact directional derivatives of
//! τ, M, g, q̈, T and P; these are checked against central differences of the f64 functions, and
//! the dual numbers' real parts against the f64 results.

use armdyn::scalar::Real;
use armdyn::testing::{random_model, random_state, RandomModelOptions, SplitMix64};
use armdyn::*;
use num_dual::Dual64;

mod common;
use common::central_points;

fn models() -> Vec<Model> {
    let mut out = Vec::new();
    for k in 0..4u64 {
        out.push(random_model(&RandomModelOptions::chain(7, 10 + k)).unwrap());
        out.push(random_model(&RandomModelOptions::everything(9, 20 + k)).unwrap());
        let prismatic =
            RandomModelOptions { prismatic: true, friction: true, ..RandomModelOptions::chain(6, 30 + k) };
        out.push(random_model(&prismatic).unwrap());
        let aligned = RandomModelOptions { aligned_axes: true, ..RandomModelOptions::chain(6, 40 + k) };
        out.push(random_model(&aligned).unwrap());
    }
    out.push(load_model("puma560").unwrap());
    out.push(load_model("panda").unwrap());
    out
}

/// `x + ε δ` for every entry.
fn seed(x: &[f64], dx: &[f64]) -> Vec<Dual64> {
    x.iter().zip(dx).map(|(a, b)| Dual64::new(*a, *b)).collect()
}
fn lift(x: &[f64]) -> Vec<Dual64> {
    x.iter().map(|a| Dual64::from_f64(*a)).collect()
}

/// Central difference of `f` along `dx` at `x`, step h.
fn central(f: &mut dyn FnMut(&[f64]) -> Vec<f64>, x: &[f64], dx: &[f64], h: f64) -> Vec<f64> {
    let (xp, xm) = central_points(x, dx, h);
    let (fp, fm) = (f(&xp), f(&xm));
    fp.iter().zip(&fm).map(|(p, m)| (p - m) / (2.0 * h)).collect()
}

fn assert_close(what: &str, model: &Model, got: &[f64], want: &[f64], tol: f64) {
    let scale = 1.0 + want.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() <= tol * scale, "{}: {what}[{k}] = {g:e}, expected {w:e}", model.name);
    }
}

fn direction(n: usize, rng: &mut SplitMix64) -> Vec<f64> {
    (0..n).map(|_| rng.normal()).collect()
}

/// Runs `check` on each of [`models`] with its own `SplitMix64::new(seed + k)` (k the model's
/// index; the check draws its state and direction from it), a dual-number and an f64 workspace.
fn for_each_model(seed: u64, mut check: impl FnMut(&Model, &mut SplitMix64, &mut Data<Dual64>, &mut Data)) {
    for (k, model) in models().iter().enumerate() {
        let mut rng = SplitMix64::new(seed + k as u64);
        check(model, &mut rng, &mut Data::with_scalar(model), &mut Data::new(model));
    }
}

#[test]
fn dual_rnea_gives_the_derivatives_of_tau() {
    for_each_model(0, |model, rng, dual, data| {
        let n = model.nv();
        let (q, qd, qdd, _) = random_state(model, rng);
        let dq = direction(n, rng);
        // ∂τ/∂q · δq
        let tau = rnea(model, dual, &seed(&q, &dq), &lift(&qd), &lift(&qdd), Friction::None).unwrap().clone();
        let plain = rnea(model, data, &q, &qd, &qdd, Friction::None).unwrap().clone();
        let re: Vec<f64> = tau.iter().map(|x| x.re).collect();
        assert_close("re τ", model, &re, plain.as_slice(), 1e-14);
        let eps: Vec<f64> = tau.iter().map(|x| x.eps).collect();
        let fd = central(
            &mut |x| rnea(model, data, x, &qd, &qdd, Friction::None).unwrap().as_slice().to_vec(),
            &q,
            &dq,
            1e-6,
        );
        assert_close("∂τ/∂q δq", model, &eps, &fd, 1e-7);
        // ∂τ/∂q̇ · δq̇ and ∂τ/∂q̈ · δq̈ = M δq̈
        let tau = rnea(model, dual, &lift(&q), &seed(&qd, &dq), &lift(&qdd), Friction::None).unwrap().clone();
        let eps: Vec<f64> = tau.iter().map(|x| x.eps).collect();
        let fd = central(
            &mut |x| rnea(model, data, &q, x, &qdd, Friction::None).unwrap().as_slice().to_vec(),
            &qd,
            &dq,
            1e-6,
        );
        assert_close("∂τ/∂q̇ δq̇", model, &eps, &fd, 1e-7);
        let tau = rnea(model, dual, &lift(&q), &lift(&qd), &seed(&qdd, &dq), Friction::None).unwrap().clone();
        let eps: Vec<f64> = tau.iter().map(|x| x.eps).collect();
        let m = crba(model, data, &q).unwrap() * nalgebra::DVector::from_column_slice(&dq);
        assert_close("M δq̈", model, &eps, m.as_slice(), 1e-12);
    });
}

#[test]
fn dual_crba_gives_the_derivative_of_the_mass_matrix() {
    for_each_model(100, |model, rng, dual, data| {
        let n = model.nv();
        let (q, ..) = random_state(model, rng);
        let dq = direction(n, rng);
        let m = crba(model, dual, &seed(&q, &dq)).unwrap().clone();
        let plain = crba(model, data, &q).unwrap().clone();
        let re: Vec<f64> = m.iter().map(|x| x.re).collect();
        assert_close("re M", model, &re, plain.as_slice(), 1e-14);
        let eps: Vec<f64> = m.iter().map(|x| x.eps).collect();
        let fd = central(&mut |x| crba(model, data, x).unwrap().as_slice().to_vec(), &q, &dq, 1e-6);
        assert_close("∂M/∂q δq", model, &eps, &fd, 1e-7);
        // Ṁ = C + Cᵀ along q̇ = δq (C from the f64 Coriolis algorithm)
        let c = coriolis(model, data, &q, &dq).unwrap().clone();
        let cc = &c + c.transpose();
        assert_close("Ṁ = C + Cᵀ", model, &eps, cc.as_slice(), 1e-10);
    });
}

#[test]
fn dual_potential_energy_gives_the_gravity_torque() {
    for_each_model(200, |model, rng, dual, data| {
        let n = model.nv();
        let (q, ..) = random_state(model, rng);
        let g = gravity(model, data, &q).unwrap().clone();
        for i in 0..n {
            // g_i = ∂P/∂q_i exactly, P by the generic potential energy
            let mut e = vec![0.0; n];
            e[i] = 1.0;
            let p = potential_energy(model, dual, &seed(&q, &e)).unwrap();
            assert!(
                (p.eps - g[i]).abs() <= 1e-11 * (1.0 + g.amax()),
                "{}: ∂P/∂q{i} = {:e}, g = {:e}",
                model.name,
                p.eps,
                g[i]
            );
        }
        // and the generic gravity torque's derivative against central differences
        let dq = direction(n, rng);
        let gd = gravity(model, dual, &seed(&q, &dq)).unwrap().clone();
        let eps: Vec<f64> = gd.iter().map(|x| x.eps).collect();
        let fd = central(&mut |x| gravity(model, data, x).unwrap().as_slice().to_vec(), &q, &dq, 1e-6);
        assert_close("∂g/∂q δq", model, &eps, &fd, 1e-7);
    });
}

#[test]
fn dual_aba_gives_the_derivatives_of_qdd() {
    for_each_model(300, |model, rng, dual, data| {
        let n = model.nv();
        let (q, qd, _, tau) = random_state(model, rng);
        let dq = direction(n, rng);
        let f = Friction::Full;
        let qdd = aba(model, dual, &seed(&q, &dq), &lift(&qd), &lift(&tau), f).unwrap().clone();
        let plain = aba(model, data, &q, &qd, &tau, f).unwrap().clone();
        let re: Vec<f64> = qdd.iter().map(|x| x.re).collect();
        assert_close("re q̈", model, &re, plain.as_slice(), 1e-13);
        let eps: Vec<f64> = qdd.iter().map(|x| x.eps).collect();
        let fd =
            central(&mut |x| aba(model, data, x, &qd, &tau, f).unwrap().as_slice().to_vec(), &q, &dq, 1e-6);
        assert_close("∂q̈/∂q δq", model, &eps, &fd, 1e-6);
        // ∂q̈/∂τ δτ = M⁻¹ δτ: M times it gives δτ back
        let qdd = aba(model, dual, &lift(&q), &lift(&qd), &seed(&tau, &dq), Friction::None).unwrap().clone();
        let eps = nalgebra::DVector::from_iterator(n, qdd.iter().map(|x| x.eps));
        let back = crba(model, data, &q).unwrap() * eps;
        assert_close("M ∂q̈/∂τ δτ", model, back.as_slice(), &dq, 1e-10);
    });
}

#[test]
fn dual_kinetic_energy_gives_the_momentum() {
    for_each_model(400, |model, rng, dual, data| {
        let n = model.nv();
        let (q, qd, ..) = random_state(model, rng);
        // ∂T/∂q̇ = M q̇ (generalised momentum)
        let p = crba(model, data, &q).unwrap() * nalgebra::DVector::from_column_slice(&qd);
        for i in 0..n {
            let mut e = vec![0.0; n];
            e[i] = 1.0;
            let t = kinetic_energy(model, dual, &lift(&q), &seed(&qd, &e)).unwrap();
            assert!((t.eps - p[i]).abs() <= 1e-12 * (1.0 + p.amax()), "{}: ∂T/∂q̇{i}", model.name);
        }
        // forward kinematics in duals: joint poses' real parts equal the f64 ones
        forward_kinematics(model, dual, &lift(&q)).unwrap();
        forward_kinematics(model, data, &q).unwrap();
        for i in 0..n {
            let (a, b) = (&dual.o_m_i[i], &data.o_m_i[i]);
            let err = a.trans.iter().zip(b.trans.iter()).map(|(x, y)| (x.re - y).abs()).fold(0.0, f64::max);
            assert!(err <= 1e-13, "{}: pose of joint {i}", model.name);
        }
    });
}

#[test]
fn dual_coriolis_and_all_terms_give_their_derivatives() {
    for_each_model(500, |model, rng, dual, data| {
        let n = model.nv();
        let (q, qd, ..) = random_state(model, rng);
        let dq = direction(n, rng);
        let c = coriolis(model, dual, &seed(&q, &dq), &lift(&qd)).unwrap().clone();
        let plain = coriolis(model, data, &q, &qd).unwrap().clone();
        let re: Vec<f64> = c.iter().map(|x| x.re).collect();
        assert_close("re C", model, &re, plain.as_slice(), 1e-14);
        let eps: Vec<f64> = c.iter().map(|x| x.eps).collect();
        let fd = central(&mut |x| coriolis(model, data, x, &qd).unwrap().as_slice().to_vec(), &q, &dq, 1e-6);
        assert_close("∂C/∂q δq", model, &eps, &fd, 1e-7);
        // all_terms in duals: the bias's derivative along q̇
        all_terms(model, dual, &lift(&q), &seed(&qd, &dq)).unwrap();
        let eps: Vec<f64> = dual.bias.iter().map(|x| x.eps).collect();
        let fd = central(&mut |x| bias(model, data, &q, x).unwrap().as_slice().to_vec(), &qd, &dq, 1e-6);
        assert_close("∂bias/∂q̇ δq̇", model, &eps, &fd, 1e-7);
    });
}
