//! The MJCF loader against MuJoCo 4.2 on MuJoCo Menagerie's arms (`tests/data/mujoco/`,
//! provenance in its README): M (armature included), the bias C q̇ + g, τ = M q̈ + bias + damping
//! (`mj_inverse` without springs and constraints), the passive forces (springs, damping), the
//! energies and the actuator forces, entry by entry; and MuJoCo's formulas on small models. A
//! model with joint equalities (the vx300s' fingers, `synthetic/gripper.xml`,
//! `synthetic/coupled_ratio.xml`) is compared in the reduced coordinates: MuJoCo's full-tree
//! quantities projected with the data's own G (M = Gᵀ M_full G, f = Gᵀ f_full).

mod common;
use common::json::vector;

use armdyn::{bias, crba, kinetic_energy, potential_energy, rnea, Data, Friction, Model};
use serde_json::Value;

fn data_dir() -> std::path::PathBuf {
    std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/mujoco"))
}

/// |a − b| / max(1, |b|): absolute for |b| ≤ 1, relative above (the reference data's rule).
fn difference(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

fn worst(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).map(|(x, y)| difference(*x, *y)).fold(0.0, f64::max)
}

/// The reference's G (`q_full = G q + c`) as rows, the identity for a model without couplings.
fn g_matrix(model: &Model, reference: &Value) -> Vec<Vec<f64>> {
    match reference.get("G") {
        Some(g) => g.as_array().unwrap().iter().map(vector).collect(),
        None => {
            (0..model.nv()).map(|i| (0..model.nv()).map(|j| f64::from(u8::from(i == j))).collect()).collect()
        }
    }
}

/// Every quantity of every state of one model: the largest difference per quantity.
fn compare(model: &Model, reference: &Value) -> Vec<(&'static str, f64)> {
    let n = model.nv();
    let g = g_matrix(model, reference);
    // Gᵀ x of a full-tree vector
    let project = |x: &[f64]| -> Vec<f64> {
        (0..n).map(|c| g.iter().zip(x).map(|(row, x)| row[c] * x).sum()).collect()
    };
    let mut data = Data::new(model);
    let mut out: Vec<(&'static str, f64)> = [
        "M",
        "bias",
        "inverse",
        "spring",
        "damper",
        "gravcomp",
        "passive",
        "kinetic",
        "potential",
        "actuator",
    ]
    .into_iter()
    .map(|k| (k, 0.0))
    .collect();
    let mut note = |k: &str, d: f64| {
        let slot = out.iter_mut().find(|(name, _)| *name == k).expect("a quantity");
        slot.1 = slot.1.max(d);
    };
    for s in reference["states"].as_array().expect("states") {
        let (q, v, a, ctrl) = (vector(&s["q"]), vector(&s["v"]), vector(&s["a"]), vector(&s["ctrl"]));
        let m_ref: Vec<f64> = s["M"].as_array().unwrap().iter().flat_map(vector).collect();
        let m = crba(model, &mut data, &q).unwrap();
        let m: Vec<f64> = (0..n).flat_map(|r| (0..n).map(move |c| (r, c))).map(|(r, c)| m[(r, c)]).collect();
        note("M", worst(&m, &m_ref));
        note("bias", worst(bias(model, &mut data, &q, &v).unwrap().as_slice(), &vector(&s["bias"])));
        let tau = rnea(model, &mut data, &q, &v, &a, Friction::Viscous).unwrap();
        note("inverse", worst(tau.as_slice(), &vector(&s["inverse"])));
        let mut spring = vec![0.0; n];
        model.spring_torque(&q, &mut spring);
        note("spring", worst(&spring, &vector(&s["spring"])));
        let v_full = model.full_velocity(&v).unwrap();
        let damper: Vec<f64> = model.joints().iter().zip(&v_full).map(|(j, v)| -j.damping * v).collect();
        let damper = project(&damper);
        note("damper", worst(&damper, &vector(&s["damper"])));
        let (mut gravcomp, mut forces) = (vec![0.0; n], vec![[0.0; 6]; model.nv_full()]);
        armdyn::algorithms::passive::gravity_compensation(model, &mut data, &q, &mut gravcomp, &mut forces)
            .unwrap();
        note("gravcomp", worst(&gravcomp, &vector(&s["gravcomp"])));
        let passive: Vec<f64> =
            spring.iter().zip(&damper).zip(&gravcomp).map(|((s, d), g)| s + d + g).collect();
        note("passive", worst(&passive, &vector(&s["passive"])));
        let t = kinetic_energy(model, &mut data, &q, &v).unwrap();
        note("kinetic", difference(t, s["energy_kinetic"].as_f64().unwrap()));
        let p = potential_energy(model, &mut data, &q).unwrap() + model.spring_energy(&q);
        let p_ref = s["energy_potential"].as_f64().unwrap() - s["potential_static"].as_f64().unwrap();
        note("potential", difference(p, p_ref));
        let mut act = vec![0.0; n];
        model.actuator_torque(&ctrl, &q, &v, &mut act);
        note("actuator", worst(&act, &vector(&s["actuator"])));
    }
    out
}

#[test]
fn menagerie_arms_agree_with_mujoco_entry_by_entry() {
    let index: Value =
        serde_json::from_str(&std::fs::read_to_string(data_dir().join("index.json")).unwrap()).unwrap();
    let models = index["models"].as_object().expect("models");
    assert!(models.len() >= 6, "at least the six arms of the issue");
    let mut report = Vec::new();
    for (name, entry) in models {
        let file = data_dir().join(entry["file"].as_str().unwrap());
        let model = armdyn::load_model(file.to_str().unwrap()).unwrap();
        let reference: Value =
            serde_json::from_str(&std::fs::read_to_string(data_dir().join(format!("{name}.json"))).unwrap())
                .unwrap();
        let joints: Vec<&str> =
            reference["joints"].as_array().unwrap().iter().map(|j| j.as_str().unwrap()).collect();
        assert_eq!(model.joint_names(), joints, "{name}: MuJoCo's joint order");
        let names: Vec<&str> = model.actuators().iter().map(|a| a.name.as_str()).collect();
        let expected: Vec<&str> =
            reference["actuators"].as_array().unwrap().iter().map(|a| a.as_str().unwrap()).collect();
        assert_eq!(names, expected, "{name}: actuators");
        let g = vector(&reference["gravity"]);
        assert_eq!(model.gravity().as_slice(), &g[..], "{name}: gravity");
        check_couplings(name, &model, &reference);
        let found = compare(&model, &reference);
        let worst = found.iter().map(|(_, d)| *d).fold(0.0, f64::max);
        report.push(format!("{name}: worst {worst:.1e} ({found:?})"));
        for (quantity, d) in found {
            assert!(d <= common::tol::REFERENCE, "{name}: {quantity} differs from MuJoCo by {d:e}");
        }
    }
    println!("{}", report.join("\n"));
}

/// The model's couplings are those the data's MuJoCo equalities give, and its full
/// configuration from each state's reduced q is the qpos MuJoCo was given.
fn check_couplings(name: &str, model: &Model, reference: &Value) {
    let Some(list) = reference.get("couplings") else {
        assert!(model.couplings().is_empty(), "{name}: couplings the data has not");
        return;
    };
    let list = list.as_array().unwrap();
    assert_eq!(model.couplings().len(), list.len(), "{name}: couplings");
    for (c, r) in model.couplings().iter().zip(list) {
        assert_eq!(
            (c.joint.as_str(), c.follows.as_str()),
            (r["joint"].as_str().unwrap(), r["follows"].as_str().unwrap())
        );
        for (x, y) in [(c.multiplier, &r["multiplier"]), (c.offset, &r["offset"])] {
            assert!(difference(x, y.as_f64().unwrap()) <= 1e-15, "{name}: {c:?} vs {r}");
        }
    }
    for s in reference["states"].as_array().unwrap() {
        let full = model.full_configuration(&vector(&s["q"])).unwrap();
        assert!(worst(&full, &vector(&s["qpos"])) <= 1e-15, "{name}: q_full");
    }
}

#[test]
fn the_panda_holds_home_with_its_actuators_as_mujoco_rk4_does() {
    use armdyn::simulate::{Controls, Input, Integrator, Settings, Simulator};
    let index: Value =
        serde_json::from_str(&std::fs::read_to_string(data_dir().join("index.json")).unwrap()).unwrap();
    let sim = &index["simulation"];
    let name = sim["model"].as_str().unwrap();
    let file = data_dir().join(index["models"][name]["file"].as_str().unwrap());
    let model = armdyn::load_model(file.to_str().unwrap()).unwrap();
    let key = model.keyframe(sim["key"].as_str().unwrap()).expect("the keyframe");
    let dt = sim["timestep"].as_f64().unwrap();
    let every = sim["rows_every_steps"].as_u64().unwrap() as usize;
    let settings = Settings { integrator: Integrator::Rk4, dt, ..Settings::default() };
    let input = Input::Actuators(Controls::Constant(key.ctrl.clone()));
    let mut sim_run = Simulator::new(&model, settings, input, &key.q, &key.qd).unwrap();
    let (trajectory, result) = sim_run.run_collect(sim["duration"].as_f64().unwrap());
    result.unwrap();
    let csv = std::fs::read_to_string(data_dir().join(sim["file"].as_str().unwrap())).unwrap();
    let rows: Vec<Vec<f64>> =
        csv.lines().skip(1).map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 1001);
    let mut worst = 0.0f64;
    for (k, row) in rows.iter().enumerate() {
        let sample = k * every;
        assert!((trajectory.t[sample] - row[0]).abs() < 1e-12);
        for j in 0..model.nv() {
            worst = worst.max((trajectory.q[sample * model.nv() + j] - row[1 + j]).abs());
        }
    }
    println!("{name}: worst |q − q_MuJoCo| over 2 s = {worst:.1e} rad");
    assert!(worst <= 1e-6, "{worst}");
}

#[test]
fn the_batch_simulator_refuses_the_passive_forces_it_does_not_apply() {
    use armdyn::simulate::{BatchSimulator, JointLimits, Settings};
    let model = armdyn::load_model(data_dir().join("synthetic/everything.xml").to_str().unwrap()).unwrap();
    assert!(!model.springs().is_empty() && !model.gravity_compensation().is_empty());
    let settings = Settings { joint_limits: JointLimits::Ignore, ..Settings::default() };
    let q = vec![0.0; model.nv()];
    let e = BatchSimulator::new(&model, settings, &q, &q, None).err().expect("refused").to_string();
    assert!(e.contains("joint springs and gravity compensation"), "{e}");
}
