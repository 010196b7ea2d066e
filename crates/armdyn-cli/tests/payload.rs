//! `armdyn identify --payload` end to end (issue #33): a UR5 carrying a tool
//! (`examples/ur5_tool.urdf`) records a log along the payload excitation
//! (`simulate --excitation payload:tool0`); the estimate from the catalogue UR5 finds the tool,
//! its URDF (`--urdf-out`, the tool as a link) loads back as the arm carrying it, and bad input
//! gives one clear error.

mod common;

use common::{armdyn_in, assert_same_friction, fails, info_json, ok, simulate_excitation, temp_dir};
use std::path::Path;

const TOOL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/ur5_tool.urdf");

/// eval's τ for one state of the UR5.
fn torque(dir: &Path, model: &str) -> Vec<f64> {
    let state =
        b"{\"q\":[0.1,-0.5,0.3,0.2,0.4,0.1],\"qd\":[0.5,-1,0.2,0.3,-0.1,0.7],\"qdd\":[1,0,-1,0.5,0.2,0.1]}\n";
    let out = armdyn_in(dir, &["eval", "--model", model], state);
    assert_eq!(out.code, Some(0), "{}", out.stderr);
    let record: serde_json::Value = serde_json::from_str(&out.stdout).unwrap();
    record["tau"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn a_tool_on_the_ur5_is_estimated_from_a_payload_excitation_and_written_as_a_link() {
    let dir = temp_dir("ur5");
    let sim = simulate_excitation(&dir, TOOL, Some("payload:tool0"), "10", "log");
    assert!(sim.contains("excitation for a payload on tool0: condition number"), "{sim}");
    simulate_excitation(&dir, TOOL, Some("2"), "5", "held_out");
    let report = ok(
        &dir,
        &[
            "identify",
            "--model",
            "ur5",
            "--data",
            "log.csv",
            "--payload",
            "tool0",
            "--validate",
            "held_out.csv",
            "--output",
            "payload.json",
            "--urdf-out",
            "with_tool.urdf",
            "--plot",
            "payload.png",
        ],
    );
    assert!(
        report.contains("payload on tool0 (moved by joint 'wrist_3_joint'), 10 parameters; method physical"),
        "{report}"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("payload.json")).unwrap()).unwrap();
    assert_eq!(json["physically_consistent"], true);
    assert_eq!(json["unseen"].as_array().unwrap().len(), 0);
    let mass = json["mass"]["value"].as_f64().unwrap();
    assert!((mass - 1.2).abs() < 1e-4, "{mass}");
    let com: Vec<f64> =
        json["com"]["value"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    for (c, want) in com.iter().zip([0.03, -0.02, 0.08]) {
        assert!((c - want).abs() < 1e-5, "{com:?}");
    }
    assert_eq!(json["parameters"].as_array().unwrap().len(), 10);
    assert!(json["parameters"][0]["std"].as_f64().unwrap() > 0.0);
    let line = report.lines().find(|l| l.starts_with("validation on")).unwrap();
    let with: f64 = line.rsplit(' ').next().unwrap().parse().unwrap();
    assert!(with < 1e-5, "{line}");
    // the URDF with the tool as a link loads as the arm carrying the estimate: its torques are
    // the real arm's to the estimate's accuracy (the tool's inertia to about 1e-5 kg·m², the
    // error of q̈ differentiated by Savitzky–Golay; the library tests the round trip exactly)
    let (got, want) = (torque(&dir, "with_tool.urdf"), torque(&dir, TOOL));
    for (a, b) in got.iter().zip(&want) {
        assert!((a - b).abs() < 1e-4 * (1.0 + b.abs()), "{got:?} vs {want:?}");
    }
    assert!(std::fs::read_to_string(dir.join("with_tool.urdf")).unwrap().contains("<link name=\"payload\">"));
    assert_eq!(&std::fs::read(dir.join("payload.png")).unwrap()[1..4], b"PNG");
}

#[test]
fn the_friction_is_refitted_with_the_payload_and_written_into_the_urdf() {
    let dir = temp_dir("friction");
    let real = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/ur5_real.urdf");
    // the perturbed UR5 with its friction, no payload: the estimate is (nearly) nothing, the
    // friction the real arm's, and the report must say what the log cannot see or give a tiny mass
    simulate_excitation(&dir, real, Some("payload:tool0"), "10", "log");
    let report = ok(
        &dir,
        &[
            "identify",
            "--model",
            real,
            "--data",
            "log.csv",
            "--payload",
            "tool0",
            "--friction",
            "full",
            "--output",
            "p.json",
            "--urdf-out",
            "out.urdf",
        ],
    );
    assert!(report.contains("re-fitted Coulomb friction"), "{report}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("p.json")).unwrap()).unwrap();
    assert!(json["mass"]["value"].as_f64().unwrap().abs() < 1e-3, "{}", json["mass"]);
    assert_eq!(json["friction"]["damping"].as_array().unwrap().len(), 6);
    assert_same_friction(&info_json(&dir, "out.urdf"), &info_json(&dir, real));
}

#[test]
fn payload_errors_name_the_culprit() {
    let dir = temp_dir("errors");
    simulate_excitation(&dir, TOOL, None, "0.5", "log");
    let err = fails(&dir, &["identify", "--model", "ur5", "--data", "log.csv", "--payload", "nowhere"], 1);
    assert!(err.contains("no frame or joint named 'nowhere'"), "{err}");
    let err = fails(&dir, &["identify", "--model", "ur5", "--data", "log.csv", "--payload", "base_link"], 1);
    assert!(err.contains("fixed to the base"), "{err}");
    let err = fails(&dir, &["identify", "--model", "planar2", "--data", "log.csv", "--payload", "link2"], 1);
    assert!(err.contains("log.csv:1:") && err.contains("missing columns"), "{err}");
    let text = std::fs::read_to_string(dir.join("log.csv")).unwrap();
    let short: String = text.lines().take(4).map(|l| format!("{l}\n")).collect();
    std::fs::write(dir.join("short.csv"), &short).unwrap();
    let err = fails(
        &dir,
        &["identify", "--model", "ur5", "--data", "short.csv", "--payload", "tool0", "--friction", "full"],
        1,
    );
    assert!(err.contains("3 samples (18 equations) for 22 unknowns"), "{err}");
    // a NaN in row 5 (line 6), column 4
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let mut cells: Vec<String> = lines[5].split(',').map(str::to_string).collect();
    cells[3] = "NaN".into();
    lines[5] = cells.join(",");
    std::fs::write(dir.join("nan.csv"), lines.join("\n") + "\n").unwrap();
    let err = fails(&dir, &["identify", "--model", "ur5", "--data", "nan.csv", "--payload", "tool0"], 1);
    assert!(err.contains("nan.csv:6:") && err.contains("not a finite number"), "{err}");
    let err = fails(&dir, &["identify", "--model", "planar2", "--base-parameters", "--payload", "link2"], 2);
    assert!(err.contains("--payload"), "{err}");
}
