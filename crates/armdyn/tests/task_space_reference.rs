//! Agreement with Pinocchio 4.1.0 on the task-space quantities of the ten reference arms
//! (`tests/data/pinocchio-taskspace`, provenance in its README): frame placement, Jacobians,
//! twists, spatial and classical accelerations and J̇ in LOCAL, WORLD and LOCAL_WORLD_ALIGNED,
//! Λ⁻¹, Λ (and where it is refused), σ_min, the parent joint's Jacobian and kinematic Hessian.
//!
//! Each quantity is compared array by array relative to the array's largest entry (1e-9, as
//! the issue asks, Λ included); the worst agreement per quantity is printed
//! (`cargo test --test task_space_reference -- --nocapture`).
#![allow(non_snake_case)]

use armdyn::algorithms::frame_motion::LINEAR_FIRST;
use armdyn::loaders::urdf;
use armdyn::*;
use nalgebra::{DMatrix, Matrix6xX};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::PathBuf;

mod common;
use common::json::numbers;
use common::{in_model_order, read_json};

/// Arrays compared at this bound relative to their largest entry (Λ too, though the data's
/// README allows it 1e-6: it inverts matrices of condition number up to 1e7).
const TOL: f64 = 1e-9;

fn data_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/pinocchio-taskspace"))
}

/// The worst relative difference seen per quantity.
#[derive(Default)]
struct Worst(BTreeMap<&'static str, (f64, String)>);

impl Worst {
    /// Compares `got` with the numbers of `expected` (same flattening) to [`TOL`] relative to the
    /// largest |expected|.
    fn check(&mut self, quantity: &'static str, what: &str, got: &[f64], expected: &Value) {
        let expected = &numbers(expected)[..];
        assert_eq!(
            got.len(),
            expected.len(),
            "{what}: {} numbers, Pinocchio has {}",
            got.len(),
            expected.len()
        );
        let scale = expected.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(f64::MIN_POSITIVE);
        let (k, err) = got
            .iter()
            .zip(expected)
            .map(|(g, e)| (g - e).abs())
            .enumerate()
            .fold((0, 0.0), |best, (k, e)| if e > best.1 { (k, e) } else { best });
        let rel = err / scale;
        assert!(
            rel <= TOL,
            "{what}: entry {k}: armdyn {:.17e}, Pinocchio {:.17e}, difference {err:e} = {rel:e} of the largest entry {scale:e}",
            got[k],
            expected[k]
        );
        self.record(quantity, what, rel);
    }

    /// Records a measured difference.
    fn record(&mut self, quantity: &'static str, what: &str, rel: f64) {
        let entry = self.0.entry(quantity).or_insert((0.0, String::new()));
        if rel >= entry.0 {
            *entry = (rel, what.to_string());
        }
    }
}

/// A motion, linear part first.
fn motion(m: &spatial::Motion) -> Vec<f64> {
    armdyn::algorithms::frame_motion::linear_first(m).to_vec()
}

/// A 6 × nv Jacobian as Pinocchio's rows (linear first), columns in the JSON's order.
fn rows(j: &Matrix6xX<f64>, perm: &[usize]) -> Vec<f64> {
    let mut out = Vec::new();
    for r in LINEAR_FIRST {
        for &c in perm {
            out.push(j[(r, c)]);
        }
    }
    out
}

/// A 6 × 6 task matrix (angular first) in Pinocchio's order (linear first).
fn task_matrix(m: &DMatrix<f64>) -> Vec<f64> {
    LINEAR_FIRST.iter().flat_map(|&r| LINEAR_FIRST.iter().map(move |&c| m[(r, c)])).collect()
}

const REFERENCES: [(&str, ReferenceFrame); 3] = [
    ("LOCAL", ReferenceFrame::Local),
    ("WORLD", ReferenceFrame::World),
    ("LOCAL_WORLD_ALIGNED", ReferenceFrame::LocalWorldAligned),
];

#[test]
fn agrees_with_pinocchio_on_every_task_space_quantity_of_the_ten_arms() {
    let index = read_json(&data_dir().join("index.json"));
    let robots = index["robots"].as_array().expect("index.json: robots");
    assert_eq!(robots.len(), 10, "the ten reference arms");
    let mut worst = Worst::default();
    let (mut refused, mut given) = (0, 0);
    for entry in robots {
        let name = entry["robot"].as_str().unwrap();
        let model = urdf::from_file(common::reference_urdf(entry["urdf_file"].as_str().unwrap()))
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let json = read_json(&data_dir().join(entry["file"].as_str().unwrap()));
        let n = model.nv();
        // perm[c] = armdyn's dof of the JSON's velocity index c
        let mut perm = vec![usize::MAX; n];
        for j in json["joints"].as_array().unwrap() {
            let jn = j["name"].as_str().unwrap();
            let k = model.joint_index(jn).unwrap_or_else(|| panic!("{name}: no joint {jn}"));
            perm[j["idx_v"].as_u64().unwrap() as usize] = k;
        }
        assert!(perm.iter().all(|&k| k < n), "{name}: joints do not cover the dofs");
        let to_model = |v: &Value| in_model_order(&numbers(v), &perm);
        let frame_name = json["frame"]["name"].as_str().unwrap();
        let frame = TaskFrame::by_name(&model, frame_name).unwrap();
        let parent = json["frame"]["parent_joint"].as_str().unwrap();
        let parent = TaskFrame::of_joint(&model, model.joint_index(parent).unwrap()).unwrap();
        let mut data = Data::new(&model);
        let mut jac = FrameJacobians::new(&model);
        let mut hess = KinematicHessian::new(&model);
        let mut osim = OperationalSpace::new(&model, Task::Pose);
        for (c, case) in json["cases"].as_array().unwrap().iter().enumerate() {
            let label = |what: &str| format!("{name} case {c}: {what}");
            let (q, v, a) = (to_model(&case["q_angle"]), to_model(&case["v"]), to_model(&case["a"]));
            forward_kinematics(&model, &mut data, &q).unwrap();
            let pose = frame.placement(&data);
            let rot: Vec<f64> = (0..3).flat_map(|i| (0..3).map(move |j| pose.rot[(i, j)])).collect();
            worst.check("oMf", &label("oMf rotation"), &rot, &case["oMf"]["rotation"]);
            let t = pose.trans.as_slice().to_vec();
            worst.check("oMf", &label("oMf translation"), &t, &case["oMf"]["translation"]);
            for (key, rf) in REFERENCES {
                let what = |q: &str| label(&format!("{q}.{key}"));
                let jd =
                    frame_jacobian_time_variation(&model, &mut data, &mut jac, &q, &v, &frame, rf).unwrap();
                let jd = rows(jd, &perm);
                worst.check(
                    "jacobian_time_variation",
                    &what("jacobian_time_variation"),
                    &jd,
                    &case["jacobian_time_variation"][key],
                );
                let j = rows(&jac.jacobian, &perm);
                worst.check("jacobian", &what("jacobian"), &j, &case["jacobian"][key]);
                let tw = frame_velocity(&model, &mut data, &q, &v, &frame, rf).unwrap();
                worst.check("velocity", &what("velocity"), &motion(&tw), &case["velocity"][key]);
                let acc = frame_acceleration(&model, &mut data, &q, &v, &a, &frame, rf).unwrap();
                worst.check("acceleration", &what("acceleration"), &motion(&acc), &case["acceleration"][key]);
                let classical = &case["classical_acceleration"][key];
                if !classical.is_null() {
                    let ca = frame_classical_acceleration(&model, &mut data, &q, &v, &a, &frame, rf).unwrap();
                    worst.check(
                        "classical_acceleration",
                        &what("classical_acceleration"),
                        &motion(&ca),
                        classical,
                    );
                }
            }
            let lwa = ReferenceFrame::LocalWorldAligned;
            // the parent joint's Jacobian and kinematic Hessian
            frame_jacobian_time_variation(&model, &mut data, &mut jac, &q, &v, &parent, lwa).unwrap();
            let pj = rows(&jac.jacobian, &perm);
            worst.check(
                "parent_joint_jacobian_lwa",
                &label("parent_joint_jacobian_lwa"),
                &pj,
                &case["parent_joint_jacobian_lwa"],
            );
            let h = kinematic_hessian(&model, &mut data, &mut hess, &q, &parent, lwa).unwrap();
            let mut hv = Vec::new();
            for r in LINEAR_FIRST {
                for &j in &perm {
                    for &k in &perm {
                        hv.push(h.get(r, j, k));
                    }
                }
            }
            worst.check(
                "kinematic_hessian",
                &label("parent_joint_kinematic_hessian_lwa"),
                &hv,
                &case["parent_joint_kinematic_hessian_lwa"],
            );
            // Λ⁻¹, σ_min, Λ (or its refusal)
            let li = osim_inertia_inverse(&model, &mut data, &mut osim, &q, &frame, lwa).unwrap();
            worst.check("Lambda_inv", &label("Lambda_inv"), &task_matrix(li), &case["Lambda_inv"]);
            let result = osim_inertia(&model, &mut data, &mut osim, &q, &frame, lwa).cloned();
            let sigma = case["jacobian_sigma_min"].as_f64().unwrap();
            let sigma_scale = numbers(&case["jacobian_singular_values"])[0];
            // σ_min relative to the largest singular value (the scale of the singular values)
            let sigma_err = (osim.sigma_min - sigma).abs() / sigma_scale;
            assert!(sigma_err <= TOL, "{}: armdyn {:e}, Pinocchio {sigma:e}", label("σ_min"), osim.sigma_min);
            worst.record("jacobian_sigma_min (of σ_max)", &label("jacobian_sigma_min"), sigma_err);
            match (&case["Lambda"], result) {
                (Value::Null, Err(AlgorithmError::SingularTask { sigma_min, rows: 6, .. })) => {
                    assert_eq!(sigma_min, osim.sigma_min);
                    refused += 1;
                }
                (Value::Null, r) => panic!("{}: Pinocchio gives no Λ, armdyn {r:?}", label("Lambda")),
                (expected, Ok(lambda)) => {
                    worst.check("Lambda", &label("Lambda"), &task_matrix(&lambda), expected);
                    // Λ Λ⁻¹ = 1
                    let id = (&lambda * &osim.lambda_inv - DMatrix::identity(6, 6)).amax();
                    assert!(id < 1e-8, "{}: |Λ Λ⁻¹ − 1| = {id:e}", label("Λ Λ⁻¹"));
                    worst.record("Lambda_Lambda_inv_minus_I (absolute)", &label("Λ Λ⁻¹ − 1"), id);
                    given += 1;
                }
                (_, Err(e)) => panic!("{}: refused: {e}", label("Lambda")),
            }
        }
    }
    // as index.json counts: the nv < 6 arms (60 cases) and 2 UR5 cases have no Λ
    assert_eq!((refused, given), (62, 138), "cases with Λ refused and given");
    println!("worst agreement per quantity (relative to the largest entry of its array):");
    for (q, (rel, what)) in &worst.0 {
        println!("  {q:<28} {rel:.2e}  ({what})");
    }
}
