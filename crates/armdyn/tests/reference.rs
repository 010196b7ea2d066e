//! Agreement with Pinocchio 4.1.0 on the ten reference arms of `tests/data/pinocchio`.
//!
//! Every URDF listed in `index.json` is loaded unmodified and every quantity of every case is
//! compared entry by entry: M, C, g, nle, rnea, aba, aba_viscous, kinetic and potential energy,
//! the world pose of the last joint and of the tip frame, and the per-joint model data
//! (placement, body mass, centre of mass, inertia, damping). Joints are matched by name.
#![allow(non_snake_case)]

use armdyn::loaders::urdf;
use armdyn::*;
use serde_json::Value;
use std::path::PathBuf;

mod common;
use common::json::{matrix, num, vector};
use common::{read_json, tol};

fn reference_dir() -> PathBuf {
    let dir = common::reference_dir();
    assert!(dir.join("index.json").is_file(), "the Pinocchio reference data is missing: {}", dir.display());
    dir
}

/// Compares one entry: absolute tolerance for |expected| ≤ 1, relative above.
fn check(got: f64, expected: f64, what: &dyn Fn() -> String) {
    let err = (got - expected).abs();
    let bound = tol::REFERENCE * expected.abs().max(1.0);
    assert!(err <= bound, "{}: armdyn {got:.17e}, Pinocchio {expected:.17e}, difference {err:e}", what());
}

fn check_pose(got: &spatial::Se3, expected: &Value, what: &str) {
    let t = vector(&expected["translation"]);
    let r = matrix(&expected["rotation"]);
    for i in 0..3 {
        check(got.trans[i], t[i], &|| format!("{what} translation[{i}]"));
        for j in 0..3 {
            check(got.rot[(i, j)], r[i][j], &|| format!("{what} rotation[{i}][{j}]"));
        }
    }
}

struct Robot {
    name: String,
    model: Model,
    json: Value,
    /// Model index of the JSON's joint k.
    perm: Vec<usize>,
}

fn robots() -> Vec<Robot> {
    let dir = reference_dir();
    let index = read_json(&dir.join("index.json"));
    let list = index["robots"].as_array().expect("index.json: robots");
    assert_eq!(list.len(), 10, "index.json lists {} robots, expected the ten reference arms", list.len());
    list.iter()
        .map(|entry| {
            let name = entry["robot"].as_str().unwrap().to_string();
            let urdf_path = common::reference_urdf(entry["urdf_file"].as_str().unwrap());
            let model = urdf::from_file(&urdf_path).unwrap_or_else(|e| panic!("{name}: {e}"));
            let json = read_json(&dir.join(format!("{name}.json")));
            let joints = json["joints"].as_array().unwrap();
            assert_eq!(model.nv(), joints.len(), "{name}: nv");
            assert_eq!(model.nv() as u64, entry["nv"].as_u64().unwrap(), "{name}: nv in index.json");
            let perm = joints
                .iter()
                .map(|j| {
                    let jn = j["name"].as_str().unwrap();
                    model.joint_index(jn).unwrap_or_else(|| panic!("{name}: no joint '{jn}' in the model"))
                })
                .collect();
            Robot { name, model, json, perm }
        })
        .collect()
}

#[test]
fn loads_all_ten_reference_urdfs_with_matching_joint_data() {
    for r in robots() {
        let joints = r.json["joints"].as_array().unwrap();
        for (k, j) in joints.iter().enumerate() {
            let mj = &r.model.joints()[r.perm[k]];
            let what = |s: &str| format!("{} joint {}: {s}", r.name, mj.name);
            let kind = j["urdf_type"].as_str().unwrap();
            assert_eq!(mj.kind.as_str(), kind, "{}", what("type"));
            let pj = j["parent"].as_u64().unwrap() as usize;
            // Pinocchio's parent index: 0 is the universe, k + 1 is joints[k].
            let expected_parent = pj.checked_sub(1).map(|p| r.perm[p]);
            assert_eq!(mj.parent, expected_parent, "{}", what("parent"));
            check_pose(&mj.placement, &j["placement"], &what("placement"));
            check(mj.body.mass, num(&j["body_mass"]), &|| what("body mass"));
            let com = vector(&j["body_com"]);
            let icom = matrix(&j["body_inertia_about_com"]);
            let (c, ic) = (mj.body.com(), mj.body.inertia_com());
            for a in 0..3 {
                check(c[a], com[a], &|| what(&format!("body com[{a}]")));
                for b in 0..3 {
                    check(ic[(a, b)], icom[a][b], &|| what(&format!("body inertia[{a}][{b}]")));
                }
            }
            check(mj.damping, num(&j["damping"]), &|| what("damping"));
            check(mj.friction, num(&j["coulomb_friction"]), &|| what("Coulomb friction"));
            check(mj.armature, num(&j["armature"]), &|| what("armature"));
            // An empty range (upper <= lower, e.g. the double pendulum's 0, 0) is loaded as
            // unlimited, with a warning: the reference data samples such joints in [−π, π] too.
            let empty =
                matches!((j["lower"].as_f64(), j["upper"].as_f64()), (Some(lo), Some(hi)) if hi <= lo);
            for (key, got) in [("lower", mj.limits.lower), ("upper", mj.limits.upper)] {
                let expected = if empty { None } else { j[key].as_f64() };
                match (expected, got) {
                    (Some(e), Some(g)) => check(g, e, &|| what(key)),
                    (None, None) => {}
                    (e, g) => panic!("{}: expected {e:?}, got {g:?}", what(key)),
                }
            }
        }
    }
}

#[test]
fn agrees_with_pinocchio_on_every_case() {
    let mut compared = 0usize;
    for r in robots() {
        let model = &r.model;
        let n = model.nv();
        let mut data = Data::new(model);
        let to_model = |v: &Value| {
            let v = vector(v);
            assert_eq!(v.len(), n);
            let mut out = vec![0.0; n];
            for k in 0..n {
                out[r.perm[k]] = v[k];
            }
            out
        };
        let ee = r.json["ee_joint"].as_str().unwrap();
        let ee = model.joint_index(ee).unwrap_or_else(|| panic!("{}: no ee joint {ee}", r.name));
        let tip = r.json["tip_frame"]
            .as_str()
            .map(|t| model.frame_index(t).unwrap_or_else(|| panic!("{}: no frame named '{t}'", r.name)));
        let cases = r.json["cases"].as_array().unwrap();
        assert_eq!(cases.len(), 20, "{}: cases", r.name);
        for (c, case) in cases.iter().enumerate() {
            let (q, v, a, tau) =
                (to_model(&case["q"]), to_model(&case["v"]), to_model(&case["a"]), to_model(&case["tau"]));
            let label = |what: &str| format!("{} case {c}: {what}", r.name);
            let cmp_mat = |got: &nalgebra::DMatrix<f64>, key: &str| {
                let e = matrix(&case[key]);
                for i in 0..n {
                    for j in 0..n {
                        check(got[(r.perm[i], r.perm[j])], e[i][j], &|| label(&format!("{key}[{i}][{j}]")));
                    }
                }
            };
            let cmp_vec = |got: &nalgebra::DVector<f64>, key: &str| {
                let e = vector(&case[key]);
                for i in 0..n {
                    check(got[r.perm[i]], e[i], &|| label(&format!("{key}[{i}]")));
                }
            };
            cmp_mat(crba(model, &mut data, &q).unwrap(), "M");
            cmp_mat(coriolis(model, &mut data, &q, &v).unwrap(), "C");
            cmp_vec(gravity(model, &mut data, &q).unwrap(), "g");
            cmp_vec(bias(model, &mut data, &q, &v).unwrap(), "nle");
            cmp_vec(rnea(model, &mut data, &q, &v, &a, Friction::None).unwrap(), "rnea");
            cmp_vec(aba(model, &mut data, &q, &v, &tau, Friction::None).unwrap(), "aba");
            cmp_vec(aba(model, &mut data, &q, &v, &tau, Friction::Viscous).unwrap(), "aba_viscous");
            let t = kinetic_energy(model, &mut data, &q, &v).unwrap();
            check(t, num(&case["kinetic_energy"]), &|| label("kinetic energy"));
            let p = potential_energy(model, &mut data, &q).unwrap();
            check(p, num(&case["potential_energy"]), &|| label("potential energy"));
            forward_kinematics(model, &mut data, &q).unwrap();
            check_pose(
                &joint_placement(model, &data, ee).unwrap(),
                &case["ee_joint_placement"],
                &label("ee_joint_placement"),
            );
            if let Some(f) = tip {
                check_pose(
                    &frame_placement(model, &data, f).unwrap(),
                    &case["tip_frame_placement"],
                    &label("tip_frame_placement"),
                );
            } else {
                assert!(case["tip_frame_placement"].is_null(), "{}", label("tip frame expected"));
            }
            compared += 1;
        }
    }
    assert_eq!(compared, 200, "ten robots × 20 cases");
}
