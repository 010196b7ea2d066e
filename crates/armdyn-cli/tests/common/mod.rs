//! What the CLI's test binaries share: running `armdyn` as a user does (in a folder, with input
//! on stdin, under a memory limit) and a fresh folder per test. Each test binary uses its part.
#![allow(dead_code)]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// The binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_armdyn");

/// A fresh empty folder under the system temp dir, named for the test binary, the process and
/// the test.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "armdyn-{}-test-{}-{name}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// What a run printed and how it ended.
pub struct Run {
    pub stdout: String,
    pub stderr: String,
    pub code: Option<i32>,
}

/// Runs `command` with `stdin` fed from another thread (a large input must not deadlock on a
/// full output pipe; the binary may stop reading at a bad line, so a broken pipe is expected).
pub fn run_with_input(mut command: Command, stdin: &[u8]) -> Run {
    let mut child = command
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("cannot start the armdyn binary");
    let mut input = child.stdin.take().unwrap();
    let text = stdin.to_vec();
    let writer = std::thread::spawn(move || {
        let _ = input.write_all(&text);
    });
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap();
    Run {
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        code: out.status.code(),
    }
}

/// `armdyn args` in `dir` with `stdin`.
pub fn armdyn_in(dir: &Path, args: &[&str], stdin: &[u8]) -> Run {
    let mut command = Command::new(BIN);
    command.args(args).current_dir(dir);
    run_with_input(command, stdin)
}

/// `armdyn args` in `dir`, nothing on stdin.
pub fn armdyn_output(dir: &Path, args: &[&str]) -> Output {
    Command::new(BIN).args(args).current_dir(dir).output().unwrap()
}

/// `armdyn args` in `dir`, which must succeed; its stdout.
pub fn ok(dir: &Path, args: &[&str]) -> String {
    let out = armdyn_output(dir, args);
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(out.status.success(), "armdyn {args:?}: {text}{}", String::from_utf8_lossy(&out.stderr));
    text
}

/// `armdyn args` in `dir`, which must fail with exit status `code` and one line on stderr; that
/// line.
pub fn fails(dir: &Path, args: &[&str], code: i32) -> String {
    let out = armdyn_output(dir, args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(code), "armdyn {args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    err
}

/// `armdyn simulate` of `model` under computed torque along an excitation (`--excitation` with
/// `excitation` as its value, or bare for the default), `duration` seconds, into `out`.csv; its
/// stdout.
pub fn simulate_excitation(
    dir: &Path,
    model: &str,
    excitation: Option<&str>,
    duration: &str,
    out: &str,
) -> String {
    let mut args = vec!["simulate", "--model", model, "--controller", "computed-torque", "--excitation"];
    args.extend(excitation);
    args.extend(["--duration", duration, "--out", out]);
    ok(dir, &args)
}

/// `armdyn info --model MODEL --json` in `dir`, parsed.
pub fn info_json(dir: &Path, model: &str) -> serde_json::Value {
    serde_json::from_str(&ok(dir, &["info", "--model", model, "--json"])).unwrap()
}

/// The viscous (`damping`) and Coulomb (`friction`) coefficients of the first six joints of two
/// `info --json` records agree to 1e-3 (relative above 1).
pub fn assert_same_friction(got: &serde_json::Value, want: &serde_json::Value) {
    for k in 0..6 {
        let (a, b) = (&got["joint_details"][k], &want["joint_details"][k]);
        for key in ["damping", "friction"] {
            let (x, y) = (a[key].as_f64().unwrap(), b[key].as_f64().unwrap());
            assert!((x - y).abs() < 1e-3 * (1.0 + y), "joint {k} {key}: {x} vs {y}");
        }
    }
}

/// A CSV file of numbers under a header line (a trajectory as `armdyn simulate` writes it): the
/// column names and the rows.
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let s = std::fs::read_to_string(path).unwrap();
    let mut lines = s.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines.map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect()).collect();
    (header, rows)
}
