//! Agreement with Pinocchio 4.1.0 on floating-base robots (`tests/data/pinocchio-floating`):
//! solo12 and b1-z1 on a free-flyer root, 20 cases each, every quantity entry by entry.
//!
//! Joints are matched by name: Pinocchio visits sibling joints in byte order of their names,
//! armdyn in document order, so the coordinates of q and the rows of every nv-vector are
//! permuted joint by joint (`Robot::q_of`, `Robot::v_of`). The free-flyer's q (position,
//! quaternion x y z w) and v (linear, angular, base frame) follow the same convention in both.
#![allow(non_snake_case)]

use armdyn::algorithms::frame_motion;
use armdyn::loaders::urdf;
use armdyn::model::JointKind;
use armdyn::*;
use serde_json::Value;
use std::path::PathBuf;

mod common;
use common::json::{matrix, num, vector};
use common::{read_json, tol};

fn data_dir() -> PathBuf {
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/pinocchio-floating"))
}

/// The worst error of one quantity, relative to `max(1, max |reference|)` (the README's
/// suggested form: large entries of q̈ and M⁻¹ relative, small ones absolute).
#[derive(Default)]
struct Worst(Vec<(String, f64)>);

impl Worst {
    fn check(&mut self, what: &str, got: &[f64], expected: &[f64]) {
        assert_eq!(got.len(), expected.len(), "{what}: length");
        let scale = expected.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        for (k, (g, e)) in got.iter().zip(expected).enumerate() {
            let err = (g - e).abs() / scale;
            assert!(
                err <= tol::REFERENCE,
                "{what}[{k}]: armdyn {g:.17e}, Pinocchio {e:.17e}, relative error {err:e}"
            );
            self.record(what, err);
        }
    }
    fn record(&mut self, what: &str, err: f64) {
        let name = what.split(' ').next().unwrap().to_string();
        match self.0.iter_mut().find(|(n, _)| *n == name) {
            Some((_, w)) => *w = w.max(err),
            None => self.0.push((name, err)),
        }
    }
}

struct Robot {
    name: String,
    model: Model,
    json: Value,
    /// Pinocchio's q index → armdyn's.
    q_perm: Vec<usize>,
    /// Pinocchio's v index → armdyn's.
    v_perm: Vec<usize>,
}

impl Robot {
    /// A Pinocchio q in armdyn's order.
    fn q_of(&self, pin: &[f64]) -> Vec<f64> {
        let mut q = vec![0.0; pin.len()];
        for (k, &i) in self.q_perm.iter().enumerate() {
            q[i] = pin[k];
        }
        q
    }
    /// A Pinocchio nv-vector in armdyn's order.
    fn v_of(&self, pin: &[f64]) -> Vec<f64> {
        let mut v = vec![0.0; pin.len()];
        for (k, &i) in self.v_perm.iter().enumerate() {
            v[i] = pin[k];
        }
        v
    }
    /// A case's state (q, v, a, τ) in armdyn's order.
    fn state(&self, case: &Value) -> [Vec<f64>; 4] {
        let v = |key: &str| self.v_of(&vector(&case[key]));
        [self.q_of(&vector(&case["q"])), v("v"), v("a"), v("tau")]
    }
    /// An armdyn nv-vector in Pinocchio's order.
    fn v_to_pin(&self, ours: &[f64]) -> Vec<f64> {
        self.v_perm.iter().map(|&i| ours[i]).collect()
    }
    /// An armdyn nq-vector in Pinocchio's order.
    fn q_to_pin(&self, ours: &[f64]) -> Vec<f64> {
        self.q_perm.iter().map(|&i| ours[i]).collect()
    }
    /// An armdyn nv × nv matrix in Pinocchio's order, row-major.
    fn m_to_pin(&self, m: &nalgebra::DMatrix<f64>) -> Vec<f64> {
        let mut out = Vec::new();
        for &r in &self.v_perm {
            for &c in &self.v_perm {
                out.push(m[(r, c)]);
            }
        }
        out
    }
}

fn robots() -> Vec<Robot> {
    let dir = data_dir();
    let index = read_json(&dir.join("index.json"));
    let entries = index["robots"].as_array().unwrap();
    // every robot from its file, and solo12 once more as the built-in model `solo12`
    let builtin = entries.iter().filter(|e| e["robot"] == "solo12").map(|e| (e, true));
    entries
        .iter()
        .map(|e| (e, false))
        .chain(builtin)
        .map(|(entry, builtin)| {
            let name = entry["robot"].as_str().unwrap().to_string();
            let urdf_path = dir.join(entry["urdf_file"].as_str().unwrap());
            // b1-z1's massless `base` link carries a tiny inertia that no rigid body has (0, 0,
            // 3e-6); Pinocchio accepts it, so must the comparison
            let options = urdf::LoadOptions { root: JointKind::FreeFlyer, ..Default::default() };
            let model = if builtin {
                armdyn::load_model("solo12").unwrap()
            } else {
                urdf::from_file_with(&urdf_path, &options).unwrap_or_else(|e| panic!("{name}: {e}"))
            };
            let name = if builtin { format!("{name} (built-in)") } else { name };
            let json = read_json(&dir.join(entry["file"].as_str().unwrap()));
            assert_eq!(model.nq() as u64, json["nq"].as_u64().unwrap(), "{name}: nq");
            assert_eq!(model.nv() as u64, json["nv"].as_u64().unwrap(), "{name}: nv");
            let (mut q_perm, mut v_perm) = (vec![0; model.nq()], vec![0; model.nv()]);
            for j in json["joints"].as_array().unwrap() {
                let jname = j["name"].as_str().unwrap();
                let ours = model.joint_index(jname).unwrap_or_else(|| panic!("{name}: no joint {jname}"));
                let ours = &model.joints()[ours];
                let (iq, nq, iv, nv) = (
                    j["idx_q"].as_u64().unwrap() as usize,
                    j["nq"].as_u64().unwrap() as usize,
                    j["idx_v"].as_u64().unwrap() as usize,
                    j["nv"].as_u64().unwrap() as usize,
                );
                assert_eq!((ours.kind.nq(), ours.kind.nv()), (nq, nv), "{name}: joint {jname} sizes");
                for k in 0..nq {
                    q_perm[iq + k] = ours.idx_q + k;
                }
                for k in 0..nv {
                    v_perm[iv + k] = ours.idx_v + k;
                }
            }
            Robot { name, model, json, q_perm, v_perm }
        })
        .collect()
}

/// M, rnea, nle, g, aba, C (and C v), the energies, rnea and aba with external forces, per
/// case; the centre of mass, A_g and h_g; integrate, difference, neutral.
#[test]
fn floating_bases_agree_with_pinocchio_entry_by_entry() {
    for r in robots() {
        let (model, name) = (&r.model, &r.name);
        let mut data = Data::new(model);
        let mut centroidal = Centroidal::new(model);
        let mut worst = Worst::default();
        worst.check("neutral", &r.q_to_pin(&model.neutral()), &vector(&r.json["neutral"]));
        let scale = num(&r.json["integrate_scale"]);
        for (c, case) in r.json["cases"].as_array().unwrap().iter().enumerate() {
            let at = |what: &str| format!("{what} ({name}, case {c})");
            let [q, v, a, tau] = r.state(case);
            let flat = |m: &Value| matrix(m).concat();
            let m = crba(model, &mut data, &q).unwrap().clone();
            worst.check(&at("M"), &r.m_to_pin(&m), &flat(&case["M"]));
            let t = rnea(model, &mut data, &q, &v, &a, Friction::None).unwrap().clone();
            worst.check(&at("rnea"), &r.v_to_pin(t.as_slice()), &vector(&case["rnea"]));
            let nle = bias(model, &mut data, &q, &v).unwrap().clone();
            worst.check(&at("nle"), &r.v_to_pin(nle.as_slice()), &vector(&case["nle"]));
            let g = gravity(model, &mut data, &q).unwrap().clone();
            worst.check(&at("g"), &r.v_to_pin(g.as_slice()), &vector(&case["g"]));
            let qdd = aba(model, &mut data, &q, &v, &tau, Friction::None).unwrap().clone();
            worst.check(&at("aba"), &r.v_to_pin(qdd.as_slice()), &vector(&case["aba"]));
            // external forces: Pinocchio's rows are [force, torque] in each joint's frame, joint by
            // joint in its order; armdyn's `Force` is (torque, force), one per joint in its order
            let mut fext = vec![spatial::Force::zero(); model.joints().len()];
            for (row, j) in matrix(&case["fext"]).iter().zip(r.json["joints"].as_array().unwrap()) {
                let k = model.joint_index(j["name"].as_str().unwrap()).unwrap();
                let v3 = |a: usize| spatial::Vec3::new(row[a], row[a + 1], row[a + 2]);
                fext[k] = spatial::Force::new(v3(3), v3(0));
            }
            let t = rnea_with_forces(model, &mut data, &q, &v, &a, &fext, Friction::None).unwrap().clone();
            worst.check(&at("rnea_fext"), &r.v_to_pin(t.as_slice()), &vector(&case["rnea_fext"]));
            let qdd = aba_with_forces(model, &mut data, &q, &v, &tau, &fext, Friction::None).unwrap().clone();
            worst.check(&at("aba_fext"), &r.v_to_pin(qdd.as_slice()), &vector(&case["aba_fext"]));
            let cm = coriolis(model, &mut data, &q, &v).unwrap().clone();
            let cv = &cm * nalgebra::DVector::from_column_slice(&v);
            let cv_ref: Vec<f64> =
                vector(&case["nle"]).iter().zip(vector(&case["g"])).map(|(n, g)| n - g).collect();
            worst.check(&at("Cv"), &r.v_to_pin(cv.as_slice()), &cv_ref);
            worst.check(&at("C"), &r.m_to_pin(&cm), &flat(&case["C"]));
            let ke = kinetic_energy(model, &mut data, &q, &v).unwrap();
            worst.check(&at("kinetic_energy"), &[ke], &[num(&case["kinetic_energy"])]);
            let com = center_of_mass(model, &mut data, &q).unwrap();
            worst.check(&at("com"), com.as_slice(), &vector(&case["com"]));
            // A_g and h_g: Pinocchio's rows are linear first, armdyn's angular first
            let a_g = centroidal_map(model, &mut data, &mut centroidal, &q).unwrap().clone();
            let a_g_pin: Vec<f64> = frame_motion::LINEAR_FIRST
                .iter()
                .flat_map(|&row| r.v_perm.iter().map(move |&col| (row, col)))
                .map(|(row, col)| a_g[(row, col)])
                .collect();
            worst.check(&at("Ag"), &a_g_pin, &flat(&case["Ag"]));
            worst.check(&at("centroidal_com"), centroidal.com.as_slice(), &vector(&case["com"]));
            let h = centroidal_momentum(model, &mut data, &mut centroidal, &q, &v).unwrap();
            let h_pin: Vec<f64> = frame_motion::LINEAR_FIRST.iter().map(|&k| h.to_array()[k]).collect();
            worst.check(&at("hg"), &h_pin, &vector(&case["hg"]));
            let pe = potential_energy(model, &mut data, &q).unwrap();
            worst.check(&at("potential_energy"), &[pe], &[num(&case["potential_energy"])]);
            // integrate(q, 0.1 v) and difference(q, q2); a quaternion and its negative are one
            // rotation, so each is compared in the sign of the reference
            let mut q1 = vec![0.0; model.nq()];
            let dv: Vec<f64> = v.iter().map(|x| x * scale).collect();
            model.integrate(&q, &dv, &mut q1).unwrap();
            let expected = vector(&case["integrate_q_v"]);
            worst.check(&at("integrate"), &same_sign_quaternions(&r, &r.q_to_pin(&q1), &expected), &expected);
            let q2 = r.q_of(&vector(&case["q2"]));
            let mut d = vec![0.0; model.nv()];
            model.difference(&q, &q2, &mut d).unwrap();
            worst.check(&at("difference"), &r.v_to_pin(&d), &vector(&case["difference_q_q2"]));
        }
        for (what, err) in &worst.0 {
            eprintln!("{name}: worst {what} {err:.1e}");
        }
    }
}

/// `got` with each quaternion's sign flipped where it points away from `expected`'s.
fn same_sign_quaternions(r: &Robot, got: &[f64], expected: &[f64]) -> Vec<f64> {
    let mut out = got.to_vec();
    for j in r.json["joints"].as_array().unwrap() {
        let at = match j["type"].as_str().unwrap() {
            "JointModelFreeFlyer" => j["idx_q"].as_u64().unwrap() as usize + 3,
            "JointModelSpherical" => j["idx_q"].as_u64().unwrap() as usize,
            _ => continue,
        };
        let d: f64 = (0..4).map(|k| out[at + k] * expected[at + k]).sum();
        if d < 0.0 {
            out[at..at + 4].iter_mut().for_each(|x| *x = -*x);
        }
    }
    out
}

/// The analytical derivatives in the tangent space against Pinocchio's
/// `computeRNEADerivatives(q, v, a)` (∂τ/∂q, ∂τ/∂v, and M as ∂τ/∂a) and
/// `computeABADerivatives(q, v, tau)` (∂q̈/∂q, ∂q̈/∂v, M⁻¹), every case, entry by entry.
#[test]
fn floating_base_derivatives_agree_with_pinocchio_entry_by_entry() {
    for r in robots() {
        let (model, name) = (&r.model, &r.name);
        let (mut data, mut dw) = (Data::new(model), Derivatives::new(model));
        let mut worst = Worst::default();
        for (c, case) in r.json["cases"].as_array().unwrap().iter().enumerate() {
            let at = |what: &str| format!("{what} ({name}, case {c})");
            let [q, v, a, tau] = r.state(case);
            let flat = |m: &Value| matrix(m).concat();
            let d = rnea_derivatives(model, &mut data, &mut dw, &q, &v, &a, Friction::None).unwrap();
            worst.check(&at("dtau_dq"), &r.m_to_pin(d.dtau_dq), &flat(&case["dtau_dq"]));
            worst.check(&at("dtau_dv"), &r.m_to_pin(d.dtau_dqd), &flat(&case["dtau_dv"]));
            worst.check(&at("dtau_da"), &r.m_to_pin(&data.mass_matrix), &flat(&case["M"]));
            worst.check(&at("rnea"), &r.v_to_pin(data.tau.as_slice()), &vector(&case["rnea"]));
            let d = aba_derivatives(model, &mut data, &mut dw, &q, &v, &tau, Friction::None).unwrap();
            worst.check(&at("ddq_dq"), &r.m_to_pin(d.dqdd_dq), &flat(&case["ddq_dq"]));
            worst.check(&at("ddq_dv"), &r.m_to_pin(d.dqdd_dqd), &flat(&case["ddq_dv"]));
            worst.check(&at("Minv"), &r.m_to_pin(d.minv), &flat(&case["Minv"]));
            worst.check(&at("aba"), &r.v_to_pin(data.qdd.as_slice()), &vector(&case["aba"]));
        }
        for (what, err) in &worst.0 {
            eprintln!("{name}: worst {what} {err:.1e}");
        }
    }
}

/// The joint-torque regressor on the floating bases: `Y π` = Pinocchio's rnea entry by entry
/// (one block per joint, the free-flyer's trunk included: the first ten columns, non-zero in the
/// free-flyer's six rows only, since the trunk's wrench loads no leg).
#[test]
fn the_regressor_times_the_parameters_is_pinocchios_rnea_on_the_floating_bases() {
    use armdyn::algorithms::regressor::{joint_torque_regressor, parameters, Regressor};
    for r in robots() {
        let (model, name) = (&r.model, &r.name);
        let (mut data, mut reg) = (Data::new(model), Regressor::new(model));
        assert_eq!(reg.y.shape(), (model.nv(), 10 * model.joints().len()), "{name}");
        let pi = parameters(model);
        let mut worst = Worst::default();
        for (c, case) in r.json["cases"].as_array().unwrap().iter().enumerate() {
            let q = r.q_of(&vector(&case["q"]));
            let (v, a) = (r.v_of(&vector(&case["v"])), r.v_of(&vector(&case["a"])));
            let y = joint_torque_regressor(model, &mut data, &mut reg, &q, &v, &a).unwrap();
            let tau = y * &pi;
            worst.check(
                &format!("Y_pi ({name}, case {c})"),
                &r.v_to_pin(tau.as_slice()),
                &vector(&case["rnea"]),
            );
            // the trunk's block reaches only the free-flyer's six rows
            let root = model.joints().iter().position(|j| j.kind == JointKind::FreeFlyer).unwrap();
            assert_eq!(root, 0, "{name}: the free-flyer is joint 0");
            assert!(y.view((6, 0), (model.nv() - 6, 10)).iter().all(|&x| x == 0.0), "{name}: trunk block");
            assert!(y.view((0, 0), (6, 10)).iter().any(|&x| x != 0.0), "{name}: trunk block empty");
        }
        for (what, err) in &worst.0 {
            eprintln!("{name}: worst {what} {err:.1e}");
        }
    }
}

/// The built-in `solo12` is the reference data's URDF, byte for byte, on a free-flyer root.
#[test]
fn builtin_solo12_is_the_reference_urdf_on_a_free_flyer() {
    let robot = armdyn::builtin::robots::find("solo12").unwrap();
    let file = std::fs::read_to_string(data_dir().join("urdf/solo12.urdf")).unwrap();
    assert!(
        robot.urdf == file,
        "the embedded solo12 differs from tests/data/pinocchio-floating/urdf/solo12.urdf"
    );
    assert_eq!(robot.root, JointKind::FreeFlyer);
    let model = armdyn::load_model("solo12").unwrap();
    assert_eq!((model.nq(), model.nv()), (19, 18));
    assert_eq!(model.joints()[0].kind, JointKind::FreeFlyer);
}
