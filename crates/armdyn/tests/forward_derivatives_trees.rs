//! `aba_derivatives` on branched trees, where it takes the sparse route (M = Lᵀ L without
//! fill-in, M⁻¹ = L⁻¹ L⁻ᵀ, products that skip the zero blocks of ∂τ/∂q and ∂τ/∂q̇): equal, to
//! round-off, to the plain dense route written out here with nalgebra (M from `crba`, its dense
//! Cholesky inverse, ∂τ/∂x from `rnea_derivatives` at the same q̈, full products). Fixed-base and
//! floating-base trees of every joint kind, sizes across the kernel's row blocks of 8 and its
//! passes of 32 rows, junk-filled and reused workspaces, and the quadruped and the quadruped
//! with an arm of the Pinocchio reference.

use armdyn::loaders::urdf;
use armdyn::model::JointKind;
use armdyn::testing::{random_model, random_state, RandomModelOptions};
use armdyn::*;
use nalgebra::DMatrix;

mod common;
use common::{tol, Rng};

fn models() -> Vec<Model> {
    let mut out = Vec::new();
    for (n, seed) in [(2usize, 1u64), (5, 2), (9, 3), (14, 4), (23, 5), (36, 6)] {
        out.push(random_model(&RandomModelOptions::everything(n, seed)).unwrap());
        out.push(random_model(&RandomModelOptions::multi_dof(n, seed + 10)).unwrap());
        let mut aligned = RandomModelOptions::multi_dof(n, seed + 20);
        aligned.aligned_axes = true;
        out.push(random_model(&aligned).unwrap());
    }
    out.push(load_model("solo12").unwrap());
    let b1 = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/pinocchio-floating/urdf/b1-z1.urdf");
    let options = urdf::LoadOptions { root: JointKind::FreeFlyer, ..Default::default() };
    out.push(urdf::from_file_with(&b1, &options).unwrap());
    out.retain(|m| !m.is_chain());
    assert!(out.iter().any(|m| m.nv() > 32), "no tree above one kernel pass of 32 rows");
    assert!(out.iter().any(|m| m.nv() < 8), "no tree below one kernel block of 8 rows");
    out
}

fn assert_close(got: &DMatrix<f64>, expected: &DMatrix<f64>, what: &str) -> f64 {
    let scale = 1.0 + expected.abs().max();
    let err = (got - expected).abs().max() / scale;
    assert!(err <= tol::ALGEBRAIC, "{what}: error {err:e} × {scale:e}\n got {got}\n expected {expected}");
    err
}

#[test]
fn sparse_forward_dynamics_derivatives_equal_the_dense_route_on_trees() {
    let mut rng = Rng::new(71);
    let mut worst = 0.0f64;
    for model in models() {
        let n = model.nv();
        let (mut data, mut ws) = (Data::new(&model), Derivatives::new(&model));
        data.reserve_all().unwrap();
        ws.reserve_all().unwrap();
        let mut plain = (Data::new(&model), Derivatives::new(&model));
        for (s, friction) in [Friction::None, Friction::Viscous, Friction::Full].into_iter().enumerate() {
            let (q, qd, _, tau) = random_state(&model, &mut rng);
            if s == 0 {
                data.fill_nan();
                ws.fill_nan();
            }
            let d = aba_derivatives(&model, &mut data, &mut ws, &q, &qd, &tau, friction).unwrap();
            let (dq, dv, minv) = (d.dqdd_dq.clone(), d.dqdd_dqd.clone(), d.minv.clone());
            let qdd = data.qdd.clone();
            // the plain route at the same (q, q̇, q̈)
            let m = crba(&model, &mut plain.0, &q).unwrap().clone();
            let m_inv = m.clone().cholesky().expect("M positive definite").inverse();
            let qdd_plain = &m_inv
                * (DMatrix::from_column_slice(n, 1, &tau) - {
                    let zero = vec![0.0; n];
                    let bias = rnea(&model, &mut plain.0, &q, &qd, &zero, friction).unwrap();
                    DMatrix::from_column_slice(n, 1, bias.as_slice())
                });
            let b = rnea_derivatives(&model, &mut plain.0, &mut plain.1, &q, &qd, qdd.as_slice(), friction)
                .unwrap();
            let (b_q, b_v) = (b.dtau_dq.clone(), b.dtau_dqd.clone());
            let what = |x: &str| format!("{} (nv {n}, {friction:?}): {x}", model.name);
            worst = worst.max(assert_close(&minv, &m_inv, &what("M⁻¹")));
            worst = worst.max(assert_close(&dq, &(-&m_inv * b_q), &what("dqdd_dq")));
            worst = worst.max(assert_close(&dv, &(-&m_inv * b_v), &what("dqdd_dqd")));
            let qdd_got = DMatrix::from_column_slice(n, 1, qdd.as_slice());
            worst = worst.max(assert_close(&qdd_got, &qdd_plain, &what("q̈")));
            assert_eq!(minv, minv.transpose(), "{}", what("M⁻¹ symmetric bit for bit"));
            // a second call on the used workspace gives the same bits
            let again = aba_derivatives(&model, &mut data, &mut ws, &q, &qd, &tau, friction).unwrap();
            assert!(
                again.dqdd_dq == &dq && again.dqdd_dqd == &dv && again.minv == &minv,
                "{}",
                what("repeat")
            );
        }
    }
    eprintln!("worst relative error against the dense route: {worst:e}");
}

/// A free-flyer root moved along its own axes carries every body rigidly through the uniform
/// gravity field, and each external force with its joint's frame: τ and q̈ do not change (here
/// for displacements of 0.7 m, to round-off), and the derivatives along those three
/// coordinates are written as exact zeros, the columns of ∂τ/∂q and ∂q̈/∂q that the kernels skip.
#[test]
fn a_free_flyer_roots_translations_change_no_torque() {
    let mut rng = Rng::new(72);
    let mut floating = 0;
    for model in models() {
        if model.joints()[0].kind != JointKind::FreeFlyer {
            continue;
        }
        floating += 1;
        let n = model.nv();
        let (mut data, mut ws) = (Data::new(&model), Derivatives::new(&model));
        let (q, qd, qdd, tau) = random_state(&model, &mut rng);
        let fext: Vec<spatial::Force> = (0..model.joints().len())
            .map(|_| {
                let mut v3 = || {
                    nalgebra::Vector3::new(
                        rng.uniform(-2.0, 2.0),
                        rng.uniform(-2.0, 2.0),
                        rng.uniform(-2.0, 2.0),
                    )
                };
                spatial::Force::new(v3(), v3())
            })
            .collect();
        let t0 = rnea_with_forces(&model, &mut data, &q, &qd, &qdd, &fext, Friction::Full).unwrap().clone();
        let a0 = aba_with_forces(&model, &mut data, &q, &qd, &tau, &fext, Friction::Full).unwrap().clone();
        for k in 0..3 {
            let mut dv = vec![0.0; n];
            dv[k] = 0.7;
            let mut moved = vec![0.0; model.nq()];
            model.integrate(&q, &dv, &mut moved).unwrap();
            let t = rnea_with_forces(&model, &mut data, &moved, &qd, &qdd, &fext, Friction::Full).unwrap();
            assert!((t - &t0).amax() <= 1e-12 * (1.0 + t0.amax()), "{}: τ moved along {k}", model.name);
            let a = aba_with_forces(&model, &mut data, &moved, &qd, &tau, &fext, Friction::Full).unwrap();
            assert!((a - &a0).amax() <= 1e-10 * (1.0 + a0.amax()), "{}: q̈ moved along {k}", model.name);
        }
        let d =
            rnea_derivatives_with_forces(&model, &mut data, &mut ws, &q, &qd, &qdd, &fext, Friction::Full)
                .unwrap();
        assert!(d.dtau_dq.columns(0, 3).iter().all(|x| *x == 0.0), "{}: ∂τ/∂q", model.name);
        assert!(d.dtau_dq.columns(3, n - 3).amax() > 0.0, "{}", model.name);
        let d = aba_derivatives_with_forces(&model, &mut data, &mut ws, &q, &qd, &tau, &fext, Friction::Full)
            .unwrap();
        assert!(d.dqdd_dq.columns(0, 3).iter().all(|x| *x == 0.0), "{}: ∂q̈/∂q", model.name);
    }
    assert!(floating >= 4, "only {floating} floating trees");
}
