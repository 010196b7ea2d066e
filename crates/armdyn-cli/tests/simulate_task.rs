//! `armdyn simulate --controller task-space`: the Panda's hand on the circle of the docs and
//! on a distant target pose, the tracking record (`PREFIX_task.csv`) and its report, the plot,
//! and the option errors.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_armdyn");
const READY: &str = "0,-0.7853981633974483,0,-2.356194490192345,0,1.5707963267948966,0.7853981633974483";

fn circle_csv() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/panda_circle.csv")
}

/// Runs `armdyn simulate` in a fresh folder: (status code, stdout, stderr, folder).
fn simulate(name: &str, args: &[&str]) -> (i32, String, String, PathBuf) {
    let dir = std::env::temp_dir().join(format!("armdyn-simulate-task-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let out = Command::new(BIN).arg("simulate").args(args).current_dir(&dir).output().unwrap();
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (out.status.code().unwrap_or(-1), text(&out.stdout), text(&out.stderr), dir)
}

/// The Panda's hand under the task-space controller: the options every run here starts with.
const HAND: [&str; 6] = ["--model", "panda", "--controller", "task-space", "--frame", "panda_hand_tcp"];

/// The number after `key` in the report.
fn number_after(text: &str, key: &str) -> f64 {
    let at = text.find(key).unwrap_or_else(|| panic!("no '{key}' in {text}")) + key.len();
    let rest = text[at..].trim_start();
    let end = rest.find(|c: char| !(c.is_ascii_digit() || "+-.e".contains(c))).unwrap_or(rest.len());
    rest[..end].parse().unwrap_or_else(|_| panic!("no number after '{key}' in {text}"))
}

#[test]
fn the_hand_follows_the_circle_and_the_record_says_how_well() {
    let csv = circle_csv();
    let (code, out, err, dir) = simulate(
        "circle",
        &[
            &HAND[..],
            &[
                "--target-file",
                csv.to_str().unwrap(),
                "--q0",
                READY,
                "--posture",
                "0,-0.7853981633974483,0.8,-2.356194490192345,0,1.5707963267948966,0.7853981633974483",
                "--duration",
                "2",
                "--plot",
                "--out",
                "circle",
            ],
        ]
        .concat(),
    );
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("tracking error of 'panda_hand_tcp' (2001 samples)"), "{out}");
    assert!(number_after(&out, "position max") < 1e-5, "{out}");
    assert!(number_after(&out, "orientation max") < 1e-5, "{out}");
    assert!(number_after(&out, "closest approach to a joint limit") > 0.3, "{out}");
    assert!(!out.contains("joint limits:"), "no joint reached a limit: {out}");
    let task = std::fs::read_to_string(dir.join("circle_task.csv")).unwrap();
    let mut lines = task.lines();
    assert_eq!(lines.next(), Some("t,x,y,z,x_d,y_d,z_d,position_error,orientation_error"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|x| x.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 2001);
    for r in &rows {
        let e = ((r[1] - r[4]).powi(2) + (r[2] - r[5]).powi(2) + (r[3] - r[6]).powi(2)).sqrt();
        assert!((e - r[7]).abs() < 1e-12 && r[7] < 1e-5, "{r:?}");
    }
    // at t = 1.5 s the target is on the far side of the circle: x_d ≈ 0.507
    assert!((rows[1500][4] - 0.506891).abs() < 1e-3, "{:?}", rows[1500]);
    for f in ["circle_task.png", "circle_task.svg", "circle.png"] {
        assert!(std::fs::metadata(dir.join(f)).unwrap().len() > 1000, "{f}");
    }
}

#[test]
fn a_distant_reachable_pose_is_reached_within_the_joint_limits() {
    // 0.49 m and 90° from the start, with the hand turned to point along y
    let (code, out, err, _) = simulate(
        "reach",
        &[
            &HAND[..],
            &[
                "--q0",
                READY,
                "--target",
                "0.25,0.45,0.3,0,0.7071068,0.7071068,0",
                "--duration",
                "4",
                "--out",
                "reach",
            ],
        ]
        .concat(),
    );
    assert_eq!(code, 0, "{err}");
    assert!(number_after(&out, "position max") > 0.4, "{out}");
    assert!(number_after(&out, "m, final") < 1e-5 && number_after(&out, "rad, final") < 1e-5, "{out}");
    assert!(!out.contains("joint limits:"), "{out}");
    assert!(number_after(&out, "closest approach to a joint limit") > 0.3, "{out}");
}

#[test]
fn task_space_options_are_checked() {
    let cases: [(&[&str], &str); 8] = [
        (&["--frame", "panda_hand_tcp"], "--frame needs --controller task-space"),
        (&["--controller", "pd", "--target", "0,0,0"], "--target needs --controller task-space"),
        (&["--controller", "task-space", "--frame", "hand"], "no frame or joint named 'hand'"),
        (&["--controller", "task-space", "--target", "1,2,3,4"], "--target has 4 values"),
        (&["--controller", "task-space", "--target", "1,2,3,2,0,0,0"], "has length 2, not 1"),
        (&["--controller", "task-space", "--osim-damping", "0"], "--osim-damping = 0 must be"),
        (&["--controller", "task-space", "--kp", "1,2"], "--kp has 2 values; give one, or 6"),
        (
            &["--controller", "task-space", "--setpoint", "0,0,0,0,0,0,0"],
            "--setpoint is not an option of --controller task-space",
        ),
    ];
    for (args, needle) in cases {
        let (code, _, err, _) =
            simulate("errors", &[&["--model", "panda", "--duration", "0.01"], args].concat());
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(needle) && err.starts_with("error: "), "{args:?}: {err}");
    }
    let (code, _, err, _) = simulate(
        "file",
        &["--model", "panda", "--controller", "task-space", "--target-file", "/no/such.csv"],
    );
    assert!(code == 1 && err.contains("cannot read '/no/such.csv'"), "{err}");
}
