//! `armdyn view` and `armdyn simulate --html` end to end, without a browser (`browser.rs` opens
//! the pages): the pages' names and sizes, the data they embed (the library's forward kinematics
//! of the trajectory's samples), the meshes they read, and every bad input as one error line that
//! leaves no page behind.

mod common;
mod viewer_common;

use armdyn::{forward_kinematics, frame_placement, joint_placement, Data};
use common::{read_csv, temp_dir};
use std::path::Path;
use viewer_common::*;

/// The bodies' poses a page embeds are the library's forward kinematics of the samples it shows,
/// which are samples of the CSV (f32 in the page).
fn check_poses_against_csv(model: &armdyn::Model, data: &serde_json::Value, csv: &Path) {
    let (_, rows) = read_csv(csv);
    let n = model.nv();
    let times = f64s(&data["frames"]["t"]);
    let poses = f32s(&data["frames"]["bodies"]);
    let tips = f32s(&data["frames"]["tip"]);
    let ee = model.frame_index(data["scene"]["end_effector"]["frame"].as_str().unwrap()).unwrap();
    assert_eq!(poses.len(), times.len() * n * 7);
    let mut d = Data::new(model);
    for (k, t) in times.iter().enumerate() {
        let row =
            rows.iter().find(|r| r[0] == *t).unwrap_or_else(|| panic!("t = {t} is not a sample of the CSV"));
        forward_kinematics(model, &mut d, &row[1..1 + n]).unwrap();
        for i in 0..n {
            let p = joint_placement(model, &d, i).unwrap().trans;
            for c in 0..3 {
                assert!((f64::from(poses[(k * n + i) * 7 + c]) - p[c]).abs() < 1e-6, "sample {k}, body {i}");
            }
        }
        let tip = frame_placement(model, &d, ee).unwrap().trans;
        for c in 0..3 {
            assert!((f64::from(tips[3 * k + c]) - tip[c]).abs() < 1e-6, "sample {k}: end effector");
        }
    }
    assert_eq!(times.first(), Some(&0.0));
    assert_eq!(times.last(), rows.last().map(|r| &r[0]), "the last sample is shown");
}

#[test]
fn a_ten_second_panda_run_at_1_khz_gives_a_page_under_2_mb() {
    let dir = temp_dir("panda10");
    let out = armdyn(&dir, &["simulate", "--model", "panda", "--duration", "10", "--html"]);
    let stdout = text(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", text(&out.stderr));
    assert!(stdout.contains("wrote panda.html (3-D view: "), "{stdout}");
    let (_, rows) = read_csv(&dir.join("panda.csv"));
    assert_eq!(rows.len(), 10_001, "the CSV keeps every sample");
    let html = std::fs::read_to_string(dir.join("panda.html")).unwrap();
    assert!(html.len() < 2_000_000, "the page is {} bytes", html.len());
    let data = page_data(&html);
    let shown = data["frames"]["count"].as_u64().unwrap();
    assert!((500..=1001).contains(&shown), "{shown} samples shown");
    assert_eq!(data["frames"]["samples"], 10_001);
    assert_eq!(data["scene"]["bodies"].as_array().unwrap().len(), 7);
    let series: Vec<&str> =
        data["series"].as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(series, ["q", "qd", "tau", "energy"]);
    let model = armdyn::load_model("panda").unwrap();
    check_poses_against_csv(&model, &data, &dir.join("panda.csv"));
    // the built-in Panda's visuals are DAE meshes, which are not read: the page says so
    assert!(text(&out.stderr).contains("note: 11 visual meshes are not drawn"), "{}", text(&out.stderr));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn view_of_a_saved_trajectory_is_the_page_of_its_run() {
    let dir = temp_dir("trajectory");
    assert!(armdyn(&dir, &["simulate", "--model", "ur5", "--duration", "2", "--out", "run"])
        .status
        .success());
    let out = armdyn(&dir, &["view", "--model", "ur5", "--trajectory", "run.csv"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(
        text(&out.stdout).lines().next().unwrap().split(" (").next().unwrap(),
        "wrote run.html",
        "beside the trajectory, named for it"
    );
    let data = page_data(&std::fs::read_to_string(dir.join("run.html")).unwrap());
    assert_eq!(data["frames"]["samples"], 2001);
    check_poses_against_csv(&armdyn::load_model("ur5").unwrap(), &data, &dir.join("run.csv"));

    // a CSV of only t and q: no plots but the angles
    let (header, rows) = read_csv(&dir.join("run.csv"));
    let mut short = header[..7].join(",") + "\n";
    for r in rows.iter().take(50) {
        short += &(r[..7].iter().map(|x| x.to_string()).collect::<Vec<_>>().join(",") + "\n");
    }
    std::fs::write(dir.join("q_only.csv"), short).unwrap();
    let out = armdyn(&dir, &["view", "--model", "ur5", "--trajectory", "q_only.csv", "-o", "q.html"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let data = page_data(&std::fs::read_to_string(dir.join("q.html")).unwrap());
    assert_eq!(data["series"].as_array().unwrap().len(), 1);
    assert_eq!(data["series"][0]["name"], "q");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn pages_are_named_as_simulates_outputs() {
    let dir = temp_dir("names");
    let out = armdyn(&dir, &["simulate", "--duration", "0.5", "--out", "run1", "--html"]);
    assert!(
        text(&out.stdout).contains("wrote run1.html (3-D view: 501 of 501 samples, "),
        "{}",
        text(&out.stdout)
    );
    std::fs::create_dir(dir.join("pages")).unwrap();
    let out = armdyn(&dir, &["simulate", "--duration", "0.5", "--html", "pages/p.html"]);
    assert!(out.status.success() && dir.join("pages/p.html").is_file(), "{}", text(&out.stderr));
    let out = armdyn(&dir, &["view", "--model", "panda", "--q", "0,0,0,-1.5,0,1.5,0.7"]);
    assert!(
        text(&out.stdout).starts_with("wrote panda.html (3-D view: one configuration, "),
        "{}",
        text(&out.stdout)
    );
    let data = page_data(&std::fs::read_to_string(dir.join("panda.html")).unwrap());
    assert_eq!(
        (data["frames"]["count"].as_u64(), data["series"].as_array().map(Vec::len)),
        (Some(1), Some(0))
    );
    // without --q: q = 0, or the nearest limit (the Panda's joint 4 stops at -0.0698)
    assert!(armdyn(&dir, &["view", "--model", "panda", "-o", "rest.html"]).status.success());
    let data = page_data(&std::fs::read_to_string(dir.join("rest.html")).unwrap());
    let model = armdyn::load_model("panda").unwrap();
    let mut q = vec![0.0; 7];
    q[3] = model.joints()[3].limits.upper.unwrap();
    let mut d = Data::new(&model);
    forward_kinematics(&model, &mut d, &q).unwrap();
    let p = f32s(&data["frames"]["bodies"]);
    let x = joint_placement(&model, &d, 6).unwrap().trans;
    assert!((0..3).all(|c| (f64::from(p[6 * 7 + c]) - x[c]).abs() < 1e-6));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn meshes_of_every_kind_are_read_and_the_rest_is_noted() {
    let dir = temp_dir("meshes");
    let urdf = write_meshbot(&dir);
    let out = armdyn(&dir, &["view", "--model", urdf.to_str().unwrap(), "--q", "0.4,0.3,0.05"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stderr = text(&out.stderr);
    let notes: Vec<&str> = stderr.lines().collect();
    assert_eq!(notes.len(), 2, "{stderr}");
    assert!(notes[0].starts_with("note: 1 visual mesh is not drawn (e.g. 'package://meshbot/meshes/gripper.dae'): only STL and OBJ files are read"), "{stderr}");
    assert!(
        notes[1].starts_with(
            "note: 1 visual mesh was not found (e.g. 'package://meshbot/meshes/missing.stl', looked for at "
        ),
        "{stderr}"
    );
    let data = page_data(&std::fs::read_to_string(dir.join("meshbot.html")).unwrap());
    let meshes: Vec<(String, u64)> = data["scene"]["meshes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| (m["file"].as_str().unwrap().to_string(), m["triangles"].as_u64().unwrap()))
        .collect();
    assert_eq!(meshes, [("base.obj".to_string(), 12), ("link1.stl".into(), 12), ("link2.stl".into(), 4)]);
    let kinds = |b: &serde_json::Value| -> Vec<String> {
        b["shapes"].as_array().unwrap().iter().map(|s| s["kind"].as_str().unwrap().to_string()).collect()
    };
    assert_eq!(kinds(&data["scene"]["base"]), ["mesh"]);
    let bodies = data["scene"]["bodies"].as_array().unwrap();
    assert_eq!(
        bodies.iter().map(kinds).collect::<Vec<_>>(),
        [vec!["mesh", "cylinder"], vec!["mesh"], vec!["capsule", "sphere"]]
    );
    assert_eq!(
        bodies[0]["shapes"][0]["color"],
        serde_json::json!([0.2, 0.4, 0.8, 1.0]),
        "the robot-level material"
    );
    assert_eq!(data["scene"]["end_effector"]["frame"], "tool");
    assert_eq!(data["notes"], serde_json::Value::Null, "the notes are the scene's");
    assert_eq!(data["scene"]["notes"].as_array().unwrap().len(), 2);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// One line, exit status `code`, and no page written (an older page left as it was).
fn fails(dir: &Path, args: &[&str], code: i32, message: &str) {
    std::fs::write(dir.join("old.html"), "old").unwrap();
    let out = armdyn(dir, args);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "{args:?}: {stderr}");
    assert_eq!(stderr.lines().count(), 1, "{args:?}: one line: {stderr}");
    assert!(stderr.starts_with(message), "{args:?}:\n{stderr}\ndoes not start with\n{message}");
    assert!(!stderr.contains("panicked"));
    let pages: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".html") || n.ends_with(".tmp"))
        .collect();
    assert_eq!(pages, ["old.html"], "{args:?}: no page (nor a temporary file) was left");
    assert_eq!(std::fs::read_to_string(dir.join("old.html")).unwrap(), "old");
}

#[test]
fn bad_input_is_one_error_line_and_no_page() {
    let dir = temp_dir("errors");
    assert!(armdyn(&dir, &["simulate", "--duration", "0.2", "--out", "planar"]).status.success());
    fails(
        &dir,
        &["view", "--model", "panda", "--q", "0.1,0.2,0.3", "-o", "old.html"],
        2,
        "error: --q has 3 values, but the model has 7 joints (panda_joint1, panda_joint2,",
    );
    fails(
        &dir,
        &["view", "--model", "planar2", "--q", "0.1,nan"],
        2,
        "error: --q: value NaN for joint 'joint2' is not finite",
    );
    fails(
        &dir,
        &["view", "--model", "panda", "--trajectory", "planar.csv", "-o", "old.html"],
        1,
        "error: reading a trajectory of model 'panda': planar.csv:1: no column q_panda_joint1 for joint 'panda_joint1'; expected the header t,q_panda_joint1,q_panda_joint2,",
    );
    let csv = std::fs::read_to_string(dir.join("planar.csv")).unwrap();
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    lines[4] = lines[4].replacen(",0,", ",zero,", 1);
    std::fs::write(dir.join("bad.csv"), lines.join("\n")).unwrap();
    fails(
        &dir,
        &["view", "--trajectory", "bad.csv", "-o", "old.html"],
        1,
        "error: reading a trajectory of model 'planar2': bad.csv:5: column 'tau_joint1': 'zero' is not a finite number",
    );
    std::fs::write(dir.join("back.csv"), [lines[0].clone(), lines[2].clone(), lines[1].clone()].join("\n"))
        .unwrap();
    fails(
        &dir,
        &["view", "--trajectory", "back.csv", "-o", "old.html"],
        1,
        "error: reading a trajectory of model 'planar2': back.csv:3: time 0 is not after the previous time 0.001",
    );
    std::fs::write(dir.join("ragged.csv"), [lines[0].clone(), lines[1].clone(), "0.5,1".into()].join("\n"))
        .unwrap();
    fails(
        &dir,
        &["view", "--trajectory", "ragged.csv", "-o", "old.html"],
        1,
        "error: reading a trajectory of model 'planar2': ragged.csv:3: 2 fields, but the header has 10",
    );
    std::fs::write(dir.join("header.csv"), &lines[0]).unwrap();
    fails(&dir, &["view", "--trajectory", "header.csv", "-o", "old.html"], 1, "error: reading a trajectory of model 'planar2': header.csv:1: the file has a header but no data rows");
    fails(
        &dir,
        &["view", "--trajectory", "none.csv"],
        1,
        "error: reading a trajectory of model 'planar2': cannot read 'none.csv'",
    );
    fails(&dir, &["view", "--max-frames", "0"], 2, "error: --max-frames = 0 must be in 1..=100000");
    fails(
        &dir,
        &["view", "--trajectory", "planar.csv", "--q", "1,2"],
        2,
        "error: the argument '--trajectory <TRAJECTORY>' cannot be used with '--q <Q>'",
    );
    fails(
        &dir,
        &["view", "-o", "no/such/folder/p.html"],
        1,
        "error: cannot write 'no/such/folder/p.html': No such file or directory",
    );
    fails(
        &dir,
        &["simulate", "--duration", "0.1", "--html", "no/p.html"],
        1,
        "error: cannot write 'no/p.html'",
    );

    // a mesh file that is there but broken
    let urdf = write_meshbot(&dir);
    let stl = urdf.parent().unwrap().join("../meshes/link1.stl");
    let bytes = std::fs::read(&stl).unwrap();
    std::fs::write(&stl, &bytes[..300]).unwrap();
    fails(
        &dir,
        &["view", "--model", urdf.to_str().unwrap(), "-o", "old.html"],
        1,
        &format!("error: mesh '{}' of link 'link1': 300 bytes: not a binary STL (its header announces 12 triangles, 684 bytes) nor an ASCII one", dir.join("meshbot/meshes/link1.stl").display()),
    );
    std::fs::write(urdf.parent().unwrap().join("../meshes/base.obj"), "v 0 0 0\nf 1 2 3\n").unwrap();
    std::fs::write(&stl, &bytes).unwrap();
    fails(&dir, &["view", "--model", urdf.to_str().unwrap(), "-o", "old.html"], 1, "error: mesh '");
    std::fs::remove_dir_all(&dir).unwrap();
}
