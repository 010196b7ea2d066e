//! Regression tests of issue #18 through the binary: each is named for what used to fail (an
//! abort, a panic, a multi-line error, a silent NaN) and asserts the one-line error or the answer.

use std::process::Command;

mod common;

use common::{armdyn_in, run_with_input, temp_dir, Run, BIN};

fn armdyn(args: &[&str], stdin: &[u8]) -> Run {
    armdyn_in(&std::env::temp_dir(), args, stdin)
}

/// Asserts a failure with exit status `code` and one error line on stderr (no control
/// characters) containing `needle`.
fn assert_one_line_error(r: &Run, code: i32, needle: &str) {
    assert_eq!(r.code, Some(code), "stderr: {}", r.stderr);
    let lines: Vec<&str> = r.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "stderr: {:?}", r.stderr);
    assert!(lines[0].starts_with("error: "), "{}", lines[0]);
    assert!(!lines[0].chars().any(char::is_control), "{:?}", lines[0]);
    assert!(r.stderr.contains(needle), "expected '{needle}' in: {}", r.stderr);
}

/// Runs each `(args, code, needle)` with nothing on stdin and asserts its one-line error.
fn assert_one_line_errors(cases: &[(&[&str], i32, &str)]) {
    for &(args, code, needle) in cases {
        assert_one_line_error(&armdyn(args, b""), code, needle);
    }
}

#[test]
fn info_on_deeply_nested_xml_no_longer_aborts() {
    let dir = temp_dir("deep");
    let n = 12_000;
    let text = format!("<robot name=\"r\">{}{}</robot>", "<a>".repeat(n), "</a>".repeat(n));
    std::fs::write(dir.join("deep.urdf"), text).unwrap();
    let r = armdyn_in(&dir, &["info", "--model", "deep.urdf"], b"");
    assert_one_line_error(&r, 1, "deep.urdf:1: malformed XML: elements nest deeper than 256 levels");
}

#[test]
fn simulate_with_one_nan_limit_no_longer_panics() {
    let dir = temp_dir("nanlimit");
    let text = "[[link]]\nname = \"base\"\n[[link]]\nname = \"arm\"\nmass = 1.0\ncom = [1.0, 0.0, 0.0]\n\
                [[joint]]\nname = \"j\"\ntype = \"revolute\"\nparent = \"base\"\nchild = \"arm\"\n\
                axis = [0.0, 0.0, 1.0]\nlower = nan\n";
    std::fs::write(dir.join("m.toml"), text).unwrap();
    let r = armdyn_in(&dir, &["simulate", "--model", "m.toml", "--duration", "0.01"], b"");
    assert_one_line_error(&r, 1, "m.toml:8: joint 'j': lower limit NaN is not finite");
}

#[test]
fn bench_with_impossible_sizes_no_longer_aborts() {
    assert_one_line_errors(&[
        (&["bench", "--states", "18446744073709551615"], 1, "of memory available"),
        (&["bench", "--model", "random:1000000"], 1, "of memory available"),
        (&["bench", "--model", "random:10000000"], 2, "at most 1000000 joints"),
        (&["bench", "--states", "1e9"], 2, "invalid value '1e9'"),
    ]);
}

#[test]
fn bench_refuses_cubic_derivatives_on_a_long_chain_instead_of_running_for_hours() {
    // aba_derivatives factorises and inverts the dense M: O(n³), about 2e11 operations per call
    // at 4000 joints; the default --algs include it
    let t0 = std::time::Instant::now();
    let r = armdyn(&["bench", "--model", "random:4000", "--states", "1", "--reps", "1"], b"");
    assert_one_line_error(&r, 1, "--algs: aba_derivatives on a 4000-joint model costs about");
    assert!(t0.elapsed().as_secs() < 60, "took {:?}", t0.elapsed());
}

#[test]
fn eval_of_an_endless_line_no_longer_exhausts_memory() {
    let zeros = vec![b'0'; (64 << 20) + 10];
    let r = armdyn(&["eval"], &zeros);
    assert_one_line_error(&r, 1, "line 1: the line is longer than 64 MiB");
}

#[test]
fn eval_lowercase_nan_gets_the_nan_message_and_a_bom_is_accepted() {
    let r = armdyn(&["eval"], b"{\"q\": [nan, 0]}\n");
    assert_one_line_error(&r, 1, "line 1: column 8: NaN and infinite values are not allowed");
    let r = armdyn(&["eval"], b"\xEF\xBB\xBF{\"q\": [0, 0]}\n");
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(r.stdout.starts_with("{\"M\":"));
}

#[test]
fn eval_streams_records_of_a_large_model() {
    // 300 joints: above the streaming threshold; the record is one line all the same.
    let q: Vec<String> = (0..300).map(|k| format!("{}", 0.01 * k as f64)).collect();
    let line = format!("{{\"q\": [{}]}}\n{{\"q\": [{}]}}\n", q.join(","), q.join(","));
    let r = armdyn(&["eval", "--model", "planar300"], line.as_bytes());
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let lines: Vec<&str> = r.stdout.lines().collect();
    assert_eq!(lines.len(), 2);
    assert_eq!(lines[0], lines[1]);
    let v: serde_json::Value = serde_json::from_str(lines[0]).unwrap();
    assert_eq!(v["M"].as_array().unwrap().len(), 300);
}

#[test]
fn argument_errors_are_one_line() {
    assert_one_line_errors(&[
        (&["bench", "--statess", "3"], 2, "unexpected argument '--statess'"),
        (&["eval", "--friction", "sticky"], 2, "invalid value 'sticky'"),
    ]);
}

#[test]
fn negative_gains_parse_without_an_equals_sign() {
    let dir = temp_dir("neg");
    let r = armdyn_in(
        &dir,
        &[
            "simulate",
            "--controller",
            "pd",
            "--kp",
            "-100",
            "--kd",
            "-1,-2",
            "--duration",
            "0.01",
            "--out",
            "neg",
        ],
        b"",
    );
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let r = armdyn_in(&dir, &["simulate", "--duration", "-1"], b"");
    assert_one_line_error(&r, 2, "--duration = -1 must be a finite number > 0");
}

#[test]
fn simulate_dt_longer_than_duration_is_refused() {
    let r = armdyn(&["simulate", "--dt", "2e9", "--duration", "1"], b"");
    assert_one_line_error(&r, 2, "--dt = 2000000000 s is longer than --duration = 1 s");
}

#[test]
fn simulate_with_a_huge_output_is_refused_with_an_estimate() {
    let r = armdyn(&["simulate", "--duration", "1e5"], b"");
    assert_one_line_error(&r, 2, "GB of CSV");
    assert!(r.stderr.contains("--large-output"));
}

#[test]
fn names_with_escape_bytes_never_reach_the_terminal() {
    let dir = temp_dir("esc");
    let text = "[[link]]\nname = \"base\"\n[[link]]\nname = \"arm\\u001b]0;title\\u0007\"\nmass = 1.0\n\
                [[joint]]\nname = \"j\\r\"\ntype = \"continuous\"\nparent = \"base\"\nchild = \"arm\\u001b]0;title\\u0007\"\n\
                axis = [0.0, 0.0, 1.0]\n";
    std::fs::write(dir.join("m.toml"), text).unwrap();
    let r = armdyn_in(&dir, &["info", "--model", "m.toml"], b"");
    assert_one_line_error(&r, 1, "contains the control character");
    assert!(r.stdout.is_empty());
}

/// `armdyn` run under an address-space limit (`ulimit -v`, KiB) in `dir`, with `stdin`.
#[cfg(target_os = "linux")]
fn armdyn_limited(dir: &std::path::Path, kib: u64, args: &[&str], stdin: &[u8]) -> Run {
    let script = format!("ulimit -v {kib} && exec \"$0\" \"$@\"");
    let mut command = Command::new("sh");
    command.arg("-c").arg(script).arg(BIN).args(args).current_dir(dir);
    run_with_input(command, stdin)
}

/// A model too large for the memory it may use used to abort `armdyn eval` and `armdyn simulate`
/// ("memory allocation of 512000000 bytes failed" for an 8000-joint chain under `ulimit -v
/// 4194304`: every workspace held nine nv × nv matrices). Now only what is asked needs nv²
/// memory, and what cannot be had is one error line. The same case scaled down: a 3000-joint
/// chain (M alone 69 MiB) under limits from 160 MiB to 1 GiB: τ and q̈ (`--only`) and a
/// simulation always answer; the full record (M, C) answers or names the matrix it cannot hold.
#[cfg(target_os = "linux")]
#[test]
fn a_chain_too_large_for_its_memory_limit_answers_or_says_so_in_one_line() {
    let n = 3000;
    let zeros = vec!["0.1"; n].join(",");
    let line = format!("{{\"q\": [{zeros}], \"qd\": [{zeros}], \"qdd\": [{zeros}], \"tau\": [{zeros}]}}\n");
    let dir = std::env::temp_dir().join(format!("armdyn-memory-limit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for kib in [163_840, 300_000, 1_048_576] {
        let only = armdyn_limited(
            &dir,
            kib,
            &["eval", "--model", "random:3000", "--only", "tau,qdd"],
            line.as_bytes(),
        );
        assert_eq!(only.code, Some(0), "--only under {kib} KiB: {}", only.stderr);
        let v: serde_json::Value = serde_json::from_str(only.stdout.trim()).unwrap();
        assert_eq!(v["tau"].as_array().unwrap().len(), n);
        assert_eq!(v["qdd"].as_array().unwrap().len(), n);
        assert!(v.get("M").is_none() && v.get("C").is_none(), "--only tau,qdd wrote more keys");
        let full = armdyn_limited(&dir, kib, &["eval", "--model", "random:3000"], line.as_bytes());
        match full.code {
            Some(0) => assert_eq!(
                serde_json::from_str::<serde_json::Value>(full.stdout.trim()).unwrap()["M"]
                    .as_array()
                    .unwrap()
                    .len(),
                n
            ),
            Some(1) => {
                let err = full.stderr.trim();
                assert_eq!(err.lines().count(), 1, "{err}");
                assert!(err.contains("matrix of a model with nv = 3000 needs 69 MiB"), "{err}");
            }
            other => panic!("full eval under {kib} KiB: exit {other:?} (an abort?): {}", full.stderr),
        }
        let sim = armdyn_limited(
            &dir,
            kib,
            &["simulate", "--model", "random:3000", "--duration", "0.002", "--out", "big"],
            b"",
        );
        assert_eq!(sim.code, Some(0), "simulate under {kib} KiB: {}", sim.stderr);
    }
    let _ = std::fs::remove_dir_all(&dir);
}
