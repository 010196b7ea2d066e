//! The `armdyn eval` contract, tested by running the binary: values against the closed forms of
//! the two-link planar arm, keys present or absent by input, friction modes, the gravity flag,
//! files, every error class, order with threads, and the help texts.

use std::io::{Read, Write};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

use serde_json::Value;

/// Tolerance for comparing with closed forms (round-off only), relative to 1 + |expected|.
const TOL: f64 = 1e-12;

mod common;
#[path = "../../armdyn/tests/common/coulomb.rs"]
mod coulomb;
use coulomb::sign;

use common::{Run, BIN};

/// Runs `armdyn` with `args` and `stdin` (fed from another thread, so that large inputs do not
/// deadlock on a full output pipe).
fn armdyn(args: &[&str], stdin: &str) -> Run {
    common::armdyn_in(&std::env::temp_dir(), args, stdin.as_bytes())
}

fn eval(args: &[&str], stdin: &str) -> Run {
    let mut all = vec!["eval"];
    all.extend_from_slice(args);
    armdyn(&all, stdin)
}

/// Runs `armdyn eval` and parses its output lines, asserting success.
fn eval_ok(args: &[&str], stdin: &str) -> Vec<Value> {
    let r = eval(args, stdin);
    assert_eq!(r.code, Some(0), "stderr: {}", r.stderr);
    assert!(r.stderr.is_empty(), "stderr: {}", r.stderr);
    r.stdout.lines().map(|l| serde_json::from_str(l).unwrap()).collect()
}

fn vector(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array().unwrap().iter().map(vector).collect()
}

fn close(got: f64, want: f64, what: &str) {
    assert!((got - want).abs() <= TOL * (1.0 + want.abs()), "{what}: got {got}, want {want}");
}

fn close_vec(got: &[f64], want: &[f64], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        close(*g, *w, &format!("{what}[{k}]"));
    }
}

/// Parameters of the two-link planar arm and its closed forms (issue 2).
struct Planar2 {
    m1: f64,
    m2: f64,
    l1: f64,
    l2: f64,
    i1: f64,
    i2: f64,
    g: f64,
}

impl Planar2 {
    fn mass(&self, q: &[f64]) -> [[f64; 2]; 2] {
        let c2 = q[1].cos();
        let m11 = self.m1 * self.l1 * self.l1
            + self.m2 * (self.l1 * self.l1 + self.l2 * self.l2 + 2.0 * self.l1 * self.l2 * c2)
            + self.i1
            + self.i2;
        let m12 = self.m2 * (self.l2 * self.l2 + self.l1 * self.l2 * c2) + self.i2;
        let m22 = self.m2 * self.l2 * self.l2 + self.i2;
        [[m11, m12], [m12, m22]]
    }
    fn coriolis(&self, q: &[f64], qd: &[f64]) -> [[f64; 2]; 2] {
        let h = self.m2 * self.l1 * self.l2 * q[1].sin();
        [[-h * qd[1], -h * (qd[0] + qd[1])], [h * qd[0], 0.0]]
    }
    fn gravity(&self, q: &[f64]) -> [f64; 2] {
        let (c1, c12) = (q[0].cos(), (q[0] + q[1]).cos());
        [
            self.g * (self.m1 + self.m2) * self.l1 * c1 + self.g * self.m2 * self.l2 * c12,
            self.g * self.m2 * self.l2 * c12,
        ]
    }
    fn potential(&self, q: &[f64]) -> f64 {
        self.g * (self.m1 + self.m2) * self.l1 * q[0].sin() + self.g * self.m2 * self.l2 * (q[0] + q[1]).sin()
    }
}

fn mat_vec(m: &[[f64; 2]; 2], v: &[f64]) -> [f64; 2] {
    [m[0][0] * v[0] + m[0][1] * v[1], m[1][0] * v[0] + m[1][1] * v[1]]
}

fn solve2(m: &[[f64; 2]; 2], b: &[f64; 2]) -> [f64; 2] {
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    [(m[1][1] * b[0] - m[0][1] * b[1]) / det, (m[0][0] * b[1] - m[1][0] * b[0]) / det]
}

/// Asserts a failed run: exit status 1, one line on stderr containing every `needle`, no panic.
fn assert_error(r: &Run, needles: &[&str]) {
    assert_eq!(r.code, Some(1), "stdout: {}\nstderr: {}", r.stdout, r.stderr);
    assert_eq!(r.stderr.lines().count(), 1, "one error line expected, got: {}", r.stderr);
    assert!(r.stderr.starts_with("error: "), "{}", r.stderr);
    for n in needles {
        assert!(r.stderr.contains(n), "'{n}' not in: {}", r.stderr);
    }
    assert_no_panic(r);
}

fn assert_no_panic(r: &Run) {
    for bad in ["panicked", "RUST_BACKTRACE", "stack backtrace"] {
        assert!(!r.stderr.contains(bad), "panic text in: {}", r.stderr);
    }
}

#[test]
fn values_match_the_planar2_closed_forms() {
    let arm = Planar2 { m1: 2.0, m2: 1.5, l1: 0.8, l2: 0.6, i1: 0.1, i2: 0.05, g: 9.7 };
    let spec = "planar2:m1=2,m2=1.5,L1=0.8,L2=0.6,I1=0.1,I2=0.05,g=9.7";
    let states = [
        ([0.3, -1.2], [0.7, 1.9], [-0.4, 2.5], [1.5, -3.0]),
        ([2.9, 0.4], [-1.1, 0.0], [0.0, 0.3], [0.2, 4.0]),
    ];
    let input: String = states
        .iter()
        .map(|(q, qd, qdd, tau)| {
            format!("{{\"q\": {q:?}, \"qd\": {qd:?}, \"qdd\": {qdd:?}, \"tau\": {tau:?}}}\n")
        })
        .collect();
    let out = eval_ok(&["--model", spec, "--friction", "none"], &input);
    assert_eq!(out.len(), states.len());
    for ((q, qd, qdd, tau), o) in states.iter().zip(&out) {
        let m = arm.mass(q);
        let c = arm.coriolis(q, qd);
        let g = arm.gravity(q);
        for r in 0..2 {
            close_vec(&matrix(&o["M"])[r], &m[r], "M");
            close_vec(&matrix(&o["C"])[r], &c[r], "C");
        }
        close_vec(&vector(&o["g"]), &g, "g");
        let cqd = mat_vec(&c, qd);
        close_vec(&vector(&o["bias"]), &[cqd[0] + g[0], cqd[1] + g[1]], "bias");
        let mqdd = mat_vec(&m, qdd);
        close_vec(&vector(&o["tau"]), &[mqdd[0] + cqd[0] + g[0], mqdd[1] + cqd[1] + g[1]], "tau");
        let want_qdd = solve2(&m, &[tau[0] - cqd[0] - g[0], tau[1] - cqd[1] - g[1]]);
        close_vec(&vector(&o["qdd"]), &want_qdd, "qdd");
        let mqd = mat_vec(&m, qd);
        close(
            o["kinetic_energy"].as_f64().unwrap(),
            0.5 * (qd[0] * mqd[0] + qd[1] * mqd[1]),
            "kinetic_energy",
        );
        close(o["potential_energy"].as_f64().unwrap(), arm.potential(q), "potential_energy");
    }
}

#[test]
fn keys_present_by_input_in_contract_order() {
    let input = "{\"q\": [0.1, 0.2]}\n\
                 {\"q\": [0.1, 0.2], \"qdd\": [1, 2]}\n\
                 {\"tau\": [1, 2], \"q\": [0.1, 0.2]}\n\
                 {\"q\": [0.1, 0.2], \"qd\": [0, 0], \"qdd\": [1, 2], \"tau\": [1, 2]}\n";
    let r = eval(&[], input);
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    let expected = [
        vec!["M", "C", "g", "bias", "kinetic_energy", "potential_energy"],
        vec!["M", "C", "g", "bias", "tau", "kinetic_energy", "potential_energy"],
        vec!["M", "C", "g", "bias", "qdd", "kinetic_energy", "potential_energy"],
        vec!["M", "C", "g", "bias", "tau", "qdd", "kinetic_energy", "potential_energy"],
    ];
    let lines: Vec<&str> = r.stdout.lines().collect();
    assert_eq!(lines.len(), expected.len());
    for (line, keys) in lines.iter().zip(&expected) {
        // Keys appear in this order in the text.
        let mut at = 0;
        for k in keys {
            let pos = line[at..]
                .find(&format!("\"{k}\":"))
                .unwrap_or_else(|| panic!("{k} missing or out of order in {line}"));
            at += pos + 1;
        }
        let v: Value = serde_json::from_str(line).unwrap();
        assert_eq!(v.as_object().unwrap().len(), keys.len(), "{line}");
    }
    // qd defaults to zeros: the first and fourth lines agree on every common key.
    let (a, d): (Value, Value) =
        (serde_json::from_str(lines[0]).unwrap(), serde_json::from_str(lines[3]).unwrap());
    for k in expected[0].iter() {
        assert_eq!(a[k], d[k], "{k}");
    }
    close(a["kinetic_energy"].as_f64().unwrap(), 0.0, "kinetic energy at rest");
}

#[test]
fn numbers_round_trip_exactly() {
    // The binary's numbers parse back to the very f64 the library computes from the same input.
    let model = armdyn::load_model("planar2:m1=1.3,L2=0.7").unwrap();
    let mut data = armdyn::Data::new(&model);
    let (q, qd, qdd) = (vec![0.1, 1.0 / 3.0], vec![-2.0f64.sqrt(), 1e-300], vec![std::f64::consts::PI, 7e22]);
    let line = format!(
        "{{\"q\": [{}, {}], \"qd\": [{:e}, {:e}], \"qdd\": [{}, {}]}}\n",
        q[0], q[1], qd[0], qd[1], qdd[0], qdd[1]
    );
    let out = eval_ok(&["--model", "planar2:m1=1.3,L2=0.7"], &line);
    let state = armdyn::batch::State { q, qd, qdd: Some(qdd), tau: None };
    let e = armdyn::batch::evaluate_state(&model, &mut data, &state, armdyn::Friction::Full).unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for r in 0..2 {
        let m_row: Vec<f64> = e.mass_matrix.row(r).iter().copied().collect();
        let c_row: Vec<f64> = e.coriolis.row(r).iter().copied().collect();
        assert_eq!(bits(&matrix(&out[0]["M"])[r]), bits(&m_row));
        assert_eq!(bits(&matrix(&out[0]["C"])[r]), bits(&c_row));
    }
    assert_eq!(bits(&vector(&out[0]["g"])), bits(e.gravity_torque.as_slice()));
    assert_eq!(bits(&vector(&out[0]["bias"])), bits(e.bias.as_slice()));
    assert_eq!(bits(&vector(&out[0]["tau"])), bits(e.tau.as_ref().unwrap().as_slice()));
    assert_eq!(out[0]["kinetic_energy"].as_f64().unwrap().to_bits(), e.kinetic_energy.to_bits());
    assert_eq!(out[0]["potential_energy"].as_f64().unwrap().to_bits(), e.potential_energy.to_bits());
}

#[test]
fn friction_modes_change_tau_and_qdd_by_b_qd_plus_tau_c_sign_qd() {
    let (b, fc) = (0.3, 0.2);
    let spec = "planar2:b=0.3,fc=0.2";
    // The second joint is at rest: sign(0) = 0, so it gets no Coulomb torque.
    let (q, qd) = ([0.4, -0.9], [0.5, 0.0]);
    let line = format!("{{\"q\": {q:?}, \"qd\": {qd:?}, \"qdd\": [0.2, -0.1], \"tau\": [3.0, 1.0]}}\n");
    let run = |mode: Option<&str>| {
        let mut args = vec!["--model", spec];
        if let Some(m) = mode {
            args.extend(["--friction", m]);
        }
        eval_ok(&args, &line).remove(0)
    };
    let (none, viscous, full, default) =
        (run(Some("none")), run(Some("viscous")), run(Some("full")), run(None));
    assert_eq!(full, default, "the default is full friction");
    let viscous_torque = [b * qd[0], b * qd[1]];
    let full_torque = [b * qd[0] + fc * sign(qd[0]), b * qd[1] + fc * sign(qd[1])];
    let m = Planar2 { m1: 1.0, m2: 1.0, l1: 1.0, l2: 1.0, i1: 0.0, i2: 0.0, g: 9.81 }.mass(&q);
    for (mode, friction) in [(&viscous, viscous_torque), (&full, full_torque)] {
        let (t, t0) = (vector(&mode["tau"]), vector(&none["tau"]));
        close_vec(&[t[0] - t0[0], t[1] - t0[1]], &friction, "tau − tau_none");
        // M (q̈_none − q̈) = friction torque
        let (a, a0) = (vector(&mode["qdd"]), vector(&none["qdd"]));
        close_vec(&mat_vec(&m, &[a0[0] - a[0], a0[1] - a[1]]), &friction, "M (qdd_none − qdd)");
        // Friction does not enter M, C, g, bias or the energies.
        for k in ["M", "C", "g", "bias", "kinetic_energy", "potential_energy"] {
            assert_eq!(mode[k], none[k], "{k}");
        }
    }
    assert_ne!(vector(&full["tau"]), vector(&viscous["tau"]));
}

#[test]
fn gravity_flag_replaces_the_model_gravity() {
    let q = [0.7f64, -0.3];
    let line = format!("{{\"q\": {q:?}}}\n");
    // planar2 lies in the x–y plane: gravity along z does no work.
    let along_z = eval_ok(&["--gravity", "0,0,-9.81"], &line).remove(0);
    close_vec(&vector(&along_z["g"]), &[0.0, 0.0], "g with gravity along z");
    close(along_z["potential_energy"].as_f64().unwrap(), 0.0, "P with gravity along z");
    // Gravity along −x (the value starts with a hyphen): P = 9.81 Σ m_i x_i.
    let along_x = eval_ok(&["--gravity", "-9.81,0,0"], &line).remove(0);
    let (s1, s12) = (q[0].sin(), (q[0] + q[1]).sin());
    close_vec(&vector(&along_x["g"]), &[-9.81 * (2.0 * s1 + s12), -9.81 * s12], "g with gravity along −x");
    let x = 2.0 * q[0].cos() + (q[0] + q[1]).cos();
    close(along_x["potential_energy"].as_f64().unwrap(), 9.81 * x, "P with gravity along −x");
    // The default is the model's own (−y for planar2).
    let default = eval_ok(&[], &line).remove(0);
    let explicit = eval_ok(&["--gravity=0,-9.81,0"], &line).remove(0);
    assert_eq!(default, explicit);
    for bad in ["1,2", "a,b,c", "0,0,inf", "0,0,-9.81,1"] {
        let r = eval(&["--gravity", bad], &line);
        assert_eq!(r.code, Some(2), "--gravity {bad}: {}", r.stderr);
        assert!(r.stderr.contains("--gravity") && r.stderr.contains("X,Y,Z"), "{}", r.stderr);
        assert_no_panic(&r);
    }
    // finite but past the model bound (1e6 m/s² per component): the model's own check
    let r = eval(&["--gravity", "0,0,-2e6"], &line);
    assert_ne!(r.code, Some(0), "{}", r.stderr);
    assert!(r.stderr.contains("gravity [0.0, 0.0, -2000000.0] exceeds the limit 1e6 m/s²"), "{}", r.stderr);
    assert_no_panic(&r);
}

#[test]
fn input_and_output_files() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("eval_files");
    std::fs::create_dir_all(&dir).unwrap();
    let (input, output) = (dir.join("in.jsonl"), dir.join("out.jsonl"));
    let text = "{\"q\": [0.1, 0.2]}\n{\"q\": [0.3, 0.4], \"qdd\": [1, 0]}";
    std::fs::write(&input, text).unwrap();
    let r = eval(&["--input", input.to_str().unwrap(), "--output", output.to_str().unwrap()], "");
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    assert!(r.stdout.is_empty());
    let written = std::fs::read_to_string(&output).unwrap();
    // The last line has no line break in the input; it is still a line.
    assert_eq!(written, eval(&[], text).stdout);
    assert_eq!(written.lines().count(), 2);

    let missing = dir.join("no-such-file.jsonl");
    let r = eval(&["--input", missing.to_str().unwrap()], "");
    assert_error(&r, &["cannot open input file", "no-such-file.jsonl"]);
    // A directory opens on Linux but cannot be read.
    let r = eval(&["--input", dir.to_str().unwrap()], "");
    assert_error(&r, &["cannot read", "eval_files"]);
    let r = eval(&["--output", dir.join("no-such-dir/out.jsonl").to_str().unwrap()], "");
    assert_error(&r, &["cannot create output file", "no-such-dir"]);
}

#[test]
fn each_bad_line_names_its_line_and_problem() {
    let good = "{\"q\": [0.1, 0.2]}\n";
    let cases: &[(&str, &[&str])] = &[
        ("{\"q\": [0.1, 0.2]", &["line 3", "EOF while parsing"]),
        ("{q: [0.1, 0.2]}", &["line 3", "column 2", "key must be a string"]),
        ("{\"qd\": [0, 0]}", &["line 3", "missing field `q`"]),
        ("{\"q\": [0.1]}", &["line 3", "q has length 1", "nv = 2"]),
        ("{\"q\": [0.1, 0.2], \"qd\": [1, 2, 3]}", &["line 3", "qd has length 3"]),
        ("{\"q\": [0.1, 0.2], \"qdd\": [1]}", &["line 3", "qdd has length 1"]),
        ("{\"q\": [0.1, 0.2], \"tau\": []}", &["line 3", "tau has length 0"]),
        ("{\"q\": [\"a\", 0.2]}", &["line 3", "invalid type: string \"a\", expected f64"]),
        ("{\"q\": 0.5}", &["line 3", "invalid type"]),
        ("{\"q\": [NaN, 0.2]}", &["line 3", "NaN and infinite values are not allowed"]),
        ("{\"q\": [0.1, -Infinity]}", &["line 3", "NaN and infinite values are not allowed"]),
        ("{\"q\": [0.1, 1e400]}", &["line 3", "number out of range"]),
        ("{\"q\": [0.1, 0.2], \"qdd \": [0, 0]}", &["line 3", "unknown field `qdd `"]),
        ("{\"q\": [0.1, 0.2], \"qd\": null}", &["line 3", "invalid type: null"]),
        ("{\"q\": [0.1, 0.2], \"q\": [0.1, 0.2]}", &["line 3", "duplicate field `q`"]),
        ("{\"q\": [0.1, 0.2]} {\"q\": [0.1, 0.2]}", &["line 3", "trailing characters"]),
        ("[0.1, 0.2]", &["line 3", "expected a JSON object"]),
        ("[[0.1, 0.2]]", &["line 3", "expected a JSON object"]),
        ("q = [0.1, 0.2]", &["line 3", "column 1", "expected a JSON object"]),
        ("", &["line 3", "empty line"]),
        ("   \t", &["line 3", "empty line"]),
        ("{\"q\": [0.1, 0.2], \"qd\": [1e200, 1e200]}", &["line 3", "not finite"]),
    ];
    for (bad, needles) in cases {
        let input = format!("{good}{good}{bad}\n{good}");
        let r = eval(&[], &input);
        assert_error(&r, needles);
        // The lines before the bad one were evaluated and written.
        assert_eq!(r.stdout.lines().count(), 2, "{bad}: {}", r.stdout);
        assert_eq!(r.stdout, eval(&[], &format!("{good}{good}")).stdout);
    }
}

#[test]
fn singular_mass_matrix_names_line_and_joint() {
    // A massless, inertia-free second link: M is singular at joint2, so forward dynamics fails.
    let spec = "planar2:m2=0,I2=0";
    let ok = eval_ok(&["--model", spec], "{\"q\": [0.1, 0.2]}\n");
    assert_eq!(ok.len(), 1, "M, C, g still evaluate");
    let r = eval(&["--model", spec], "{\"q\": [0.1, 0.2]}\n{\"q\": [0.1, 0.2], \"tau\": [1, 1]}\n");
    assert_error(&r, &["line 2", "singular", "joint2"]);
    assert_eq!(r.stdout.lines().count(), 1);
}

#[test]
fn bad_arguments_fail_cleanly() {
    let r = eval(&["--model", "planet2"], "");
    assert_error(&r, &["unknown model 'planet2'", "planar2"]);
    let r = eval(&["--model", "planar2:m9=1"], "");
    assert_error(&r, &["m9"]);
    for args in
        [&["--friction", "coulomb"][..], &["--threads", "0"], &["--threads", "x"], &["--no-such-flag"]]
    {
        let r = eval(args, "");
        assert_eq!(r.code, Some(2), "{args:?}: {}", r.stderr);
        assert!(r.stderr.contains(args[0]), "{}", r.stderr);
        assert_no_panic(&r);
    }
}

#[test]
fn empty_input_gives_empty_output() {
    let r = eval(&[], "");
    assert_eq!((r.code, r.stdout.as_str(), r.stderr.as_str()), (Some(0), "", ""));
}

/// `n` lines of varied states on planar3, with a bad line at `bad` (1-based) if given.
fn many_lines(n: usize, bad: Option<usize>) -> String {
    (1..=n)
        .map(|k| {
            if Some(k) == bad {
                return "{\"q\": [0.1, 0.2]}\n".to_string();
            }
            let x = k as f64;
            match k % 3 {
                0 => format!("{{\"q\": [{}, {}, {}]}}\n", 0.001 * x, -0.002 * x, (0.01 * x).sin()),
                1 => format!(
                    "{{\"q\": [{}, 0.5, -0.5], \"qd\": [1, {}, 0], \"qdd\": [0, 1, {}]}}\n",
                    0.01 * x,
                    0.1 * x,
                    -x
                ),
                _ => format!("{{\"q\": [0.2, {}, 0.1], \"tau\": [{}, 0, 1]}}\n", (0.3 * x).cos(), 0.5 * x),
            }
        })
        .collect()
}

#[test]
fn threads_preserve_order_and_bytes() {
    let input = many_lines(5000, None);
    let one = eval(&["--model", "planar3", "--threads", "1"], &input);
    let two = eval(&["--model", "planar3", "--threads", "2"], &input);
    let default = eval(&["--model", "planar3"], &input);
    assert_eq!(one.code, Some(0), "{}", one.stderr);
    assert_eq!(one.stdout.lines().count(), 5000);
    assert!(one.stdout == two.stdout, "1 and 2 threads differ");
    assert!(one.stdout == default.stdout, "1 thread and the default differ");
    // Line k answers input line k: lines k ≡ 1 (mod 3) carry tau, k ≡ 2 carry qdd.
    for (k, line) in one.stdout.lines().enumerate().map(|(i, l)| (i + 1, l)) {
        let v: Value = serde_json::from_str(line).unwrap();
        assert_eq!(v.get("tau").is_some(), k % 3 == 1, "line {k}");
        assert_eq!(v.get("qdd").is_some(), k % 3 == 2, "line {k}");
    }
}

#[test]
fn an_error_in_a_parallel_chunk_keeps_the_lines_before_it() {
    let input = many_lines(3000, Some(2345));
    let r = eval(&["--model", "planar3", "--threads", "2"], &input);
    assert_error(&r, &["line 2345", "q has length 2", "nv = 3"]);
    let before = eval(&["--model", "planar3", "--threads", "1"], &many_lines(2344, None));
    assert!(r.stdout == before.stdout, "the 2344 lines before the error differ");
}

#[test]
fn answers_each_line_before_the_input_ends() {
    // A program that writes one line and waits for its answer must get it.
    let mut child = Command::new(BIN)
        .args(["eval"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut input = child.stdin.take().unwrap();
    let mut output = child.stdout.take().unwrap();
    input.write_all(b"{\"q\": [0.1, 0.2]}\n").unwrap();
    input.flush().unwrap();
    let (send, receive) = mpsc::channel();
    std::thread::spawn(move || {
        let mut answer = Vec::new();
        let mut byte = [0u8; 1];
        while output.read(&mut byte).is_ok_and(|n| n == 1) {
            answer.push(byte[0]);
            if byte[0] == b'\n' {
                break;
            }
        }
        let _ = send.send(answer);
    });
    let answer = receive.recv_timeout(Duration::from_secs(60));
    drop(input);
    let status = child.wait().unwrap();
    let answer = answer.expect("no answer to the first line while the input was still open");
    let v: Value = serde_json::from_slice(&answer).unwrap();
    assert!(v.get("M").is_some());
    assert!(status.success());
}

#[test]
fn help_texts_work_and_carry_examples() {
    let r = armdyn(&["--help"], "");
    assert_eq!(r.code, Some(0), "{}", r.stderr);
    for word in ["eval", "info", "simulate", "bench", "Examples:", "armdyn simulate"] {
        assert!(r.stdout.contains(word), "'{word}' not in armdyn --help:\n{}", r.stdout);
    }
    for sub in ["eval", "info", "simulate", "bench"] {
        let r = armdyn(&[sub, "--help"], "");
        assert_eq!(r.code, Some(0), "{sub}: {}", r.stderr);
        assert!(r.stdout.contains("Examples:"), "no examples in armdyn {sub} --help:\n{}", r.stdout);
        assert!(r.stdout.contains(&format!("armdyn {sub}")), "armdyn {sub} --help:\n{}", r.stdout);
        assert!(r.stdout.contains("--model"), "armdyn {sub} --help:\n{}", r.stdout);
    }
    let r = armdyn(&["eval", "--help"], "");
    for flag in ["--friction", "--gravity", "--input", "--output", "--threads", "kinetic_energy"] {
        assert!(r.stdout.contains(flag), "'{flag}' not in armdyn eval --help");
    }
}

/// `--method lagrange` gives the same record as the recursive route (two implementations);
/// `--method both` adds the largest difference per quantity, all at round-off level.
#[test]
fn methods_agree_and_both_reports_differences() {
    let input = "{\"q\":[0.3,-1.2],\"qd\":[0.7,0.4],\"qdd\":[1.0,-2.0],\"tau\":[3.0,1.0]}\n\
                 {\"q\":[2.0,0.1],\"qd\":[-0.2,1.5]}\n";
    let model = ["--model", "planar2:m1=2,L2=0.7,I1=0.1,b=0.3,fc=0.2"];
    let rec = eval_ok(&model, input);
    let lag = eval_ok(&[&model[..], &["--method", "lagrange"]].concat(), input);
    let both = eval_ok(&[&model[..], &["--method", "both"]].concat(), input);
    assert_eq!(rec.len(), 2);
    for k in 0..2 {
        for key in ["g", "bias"] {
            close_vec(&vector(&lag[k][key]), &vector(&rec[k][key]), key);
        }
        for key in ["M", "C"] {
            let (a, b) = (matrix(&lag[k][key]), matrix(&rec[k][key]));
            for r in 0..2 {
                close_vec(&a[r], &b[r], key);
            }
        }
        let diff = both[k]["max_difference"].as_object().expect("max_difference object");
        let expected: &[&str] = if k == 0 {
            &["M", "C", "g", "bias", "tau", "qdd", "kinetic_energy", "potential_energy"]
        } else {
            &["M", "C", "g", "bias", "kinetic_energy", "potential_energy"]
        };
        let mut keys: Vec<&str> = diff.keys().map(|s| s.as_str()).collect();
        let mut expected = expected.to_vec();
        keys.sort();
        expected.sort();
        assert_eq!(keys, expected);
        for (key, v) in diff {
            let v = v.as_f64().unwrap();
            assert!((0.0..1e-10).contains(&v), "{key}: {v}");
        }
        assert_eq!(both[k]["M"], rec[k]["M"], "--method both prints the recursive record");
    }
    close_vec(&vector(&lag[0]["tau"]), &vector(&rec[0]["tau"]), "tau");
    close_vec(&vector(&lag[0]["qdd"]), &vector(&rec[0]["qdd"]), "qdd");
}

/// The Puma 560's direction-dependent Coulomb friction through both routes: `--method both`
/// reports round-off differences in τ and q̈ (velocities of both signs and one at rest), and the
/// torque differs from the frictionless one by |G| Tc⁺ or |G| Tc⁻ (joint 2: 107.815 · 0.126
/// forwards, −107.815 · 0.071 backwards).
#[test]
fn asymmetric_coulomb_friction_agrees_through_both_methods() {
    let input = "{\"q\":[0.1,0.5,-0.3,0.2,0.4,0.1],\"qd\":[0.5,1.0,-0.7,0.0,-0.2,0.3],\"qdd\":[0.1,0.2,0.3,0.4,0.5,0.6],\"tau\":[1,2,3,0.1,0.2,0.3]}\n\
                 {\"q\":[0.1,0.5,-0.3,0.2,0.4,0.1],\"qd\":[0.5,-1.0,-0.7,0.0,-0.2,0.3],\"qdd\":[0.1,0.2,0.3,0.4,0.5,0.6]}\n";
    let both = eval_ok(&["--model", "puma560", "--method", "both"], input);
    for record in &both {
        for (key, v) in record["max_difference"].as_object().unwrap() {
            let v = v.as_f64().unwrap();
            assert!((0.0..1e-9).contains(&v), "{key}: {v}");
        }
    }
    let none = eval_ok(&["--model", "puma560", "--friction", "none"], input);
    let viscous = eval_ok(&["--model", "puma560", "--friction", "viscous"], input);
    let coulomb = |k: usize| vector(&both[k]["tau"])[1] - vector(&viscous[k]["tau"])[1];
    assert!((coulomb(0) - 107.815 * 0.126).abs() < 1e-9, "{}", coulomb(0));
    assert!((coulomb(1) + 107.815 * 0.071).abs() < 1e-9, "{}", coulomb(1));
    let at_rest = vector(&both[0]["tau"])[3] - vector(&none[0]["tau"])[3];
    assert_eq!(at_rest, 0.0, "no friction at q̇ = 0");
}

/// `--christoffel` prints c_ijk = ½(∂m_kj/∂q_i + ∂m_ki/∂q_j − ∂m_ij/∂q_k) as [i][j][k]; for the
/// two-link arm (h = m2 L1 L2 sin q2) the non-zero symbols are c_112 = h, c_121 = c_211 = c_221 = −h,
/// and C_kj = Σ_i c_ijk q̇_i.
#[test]
fn christoffel_symbols_of_the_two_link_arm() {
    let out = eval_ok(&["--christoffel"], "{\"q\":[0.4,0.9],\"qd\":[0.3,-0.8]}\n");
    let c = &out[0]["christoffel"];
    let h = 0.9f64.sin();
    let want = [[[0.0, h], [-h, 0.0]], [[-h, 0.0], [-h, 0.0]]];
    for i in 0..2 {
        for j in 0..2 {
            for k in 0..2 {
                close(c[i][j][k].as_f64().unwrap(), want[i][j][k], "c_ijk");
            }
        }
    }
    let cm = matrix(&out[0]["C"]);
    let qd = [0.3, -0.8];
    for k in 0..2 {
        for j in 0..2 {
            let s: f64 = (0..2).map(|i| c[i][j][k].as_f64().unwrap() * qd[i]).sum();
            close(cm[k][j], s, "C from Christoffel symbols");
        }
    }
}

/// `armdyn eval` on a URDF, end to end, against Pinocchio's reference values
/// (`crates/armdyn/tests/data/pinocchio/*.json`, the first two cases of three arms): M, C, g, bias = nle,
/// tau = rnea (friction none), qdd = aba, energies.
#[test]
fn urdf_models_match_the_pinocchio_reference_through_the_cli() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../armdyn/tests/data/pinocchio");
    for robot in ["ur5", "panda", "kinova"] {
        let path = format!("{dir}/{robot}.json");
        let text = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("cannot read the Pinocchio reference {path}: {e}"));
        let reference: Value = serde_json::from_str(&text).unwrap();
        let file = reference["urdf_file"].as_str().unwrap().trim_start_matches("urdf/");
        let urdf = format!("{}/../armdyn/robots/{file}", env!("CARGO_MANIFEST_DIR"));
        let cases = &reference["cases"].as_array().unwrap()[..2];
        let input: String = cases
            .iter()
            .map(|c| {
                format!(
                    "{}\n",
                    serde_json::json!({"q": c["q"], "qd": c["v"], "qdd": c["a"], "tau": c["tau"]})
                )
            })
            .collect();
        let out = eval_ok(&["--model", &urdf, "--friction", "none"], &input);
        assert_eq!(out.len(), 2);
        let near = |got: f64, want: f64, what: &str| {
            assert!((got - want).abs() <= 1e-9 * want.abs().max(1.0), "{robot} {what}: {got} vs {want}");
        };
        for (o, c) in out.iter().zip(cases) {
            for (key, want) in [("g", "g"), ("bias", "nle"), ("tau", "rnea"), ("qdd", "aba")] {
                let (g, w) = (vector(&o[key]), vector(&c[want]));
                assert_eq!(g.len(), w.len());
                for k in 0..g.len() {
                    near(g[k], w[k], key);
                }
            }
            for key in ["M", "C"] {
                let (g, w) = (matrix(&o[key]), matrix(&c[key]));
                for r in 0..g.len() {
                    for k in 0..g.len() {
                        near(g[r][k], w[r][k], key);
                    }
                }
            }
            near(
                o["kinetic_energy"].as_f64().unwrap(),
                c["kinetic_energy"].as_f64().unwrap(),
                "kinetic energy",
            );
            near(
                o["potential_energy"].as_f64().unwrap(),
                c["potential_energy"].as_f64().unwrap(),
                "potential energy",
            );
        }
    }
}

/// `--digits N` rounds every number to N significant digits, so printed results do not depend
/// on the CPU's last bits (fused multiply-adds); the values stay within 10^(1−N) of the full ones.
#[test]
fn digits_round_every_number_of_the_record() {
    let input = "{\"q\":[0.3,-0.5],\"qd\":[1.0,0.2],\"qdd\":[0.0,1.0],\"tau\":[1.0,2.0]}\n";
    let full = eval_ok(&["--christoffel"], input);
    let short = eval_ok(&["--christoffel", "--digits", "6"], input);
    fn numbers(v: &Value, out: &mut Vec<f64>) {
        match v {
            Value::Number(n) => out.push(n.as_f64().unwrap()),
            Value::Array(a) => a.iter().for_each(|x| numbers(x, out)),
            Value::Object(o) => o.values().for_each(|x| numbers(x, out)),
            _ => {}
        }
    }
    let (mut a, mut b) = (vec![], vec![]);
    numbers(&full[0], &mut a);
    numbers(&short[0], &mut b);
    assert_eq!(a.len(), b.len());
    assert!(a.len() > 20);
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 5e-6 * x.abs(), "{x} rounded to {y}");
        let text = format!("{y:e}");
        let mantissa = text.split('e').next().unwrap().replace(['-', '.'], "");
        assert!(mantissa.len() <= 6, "{y} has more than 6 digits");
    }
    assert_eq!(short[0]["g"], serde_json::json!([28.3582, 9.61445]));
}

/// Plain records (the recursive route, no extra keys) are computed in SIMD lane groups
/// (`batch::evaluate`); with an extra key each line takes the one-state path. Both give the same
/// numbers, bit for bit (JSON prints the shortest round-trip form), on runs of lines of one shape,
/// lines of mixed shapes, and with a bad line inside a group (which ends the run with its error).
#[test]
fn lane_groups_print_the_numbers_of_the_one_state_path() {
    let mut lines = String::new();
    for k in 0..45 {
        let x = |j: usize| ((k * 7 + j) as f64 * 0.37).sin();
        let q: Vec<f64> = (0..6).map(x).collect();
        let qd: Vec<f64> = (0..6).map(|j| if (k + j) % 5 == 0 { 0.0 } else { 0.5 * x(j + 3) }).collect();
        let mut obj = serde_json::json!({"q": q, "qd": qd});
        if k % 16 < 8 {
            obj["qdd"] = serde_json::json!((0..6).map(|j| x(j + 1)).collect::<Vec<_>>());
        }
        if k % 3 != 0 {
            obj["tau"] = serde_json::json!((0..6).map(|j| 10.0 * x(j + 2)).collect::<Vec<_>>());
        }
        lines.push_str(&obj.to_string());
        lines.push('\n');
    }
    for threads in ["1", "2"] {
        let plain = eval_ok(&["--model", "ur5", "--threads", threads], &lines);
        let with_extra = eval_ok(&["--model", "ur5", "--threads", threads, "--christoffel"], &lines);
        assert_eq!(plain.len(), 45);
        for (k, (a, b)) in plain.iter().zip(&with_extra).enumerate() {
            let mut b = b.clone();
            b.as_object_mut().unwrap().remove("christoffel");
            assert_eq!(a, &b, "line {}", k + 1);
        }
    }
    // A bad line inside a lane group: the lines before it are answered, then its error.
    let mut bad: Vec<&str> = lines.lines().collect();
    bad[10] = r#"{"q": [0, 0, 0, 0, 0, "x"]}"#;
    let r = eval(&["--model", "ur5"], &(bad.join("\n") + "\n"));
    assert_eq!(r.code, Some(1), "{}", r.stderr);
    assert_eq!(r.stdout.lines().count(), 10);
    assert!(r.stderr.contains("line 11"), "{}", r.stderr);
}
