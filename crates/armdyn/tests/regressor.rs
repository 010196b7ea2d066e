//! The joint-torque regressor: Y π = τ on random chains and trees (every joint kind, fixed
//! links, offset inertias), and entry by entry against Pinocchio 4.1's
//! `computeJointTorqueRegressor` and `toDynamicParameters` (vendored `derivatives/<robot>.json`).

use armdyn::algorithms::regressor::{
    body_from_parameters, body_parameters, joint_torque_regressor, parameters, Regressor,
};
use armdyn::testing::{random_model, random_state, RandomModelOptions, SplitMix64};
use armdyn::*;
use serde_json::Value;

mod common;
use common::json::vector;
use common::tol;

#[test]
fn y_pi_is_the_rnea_torque_on_random_chains_and_trees() {
    for seed in 0..12 {
        let opts = if seed % 2 == 0 {
            RandomModelOptions::everything(9, seed)
        } else {
            RandomModelOptions::chain(7, seed)
        };
        let model = random_model(&opts).unwrap();
        let n = model.nv();
        let model = model.with_armature(&vec![0.0; n]).unwrap();
        let (mut data, mut reg) = (Data::new(&model), Regressor::new(&model));
        let mut rng = SplitMix64::new(seed);
        for _ in 0..5 {
            let (q, qd, qdd, _) = random_state(&model, &mut rng);
            let y = joint_torque_regressor(&model, &mut data, &mut reg, &q, &qd, &qdd).unwrap().clone();
            let tau = rnea(&model, &mut data, &q, &qd, &qdd, Friction::None).unwrap().clone();
            let err = (&y * parameters(&model) - &tau).amax();
            assert!(err < tol::ALGEBRAIC * (1.0 + tau.amax()), "seed {seed}: |Y π − τ| = {err:e}");
            // block j is zero in the rows of joints that do not carry body j
            for i in 0..n {
                for j in 0..n {
                    if !model.is_ancestor(i, j) {
                        assert!(
                            y.view((i, 10 * j), (1, 10)).iter().all(|&x| x == 0.0),
                            "seed {seed}: Y[{i}, {j}]"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn body_parameters_round_trip() {
    let model = load_model("panda").unwrap();
    for j in model.joints() {
        let p = body_parameters(&j.body);
        let back = body_from_parameters(&p);
        assert_eq!(body_parameters(&back), p);
    }
}

#[test]
fn the_regressor_and_parameters_match_pinocchio_on_the_ten_arms() {
    let dir = common::reference_dir();
    let index: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("index.json")).unwrap()).unwrap();
    let read = |p: std::path::PathBuf| -> Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let mut cases = 0;
    for entry in index["robots"].as_array().unwrap() {
        let name = entry["robot"].as_str().unwrap();
        let model = urdf_model(entry);
        let json = read(dir.join(format!("{name}.json")));
        let deriv = read(dir.join(format!("derivatives/{name}.json")));
        let joints = json["joints"].as_array().unwrap();
        // model index of the JSON's joint k
        let perm: Vec<usize> =
            joints.iter().map(|j| model.joint_index(j["name"].as_str().unwrap()).unwrap()).collect();
        let check = |got: f64, want: f64, what: &dyn Fn() -> String| {
            assert!(
                (got - want).abs() <= tol::REFERENCE * want.abs().max(1.0),
                "{name} {}: armdyn {got}, Pinocchio {want}",
                what()
            );
        };
        let pi = parameters(&model);
        let want_pi = vector(&deriv["parameters"]);
        for (k, &m) in perm.iter().enumerate() {
            for p in 0..10 {
                check(pi[10 * m + p], want_pi[10 * k + p], &|| format!("π[body {k}, {p}]"));
            }
        }
        let (mut data, mut reg) = (Data::new(&model), Regressor::new(&model));
        for (case, d) in json["cases"].as_array().unwrap().iter().zip(deriv["cases"].as_array().unwrap()) {
            let arr = |key: &str| -> Vec<f64> {
                let v = vector(&case[key]);
                let mut out = vec![0.0; v.len()];
                for (k, &m) in perm.iter().enumerate() {
                    out[m] = v[k];
                }
                out
            };
            let (q, v, a) = (arr("q"), arr("v"), arr("a"));
            let y = joint_torque_regressor(&model, &mut data, &mut reg, &q, &v, &a).unwrap();
            let want = d["regressor"].as_array().unwrap();
            for (r, &mr) in perm.iter().enumerate() {
                let row = vector(&want[r]);
                for (k, &mk) in perm.iter().enumerate() {
                    for p in 0..10 {
                        check(y[(mr, 10 * mk + p)], row[10 * k + p], &|| format!("Y[{r}][{}]", 10 * k + p));
                    }
                }
            }
            cases += 1;
        }
    }
    assert_eq!(cases, 200);
}

fn urdf_model(entry: &Value) -> Model {
    armdyn::loaders::urdf::from_file(common::reference_urdf(entry["urdf_file"].as_str().unwrap())).unwrap()
}
