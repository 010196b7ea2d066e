//! What the viewer tests share (`view.rs`, `browser.rs`) beside `common`: running the binary, a
//! robot with visual meshes of every kind written into a folder laid out as a ROS package.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Runs `armdyn ARGS` in `dir`.
pub fn armdyn(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armdyn")).args(args).current_dir(dir).output().unwrap()
}

pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A binary STL of a box centred on the origin (12 triangles).
pub fn box_stl(half: [f32; 3]) -> Vec<u8> {
    let [x, y, z] = half;
    let c = |i: usize| {
        [if i & 1 == 0 { -x } else { x }, if i & 2 == 0 { -y } else { y }, if i & 4 == 0 { -z } else { z }]
    };
    let faces = [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]];
    let mut out = vec![b' '; 80];
    out[..20].copy_from_slice(b"armdyn test box     ");
    out.extend_from_slice(&12u32.to_le_bytes());
    for f in faces {
        for t in [[f[0], f[1], f[2]], [f[0], f[2], f[3]]] {
            out.extend_from_slice(&[0u8; 12]);
            for i in t {
                for v in c(i) {
                    out.extend_from_slice(&v.to_le_bytes());
                }
            }
            out.extend_from_slice(&[0, 0]);
        }
    }
    out
}

/// An ASCII STL of a tetrahedron of edge `s` with a corner at the origin.
pub fn tetra_stl(s: f32) -> String {
    let p = [[0.0, 0.0, 0.0], [s, 0.0, 0.0], [0.0, s, 0.0], [0.0, 0.0, s]];
    let mut out = String::from("solid tetra\n");
    for t in [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]] {
        out.push_str(" facet normal 0 0 0\n  outer loop\n");
        for i in t {
            out.push_str(&format!("   vertex {} {} {}\n", p[i][0], p[i][1], p[i][2]));
        }
        out.push_str("  endloop\n endfacet\n");
    }
    out.push_str("endsolid tetra\n");
    out
}

/// An OBJ of a square plate of half-width `h` and thickness `t` (quads: fanned by the reader).
pub fn plate_obj(h: f32, t: f32) -> String {
    let mut out = String::from("# a plate\no plate\n");
    for z in [0.0, t] {
        for (x, y) in [(-h, -h), (h, -h), (h, h), (-h, h)] {
            out.push_str(&format!("v {x} {y} {z}\n"));
        }
    }
    out.push_str("vn 0 0 1\nf 1//1 4//1 3//1 2//1\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n");
    out
}

/// The URDF of `meshbot`: three moving joints (revolute, revolute, prismatic) and a fixed tool;
/// visuals of every kind: an OBJ on the base (relative name), a binary STL on link 1
/// (`package://`), an ASCII STL on link 2 (`file://` absolute), primitives, one mesh that is
/// missing and one DAE.
pub fn meshbot_urdf(package: &Path) -> String {
    let tetra = package.join("meshes/link2.stl");
    format!(
        r#"<robot name="meshbot">
  <material name="blue"><color rgba="0.2 0.4 0.8 1"/></material>
  <link name="base">
    <visual><geometry><mesh filename="../meshes/base.obj"/></geometry><material name="grey"><color rgba="0.5 0.5 0.5 1"/></material></visual>
  </link>
  <link name="link1">
    <inertial><origin xyz="0 0 0.2"/><mass value="3"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.005"/></inertial>
    <visual><origin xyz="0 0 0.2"/><geometry><mesh filename="package://meshbot/meshes/link1.stl" scale="1 1 1"/></geometry><material name="blue"/></visual>
    <visual><origin xyz="0 0 0.42"/><geometry><cylinder radius="0.05" length="0.06"/></geometry></visual>
  </link>
  <link name="link2">
    <inertial><origin xyz="0.15 0 0"/><mass value="2"/><inertia ixx="0.002" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
    <visual><geometry><mesh filename="file://{tetra}" scale="0.3 0.3 0.3"/></geometry><material name="orange"><color rgba="1 0.5 0.1 1"/></material></visual>
    <visual><geometry><mesh filename="package://meshbot/meshes/missing.stl"/></geometry></visual>
  </link>
  <link name="link3">
    <inertial><origin xyz="0.1 0 0"/><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <visual><origin xyz="0.1 0 0" rpy="0 1.5707963 0"/><geometry><capsule radius="0.02" length="0.16"/></geometry></visual>
    <visual><geometry><mesh filename="package://meshbot/meshes/gripper.dae"/></geometry></visual>
  </link>
  <link name="tool">
    <visual><geometry><sphere radius="0.03"/></geometry><material name="blue"/></visual>
  </link>
  <joint name="turn" type="revolute"><parent link="base"/><child link="link1"/><origin xyz="0 0 0.05"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="50" velocity="2"/></joint>
  <joint name="lift" type="revolute"><parent link="link1"/><child link="link2"/><origin xyz="0 0 0.45"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="50" velocity="2"/></joint>
  <joint name="slide" type="prismatic"><parent link="link2"/><child link="link3"/><origin xyz="0.3 0 0"/><axis xyz="1 0 0"/><limit lower="-0.05" upper="0.15" effort="50" velocity="1"/></joint>
  <joint name="tool_mount" type="fixed"><parent link="link3"/><child link="tool"/><origin xyz="0.2 0 0"/></joint>
</robot>
"#,
        tetra = tetra.display()
    )
}

/// Writes `meshbot` into `dir/meshbot/` as a ROS package (`urdf/meshbot.urdf`, `meshes/…`);
/// returns the URDF's path.
pub fn write_meshbot(dir: &Path) -> PathBuf {
    let package = dir.join("meshbot");
    std::fs::create_dir_all(package.join("urdf")).unwrap();
    std::fs::create_dir_all(package.join("meshes")).unwrap();
    std::fs::write(package.join("meshes/base.obj"), plate_obj(0.12, 0.02)).unwrap();
    std::fs::write(package.join("meshes/link1.stl"), box_stl([0.04, 0.04, 0.2])).unwrap();
    std::fs::write(package.join("meshes/link2.stl"), tetra_stl(1.0)).unwrap();
    std::fs::write(package.join("meshes/gripper.dae"), "<COLLADA/>").unwrap();
    let urdf = package.join("urdf/meshbot.urdf");
    std::fs::write(&urdf, meshbot_urdf(&package)).unwrap();
    urdf
}

/// The data a page embeds (the JSON of its `armdyn-data` script).
pub fn page_data(html: &str) -> serde_json::Value {
    let start = html.find(r#"<script id="armdyn-data" type="application/json">"#).expect("no data script");
    let rest = &html[start..];
    let open = rest.find('>').unwrap() + 1;
    let close = rest.find("</script>").unwrap();
    serde_json::from_str(&rest[open..close]).expect("the page data is JSON")
}

/// Decodes standard base64.
pub fn base64(text: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    };
    let mut out = Vec::new();
    for chunk in text.as_bytes().chunks(4) {
        let n = chunk.iter().take_while(|&&c| c != b'=').count();
        let mut acc = 0u32;
        for (k, &c) in chunk[..n].iter().enumerate() {
            acc |= u32::from(value(c)) << (18 - 6 * k);
        }
        out.extend_from_slice(&acc.to_be_bytes()[1..n]);
    }
    out
}

/// A base64 text of little-endian f32 values.
pub fn f32s(v: &serde_json::Value) -> Vec<f32> {
    base64(v.as_str().unwrap()).chunks(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect()
}

/// A base64 text of little-endian f64 values.
pub fn f64s(v: &serde_json::Value) -> Vec<f64> {
    base64(v.as_str().unwrap()).chunks(8).map(|b| f64::from_le_bytes(b.try_into().unwrap())).collect()
}
