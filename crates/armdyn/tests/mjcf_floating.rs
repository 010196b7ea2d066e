//! MJCF `ball` and `free` joints against MuJoCo 4.2 itself (`tests/data/mujoco/floating/`,
//! written by `regenerate_floating.py`; provenance in `tests/data/mujoco/README.md`): Menagerie's
//! Unitree Go2 on its free joint and two models of armdyn's own (ball joints on a fixed base; two
//! free bodies with a ball-jointed child), entry by entry after the change of velocity
//! coordinates.
//!
//! MuJoCo's velocity coordinates differ from armdyn's on a free joint only (its linear part is
//! the body origin's velocity in world axes, armdyn's is in the body frame): with R the body's
//! rotation, `q̇ = T qvel`, `T = diag(Rᵀ, I₃)` on a free joint's six entries and the identity
//! elsewhere, and `q̈ = T qacc + Ṫ qvel` with `Ṫ qvel = (−ω × Rᵀ ṗ, 0)`. Power is the same in both
//! coordinates, so a generalized force maps as `qfrc = Tᵀ τ`. Then
//!
//! ```text
//! M_mj         = Tᵀ M(q) T                                  (mj_fullM)
//! qfrc_bias    = Tᵀ RNEA(q, T qvel, Ṫ qvel)                 (= Tᵀ (C q̇ + g + M Ṫ qvel))
//! qfrc_inverse = Tᵀ RNEA(q, T qvel, T qacc + Ṫ qvel)        (mj_inverse)
//! qacc         = T⁻¹ (ABA(q, T qvel, T⁻ᵀ qfrc) − Ṫ qvel)   (mj_forward with qfrc_applied)
//! ```
//!
//! all through `armdyn::loaders::mjcf::{coordinates_from_mujoco, coordinates_to_mujoco}` (T's
//! columns are the armdyn velocities of MuJoCo's unit velocities). Ball joints need no change
//! (ω in the body frame on both sides); quaternions are reordered (w x y z ↔ x y z w). Tolerance:
//! `tol::REFERENCE` = 1e-9 relative to `1 + max |entry|` of each compared quantity.

mod common;
use common::json::vector;

use armdyn::loaders::mjcf::{self, ArmdynCoordinates, MujocoCoordinates};
use armdyn::model::JointKind;
use armdyn::{aba, crba, rnea, Data, Friction, Model};
use common::tol;
use nalgebra::{DMatrix, DVector};
use serde_json::Value;

fn data_dir() -> std::path::PathBuf {
    std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/mujoco"))
}

fn load(name: &str) -> (Model, Value) {
    let dir = data_dir();
    let reference = common::read_json(&dir.join("floating").join(format!("{name}.json")));
    let file = reference["file"].as_str().expect("file");
    let model = mjcf::from_file(dir.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
    (model, reference)
}

/// `max |a − b| / (1 + max |entry|)`, the measure `common::assert_close_*` bounds.
fn relative(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = 1.0 + a.iter().chain(b).fold(0.0_f64, |m, x| m.max(x.abs()));
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale
}

/// The worst relative difference per quantity over every state of one model; asserts each
/// within `tol::REFERENCE`.
fn compare(name: &str) -> [(&'static str, f64); 4] {
    let (model, reference) = load(name);
    let nv = model.nv();
    assert_eq!(model.nq(), reference["nq"].as_u64().unwrap() as usize, "{name}: nq");
    assert_eq!(nv, reference["nv"].as_u64().unwrap() as usize, "{name}: nv");
    let names: Vec<&str> =
        reference["joints"].as_array().unwrap().iter().map(|j| j[0].as_str().unwrap_or("")).collect();
    let kinds: Vec<&str> =
        reference["joints"].as_array().unwrap().iter().map(|j| j[1].as_str().unwrap()).collect();
    let ours: Vec<(&str, JointKind)> = model.joints().iter().map(|j| (j.name.as_str(), j.kind)).collect();
    assert_eq!(ours.len(), kinds.len(), "{name}: joints {ours:?} vs MuJoCo's {names:?}");
    for ((n, k), (mj_name, mj_kind)) in ours.iter().zip(names.iter().zip(&kinds)) {
        let expected = match *mj_kind {
            "free" => &[JointKind::FreeFlyer][..],
            "ball" => &[JointKind::Spherical],
            "slide" => &[JointKind::Prismatic],
            _ => &[JointKind::Revolute, JointKind::Continuous],
        };
        assert!(expected.contains(k), "{name}: joint {n} is {k:?}, MuJoCo's {mj_name} is {mj_kind}");
        if !mj_name.is_empty() {
            assert_eq!(n, mj_name, "{name}: joint order");
        }
    }
    let mut data = Data::new(&model);
    let mut worst = [("M", 0.0), ("bias", 0.0), ("inverse", 0.0), ("forward", 0.0)];
    for s in reference["states"].as_array().expect("states") {
        let (qpos, qvel, qacc, qfrc) =
            (vector(&s["qpos"]), vector(&s["qvel"]), vector(&s["qacc"]), vector(&s["qfrc"]));
        let mj = MujocoCoordinates { qpos: qpos.clone(), qvel: qvel.clone(), qacc, qfrc };
        let ad = mjcf::coordinates_from_mujoco(&model, &mj).unwrap();
        let back = |ad: &ArmdynCoordinates| mjcf::coordinates_to_mujoco(&model, ad).unwrap();
        // M_mj = Tᵀ M T, T's column k = armdyn's velocity of MuJoCo's unit velocity e_k
        let mut t = DMatrix::zeros(nv, nv);
        for k in 0..nv {
            let mut e = vec![0.0; nv];
            e[k] = 1.0;
            let unit =
                MujocoCoordinates { qpos: qpos.clone(), qvel: e, qacc: vec![0.0; nv], qfrc: vec![0.0; nv] };
            t.set_column(k, &DVector::from_vec(mjcf::coordinates_from_mujoco(&model, &unit).unwrap().qd));
        }
        let m = crba(&model, &mut data, &ad.q).unwrap().clone();
        let m_mj = t.transpose() * m * &t;
        let m_ref = DMatrix::from_row_iterator(nv, nv, s["M"].as_array().unwrap().iter().flat_map(vector));
        common::assert_close_mat(&m_mj, &m_ref, tol::REFERENCE, &format!("{name}: M"));
        worst[0].1 = f64::max(worst[0].1, relative(m_mj.as_slice(), m_ref.as_slice()));
        // qfrc_bias: RNEA at MuJoCo's qacc = 0, i.e. armdyn's q̈ = Ṫ qvel
        let still =
            mjcf::coordinates_from_mujoco(&model, &MujocoCoordinates { qacc: vec![0.0; nv], ..mj.clone() })
                .unwrap();
        let tau = rnea(&model, &mut data, &still.q, &still.qd, &still.qdd, Friction::None).unwrap().clone();
        let bias = back(&ArmdynCoordinates { tau: tau.as_slice().to_vec(), ..still.clone() }).qfrc;
        // qfrc_inverse
        let tau = rnea(&model, &mut data, &ad.q, &ad.qd, &ad.qdd, Friction::None).unwrap().clone();
        let inverse = back(&ArmdynCoordinates { tau: tau.as_slice().to_vec(), ..ad.clone() }).qfrc;
        // mj_forward with qfrc_applied
        let qdd = aba(&model, &mut data, &ad.q, &ad.qd, &ad.tau, Friction::None).unwrap().clone();
        let forward = back(&ArmdynCoordinates { qdd: qdd.as_slice().to_vec(), ..ad.clone() }).qacc;
        for (k, got) in [(1, bias), (2, inverse), (3, forward)] {
            let (what, worst) = &mut worst[k];
            let want = vector(&s[*what]);
            common::assert_close_vec(
                &got.clone().into(),
                &want.clone().into(),
                tol::REFERENCE,
                &format!("{name}: {what}"),
            );
            *worst = f64::max(*worst, relative(&got, &want));
        }
    }
    println!("{name}: worst relative difference {worst:?}");
    worst
}

#[test]
fn menagerie_go2_on_its_free_joint_matches_mujoco() {
    compare("go2");
}

#[test]
fn ball_joints_on_a_fixed_base_match_mujoco() {
    compare("ball_arm");
}

#[test]
fn two_free_bodies_with_a_ball_jointed_child_match_mujoco() {
    compare("free_bodies");
}

/// The actuators, springs and gravity compensation of a model with a free (and a ball) joint
/// against MuJoCo's at the same random states with random controls (`actuator_force` per
/// actuator, `qfrc_actuator`, `qfrc_spring` per dof, the free joint's six entries zero, and
/// `qfrc_gravcomp`, whose free-joint entries hold the compensated weight), and its keyframes: the state each
/// `<key>` gives (q̇ of the free joint turned into its body frame) has MuJoCo's `qfrc_actuator`,
/// `qfrc_spring` and `qfrc_bias` there. Go2's 12 motors are listed in another order than its
/// joints; `floating_actuated` has a position servo with dampratio (its kv from the inertia
/// the hinge sees beside the free base) and gear, a velocity actuator with a forcerange, an
/// affine one on a sprung hinge, a motor under a ball joint clamped by actuatorfrcrange, and
/// gravcomp on the free body, the ball-jointed one and a hinged one.
fn compare_actuation(name: &str) -> [(&'static str, f64); 5] {
    let (model, reference) = load(name);
    let nv = model.nv();
    let names: Vec<&str> = model.actuators().iter().map(|a| a.name.as_str()).collect();
    let expected: Vec<&str> =
        reference["actuators"].as_array().unwrap().iter().map(|a| a.as_str().unwrap()).collect();
    assert_eq!(names, expected, "{name}: actuators");
    let mut worst =
        [("actuator_force", 0.0), ("actuator", 0.0), ("spring", 0.0), ("key bias", 0.0), ("gravcomp", 0.0)];
    let mut check = |k: usize, what: &str, ours: &[f64], theirs: &[f64]| {
        common::assert_close_vec(
            &ours.to_vec().into(),
            &theirs.to_vec().into(),
            tol::REFERENCE,
            &format!("{name}: {what}"),
        );
        worst[k].1 = f64::max(worst[k].1, relative(ours, theirs));
    };
    let zeros = vec![0.0; nv];
    // armdyn's (q, q̇) of MuJoCo's (qpos, qvel), and a generalized force back in MuJoCo's
    let state = |qpos: Vec<f64>, qvel: Vec<f64>| {
        let mj = MujocoCoordinates { qpos, qvel, qacc: zeros.clone(), qfrc: zeros.clone() };
        mjcf::coordinates_from_mujoco(&model, &mj).unwrap()
    };
    let force = |ad: &ArmdynCoordinates, tau: &[f64]| {
        mjcf::coordinates_to_mujoco(&model, &ArmdynCoordinates { tau: tau.to_vec(), ..ad.clone() })
            .unwrap()
            .qfrc
    };
    let (mut tau, mut data) = (vec![0.0; nv], Data::new(&model));
    for s in reference["states"].as_array().expect("states") {
        let ad = state(vector(&s["qpos"]), vector(&s["qvel"]));
        let ctrl = vector(&s["ctrl"]);
        let forces: Vec<f64> = model
            .actuators()
            .iter()
            .zip(&ctrl)
            .map(|(a, &u)| {
                let j = &model.joints()[a.joint];
                a.force(u, ad.q[j.idx_q], ad.qd[j.idx_v])
            })
            .collect();
        check(0, "actuator_force", &forces, &vector(&s["actuator_force"]));
        model.actuator_torque(&ctrl, &ad.q, &ad.qd, &mut tau);
        check(1, "qfrc_actuator", &force(&ad, &tau), &vector(&s["actuator"]));
        model.spring_torque(&ad.q, &mut tau);
        check(2, "qfrc_spring", &force(&ad, &tau), &vector(&s["spring"]));
        let mut forces = vec![[0.0; 6]; model.nv_full()];
        armdyn::algorithms::passive::gravity_compensation(&model, &mut data, &ad.q, &mut tau, &mut forces)
            .unwrap();
        check(4, "qfrc_gravcomp", &force(&ad, &tau), &vector(&s["gravcomp"]));
    }
    let keys = reference["keys"].as_array().expect("keys");
    assert_eq!(model.keyframes().len(), keys.len(), "{name}: keyframes");
    for key in keys {
        let key_name = key["name"].as_str().unwrap();
        let ours = model.keyframe(key_name).unwrap_or_else(|| panic!("{name}: key {key_name}"));
        let ad = state(vector(&key["qpos"]), vector(&key["qvel"]));
        assert!(relative(&ours.q, &ad.q) < 1e-15, "{name} {key_name}: q {:?} vs {:?}", ours.q, ad.q);
        assert!(relative(&ours.qd, &ad.qd) < 1e-15, "{name} {key_name}: qd {:?} vs {:?}", ours.qd, ad.qd);
        assert_eq!(ours.ctrl, vector(&key["ctrl"]), "{name} {key_name}: ctrl");
        model.actuator_torque(&ours.ctrl, &ours.q, &ours.qd, &mut tau);
        check(1, "key qfrc_actuator", &force(&ad, &tau), &vector(&key["actuator"]));
        model.spring_torque(&ours.q, &mut tau);
        check(2, "key qfrc_spring", &force(&ad, &tau), &vector(&key["spring"]));
        // qfrc_bias at the key's state: RNEA at MuJoCo's qacc = 0 (armdyn's q̈ = Ṫ qvel)
        let mj = MujocoCoordinates {
            qpos: vector(&key["qpos"]),
            qvel: vector(&key["qvel"]),
            qacc: zeros.clone(),
            qfrc: zeros.clone(),
        };
        let still = mjcf::coordinates_from_mujoco(&model, &mj).unwrap();
        let bias = rnea(&model, &mut data, &ours.q, &ours.qd, &still.qdd, Friction::None).unwrap().clone();
        check(3, "key qfrc_bias", &force(&ad, bias.as_slice()), &vector(&key["bias"]));
    }
    println!("{name}: worst relative difference {worst:?}");
    worst
}

#[test]
fn menagerie_go2_actuators_and_keyframe_match_mujoco() {
    let worst = compare_actuation("go2");
    // the motors' torques are the clamped controls: exact
    assert_eq!(worst[1].1, 0.0, "{worst:?}");
}

#[test]
fn actuators_springs_and_keyframes_beside_free_and_ball_joints_match_mujoco() {
    compare_actuation("floating_actuated");
    compare("floating_actuated");
}

/// MuJoCo → armdyn → MuJoCo is the identity (to round-off), and a free joint's linear parts
/// turn with its body: here a quarter turn about z takes world x to the body's −y.
#[test]
fn coordinates_round_trip() {
    let (model, reference) = load("free_bodies");
    for s in reference["states"].as_array().unwrap() {
        let mj = MujocoCoordinates {
            qpos: vector(&s["qpos"]),
            qvel: vector(&s["qvel"]),
            qacc: vector(&s["qacc"]),
            qfrc: vector(&s["qfrc"]),
        };
        let ad = mjcf::coordinates_from_mujoco(&model, &mj).unwrap();
        let again = mjcf::coordinates_to_mujoco(&model, &ad).unwrap();
        for (a, b) in [
            (&again.qpos, &mj.qpos),
            (&again.qvel, &mj.qvel),
            (&again.qacc, &mj.qacc),
            (&again.qfrc, &mj.qfrc),
        ] {
            assert!(relative(a, b) < 1e-15, "{a:?} vs {b:?}");
        }
        // power is the same in both coordinates: qfrc · qvel = τ · q̇
        let p_mj: f64 = mj.qfrc.iter().zip(&mj.qvel).map(|(f, v)| f * v).sum();
        let p_ad: f64 = ad.tau.iter().zip(&ad.qd).map(|(f, v)| f * v).sum();
        assert!((p_mj - p_ad).abs() < 1e-12 * (1.0 + p_mj.abs()));
    }
}

/// The conversions name the argument and the joint on bad input, never panic.
#[test]
fn conversion_errors_name_the_argument_and_joint() {
    let (model, _) = load("free_bodies");
    let (nq, nv) = (model.nq(), model.nv());
    let ok = MujocoCoordinates {
        qpos: mjcf::coordinates_to_mujoco(
            &model,
            &ArmdynCoordinates {
                q: model.neutral(),
                qd: vec![0.0; nv],
                qdd: vec![0.0; nv],
                tau: vec![0.0; nv],
            },
        )
        .unwrap()
        .qpos,
        qvel: vec![0.0; nv],
        qacc: vec![0.0; nv],
        qfrc: vec![0.0; nv],
    };
    assert_eq!(&ok.qpos[3..7], &[1.0, 0.0, 0.0, 0.0], "the neutral quaternion is w = 1 first");
    let err = |mj: MujocoCoordinates| mjcf::coordinates_from_mujoco(&model, &mj).unwrap_err().to_string();
    let short = err(MujocoCoordinates { qpos: vec![0.0; nv], ..ok.clone() });
    assert!(short.contains("qpos") && short.contains(&nq.to_string()), "{short}");
    let mut half = ok.clone();
    half.qpos[3] = 0.5;
    let e = err(half);
    assert!(e.contains("qpos") && e.contains("root"), "{e}");
    let mut nan = ok.clone();
    nan.qvel[7] = f64::NAN;
    let e = err(nan);
    assert!(e.contains("qvel") && e.contains("hip"), "{e}");
    let e = err(MujocoCoordinates { qfrc: vec![0.0; nv + 1], ..ok });
    assert!(e.contains("qfrc"), "{e}");
    // a free-flyer away from the world origin has no MuJoCo coordinates here
    let urdf = std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/pinocchio-floating/urdf/solo12.urdf"
    ));
    let text = std::fs::read_to_string(urdf).unwrap();
    let solo = armdyn::loaders::urdf::from_str(&text.replacen("<link name=\"base_link\">", "<link name=\"world\"/><joint name=\"root\" type=\"floating\"><origin xyz=\"0 0 0.3\"/><parent link=\"world\"/><child link=\"base_link\"/></joint><link name=\"base_link\">", 1), "solo12.urdf").unwrap();
    let q = solo.neutral();
    let e = mjcf::coordinates_to_mujoco(
        &solo,
        &ArmdynCoordinates {
            q,
            qd: vec![0.0; solo.nv()],
            qdd: vec![0.0; solo.nv()],
            tau: vec![0.0; solo.nv()],
        },
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("root") && e.contains("free-flyer not at the world origin"), "{e}");
}
