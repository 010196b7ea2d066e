//! The centroidal momentum matrix A_g and momentum h_g = A_g q̇ (`centroidal_map`,
//! `centroidal_momentum`) by physics, on fixed-base arms and on random floating trees:
//! the linear momentum is m ċ (central differences of `center_of_mass` along the motion), and a
//! floating robot without gravity, friction or torques keeps its momentum (ABA's q̈, central
//! differences in time). Pinocchio's own A_g and h_g are compared in `floating_reference.rs`.

use armdyn::testing::{random_configuration, random_model, RandomModelOptions, SplitMix64};
use armdyn::*;

mod common;
use common::tol;

/// The largest entry's size, at least 1.
fn scale(x: &[f64]) -> f64 {
    x.iter().fold(1.0f64, |m, v| m.max(v.abs()))
}

/// q ⊕ v (nq = nv on one-axis models: q + v).
fn moved(model: &Model, q: &[f64], v: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; model.nq()];
    model.integrate(q, v, &mut out).unwrap();
    out
}

/// Checks `l = m ċ` at (q, q̇): ċ by central differences of `center_of_mass` along q ⊕ t q̇.
fn check_linear_momentum(model: &Model, q: &[f64], qd: &[f64], what: &str) {
    let (mut data, mut cm) = (Data::new(model), Centroidal::new(model));
    let h = centroidal_momentum(model, &mut data, &mut cm, q, qd).unwrap();
    let c0 = cm.com;
    let eps = 1e-6;
    let at = |t: f64| {
        let v: Vec<f64> = qd.iter().map(|x| x * t).collect();
        center_of_mass(model, &mut Data::new(model), &moved(model, q, &v)).unwrap()
    };
    let c_dot = (at(eps) - at(-eps)) / (2.0 * eps);
    let m = model.total_mass();
    assert!((cm.mass - m).abs() <= 1e-12 * m, "{what}: mass {} vs {m}", cm.mass);
    assert!((c0 - center_of_mass(model, &mut data, q).unwrap()).norm() <= 1e-12, "{what}: com");
    let s = scale(&[h.f.norm(), m * c_dot.norm()]);
    for k in 0..3 {
        assert!(
            (h.f[k] - m * c_dot[k]).abs() <= tol::FINITE_DIFFERENCE * s,
            "{what}: l[{k}] = {:e}, m ċ = {:e}",
            h.f[k],
            m * c_dot[k]
        );
    }
    // h_g = A_g q̇, column by column
    let a_g = centroidal_map(model, &mut data, &mut cm, q).unwrap().clone();
    let by_map = &a_g * nalgebra::DVector::from_column_slice(qd);
    for (k, x) in h.to_array().iter().enumerate() {
        assert!((by_map[k] - x).abs() <= 1e-12 * scale(by_map.as_slice()), "{what}: h_g[{k}] vs A_g q̇");
    }
}

#[test]
fn linear_momentum_is_mass_times_com_velocity_on_fixed_base_arms() {
    let mut rng = SplitMix64::new(11);
    let mut models: Vec<Model> = ["ur5", "panda", "kinova", "puma560", "planar3"]
        .iter()
        .map(|name| load_model(name).unwrap())
        .collect();
    models.push(random_model(&RandomModelOptions::chain(7, 3)).unwrap());
    models.push(random_model(&RandomModelOptions::everything(9, 4)).unwrap());
    for model in &models {
        for case in 0..5 {
            let q = random_configuration(model, &mut rng);
            let qd: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-2.0, 2.0)).collect();
            check_linear_momentum(model, &q, &qd, &format!("{} case {case}", model.name));
        }
    }
}

/// Random trees on a free-flyer root (spherical, planar and one-axis joints), without friction
/// and armature (a rotor's inertia is not a body's momentum).
fn floating_models() -> Vec<Model> {
    [(1usize, 21u64), (3, 22), (6, 23), (10, 24), (4, 25), (5, 26), (8, 27), (2, 28)]
        .into_iter()
        .map(|(n, seed)| {
            let opts = RandomModelOptions { friction: false, ..RandomModelOptions::multi_dof(n, seed) };
            let model = random_model(&opts).unwrap();
            assert_eq!(model.joints()[0].kind, model::JointKind::FreeFlyer);
            model
        })
        .collect()
}

#[test]
fn linear_momentum_is_mass_times_com_velocity_on_floating_trees() {
    let mut rng = SplitMix64::new(12);
    for model in floating_models() {
        for case in 0..5 {
            let q = random_configuration(&model, &mut rng);
            let qd: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-2.0, 2.0)).collect();
            check_linear_momentum(&model, &q, &qd, &format!("{} case {case}", model.name));
        }
    }
}

/// Without gravity, friction or torques nothing acts on a floating robot from outside: h_g is
/// constant along its motion (q̈ by ABA), d/dt h_g = 0 by central differences in time. (Only the
/// trees whose every dof hangs from the free-flyer: a random tree may also fix branches to the
/// world beside it, and those branches push.)
#[test]
fn a_free_floating_robot_keeps_its_centroidal_momentum() {
    let mut rng = SplitMix64::new(13);
    let floating: Vec<Model> =
        floating_models().into_iter().filter(|m| (0..m.nv()).all(|k| m.is_ancestor(0, k))).collect();
    assert!(floating.len() >= 2, "too few wholly floating trees: {}", floating.len());
    for model in floating {
        assert!(model.joints().iter().all(|j| j.armature == 0.0), "{}: armature", model.name);
        let model = model.with_gravity(spatial::Vec3::zeros()).unwrap();
        let (mut data, mut cm) = (Data::new(&model), Centroidal::new(&model));
        for case in 0..5 {
            let q = random_configuration(&model, &mut rng);
            let v: Vec<f64> = (0..model.nv()).map(|_| rng.uniform(-1.0, 1.0)).collect();
            let tau = vec![0.0; model.nv()];
            let a = aba(&model, &mut data, &q, &v, &tau, Friction::None).unwrap().clone();
            let eps = 1e-5;
            // q(t) = q ⊕ (t v + t²/2 a), v(t) = v + t a, to second order
            let mut at = |t: f64| {
                let dq: Vec<f64> = v.iter().zip(a.iter()).map(|(v, a)| t * v + 0.5 * t * t * a).collect();
                let vt: Vec<f64> = v.iter().zip(a.iter()).map(|(v, a)| v + t * a).collect();
                centroidal_momentum(&model, &mut data, &mut cm, &moved(&model, &q, &dq), &vt)
                    .unwrap()
                    .to_array()
            };
            let (plus, minus) = (at(eps), at(-eps));
            let h = at(0.0);
            // the size of the momentum's parts that change: A_g a, and h itself
            let a_g = centroidal_map(&model, &mut data, &mut cm, &q).unwrap().clone();
            let a_g_a = &a_g * &a;
            let s = scale(&h).max(scale(a_g_a.as_slice()));
            for k in 0..6 {
                let rate = (plus[k] - minus[k]) / (2.0 * eps);
                assert!(
                    rate.abs() <= 1e-6 * s,
                    "{} case {case}: d/dt h_g[{k}] = {rate:e} (scale {s:e})",
                    model.name
                );
            }
        }
    }
}

#[test]
fn centroidal_inputs_are_checked() {
    let model = random_model(&RandomModelOptions::multi_dof(4, 5)).unwrap();
    let (mut data, mut cm) = (Data::new(&model), Centroidal::new(&model));
    let q = model.neutral();
    let err = centroidal_map(&model, &mut data, &mut cm, &q[..model.nv()]).unwrap_err();
    assert!(matches!(err, AlgorithmError::ConfigurationDimension { .. }), "{err}");
    let err = centroidal_momentum(&model, &mut data, &mut cm, &q, &q).unwrap_err();
    assert!(matches!(err, AlgorithmError::Dimension { arg: "qd", .. }), "{err}");
    let other = random_model(&RandomModelOptions::multi_dof(6, 5)).unwrap();
    let mut wrong = Centroidal::new(&other);
    let err = centroidal_map(&model, &mut data, &mut wrong, &q).unwrap_err();
    assert!(matches!(err, AlgorithmError::Dimension { arg: "centroidal", .. }), "{err}");
    let mut bad = q.clone();
    bad[3] = f64::NAN;
    assert!(centroidal_map(&model, &mut data, &mut cm, &bad).is_err());
}
