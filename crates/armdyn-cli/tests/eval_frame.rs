//! `armdyn eval --frame NAME [--reference ...] [--hessian]`: the task-space keys, in order and
//! present by input, against Pinocchio's task-space data through the binary (linear-first
//! 6-vectors, rows, the placement's rotation rows, Λ or `null` with `osim_sigma_min`), and the
//! errors.

use serde_json::Value;
use std::io::Write;
use std::process::{Command, Stdio};

#[path = "../../armdyn/tests/common/json.rs"]
mod json;
use json::numbers;

const BIN: &str = env!("CARGO_BIN_EXE_armdyn");

fn data_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../armdyn/tests/data/pinocchio-taskspace")
}

fn robot_dir() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../armdyn/robots")
}

/// Runs `armdyn eval` with `args` on `stdin`: (status, stdout, stderr).
fn eval(args: &[&str], stdin: &str) -> (bool, String, String) {
    let mut child = Command::new(BIN)
        .arg("eval")
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child.stdin.take().unwrap().write_all(stdin.as_bytes()).unwrap();
    let out = child.wait_with_output().unwrap();
    (out.status.success(), String::from_utf8(out.stdout).unwrap(), String::from_utf8(out.stderr).unwrap())
}

/// The keys `--frame NAME --hessian` adds after the contract's, in their order.
const FRAME_KEYS: [&str; 10] = [
    "frame_placement",
    "frame_jacobian",
    "frame_velocity",
    "frame_acceleration",
    "frame_classical_acceleration",
    "frame_jacobian_dot",
    "frame_bias_acceleration",
    "osim_inertia",
    "osim_inertia_inverse",
    "kinematic_hessian",
];

fn assert_close(got: &Value, want: &Value, what: &str) {
    let (g, w) = (numbers(got), numbers(want));
    assert_eq!(g.len(), w.len(), "{what}: {got} vs {want}");
    let scale = w.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(1e-300);
    for (k, (a, b)) in g.iter().zip(&w).enumerate() {
        assert!((a - b).abs() <= 1e-9 * scale, "{what}[{k}]: armdyn {a:e}, Pinocchio {b:e}");
    }
}

#[test]
fn the_frame_keys_follow_the_contract_in_order() {
    let line = r#"{"q": [0.1, -0.6, 0.2, -2.2, 0.1, 1.7, 0.8], "qd": [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7], "qdd": [1, 0, 0, 0, 0, 0, 1]}"#;
    let input = format!("{line}\n{}\n", r#"{"q": [0.1, -0.6, 0.2, -2.2, 0.1, 1.7, 0.8]}"#);
    let (ok, out, err) = eval(&["--model", "panda", "--frame", "panda_hand_tcp", "--hessian"], &input);
    assert!(ok, "{err}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 2);
    // the keys' order in the text (serde_json's map would sort them)
    let order = |l: &str, keys: &[&str]| {
        let at: Vec<Option<usize>> = keys.iter().map(|k| l.find(&format!("\"{k}\":"))).collect();
        assert!(at.iter().all(Option::is_some), "{keys:?} in {l}");
        assert!(at.windows(2).all(|w| w[0] < w[1]), "{keys:?} out of order in {l}");
        assert!(l.find("\"potential_energy\":") < at[0], "the frame keys come after the contract's");
    };
    order(lines[0], &FRAME_KEYS);
    assert!(!lines[0].contains("osim_sigma_min"), "Λ is not refused here");
    // without qdd: no accelerations (they need q̈); the rest stays
    let without: Vec<&str> = FRAME_KEYS
        .iter()
        .copied()
        .filter(|k| !k.starts_with("frame_acc") && !k.starts_with("frame_classical"))
        .collect();
    order(lines[1], &without);
    assert!(!lines[1].contains("frame_acceleration") && !lines[1].contains("frame_classical_acceleration"));
    // shapes
    let v: Value = serde_json::from_str(lines[0]).unwrap();
    assert_eq!(v["frame_jacobian"].as_array().unwrap().len(), 6);
    assert_eq!(v["frame_jacobian"][0].as_array().unwrap().len(), 7);
    assert_eq!(v["osim_inertia"].as_array().unwrap().len(), 6);
    let h = &v["kinematic_hessian"];
    assert_eq!(
        (h.as_array().unwrap().len(), h[0].as_array().unwrap().len(), h[0][0].as_array().unwrap().len()),
        (6, 7, 7)
    );
    assert_eq!(v["frame_placement"]["rotation"].as_array().unwrap().len(), 3);
    // no Hessian unless asked for
    let (_, out, _) = eval(&["--model", "panda", "--frame", "panda_hand_tcp"], &input);
    assert!(!out.contains("kinematic_hessian"));
}

/// `--only` selects among the contract's keys; the frame's keys come whatever it selects, the
/// same bits as without it.
#[test]
fn only_keeps_the_frame_keys() {
    let input = r#"{"q": [0.1, -1.2, 1.4, -0.6, 1.2, 0.3], "qd": [0.5, 0.1, -0.2, 0.3, 0.0, 0.4], "qdd": [1, 0, 0, 0, 0, 1]}"#;
    let args = ["--model", "ur5", "--frame", "tool0"];
    let (ok, all, err) = eval(&args, input);
    assert!(ok, "{err}");
    let (ok, only, err) = eval(&[&args[..], &["--only", "g,tau"]].concat(), input);
    assert!(ok, "{err}");
    let (all, only): (Value, Value) =
        (serde_json::from_str(&all).unwrap(), serde_json::from_str(&only).unwrap());
    let keys: Vec<&str> = only.as_object().unwrap().keys().map(String::as_str).collect();
    // every frame key but the Hessian (not asked for)
    let mut want = [&["g", "tau"][..], &FRAME_KEYS[..9]].concat();
    let mut sorted = keys.clone();
    sorted.sort_unstable();
    want.sort_unstable();
    assert_eq!(sorted, want);
    // (g and tau by their own algorithms under --only, so their last bits may differ)
    for k in keys.iter().filter(|k| k.starts_with("frame_") || k.starts_with("osim_")) {
        assert_eq!(only[k], all[k], "{k}");
    }
}

#[test]
fn the_frame_keys_agree_with_pinocchio_through_the_binary() {
    let index: Value =
        serde_json::from_str(&std::fs::read_to_string(data_dir().join("index.json")).unwrap()).unwrap();
    let mut compared = 0;
    for entry in index["robots"].as_array().unwrap() {
        let json: Value = serde_json::from_str(
            &std::fs::read_to_string(data_dir().join(entry["file"].as_str().unwrap())).unwrap(),
        )
        .unwrap();
        let urdf_file = entry["urdf_file"].as_str().unwrap().trim_start_matches("urdf/");
        let urdf = robot_dir().join(urdf_file);
        let frame = json["frame"]["name"].as_str().unwrap();
        // serial chains in base-to-tip order (as armdyn's joint order), so the JSON's vectors are
        // armdyn's
        let cases = json["cases"].as_array().unwrap();
        let input: String = cases
            .iter()
            .take(4)
            .map(|c| format!("{{\"q\": {}, \"qd\": {}, \"qdd\": {}}}\n", c["q_angle"], c["v"], c["a"]))
            .collect();
        for (key, reference) in
            [("LOCAL", "local"), ("WORLD", "world"), ("LOCAL_WORLD_ALIGNED", "local_world_aligned")]
        {
            let args = ["--model", urdf.to_str().unwrap(), "--frame", frame, "--reference", reference];
            let (ok, out, err) = eval(&args, &input);
            assert!(ok, "{}: {err}", entry["robot"]);
            for (c, line) in out.lines().enumerate() {
                let v: Value = serde_json::from_str(line).unwrap();
                let case = &cases[c];
                let what = |k: &str| format!("{} case {c} {k} {key}", entry["robot"]);
                assert_close(&v["frame_jacobian"], &case["jacobian"][key], &what("jacobian"));
                assert_close(&v["frame_velocity"], &case["velocity"][key], &what("velocity"));
                assert_close(&v["frame_acceleration"], &case["acceleration"][key], &what("acceleration"));
                assert_close(
                    &v["frame_jacobian_dot"],
                    &case["jacobian_time_variation"][key],
                    &what("jacobian_dot"),
                );
                if !case["classical_acceleration"][key].is_null() {
                    assert_close(
                        &v["frame_classical_acceleration"],
                        &case["classical_acceleration"][key],
                        &what("classical"),
                    );
                }
                assert_close(&v["frame_placement"]["rotation"], &case["oMf"]["rotation"], &what("rotation"));
                assert_close(
                    &v["frame_placement"]["translation"],
                    &case["oMf"]["translation"],
                    &what("translation"),
                );
                if key == "LOCAL_WORLD_ALIGNED" {
                    assert_close(&v["osim_inertia_inverse"], &case["Lambda_inv"], &what("Lambda_inv"));
                    match &case["Lambda"] {
                        Value::Null => {
                            assert!(v["osim_inertia"].is_null(), "{}", what("Lambda"));
                            let sigma = v["osim_sigma_min"].as_f64().expect("osim_sigma_min when refused");
                            assert!(sigma <= 1e-3, "{}: σ_min {sigma}", what("Lambda"));
                        }
                        lambda => {
                            assert_close(&v["osim_inertia"], lambda, &what("Lambda"));
                            assert!(v.get("osim_sigma_min").is_none());
                        }
                    }
                }
                compared += 1;
            }
        }
    }
    assert_eq!(compared, 10 * 4 * 3);
}

#[test]
fn frame_errors_are_named() {
    let (ok, _, err) = eval(&["--model", "ur5", "--frame", "elbow"], "");
    assert!(!ok);
    assert!(
        err.contains("no frame or joint named 'elbow'")
            && err.contains("tool0")
            && err.contains("wrist_3_joint"),
        "{err}"
    );
    for flag in [&["--reference", "world"][..], &["--hessian"][..]] {
        let (ok, _, err) = eval(&[&["--model", "ur5"], flag].concat(), "");
        assert!(!ok && err.contains("--frame"), "{flag:?}: {err}");
    }
    let (ok, _, err) = eval(&["--model", "ur5", "--frame", "tool0", "--reference", "body"], "");
    assert!(!ok && err.contains("local_world_aligned"), "{err}");
    // the other spelling of the default
    let (ok, _, err) =
        eval(&["--model", "ur5", "--frame", "tool0", "--reference", "local-world-aligned"], "");
    assert!(ok, "{err}");
    // a bad line is still named by its line
    let (ok, out, err) =
        eval(&["--model", "ur5", "--frame", "tool0"], "{\"q\": [0, 0, 0, 0, 0, 0]}\n{\"q\": [0, 0]}\n");
    assert!(!ok && out.lines().count() == 1 && err.contains("line 2: q has length 2"), "{err}");
}
