//! The loaders: the same arm from different descriptions has the same dynamics; URDF features
//! (trees, prismatic joints, inertial rpy, defaults, ignored elements, mimic); the TOML files in
//! `models/`; `load_model` names.
#![allow(non_snake_case)]

use armdyn::loaders::{dh, model_file, urdf};
use armdyn::testing::SplitMix64;
use armdyn::*;
use nalgebra::{DMatrix, DVector};

mod common;
use common::{assert_close_mat, assert_same_placement, tol};

fn models_dir() -> String {
    concat!(env!("CARGO_MANIFEST_DIR"), "/../../models").to_string()
}

fn col(v: &DVector<f64>) -> DMatrix<f64> {
    DMatrix::from_column_slice(v.len(), 1, v.as_slice())
}

/// A random state with angles in [−π, π], velocities and accelerations N(0, 1).
fn state(n: usize, rng: &mut SplitMix64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q = (0..n).map(|_| rng.uniform(-std::f64::consts::PI, std::f64::consts::PI)).collect();
    let qd = (0..n).map(|_| rng.normal()).collect();
    let qdd = (0..n).map(|_| rng.normal()).collect();
    (q, qd, qdd)
}

/// Compares M − diag(armature_a − armature_b), C, g and τ − (armature_a − armature_b) q̈ of two
/// models of the same arm on random states.
fn assert_same_dynamics(a: &Model, b: &Model, armature_diff: &[f64], seed: u64, what: &str) {
    assert_eq!(a.nv(), b.nv(), "{what}: nv");
    let n = a.nv();
    let (mut da, mut db) = (Data::new(a), Data::new(b));
    let mut rng = SplitMix64::new(seed);
    let arm = DMatrix::from_diagonal(&DVector::from_column_slice(armature_diff));
    for _ in 0..20 {
        let (q, qd, qdd) = state(n, &mut rng);
        let ma = crba(a, &mut da, &q).unwrap() - &arm;
        assert_close_mat(&ma, crba(b, &mut db, &q).unwrap(), tol::SAME_ARM, &format!("{what}: M"));
        assert_close_mat(
            coriolis(a, &mut da, &q, &qd).unwrap(),
            coriolis(b, &mut db, &q, &qd).unwrap(),
            tol::SAME_ARM,
            &format!("{what}: C"),
        );
        assert_close_mat(
            &col(gravity(a, &mut da, &q).unwrap()),
            &col(gravity(b, &mut db, &q).unwrap()),
            tol::SAME_ARM,
            &format!("{what}: g"),
        );
        let ta = rnea(a, &mut da, &q, &qd, &qdd, Friction::None).unwrap()
            - &arm * DVector::from_column_slice(&qdd);
        assert_close_mat(
            &col(&ta),
            &col(rnea(b, &mut db, &q, &qd, &qdd, Friction::None).unwrap()),
            tol::SAME_ARM,
            &format!("{what}: rnea"),
        );
    }
}

/// The Puma 560 written by hand as URDF from its standard DH table: URDF link i's frame is DH
/// frame i−1 turned by q_i, so joint i+1's origin is `Tz(d_i) Tx(a_i) Rx(α_i)` (xyz = (a, 0, d),
/// rpy = (α, 0, 0)) and link i's inertial has xyz = Rx(α_i) r_i + (a_i, 0, d_i) and rpy = (α_i, 0, 0)
/// with the DH-frame tensor. Link 1 (massless with I_yy = 0.35 in DH frame 1, i.e. about z₀) is
/// a 1 kg disc centred on the fixed axis with moment 0.35 about it: the same dynamics. Link 3's
/// I_zz is 0.0225 instead of the toolbox's 0.0125, which no rigid body can have together with
/// I_xx = 0.066, I_yy = 0.086 (URDF rejects it; the DH table is changed to match).
const PUMA_URDF: &str = r#"<robot name="puma560_urdf">
  <link name="base"/>
  <link name="l1"><inertial><origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><mass value="1"/>
    <inertia ixx="0.175" ixy="0" ixz="0" iyy="0.35" iyz="0" izz="0.175"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.068 0.006 0.2275" rpy="0 0 0"/><mass value="17.4"/>
    <inertia ixx="0.13" ixy="0" ixz="0" iyy="0.524" iyz="0" izz="0.539"/></inertial></link>
  <link name="l3"><inertial><origin xyz="0 0.070 0.16415" rpy="-1.5707963267948966 0 0"/><mass value="4.8"/>
    <inertia ixx="0.066" ixy="0" ixz="0" iyy="0.086" iyz="0" izz="0.0225"/></inertial></link>
  <link name="l4"><inertial><origin xyz="0 0 0.4508" rpy="1.5707963267948966 0 0"/><mass value="0.82"/>
    <inertia ixx="1.8e-3" ixy="0" ixz="0" iyy="1.3e-3" iyz="0" izz="1.8e-3"/></inertial></link>
  <link name="l5"><inertial><origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/><mass value="0.34"/>
    <inertia ixx="0.3e-3" ixy="0" ixz="0" iyy="0.4e-3" iyz="0" izz="0.3e-3"/></inertial></link>
  <link name="l6"><inertial><origin xyz="0 0 0.032"/><mass value="0.09"/>
    <inertia ixx="0.15e-3" ixy="0" ixz="0" iyy="0.15e-3" iyz="0" izz="0.04e-3"/></inertial></link>
  <link name="flange"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><axis xyz="0 0 1"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/></joint>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><axis xyz="0 0 1"/>
    <origin xyz="0.4318 0 0"/></joint>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/><axis xyz="0 0 1"/>
    <origin xyz="0.0203 0 0.15005" rpy="-1.5707963267948966 0 0"/></joint>
  <joint name="j5" type="revolute"><parent link="l4"/><child link="l5"/><axis xyz="0 0 1"/>
    <origin xyz="0 0 0.4318" rpy="1.5707963267948966 0 0"/></joint>
  <joint name="j6" type="revolute"><parent link="l5"/><child link="l6"/><axis xyz="0 0 1"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/></joint>
  <joint name="flange_joint" type="fixed"><parent link="l6"/><child link="flange"/></joint>
</robot>"#;

#[test]
fn puma560_dh_and_urdf_have_the_same_dynamics() {
    let mut table = armdyn::builtin::puma560_table();
    table.links[2].inertia[(2, 2)] = 0.0225;
    let dh_model = dh::build(&table).unwrap();
    let urdf_model = urdf::from_str(PUMA_URDF, "puma560.urdf").unwrap();
    // The DH model's armature is G² J_m plus link 1's 0.35 about z₀; the URDF carries the 0.35
    // as link 1's inertia instead.
    let motor: Vec<f64> = table.links.iter().map(|l| l.gear * l.gear * l.jm).collect();
    assert!((dh_model.joints()[0].armature - motor[0] - 0.35).abs() < 1e-15);
    assert_same_dynamics(&dh_model, &urdf_model, &motor, 7, "puma560 DH vs URDF");
    // The tool frame (DH frame 6) and the URDF flange agree.
    let mut rng = SplitMix64::new(8);
    for _ in 0..10 {
        let (q, ..) = state(6, &mut rng);
        assert_same_placement(&dh_model, "tool", &urdf_model, "flange", &q);
    }
}

#[test]
fn puma560_has_the_toolbox_parameters() {
    let m = load_model("puma560").unwrap();
    assert_eq!(m.joint_names(), ["joint1", "joint2", "joint3", "joint4", "joint5", "joint6"]);
    let j2 = &m.joints()[1];
    assert!((j2.armature - 107.815f64.powi(2) * 200e-6).abs() < 1e-12);
    assert!((j2.damping - 107.815f64.powi(2) * 0.817e-3).abs() < 1e-12);
    assert!((j2.friction - 107.815 * 0.126).abs() < 1e-12);
    assert!((j2.friction_negative - 107.815 * 0.071).abs() < 1e-12);
    assert!((m.total_mass() - (17.4 + 4.8 + 0.82 + 0.34 + 0.09)).abs() < 1e-12);
    // The massless link 1 is reported; the direction-dependent Coulomb friction is modelled
    // exactly, so it warns no more.
    assert!(m.warnings().iter().any(|w| w.contains("joint 'joint1'") && w.contains("armature")));
    assert!(!m.warnings().iter().any(|w| w.contains("Coulomb")), "{:?}", m.warnings());
    assert!(m.warnings().iter().any(|w| w.contains("link 'link3'") && w.contains("triangle inequality")));
    // Static gravity torque at the zero pose (arm horizontal along x): joint 2 holds links 2–6.
    let mut data = Data::new(&m);
    let g = gravity(&m, &mut data, &[0.0; 6]).unwrap();
    assert!(g[0].abs() < 1e-12);
    assert!(g[1] > 30.0 && g[1] < 40.0, "g2 = {}", g[1]);
}

#[test]
fn puma560_toml_file_equals_the_builtin() {
    let file = load_model(&format!("{}/puma560_dh.toml", models_dir())).unwrap();
    let builtin = armdyn::builtin::puma560().unwrap();
    assert_eq!(file.joint_names(), builtin.joint_names());
    for (a, b) in file.joints().iter().zip(builtin.joints()) {
        for (x, y) in [
            (a.armature, b.armature),
            (a.damping, b.damping),
            (a.friction, b.friction),
            (a.friction_negative, b.friction_negative),
            (a.limits.lower.unwrap(), b.limits.lower.unwrap()),
            (a.limits.upper.unwrap(), b.limits.upper.unwrap()),
        ] {
            assert!((x - y).abs() < 1e-12, "joint {}: {x} vs {y}", a.name);
        }
    }
    assert_eq!(file.warnings(), builtin.warnings());
    assert_same_dynamics(&file, &builtin, &[0.0; 6], 9, "puma560_dh.toml vs built-in");
}

#[test]
fn planar2_toml_file_equals_the_builtin() {
    let file = load_model(&format!("{}/planar2.toml", models_dir())).unwrap();
    let builtin = load_model("planar2").unwrap();
    assert_eq!(file.joint_names(), builtin.joint_names());
    assert_eq!(file.gravity(), builtin.gravity());
    assert_same_dynamics(&file, &builtin, &[0.0; 2], 10, "planar2.toml vs built-in");
}

#[test]
fn planar2_as_standard_and_modified_dh_equals_the_builtin() {
    let builtin = builtin::planar2(&builtin::PlanarParams {
        masses: vec![1.5, 0.7],
        lengths: vec![0.8, 0.6],
        inertias: vec![0.2, 0.1],
        ..Default::default()
    })
    .unwrap();
    // Standard DH: frame i sits at the end of link i, where the point mass is.
    let standard = r#"
gravity = [0.0, -9.81, 0.0]
[dh]
convention = "standard"
[[dh.link]]
a = 0.8
m = 1.5
I = [0.1, 0.1, 0.2]
[[dh.link]]
a = 0.6
m = 0.7
I = [0.05, 0.05, 0.1]
"#;
    // Modified DH: frame i sits at joint i, the mass at (L_i, 0, 0).
    let modified = r#"
gravity = [0.0, -9.81, 0.0]
[dh]
convention = "modified"
[[dh.link]]
m = 1.5
r = [0.8, 0.0, 0.0]
I = [0.1, 0.1, 0.2]
[[dh.link]]
a = 0.8
m = 0.7
r = [0.6, 0.0, 0.0]
I = [0.05, 0.05, 0.1]
"#;
    for (text, name) in [(standard, "standard.toml"), (modified, "modified.toml")] {
        let m = model_file::from_str(text, name).unwrap();
        assert_same_dynamics(&m, &builtin, &[0.0; 2], 11, name);
    }
}

#[test]
fn dh_prismatic_row_and_motor_terms() {
    let text = r#"
[dh]
convention = "standard"
[[dh.link]]
name = "lift"
type = "prismatic"
theta = 0.0
offset = 0.5
m = 2.0
Jm = 1e-4
G = 10.0
B = 1e-3
Tc = 0.02
"#;
    let m = model_file::from_str(text, "lift.toml").unwrap();
    let j = &m.joints()[0];
    assert_eq!(j.kind, model::JointKind::Prismatic);
    assert!(
        (j.armature - 1e-2).abs() < 1e-15
            && (j.damping - 0.1).abs() < 1e-15
            && (j.friction - 0.2).abs() < 1e-15
    );
    // Lifting along world z: M = m + armature, g = m g.
    let mut data = Data::new(&m);
    assert!((crba(&m, &mut data, &[0.3]).unwrap()[(0, 0)] - 2.01).abs() < 1e-12);
    assert!((gravity(&m, &mut data, &[0.3]).unwrap()[0] - 2.0 * 9.81).abs() < 1e-12);
    forward_kinematics(&m, &mut data, &[0.3]).unwrap();
    let tool = placement_by_name(&m, &data, "tool").unwrap();
    assert!((tool.trans.z - 0.8).abs() < 1e-15, "offset + q");
    // A d on a prismatic row is an error with its line.
    let bad = text.replace("theta = 0.0", "d = 1.0");
    let e = model_file::from_str(&bad, "lift.toml").unwrap_err().to_string();
    assert!(
        e.contains("lift.toml:4:") && e.contains("joint 'lift'") && e.contains("d is the joint variable"),
        "{e}"
    );
}

/// A branching tree with every joint type, given joints-first with ignored elements, fixed
/// joints merged, and siblings in document order ("zeta" before "alpha").
const TREE_URDF: &str = r#"<?xml version="1.0"?>
<!-- a tree: base - trunk - {zeta_arm - zeta_hand, alpha_slider - alpha_tip(fixed)} -->
<robot name="tree">
  <joint name="trunk_joint" type="revolute">
    <parent link="base"/><child link="trunk"/><axis xyz="0 0 2"/>
    <limit lower="-2" upper="2" effort="10" velocity="3"/>
    <dynamics damping="0.1" friction="0.2"/>
  </joint>
  <joint name="zeta_joint" type="continuous">
    <parent link="trunk"/><child link="zeta_arm"/><origin xyz="0.1 0 0.5" rpy="0.3 -0.2 0.1"/>
    <axis xyz="0 1 1"/>
    <mimic joint="trunk_joint" multiplier="1"/>
  </joint>
  <joint name="zeta_hand_joint" type="revolute">
    <parent link="zeta_arm"/><child link="zeta_hand"/><origin xyz="0 0.4 0"/>
  </joint>
  <joint name="alpha_joint" type="prismatic">
    <parent link="trunk"/><child link="alpha_slider"/><origin xyz="0 0 0.5" rpy="0 1.5707963267948966 0"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.3" effort="100" velocity="1"/>
  </joint>
  <joint name="alpha_tip_joint" type="fixed">
    <parent link="alpha_slider"/><child link="alpha_tip"/><origin xyz="0.2 0 0"/>
  </joint>
  <transmission name="t1"><joint name="trunk_joint"><hardwareInterface>Effort</hardwareInterface></joint></transmission>
  <gazebo reference="trunk"><material>Gazebo/Red</material></gazebo>
  <material name="red"><color rgba="1 0 0 1"/></material>
  <link name="base"><visual><geometry><box size="1 1 1"/></geometry></visual></link>
  <link name="trunk">
    <collision><geometry><cylinder radius="0.1" length="1"/></geometry></collision>
    <inertial><origin xyz="0 0 0.25" rpy="0.1 0.2 0.3"/><mass value="3"/>
      <inertia ixx="0.3" ixy="0.01" ixz="0" iyy="0.25" iyz="0.02" izz="0.1"/></inertial>
  </link>
  <link name="zeta_arm"><inertial><origin xyz="0 0.2 0"/><mass value="1"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.02"/></inertial></link>
  <link name="zeta_hand"><inertial><origin xyz="0.05 0 0"/><mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
  <link name="alpha_slider"><inertial><mass value="2"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <link name="alpha_tip"><inertial><origin xyz="0.05 0 0"/><mass value="0.4"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial></link>
</robot>
"#;

#[test]
fn branching_tree_urdf_order_defaults_and_invariants() {
    // coupled by default: zeta_joint follows trunk_joint (multiplier 1, offset 0)
    let coupled = urdf::from_str(TREE_URDF, "tree.urdf").unwrap();
    assert_eq!((coupled.nv(), coupled.nv_full()), (3, 4));
    let c = &coupled.couplings()[0];
    assert_eq!(
        (c.joint.as_str(), c.follows.as_str(), c.multiplier, c.offset),
        ("zeta_joint", "trunk_joint", 1.0, 0.0)
    );
    assert!(coupled.warnings().iter().all(|w| !w.contains("mimic")), "{:?}", coupled.warnings());
    let options = urdf::LoadOptions { mimic: urdf::Mimic::Ignore, ..Default::default() };
    let m = urdf::from_str_with(TREE_URDF, "tree.urdf", &options).unwrap();
    assert_eq!(m.joint_names(), ["trunk_joint", "zeta_joint", "zeta_hand_joint", "alpha_joint"]);
    let parents: Vec<Option<usize>> = m.joints().iter().map(|j| j.parent).collect();
    assert_eq!(parents, [None, Some(0), Some(1), Some(0)]);
    assert!(!m.is_chain());
    let j = m.joints();
    assert_eq!(j[0].axis, spatial::Vec3::z(), "axis normalised");
    assert!((j[1].axis - spatial::Vec3::new(0.0, 1.0, 1.0) / 2f64.sqrt()).norm() < 1e-15);
    assert_eq!(j[2].axis, spatial::Vec3::x(), "URDF default axis (1, 0, 0)");
    assert_eq!(j[0].limits.lower, Some(-2.0));
    assert_eq!(j[0].limits.effort, Some(10.0));
    assert_eq!((j[0].damping, j[0].friction), (0.1, 0.2));
    assert_eq!(j[1].limits.lower, None, "continuous joints have no position limits");
    assert_eq!(j[3].kind, model::JointKind::Prismatic);
    // The fixed tip is merged into the slider's body.
    assert!((j[3].body.mass - 2.4).abs() < 1e-15);
    assert!((m.total_mass() - 6.9).abs() < 1e-12);
    // Mimic ignored: loaded as an independent joint, with a warning.
    assert!(
        m.warnings().iter().any(|w| w.contains("joint 'zeta_joint'") && w.contains("mimic")),
        "{:?}",
        m.warnings()
    );
    // Inertial rpy: the trunk's tensor is rotated into the link frame, I = R I' Rᵀ.
    let r = spatial::rpy(0.1, 0.2, 0.3);
    let i_frame = spatial::Mat3::new(0.3, 0.01, 0.0, 0.01, 0.25, 0.02, 0.0, 0.02, 0.1);
    assert!((j[0].body.inertia_com() - r * i_frame * r.transpose()).norm() < 1e-14);
    assert!((j[0].body.com() - spatial::Vec3::new(0.0, 0.0, 0.25)).norm() < 1e-15);

    // Invariants: ABA inverts RNEA, M from CRBA matches RNEA columns.
    let mut data = Data::new(&m);
    let mut rng = SplitMix64::new(12);
    for _ in 0..10 {
        let (q, qd, qdd) = state(4, &mut rng);
        let tau = rnea(&m, &mut data, &q, &qd, &qdd, Friction::None).unwrap().clone();
        let back = aba(&m, &mut data, &q, &qd, tau.as_slice(), Friction::None).unwrap().clone();
        assert_close_mat(&col(&back), &col(&DVector::from_vec(qdd.clone())), tol::SOLVE, "aba(rnea)");
        let mm = crba(&m, &mut data, &q).unwrap().clone();
        let b = bias(&m, &mut data, &q, &qd).unwrap().clone();
        assert_close_mat(
            &col(&(&mm * DVector::from_vec(qdd) + b)),
            &col(&tau),
            tol::ALGEBRAIC,
            "M qdd + bias",
        );
    }
}

#[test]
fn prismatic_urdf_matches_the_cart_pendulum_closed_form() {
    // A cart sliding along x (m1) carrying a pendulum about y (m2 at distance l below the pivot).
    let (m1, m2, l, g0) = (2.0, 0.5, 0.7, 9.81);
    let text = format!(
        r#"<robot name="cart_pendulum">
  <link name="rail"/>
  <link name="cart"><inertial><mass value="{m1}"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <link name="bob"><inertial><origin xyz="0 0 -{l}"/><mass value="{m2}"/><inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
  <joint name="slide" type="prismatic"><parent link="rail"/><child link="cart"/><axis xyz="1 0 0"/></joint>
  <joint name="swing" type="continuous"><parent link="cart"/><child link="bob"/><axis xyz="0 1 0"/></joint>
</robot>"#
    );
    let m = urdf::from_str(&text, "cart.urdf").unwrap();
    assert_eq!(m.joint_names(), ["slide", "swing"]);
    let mut data = Data::new(&m);
    let mut rng = SplitMix64::new(13);
    for _ in 0..10 {
        let (q, qd, qdd) = state(2, &mut rng);
        let (c, s) = (q[1].cos(), q[1].sin());
        // T = ½(m1 + m2) ẋ² − m2 l cosθ ẋ θ̇ + ½ m2 l² θ̇²,  P = −m2 g l cosθ
        let M = DMatrix::from_row_slice(2, 2, &[m1 + m2, -m2 * l * c, -m2 * l * c, m2 * l * l]);
        let g = DVector::from_vec(vec![0.0, m2 * g0 * l * s]);
        let cqd = DVector::from_vec(vec![m2 * l * s * qd[1] * qd[1], 0.0]);
        assert_close_mat(crba(&m, &mut data, &q).unwrap(), &M, tol::ALGEBRAIC, "M");
        assert_close_mat(&col(gravity(&m, &mut data, &q).unwrap()), &col(&g), tol::ALGEBRAIC, "g");
        let tau = &M * DVector::from_vec(qdd.clone()) + &cqd + &g;
        assert_close_mat(
            &col(rnea(&m, &mut data, &q, &qd, &qdd, Friction::None).unwrap()),
            &col(&tau),
            tol::ALGEBRAIC,
            "rnea",
        );
    }
}

#[test]
fn native_toml_errors_name_the_line() {
    let text = r#"
[[link]]
name = "base"
[[link]]
name = "arm"
mass = -1.0
[[joint]]
name = "j1"
type = "revolute"
parent = "base"
child = "arm"
axis = [0.0, 0.0, 1.0]
"#;
    let e = model_file::from_str(text, "bad.toml").unwrap_err().to_string();
    assert!(e.contains("bad.toml:5:") && e.contains("link 'arm'") && e.contains("negative mass"), "{e}");
    let text = text.replace("mass = -1.0", "mass = 1.0");
    let e = model_file::from_str(&text.replace("parent = \"base\"", "parent = \"bse\""), "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.toml:8:") && e.contains("parent link 'bse' does not exist"), "{e}");
    let e = model_file::from_str(&text.replace("axis = ", "axes = "), "bad.toml").unwrap_err().to_string();
    assert!(e.contains("bad.toml:") && e.contains("axes"), "{e}");
    let e = model_file::from_str(&text.replace("axis = [0.0, 0.0, 1.0]", ""), "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("bad.toml:8:") && e.contains("joint 'j1'") && e.contains("needs an axis"), "{e}");
}

#[test]
fn load_model_dispatches_and_lists_the_builtins() {
    assert_eq!(load_model("planar3").unwrap().nv(), 3);
    assert_eq!(load_model("planar2:m1=2,L2=0.5").unwrap().nv(), 2);
    assert_eq!(load_model("puma560").unwrap().nv(), 6);
    let e = load_model("robot9000").unwrap_err().to_string();
    for name in ["robot9000", "puma560", "planar2", "planarN", ".urdf", ".toml"] {
        assert!(e.contains(name), "{e} should mention {name}");
    }
    let e = load_model("/nonexistent/arm.urdf").unwrap_err().to_string();
    assert!(e.contains("/nonexistent/arm.urdf"), "{e}");
    let e = load_model("/nonexistent/arm.toml").unwrap_err().to_string();
    assert!(e.contains("/nonexistent/arm.toml"), "{e}");
}

/// The Puma 560's Coulomb friction is direction-dependent, as in Corke's Robotics Toolbox
/// (`Link.friction`: τ_f = |G| (B |G| q̇ + Tc⁺) while q̇ > 0, |G| (B |G| q̇ + Tc⁻) while q̇ < 0,
/// |G| B |G| q̇ = 0 at q̇ = 0; `rne` adds it to the rigid-body torque). Computed here by hand from
/// `mdl_puma560`'s motor parameters, not from the model.
#[test]
fn puma560_coulomb_friction_depends_on_the_direction_as_in_the_toolbox() {
    let gear = [-62.6111, 107.815, -53.7063, 76.0364, 71.923, 76.686];
    let b = [1.48e-3, 0.817e-3, 1.38e-3, 71.2e-6, 82.6e-6, 36.7e-6];
    let tc = [
        [0.395, -0.435],
        [0.126, -0.071],
        [0.132, -0.105],
        [11.2e-3, -16.9e-3],
        [9.26e-3, -14.5e-3],
        [3.96e-3, -10.5e-3],
    ];
    let toolbox = |k: usize, qd: f64| {
        let g: f64 = gear[k];
        let coulomb = if qd > 0.0 {
            tc[k][0]
        } else if qd < 0.0 {
            tc[k][1]
        } else {
            0.0
        };
        g.abs() * (b[k] * g.abs() * qd + coulomb)
    };
    let m = load_model("puma560").unwrap();
    let mut data = Data::new(&m);
    let mut rng = SplitMix64::new(560);
    for case in 0..20 {
        let (q, mut qd, qdd) = state(6, &mut rng);
        if case % 4 == 0 {
            qd[case % 6] = 0.0; // at rest: no Coulomb torque
        }
        let rigid = rnea(&m, &mut data, &q, &qd, &qdd, Friction::None).unwrap().clone();
        let full = rnea(&m, &mut data, &q, &qd, &qdd, Friction::Full).unwrap().clone();
        for k in 0..6 {
            let want = toolbox(k, qd[k]);
            assert!(
                (full[k] - rigid[k] - want).abs() < 1e-12 * (1.0 + want.abs()),
                "case {case} joint {k}: q̇ = {}, friction {} vs the toolbox's {want}",
                qd[k],
                full[k] - rigid[k]
            );
        }
    }
    // Joint 2 moving backwards: |G| Tc⁻ = −107.815 · 0.071 N·m (the average would have been
    // −107.815 · 0.0985, 2.97 N·m off).
    let f = friction_torque(&m, &mut data, &[0.0, -1e-12, 0.0, 0.0, 0.0, 0.0], Friction::Full).unwrap();
    assert!((f[1] + 107.815 * 0.071).abs() < 1e-9, "{}", f[1]);
    // The Euler–Lagrange route applies the same friction: its forward dynamics undoes the
    // recursive inverse dynamics.
    let (q, qd, qdd) = state(6, &mut rng);
    let tau = rnea(&m, &mut data, &q, &qd, &qdd, Friction::Full).unwrap().clone();
    let back = armdyn::lagrange::forward_dynamics(&m, &q, &qd, tau.as_slice(), Friction::Full).unwrap();
    let err = (0..6).map(|k| (back[k] - qdd[k]).abs()).fold(0.0, f64::max);
    assert!(err < tol::SOLVE, "Lagrange forward dynamics undoes the recursive torque to {err:e}");
}

#[test]
fn coulomb_pairs_load_from_both_toml_formats_and_wrong_signs_are_errors() {
    let native = |friction: &str| {
        format!(
            "[[link]]\nname = \"base\"\n[[link]]\nname = \"l1\"\nmass = 1.0\ncom = [0.5, 0.0, 0.0]\n\
             [[joint]]\nname = \"j1\"\ntype = \"continuous\"\nparent = \"base\"\nchild = \"l1\"\n\
             axis = [0.0, 0.0, 1.0]\nfriction = {friction}\n"
        )
    };
    let m = model_file::from_str(&native("[0.3, -0.1]"), "pair.toml").unwrap();
    assert_eq!((m.joints()[0].friction, m.joints()[0].friction_negative), (0.3, 0.1));
    let m = model_file::from_str(&native("0.2"), "one.toml").unwrap();
    assert_eq!((m.joints()[0].friction, m.joints()[0].friction_negative), (0.2, 0.2));
    let mut data = Data::new(&m);
    for (qd, want) in [(1.0, 0.2), (-1.0, -0.2), (0.0, 0.0)] {
        assert_eq!(friction_torque(&m, &mut data, &[qd], Friction::Full).unwrap()[0], want);
    }
    let e = model_file::from_str(&native("[0.3, 0.1]"), "bad.toml").unwrap_err().to_string();
    assert!(e.contains("bad.toml:") && e.contains("joint 'j1'") && e.contains("τ_c- ≤ 0"), "{e}");
    let dh =
        |tc: &str| format!("[dh]\nconvention = \"standard\"\n[[dh.link]]\na = 0.5\nm = 1.0\nTc = {tc}\n");
    let m = dh::from_str(&dh("[0.3, -0.1]"), "dh.toml").unwrap();
    assert_eq!((m.joints()[0].friction, m.joints()[0].friction_negative), (0.3, 0.1));
    let e = dh::from_str(&dh("[-0.3, -0.1]"), "dh.toml").unwrap_err().to_string();
    assert!(e.contains("dh.toml:") && e.contains("Tc+ ≥ 0"), "{e}");
}

/// `random:N[:SEED]` and `random-tree:N[:SEED]` are model specs everywhere (they used to work
/// only in `armdyn bench`), with clear errors for bad N and SEED.
#[test]
fn random_models_are_model_specs_everywhere() {
    let chain = load_model("random:7").unwrap();
    assert_eq!(chain.nv(), 7);
    assert!(chain.is_chain());
    assert_eq!(load_model("random:7:1").unwrap().joints(), chain.joints(), "seed 1 is the default");
    assert_ne!(load_model("random:7:2").unwrap().joints(), chain.joints());
    let tree = load_model("random-tree:9:3").unwrap();
    assert_eq!(tree.nv(), 9);
    for (spec, part) in [
        ("random:0", "positive integer"),
        ("random:x", "positive integer"),
        ("random:5:-1", "SEED"),
        ("random:5:1:2", "unexpected"),
        ("random:2000000", "at most"),
    ] {
        let e = load_model(spec).unwrap_err().to_string();
        assert!(e.contains(spec) && e.contains(part), "{spec}: {e}");
    }
}

#[test]
fn every_model_spec_parses_to_its_kind_and_loads_as_load_model_does() {
    use armdyn::ModelSpec;
    for name in armdyn::builtin::robots::ROBOTS.iter().map(|r| r.name).filter(|n| *n != "talos_left_arm") {
        assert_eq!(ModelSpec::parse(name).unwrap(), ModelSpec::Robot(name));
    }
    let cases = [
        ("puma560", ModelSpec::Puma560),
        ("random:5", ModelSpec::Random { joints: 5, seed: None, tree: false }),
        ("random-tree:4:9", ModelSpec::Random { joints: 4, seed: Some(9), tree: true }),
        ("planar3", ModelSpec::Planar(armdyn::builtin::PlanarParams::new(3))),
        ("a/b.Toml", ModelSpec::Toml("a/b.Toml".into())),
    ];
    for (text, spec) in cases {
        assert_eq!(ModelSpec::parse(text).unwrap(), spec, "{text}");
        if !matches!(spec, ModelSpec::Toml(_)) {
            let (a, b) = (spec.load().unwrap(), armdyn::load_model(text).unwrap());
            assert_eq!((a.name.as_str(), a.nv()), (b.name.as_str(), b.nv()), "{text}");
        }
    }
    // a random model without a seed takes the caller's
    let spec = ModelSpec::parse("random:6").unwrap();
    let seeded =
        |s| armdyn::testing::random_model(&armdyn::testing::RandomModelOptions::chain(6, s)).unwrap();
    assert_eq!(spec.load_with_seed(4).unwrap().joints()[2].axis, seeded(4).joints()[2].axis);
    assert_eq!(spec.load().unwrap().joints()[2].axis, seeded(1).joints()[2].axis);
    // the words of the errors are those of load_model
    for bad in ["random:x", "planar3:q=1", "puma561"] {
        assert_eq!(
            ModelSpec::parse(bad).unwrap_err().to_string(),
            armdyn::load_model(bad).unwrap_err().to_string()
        );
    }
}

/// A native TOML file with every joint of several degrees of freedom (a free-flyer root, a
/// spherical and a planar joint) reads into the model the builder makes from the same
/// description, bit for bit: the same sizes, kinds, indices and dynamics at random states.
#[test]
fn native_toml_multi_dof_kinds_round_trip_to_the_builder() {
    use armdyn::model::{Inertial, JointKind, JointSpec};
    use armdyn::spatial::{Mat3, Se3, Vec3};
    let text = r#"
name = "floating_tree"
[[link]]
name = "world"
[[link]]
name = "trunk"
mass = 5.0
com = [0.01, 0.0, 0.02]
inertia = [0.1, 0.2, 0.25]
[[link]]
name = "head"
mass = 1.0
com = [0.0, 0.0, 0.1]
inertia = [0.01, 0.01, 0.005]
[[link]]
name = "slider"
mass = 0.5
com = [0.05, 0.0, 0.0]
inertia = [0.002, 0.003, 0.004]
[[joint]]
name = "base"
type = "free-flyer"
parent = "world"
child = "trunk"
[[joint]]
name = "neck"
type = "spherical"
parent = "trunk"
child = "head"
origin = { xyz = [0.0, 0.0, 0.3], rpy = [0.1, 0.0, 0.0] }
[[joint]]
name = "table"
type = "planar"
parent = "trunk"
child = "slider"
origin = { xyz = [0.2, 0.0, 0.0] }
axis = [0.0, 0.0, 1.0]
"#;
    let from_toml = model_file::from_str(text, "floating_tree.toml").unwrap();
    let mut b = ModelBuilder::new("floating_tree");
    let inertial = |mass: f64, com: [f64; 3], i: [f64; 3]| Inertial {
        mass,
        com: Vec3::from(com),
        inertia: Mat3::from_diagonal(&Vec3::from(i)),
    };
    b.add_link("world", None);
    b.add_link("trunk", Some(inertial(5.0, [0.01, 0.0, 0.02], [0.1, 0.2, 0.25])));
    b.add_link("head", Some(inertial(1.0, [0.0, 0.0, 0.1], [0.01, 0.01, 0.005])));
    b.add_link("slider", Some(inertial(0.5, [0.05, 0.0, 0.0], [0.002, 0.003, 0.004])));
    b.add_joint(JointSpec::new("base", JointKind::FreeFlyer, "world", "trunk", Vec3::z()));
    b.add_joint(
        JointSpec::new("neck", JointKind::Spherical, "trunk", "head", Vec3::z())
            .origin(Se3::from_xyz_rpy([0.0, 0.0, 0.3], [0.1, 0.0, 0.0])),
    );
    b.add_joint(
        JointSpec::new("table", JointKind::Planar, "trunk", "slider", Vec3::z())
            .origin(Se3::from_xyz_rpy([0.2, 0.0, 0.0], [0.0, 0.0, 0.0])),
    );
    let built = b.build().unwrap();
    assert_eq!((from_toml.nq(), from_toml.nv()), (7 + 4 + 4, 6 + 3 + 3));
    assert_eq!((from_toml.nq(), from_toml.nv()), (built.nq(), built.nv()));
    for (a, b) in from_toml.joints().iter().zip(built.joints()) {
        assert_eq!((&a.name, a.kind, a.idx_q, a.idx_v), (&b.name, b.kind, b.idx_q, b.idx_v));
    }
    let mut rng = SplitMix64::new(5);
    let (mut da, mut db) = (Data::new(&from_toml), Data::new(&built));
    for _ in 0..5 {
        let q = armdyn::testing::random_configuration(&built, &mut rng);
        let v: Vec<f64> = (0..built.nv()).map(|_| rng.uniform(-1.0, 1.0)).collect();
        assert_eq!(crba(&from_toml, &mut da, &q).unwrap(), crba(&built, &mut db, &q).unwrap());
        assert_eq!(
            rnea(&from_toml, &mut da, &q, &v, &v, Friction::None).unwrap(),
            rnea(&built, &mut db, &q, &v, &v, Friction::None).unwrap()
        );
    }
    // and the same description through the loader's root option: a free-flyer added by
    // `load_with_root` under a TOML whose root link is the trunk is the file's own free-flyer
    let unrooted = text.replace("[[link]]\nname = \"world\"\n", "").replace(
        "[[joint]]\nname = \"base\"\ntype = \"free-flyer\"\nparent = \"world\"\nchild = \"trunk\"\n",
        "",
    );
    let dir = std::env::temp_dir().join(format!("armdyn-toml-root-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("tree.toml");
    std::fs::write(&path, unrooted).unwrap();
    let rooted = armdyn::spec::load_model_with_root(path.to_str().unwrap(), JointKind::FreeFlyer).unwrap();
    assert_eq!((rooted.nq(), rooted.nv()), (built.nq(), built.nv()));
    assert_eq!(rooted.joints()[0].kind, JointKind::FreeFlyer);
    let q = armdyn::testing::random_configuration(&built, &mut rng);
    let mut dr = Data::new(&rooted);
    assert_eq!(crba(&rooted, &mut dr, &q).unwrap(), crba(&built, &mut db, &q).unwrap());
    std::fs::remove_dir_all(&dir).ok();
    // an unknown kind names the new ones
    let err =
        model_file::from_str(&text.replace("\"spherical\"", "\"ball\""), "t.toml").unwrap_err().to_string();
    assert!(err.contains("spherical") && err.contains("free-flyer") && err.contains("planar"), "{err}");
}

/// `--root free-flyer` on every loader that can add one, the clear error on the others.
#[test]
fn a_free_flyer_root_is_added_by_every_loader_that_can() {
    use armdyn::model::JointKind;
    let ff = JointKind::FreeFlyer;
    for spec in ["ur5", "puma560", "planar2", &format!("{}/planar2.toml", models_dir())] {
        let fixed = load_model(spec).unwrap();
        let floating = armdyn::spec::load_model_with_root(spec, ff).unwrap();
        assert_eq!((floating.nq(), floating.nv()), (fixed.nq() + 7, fixed.nv() + 6), "{spec}");
        assert_eq!(floating.joints()[0].kind, ff, "{spec}");
        assert_eq!(floating.joints()[0].name, "root_joint", "{spec}");
    }
    let err = armdyn::spec::load_model_with_root("random:3", ff).unwrap_err().to_string();
    assert!(err.contains("random model") && err.contains("free-flyer"), "{err}");
    let solo = armdyn::spec::load_model_with_root("solo12", JointKind::Fixed).unwrap();
    assert_eq!(solo.nv(), 18);
}
