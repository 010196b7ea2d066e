//! Coupled (mimic) joints against Pinocchio 4.1.0 (`tests/data/pinocchio-mimic`): the Panda with
//! its hand, `panda_finger_joint2 = 1 · panda_finger_joint1 + 0`, loaded with its mimic joint
//! coupled (Pinocchio's `buildModelFromUrdf(file, mimic=True)`): 20 cases, rnea, M, nle, g and
//! forward dynamics entry by entry in the reduced coordinates (nv = 8), q expanded to every
//! joint (`q_full`), and the same arm with its mimic joint ignored (nv = 9) against
//! `G^T (·)_full G`.
//!
//! Joints are matched by name (armdyn visits siblings in document order, Pinocchio in byte order
//! of their names: the same order for this arm, checked).
#![allow(non_snake_case)]

use armdyn::loaders::urdf::{self, LoadOptions, Mimic};
use armdyn::*;
use serde_json::Value;

mod common;
use common::json::{matrix, vector};
use common::tol;

fn reference() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/pinocchio-mimic/panda.json");
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"));
    serde_json::from_str(&text).unwrap()
}

/// Entry by entry, relative to max(1, max |reference|) (the data's README).
fn close(what: &str, case: usize, got: &[f64], expected: &[f64]) -> f64 {
    assert_eq!(got.len(), expected.len(), "case {case}: {what}: length");
    let scale = expected.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    let mut worst = 0.0f64;
    for (k, (g, e)) in got.iter().zip(expected).enumerate() {
        let err = (g - e).abs() / scale;
        assert!(err <= tol::REFERENCE, "case {case}: {what}[{k}]: armdyn {g:e}, Pinocchio {e:e} ({err:e})");
        worst = worst.max(err);
    }
    worst
}

fn panda_with_hand(mimic: Mimic) -> Model {
    let robot = builtin::robots::find("panda_with_hand").unwrap();
    let options = LoadOptions { mimic, ..Default::default() };
    urdf::from_str_with(robot.urdf, "panda.urdf", &options).unwrap()
}

#[test]
fn the_built_in_arm_is_the_reference_urdf() {
    let robot = builtin::robots::find("panda_with_hand").unwrap();
    let vendored = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/pinocchio-mimic/urdf/panda.urdf");
    assert_eq!(robot.urdf, std::fs::read_to_string(vendored).unwrap(), "the URDF Pinocchio loaded");
}

#[test]
fn the_joint_table_is_pinocchios() {
    let json = reference();
    let model = panda_with_hand(Mimic::Couple);
    assert_eq!((model.nq(), model.nv()), (8, 8));
    assert_eq!((model.nq_full(), model.nv_full()), (9, 9));
    let couplings = model.couplings();
    let table = json["mimic_joints"].as_array().unwrap();
    assert_eq!(couplings.len(), table.len());
    for (c, t) in couplings.iter().zip(table) {
        assert_eq!(c.joint, t["joint"].as_str().unwrap());
        assert_eq!(c.follows, t["primary"].as_str().unwrap());
        assert_eq!(c.multiplier, t["multiplier"].as_f64().unwrap());
        assert_eq!(c.offset, t["offset"].as_f64().unwrap());
    }
    for j in json["joints"].as_array().unwrap() {
        let name = j["name"].as_str().unwrap();
        let k = model.joint_index(name).unwrap_or_else(|| panic!("no joint {name}"));
        let joint = &model.joints()[k];
        assert_eq!(joint.idx_v, j["idx_v"].as_u64().unwrap() as usize, "{name}: idx_v (reduced)");
        assert_eq!(model.full_index(k).1, j["idx_v_full"].as_u64().unwrap() as usize, "{name}: idx_v_full");
    }
    // no warning is lost: the coupled model warns of nothing about mimic joints
    assert!(model.warnings().iter().all(|w| !w.contains("mimic")), "{:?}", model.warnings());
}

#[test]
fn rnea_crba_nle_gravity_and_forward_dynamics_agree_with_pinocchio() {
    let json = reference();
    let model = panda_with_hand(Mimic::Couple);
    let mut data = Data::new(&model);
    let mut worst = [0.0f64; 6];
    for (c, case) in json["cases"].as_array().unwrap().iter().enumerate() {
        let (q, v, a, tau) =
            (vector(&case["q"]), vector(&case["v"]), vector(&case["a"]), vector(&case["tau"]));
        worst[0] = worst[0].max(close(
            "rnea",
            c,
            rnea(&model, &mut data, &q, &v, &a, Friction::None).unwrap().as_slice(),
            &vector(&case["rnea"]),
        ));
        let m = crba(&model, &mut data, &q).unwrap().clone();
        let m_ref: Vec<f64> = matrix(&case["M"]).concat();
        let m_rows: Vec<f64> =
            (0..8).flat_map(|i| (0..8).map(move |j| (i, j))).map(|(i, j)| m[(i, j)]).collect();
        worst[1] = worst[1].max(close("M", c, &m_rows, &m_ref));
        worst[2] = worst[2].max(close(
            "nle",
            c,
            bias(&model, &mut data, &q, &v).unwrap().as_slice(),
            &vector(&case["nle"]),
        ));
        worst[3] = worst[3].max(close(
            "g",
            c,
            gravity(&model, &mut data, &q).unwrap().as_slice(),
            &vector(&case["g"]),
        ));
        let qdd = aba(&model, &mut data, &q, &v, &tau, Friction::None).unwrap();
        worst[4] =
            worst[4].max(close("forward_dynamics", c, qdd.as_slice(), &vector(&case["forward_dynamics"])));
        worst[5] = worst[5].max(close(
            "q_full",
            c,
            &model.full_configuration(&q).unwrap(),
            &vector(&case["q_full"]),
        ));
        assert_eq!(model.full_velocity(&v).unwrap(), vector(&case["v_full"]), "case {c}: v_full = G v");
        // the Coriolis matrix (Pinocchio 4.1's is wrong on mimic models, so it is checked by
        // its identity): C q̇ + g = nle
        let cm = coriolis(&model, &mut data, &q, &v).unwrap().clone();
        let cv = &cm * nalgebra::DVector::from_column_slice(&v) + gravity(&model, &mut data, &q).unwrap();
        close("C v + g", c, cv.as_slice(), &vector(&case["nle"]));
    }
    eprintln!(
        "worst relative errors: rnea {:.1e}, M {:.1e}, nle {:.1e}, g {:.1e}, q̈ {:.1e}, q_full {:.1e}",
        worst[0], worst[1], worst[2], worst[3], worst[4], worst[5]
    );
}

#[test]
fn ignoring_the_mimic_joint_gives_the_independent_joint_model_whose_projection_is_the_reference() {
    let json = reference();
    let free = panda_with_hand(Mimic::Ignore);
    assert_eq!((free.nv(), free.nv_full()), (9, 9));
    assert!(free.couplings().is_empty());
    let warned: Vec<_> = free.warnings().iter().filter(|w| w.contains("panda_finger_joint2")).collect();
    assert_eq!(warned.len(), 1, "one warning names the ignored mimic joint: {:?}", free.warnings());
    let g = matrix(&json["G"]);
    let mut data = Data::new(&free);
    for (c, case) in json["cases"].as_array().unwrap().iter().enumerate().take(5) {
        let (q, v, a) = (vector(&case["q_full"]), vector(&case["v_full"]), vector(&case["a_full"]));
        let tau_full = rnea(&free, &mut data, &q, &v, &a, Friction::None).unwrap().clone();
        let projected: Vec<f64> = (0..8).map(|r| (0..9).map(|i| g[i][r] * tau_full[i]).sum()).collect();
        close("G^T rnea_full", c, &projected, &vector(&case["rnea"]));
    }
}
