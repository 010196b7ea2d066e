//! The CLI on MJCF models: `info` shows actuators, springs, gravity compensation and keyframes;
//! `eval` reports the passive terms under their own keys, equal to MuJoCo's; `simulate` takes
//! `--keyframe` and `--controller actuators`, and refuses what does not fit.

use std::io::Write;
use std::process::{Command, Stdio};

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../armdyn/tests/data/mujoco");

fn armdyn(args: &[&str], dir: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_armdyn")).args(args).current_dir(dir).output().expect("run armdyn")
}

fn everything() -> String {
    format!("{DATA}/synthetic/everything.xml")
}

#[test]
fn info_shows_actuators_springs_gravity_compensation_and_keyframes() {
    let out = armdyn(&["info", "--model", &everything()], &std::env::temp_dir());
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    for section in
        ["actuators (force", "joint springs", "gravity compensation", "keyframes", "<equality><joint>"]
    {
        assert!(text.contains(section), "no '{section}' in\n{text}");
    }
    let out = armdyn(&["info", "--model", &everything(), "--json"], &std::env::temp_dir());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["actuators"].as_array().unwrap().len(), 4);
    assert_eq!(v["keyframes"][0]["name"], "home");
    assert_eq!(v["springs"].as_array().unwrap().len(), 4);
}

#[test]
fn eval_reports_spring_and_gravity_compensation_torques_as_mujoco_does() {
    let reference: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(format!("{DATA}/everything.json")).unwrap()).unwrap();
    let state = &reference["states"][0];
    let mut child = Command::new(env!("CARGO_BIN_EXE_armdyn"))
        .args(["eval", "--model", &everything(), "--friction", "viscous"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let line = serde_json::json!({"q": state["q"], "qd": state["v"], "qdd": state["a"]});
    writeln!(child.stdin.take().unwrap(), "{line}").unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for (key, reference_key) in
        [("spring_torque", "spring"), ("gravcomp_torque", "gravcomp"), ("tau", "inverse")]
    {
        let got: Vec<f64> = v[key].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        let want: Vec<f64> =
            state[reference_key].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() <= 1e-9 * w.abs().max(1.0), "{key}: {got:?} vs MuJoCo {want:?}");
        }
    }
    assert!(v["spring_energy"].as_f64().unwrap() > 0.0);
}

#[test]
fn simulate_refuses_actuators_a_model_lacks_and_keyframes_it_does_not_have() {
    let dir = std::env::temp_dir();
    let out =
        armdyn(&["simulate", "--model", "panda", "--controller", "actuators", "--duration", "0.01"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("the model has no actuators"));
    let out =
        armdyn(&["simulate", "--model", &everything(), "--keyframe", "away", "--duration", "0.01"], &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no such keyframe (its keyframes: home)"));
    let out = armdyn(
        &[
            "simulate",
            "--model",
            &everything(),
            "--controller",
            "actuators",
            "--ctrl",
            "1,2",
            "--duration",
            "0.01",
        ],
        &dir,
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("--ctrl has 2 values, but the model has 4 actuators")
    );
}

#[test]
fn simulate_runs_the_actuators_from_a_keyframe_and_a_control_file() {
    let dir = std::env::temp_dir().join(format!("armdyn-mjcf-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("ctrl.csv"), "t,ctrl_a1,ctrl_a2,ctrl_a3,ctrl_a4\n0,0,0,0,0\n0.1,0.5,0.1,0.2,0\n")
        .unwrap();
    let model = everything();
    let args = [
        "simulate",
        "--model",
        &model,
        "--keyframe",
        "home",
        "--controller",
        "actuators",
        "--duration",
        "0.2",
    ];
    let out = armdyn(&[&args[..], &["--ctrl-file", "ctrl.csv", "--out", "run"]].concat(), &dir);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let csv = std::fs::read_to_string(dir.join("run.csv")).unwrap();
    let first = csv.lines().nth(1).unwrap();
    assert!(first.starts_with("0,0,0.1,0,0.2,"), "starts at the keyframe: {first}");
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("balance error"), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}
