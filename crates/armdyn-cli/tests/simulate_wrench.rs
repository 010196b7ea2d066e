//! `armdyn simulate` on a floating body (a URDF `floating` joint: nq = 7, nv = 6) with an
//! external wrench: the coordinate columns, the acceleration the wrench gives, the wrench CSV,
//! and the errors of bad wrench arguments.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

mod common;
use common::read_csv;

/// A fresh folder holding `brick.urdf`.
fn temp_dir(name: &str) -> PathBuf {
    let dir = common::temp_dir(name);
    std::fs::write(dir.join("brick.urdf"), BRICK).unwrap();
    dir
}

/// A 2 kg brick on a floating joint `free`, a fixed link `tool` 0.3 m above its centre of mass.
const BRICK: &str = r#"<robot name="brick">
  <link name="world"/>
  <link name="body">
    <inertial><origin xyz="0 0 0"/><mass value="2"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/></inertial>
  </link>
  <link name="tool"/>
  <joint name="free" type="floating"><parent link="world"/><child link="body"/></joint>
  <joint name="mount" type="fixed"><parent link="body"/><child link="tool"/><origin xyz="0 0 0.3"/></joint>
</robot>"#;

fn armdyn(dir: &Path, args: &[&str]) -> Output {
    let base = ["simulate", "--model", "brick.urdf", "--integrator", "euler", "--friction", "none"];
    Command::new(env!("CARGO_BIN_EXE_armdyn")).args(base).args(args).current_dir(dir).output().unwrap()
}

/// A vertical 4 N at the tool (on the body's z axis: no moment about the centre of mass) lifts
/// the 2 kg brick against gravity: v_z(t) = (4/2 − 9.81) t exactly under Euler, no rotation; the
/// columns name every coordinate; the same wrench as a CSV series gives the same file.
#[test]
fn a_wrench_on_a_floating_body_from_the_command_line() {
    let dir = temp_dir("lift");
    let args = ["--duration", "0.01", "--dt", "0.001", "--wrench", "tool:0,0,4,0,0,0", "--out", "a"];
    let out = armdyn(&dir, &args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (header, rows) = read_csv(&dir.join("a.csv"));
    let coords = |p: &str, cs: &[&str]| cs.iter().map(|c| format!("{p}_free.{c}")).collect::<Vec<_>>();
    let mut expect = vec!["t".to_string()];
    expect.extend(coords("q", &["x", "y", "z", "qx", "qy", "qz", "qw"]));
    expect.extend(coords("qd", &["vx", "vy", "vz", "wx", "wy", "wz"]));
    expect.extend(coords("tau", &["fx", "fy", "fz", "nx", "ny", "nz"]));
    expect.extend(["kinetic_energy", "potential_energy", "energy"].map(String::from));
    assert_eq!(header, expect);
    assert_eq!(rows.len(), 11);
    let last = rows.last().unwrap();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let vz = last[col("qd_free.vz")];
    assert!((vz - (2.0 - 9.81) * 0.01).abs() < 1e-12, "v_z = {vz}");
    for c in ["qd_free.wx", "qd_free.wy", "qd_free.wz", "q_free.qx", "q_free.x"] {
        assert!(last[col(c)].abs() < 1e-15, "{c} = {}", last[col(c)]);
    }
    assert_eq!(last[col("q_free.qw")], 1.0);
    std::fs::write(dir.join("w.csv"), "t,fx,fy,fz,nx,ny,nz\n0,0,0,4,0,0,0\n5,0,0,4,0,0,0\n").unwrap();
    let args = ["--duration", "0.01", "--dt", "0.001", "--wrench-csv", "tool:w.csv", "--out", "b"];
    let out = armdyn(&dir, &args);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (a, b) = (
        std::fs::read_to_string(dir.join("a.csv")).unwrap(),
        std::fs::read_to_string(dir.join("b.csv")).unwrap(),
    );
    assert_eq!(a, b);
}

/// Bad wrench arguments fail with a message naming the culprit, and write no trajectory.
#[test]
fn bad_wrench_arguments_name_the_culprit() {
    let dir = temp_dir("bad");
    std::fs::write(dir.join("short.csv"), "t,fx,fy,fz,nx,ny\n0,1,2,3,4,5\n").unwrap();
    for (args, culprit) in [
        (&["--wrench", "nowhere:0,0,1,0,0,0"][..], "nowhere"),
        (&["--wrench", "world:0,0,1,0,0,0"][..], "fixed base"),
        (&["--wrench", "tool:1,2,3"][..], "six finite numbers"),
        (&["--wrench", "tool:1,2,3,4,5,nan"][..], "six finite numbers"),
        (&["--wrench", "tool"][..], "FRAME:VALUE"),
        (&["--wrench-csv", "tool:missing.csv"][..], "missing.csv"),
        (&["--wrench-csv", "tool:short.csv"][..], "nz"),
        (&["--wrench", "tool:0,0,1,0,0,0", "--wrench-csv", "tool:short.csv"][..], "cannot be used with"),
    ] {
        let mut all = vec!["--duration", "0.01", "--out", "bad"];
        all.extend(args);
        let out = armdyn(&dir, &all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains(culprit), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
    assert!(!dir.join("bad.csv").exists());
}
