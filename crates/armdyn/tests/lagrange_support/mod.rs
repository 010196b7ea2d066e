//! Shared by `tests/lagrange.rs` and `tests/lagrange_reference.rs`: the Pinocchio reference data
//! (`tests/data/pinocchio/*.json`, conventions in its README) and the comparison
//! of the Euler–Lagrange route against it.
#![allow(dead_code)]

use armdyn::model::{Inertial, JointKind, JointSpec, ModelBuilder};
use armdyn::spatial::{Mat3, Se3, Vec3};
use armdyn::{lagrange, Friction, Model};
use nalgebra::{DMatrix, DVector};
use serde_json::Value;
use std::path::PathBuf;

use super::common::{assert_close_mat, assert_close_vec, tol};

pub use super::common::reference_dir;

/// Every robot listed in `index.json`: (name, URDF path, parsed JSON).
pub fn robots() -> Vec<(String, PathBuf, Value)> {
    let dir = reference_dir();
    let read = |p: PathBuf| -> Value {
        let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("cannot read {}: {e}", p.display()));
        serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
    };
    let index = read(dir.join("index.json"));
    let list = index["robots"].as_array().expect("index.json: robots[]");
    assert!(list.len() >= 10, "index.json lists {} robots, expected the 10 of the README", list.len());
    list.iter()
        .map(|r| {
            let name = r["robot"].as_str().expect("robot name").to_string();
            let urdf = super::common::reference_urdf(r["urdf_file"].as_str().expect("urdf_file"));
            let json = read(dir.join(format!("{name}.json")));
            (name, urdf, json)
        })
        .collect()
}

pub fn vec_of(v: &Value) -> Vec<f64> {
    v.as_array().expect("array").iter().map(|x| x.as_f64().expect("number")).collect()
}

pub fn mat_of(v: &Value) -> DMatrix<f64> {
    let rows: Vec<Vec<f64>> = v.as_array().expect("matrix").iter().map(vec_of).collect();
    DMatrix::from_fn(rows.len(), rows[0].len(), |r, c| rows[r][c])
}

fn vec3(v: &Value) -> Vec3 {
    let x = vec_of(v);
    Vec3::new(x[0], x[1], x[2])
}

fn mat3(v: &Value) -> Mat3 {
    let m = mat_of(v);
    Mat3::from_fn(|r, c| m[(r, c)])
}

/// Builds the model from the JSON's own joint data (placements, axes, combined bodies in the
/// joint frames, damping, friction), without the URDF loader. Joint k's link is `body_k`.
pub fn model_from_json(json: &Value) -> Model {
    let mut b = ModelBuilder::new(json["robot"].as_str().expect("robot"));
    b.gravity(vec3(&json["gravity"]));
    b.add_link("base", None);
    for (k, j) in json["joints"].as_array().expect("joints[]").iter().enumerate() {
        let link = format!("body_{k}");
        b.add_link(
            &link,
            Some(Inertial {
                mass: j["body_mass"].as_f64().expect("body_mass"),
                com: vec3(&j["body_com"]),
                inertia: mat3(&j["body_inertia_about_com"]),
            }),
        );
        // Pinocchio's parent index: 0 is the universe, p ≥ 1 is joints[p − 1].
        let parent = match j["parent"].as_u64().expect("parent") {
            0 => "base".to_string(),
            p => format!("body_{}", p - 1),
        };
        let kind = match j["urdf_type"].as_str().expect("urdf_type") {
            "revolute" => JointKind::Revolute,
            "continuous" => JointKind::Continuous,
            "prismatic" => JointKind::Prismatic,
            other => panic!("unexpected joint type {other}"),
        };
        let place = &j["placement"];
        let origin = Se3::new(mat3(&place["rotation"]), vec3(&place["translation"]));
        b.add_joint(
            JointSpec::new(j["name"].as_str().expect("name"), kind, &parent, &link, vec3(&j["urdf_axis"]))
                .origin(origin)
                .damping(j["damping"].as_f64().expect("damping"))
                .friction(j["coulomb_friction"].as_f64().expect("coulomb_friction")),
        );
    }
    b.build().expect("model from the reference JSON")
}

pub fn assert_close(a: f64, b: f64, rel: f64, what: &str) {
    assert!((a - b).abs() <= rel * (1.0 + a.abs().max(b.abs())), "{what}: {a} vs {b}");
}

/// Compares the Euler–Lagrange route on `model` with every case of the reference `json`:
/// M, C, g, C q̇ + g, aba (no friction), aba_viscous (viscous friction), K and P.
/// Returns the number of cases checked.
pub fn check_lagrange_against_reference(model: &Model, json: &Value) -> usize {
    let robot = json["robot"].as_str().expect("robot");
    let names: Vec<&str> = json["joints"]
        .as_array()
        .expect("joints[]")
        .iter()
        .map(|j| j["name"].as_str().expect("name"))
        .collect();
    assert_eq!(model.joint_names(), names, "{robot}: joint order differs from Pinocchio's");
    let cases = json["cases"].as_array().expect("cases[]");
    for (c, case) in cases.iter().enumerate() {
        let what = |q: &str| format!("{robot} case {c}: {q}");
        let (q, v, tau) = (vec_of(&case["q"]), vec_of(&case["v"]), vec_of(&case["tau"]));
        let m = lagrange::mass_matrix(model, &q).unwrap();
        assert_close_mat(&m, &mat_of(&case["M"]), tol::PEER, &what("M"));
        let cm = lagrange::coriolis(model, &q, &v).unwrap();
        assert_close_mat(&cm, &mat_of(&case["C"]), tol::PEER, &what("C"));
        let g = lagrange::gravity(model, &q).unwrap();
        assert_close_vec(&g, &DVector::from_vec(vec_of(&case["g"])), tol::PEER, &what("g"));
        let nle = lagrange::bias(model, &q, &v).unwrap();
        assert_close_vec(&nle, &DVector::from_vec(vec_of(&case["nle"])), tol::PEER, &what("nle"));
        let aba = lagrange::forward_dynamics(model, &q, &v, &tau, Friction::None).unwrap();
        assert_close_vec(&aba, &DVector::from_vec(vec_of(&case["aba"])), tol::PEER, &what("aba"));
        let aba_viscous = lagrange::forward_dynamics(model, &q, &v, &tau, Friction::Viscous).unwrap();
        assert_close_vec(
            &aba_viscous,
            &DVector::from_vec(vec_of(&case["aba_viscous"])),
            tol::PEER,
            &what("aba_viscous"),
        );
        let k = lagrange::kinetic_energy(model, &q, &v).unwrap();
        assert_close(k, case["kinetic_energy"].as_f64().unwrap(), tol::PEER, &what("kinetic energy"));
        let p = lagrange::potential_energy(model, &q).unwrap();
        assert_close(p, case["potential_energy"].as_f64().unwrap(), tol::PEER, &what("potential energy"));
    }
    cases.len()
}
