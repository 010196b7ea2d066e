//! The analytical derivatives against Pinocchio 4.1.0 on the ten reference arms
//! (`tests/data/pinocchio/derivatives/<robot>.json`, the states of `<robot>.json`): ∂τ/∂q, ∂τ/∂q̇
//! (computeRNEADerivatives at q, v, a), ∂q̈/∂q, ∂q̈/∂q̇, M⁻¹ (computeABADerivatives at q, v, τ)
//! and ∂g/∂q (computeGeneralizedGravityDerivatives), entry by entry, joints matched by name,
//! no friction (Pinocchio's rnea and aba have none).

use armdyn::loaders::urdf;
use armdyn::*;
use serde_json::Value;

mod common;
use common::json::{matrix, vector};
use common::{in_model_order, read_json, tol};

/// Largest error of each quantity over all robots, relative for |x| > 1 (as `tol::REFERENCE`).
#[derive(Default)]
struct Worst(std::collections::BTreeMap<&'static str, f64>);

#[test]
fn derivatives_agree_with_pinocchio_on_all_ten_arms() {
    let dir = common::reference_dir();
    let index = read_json(&dir.join("index.json"));
    let list = index["robots"].as_array().expect("index.json: robots");
    assert_eq!(list.len(), 10);
    let mut worst = Worst::default();
    let mut compared = 0;
    for entry in list {
        let name = entry["robot"].as_str().unwrap();
        let model = urdf::from_file(common::reference_urdf(entry["urdf_file"].as_str().unwrap())).unwrap();
        let n = model.nv();
        let states = read_json(&dir.join(format!("{name}.json")));
        let derivs = read_json(&dir.join("derivatives").join(format!("{name}.json")));
        let perm: Vec<usize> = states["joints"]
            .as_array()
            .unwrap()
            .iter()
            .map(|j| model.joint_index(j["name"].as_str().unwrap()).unwrap())
            .collect();
        let to_model = |v: &Value| in_model_order(&vector(v), &perm);
        let (mut data, mut dv_ws) = (Data::new(&model), Derivatives::new(&model));
        let cases = states["cases"].as_array().unwrap();
        let dcases = derivs["cases"].as_array().unwrap();
        assert_eq!(cases.len(), 20);
        assert_eq!(dcases.len(), 20);
        for (c, (case, dcase)) in cases.iter().zip(dcases).enumerate() {
            let (q, v, a, tau) =
                (to_model(&case["q"]), to_model(&case["v"]), to_model(&case["a"]), to_model(&case["tau"]));
            let mut cmp = |got: &nalgebra::DMatrix<f64>, key: &'static str| {
                let e = matrix(&dcase[key]);
                for i in 0..n {
                    for j in 0..n {
                        let (g, x) = (got[(perm[i], perm[j])], e[i][j]);
                        let err = (g - x).abs() / x.abs().max(1.0);
                        assert!(
                            err <= tol::REFERENCE,
                            "{name} case {c}: {key}[{i}][{j}]: armdyn {g:.17e}, Pinocchio {x:.17e}"
                        );
                        let w = worst.0.entry(key).or_insert(0.0);
                        *w = w.max(err);
                    }
                }
            };
            let d = rnea_derivatives(&model, &mut data, &mut dv_ws, &q, &v, &a, Friction::None).unwrap();
            cmp(d.dtau_dq, "dtau_dq");
            cmp(d.dtau_dqd, "dtau_dv");
            let d = aba_derivatives(&model, &mut data, &mut dv_ws, &q, &v, &tau, Friction::None).unwrap();
            cmp(d.dqdd_dq, "ddq_dq");
            cmp(d.dqdd_dqd, "ddq_dv");
            cmp(d.minv, "ddq_dtau");
            cmp(gravity_derivatives(&model, &mut data, &mut dv_ws, &q).unwrap(), "dg_dq");
            compared += 1;
        }
    }
    assert_eq!(compared, 200);
    for (k, w) in &worst.0 {
        println!("{k}: max error {w:.1e}");
    }
}
