//! The built-in real arms: every one loads with no file, gives the same model bit for bit as
//! its URDF file in `crates/armdyn/robots/`, is listed in the unknown-model error, and matches
//! the Pinocchio reference data's joint count.

use armdyn::builtin::robots;
use armdyn::loaders::urdf;
use armdyn::testing::SplitMix64;
use armdyn::*;

mod common;

fn robots_dir() -> std::path::PathBuf {
    std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/robots"))
}

#[test]
fn the_built_in_arms_are_the_ones_the_issue_names() {
    let names: Vec<&str> = robots::ROBOTS.iter().map(|r| r.name).collect();
    let mut expected = vec![
        "panda",
        "panda_with_hand",
        "ur5",
        "ur10",
        "kinova",
        "xarm7",
        "z1",
        "talos_left_arm",
        "finger_edu",
        "double_pendulum",
        "solo12",
    ];
    if cfg!(not(feature = "talos")) {
        expected.retain(|n| *n != "talos_left_arm");
    }
    assert_eq!(names, expected);
}

#[test]
fn every_built_in_arm_equals_its_urdf_file_bit_for_bit() {
    let mut rng = SplitMix64::new(11);
    for robot in robots::ROBOTS {
        let builtin = load_model(robot.name).unwrap_or_else(|e| panic!("{}: {e}", robot.name));
        let path = robots_dir().join(robot.file);
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text, robot.urdf, "{}: the embedded text is the file's", robot.name);
        // (solo12: on its free-flyer root, as built in)
        let options = urdf::LoadOptions { root: robot.root, ..Default::default() };
        let file = urdf::from_file_with(&path, &options).unwrap();
        assert_eq!(builtin.joint_names(), file.joint_names(), "{}", robot.name);
        assert_eq!(builtin.joints(), file.joints(), "{}: joints and bodies", robot.name);
        assert_eq!(builtin.gravity(), file.gravity(), "{}", robot.name);
        assert!(
            builtin.frame_index(robot.tip_frame).is_some(),
            "{}: tip frame {}",
            robot.name,
            robot.tip_frame
        );
        let n = builtin.nv();
        let (mut a, mut b) = (Data::new(&builtin), Data::new(&file));
        for _ in 0..5 {
            let q: Vec<f64> = if builtin.nq() == n {
                (0..n).map(|_| rng.uniform(-3.0, 3.0)).collect()
            } else {
                armdyn::testing::random_configuration(&builtin, &mut rng)
            };
            let qd: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
            let qdd: Vec<f64> = (0..n).map(|_| rng.normal()).collect();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            let ma = crba(&builtin, &mut a, &q).unwrap().clone();
            let mb = crba(&file, &mut b, &q).unwrap().clone();
            assert_eq!(bits(ma.as_slice()), bits(mb.as_slice()), "{}: M", robot.name);
            let ga = gravity(&builtin, &mut a, &q).unwrap().clone();
            let gb = gravity(&file, &mut b, &q).unwrap().clone();
            assert_eq!(bits(ga.as_slice()), bits(gb.as_slice()), "{}: g", robot.name);
            let ta = rnea(&builtin, &mut a, &q, &qd, &qdd, Friction::Full).unwrap().clone();
            let tb = rnea(&file, &mut b, &q, &qd, &qdd, Friction::Full).unwrap().clone();
            assert_eq!(bits(ta.as_slice()), bits(tb.as_slice()), "{}: τ", robot.name);
        }
    }
}

#[test]
fn built_in_arms_have_the_reference_data_joint_counts() {
    // the fixed-base arms' data, and the floating-base data (solo12)
    let floating =
        std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/pinocchio-floating"));
    let mut entries = Vec::new();
    let mimic = std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/pinocchio-mimic"));
    for dir in [common::reference_dir(), floating, mimic] {
        let text = std::fs::read_to_string(dir.join("index.json")).unwrap();
        let index: serde_json::Value = serde_json::from_str(&text).unwrap();
        entries.extend(index["robots"].as_array().unwrap().iter().cloned());
    }
    let mut checked = 0;
    for entry in &entries {
        let file = entry["urdf_file"].as_str().unwrap().trim_start_matches("urdf/");
        if let Some(robot) = robots::ROBOTS.iter().find(|r| r.file == file) {
            let m = load_model(robot.name).unwrap();
            assert_eq!(m.nv() as u64, entry["nv"].as_u64().unwrap(), "{}", robot.name);
            checked += 1;
        }
    }
    assert_eq!(checked, robots::ROBOTS.len(), "every built-in arm is a reference robot");
    assert_eq!(load_model("panda").unwrap().nv(), 7, "the Panda with its fingers fixed");
}

#[test]
fn the_unknown_model_error_lists_every_built_in() {
    let e = load_model("pandas").unwrap_err().to_string();
    for robot in robots::ROBOTS {
        assert!(e.contains(robot.name), "{} missing from: {e}", robot.name);
    }
    assert!(e.contains("puma560") && e.contains("planar2"), "{e}");
}

#[test]
fn errors_in_a_built_in_name_the_built_in() {
    // (an embedded text cannot be made invalid; the source name it would carry is checked)
    let m = robots::load("ur5").unwrap().unwrap();
    assert_eq!(m.nv(), 6);
    assert!(robots::load("ur5.urdf").is_none());
    let e = urdf::from_str("<robot name='x'><link name='a'/><joint name='j'/></robot>", "builtin:x (x.urdf)")
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("builtin:x (x.urdf):"), "{e}");
}

/// Regression (caught before it landed): URDF's one `<dynamics friction>` value is symmetric
/// Coulomb friction, τ_c sign(q̇), on every arm that has it (xArm7, TALOS arm, Z1): the torque at
/// −q̇ is minus the torque at q̇. (Setting `JointSpec::friction` alone once left the q̇ < 0 side
/// at zero.)
#[test]
fn urdf_coulomb_friction_is_symmetric() {
    for name in ["xarm7", "z1", "finger_edu"] {
        let m = load_model(name).unwrap();
        let mut data = Data::new(&m);
        let n = m.nv();
        let qd: Vec<f64> = (0..n).map(|k| 0.1 + k as f64).collect();
        let minus: Vec<f64> = qd.iter().map(|v| -v).collect();
        let forward = friction_torque(&m, &mut data, &qd, Friction::Full).unwrap().clone();
        let backward = friction_torque(&m, &mut data, &minus, Friction::Full).unwrap().clone();
        for k in 0..n {
            let j = &m.joints()[k];
            assert_eq!(j.friction, j.friction_negative, "{name} {}", j.name);
            assert_eq!(forward[k], -backward[k], "{name} {}", j.name);
            assert_eq!(forward[k], j.damping * qd[k] + j.friction, "{name} {}", j.name);
        }
    }
    assert!(load_model("xarm7").unwrap().joints().iter().all(|j| j.friction == 1.0));
}
