//! `armdyn bench`: the JSON report has every key with positive numbers, and bad arguments give
//! clear errors. Tiny --states/--reps keep it fast; timings themselves are never asserted.

use serde_json::Value;
use std::process::{Command, Output};

fn armdyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_armdyn")).args(args).output().expect("armdyn runs")
}

fn bench_json(args: &[&str]) -> Value {
    let out = armdyn(&[&["bench", "--json", "--states", "20", "--reps", "3"], args].concat());
    assert!(out.status.success(), "armdyn bench failed: {}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("armdyn bench --json prints JSON")
}

fn assert_positive(v: &Value, what: &str) {
    let x = v.as_f64().unwrap_or_else(|| panic!("{what} is not a number: {v}"));
    assert!(x.is_finite() && x > 0.0, "{what} = {x} is not a positive number");
}

const DEFAULT_ALGS: [&str; 11] = [
    "rnea",
    "crba",
    "coriolis",
    "gravity",
    "bias",
    "aba",
    "forward_kinematics",
    "rk4_step",
    "rnea_derivatives",
    "aba_derivatives",
    "gravity_derivatives",
];

#[test]
fn json_report_has_every_algorithm_with_positive_timings() {
    for model in ["planar2", "random:7", "random-tree:5:3"] {
        let v = bench_json(&["--model", model]);
        assert_eq!(v["model"], model);
        let nv = v["nv"].as_u64().expect("nv is an integer");
        assert!(nv > 0);
        let algs = v["algorithms"].as_object().expect("algorithms is an object");
        assert_eq!(algs.len(), DEFAULT_ALGS.len(), "{algs:?}");
        for a in DEFAULT_ALGS {
            for key in ["median_ns", "min_ns", "max_ns"] {
                assert_positive(&v["algorithms"][a][key], &format!("{model}: algorithms.{a}.{key}"));
            }
            let (min, med, max) = (
                v["algorithms"][a]["min_ns"].as_f64().unwrap(),
                v["algorithms"][a]["median_ns"].as_f64().unwrap(),
                v["algorithms"][a]["max_ns"].as_f64().unwrap(),
            );
            assert!(min <= med && med <= max, "{model} {a}: min {min}, median {med}, max {max}");
            assert_eq!(v["algorithms"][a]["reps_ns"].as_array().map(Vec::len), Some(3));
        }
        assert_positive(
            &v["algorithms"]["rk4_step"]["steps_per_s"],
            &format!("{model}: rk4_step.steps_per_s"),
        );
        // the split of a step: RK4 evaluates forward dynamics four times
        assert_eq!(v["algorithms"]["rk4_step"]["forward_dynamics_per_step"].as_f64(), Some(4.0), "{model}");
        let stops = v["algorithms"]["rk4_step"]["limit_stops_per_step"].as_f64();
        assert!(stops.is_some_and(|x| (0.0..=nv as f64).contains(&x)), "{model}: {stops:?}");
        let held = v["algorithms"]["rk4_step"]["held_per_step"].as_f64();
        assert!(held.is_some_and(|x| (0.0..=4.0).contains(&x)), "{model}: {held:?}");
    }
    assert_eq!(bench_json(&["--model", "random:7"])["nv"], 7);
}

#[test]
fn algs_selects_and_nle_means_bias() {
    let v = bench_json(&["--model", "planar2", "--algs", "nle,forward_dynamics_cholesky,frame_jacobian"]);
    let keys: Vec<&String> = v["algorithms"].as_object().unwrap().keys().collect();
    assert_eq!(keys.len(), 3, "{keys:?}");
    for a in ["bias", "forward_dynamics_cholesky", "frame_jacobian"] {
        assert_positive(&v["algorithms"][a]["median_ns"], a);
    }
}

/// The task-space algorithms of the Pinocchio harness's opt-ins (on the last joint's frame), on a
/// chain and on a tree whose last joint is on a branch.
#[test]
fn the_task_space_algorithms_are_timed() {
    let algs = ["osim_inverse", "classical_acceleration", "jacobian_time_variation"];
    for model in ["panda", "kinova", "random-tree:9:4"] {
        let v = bench_json(&["--model", model, "--algs", &algs.join(","), "--no-batch"]);
        let keys: Vec<&String> = v["algorithms"].as_object().unwrap().keys().collect();
        assert_eq!(keys.len(), 3, "{model}: {keys:?}");
        for a in algs {
            assert_positive(&v["algorithms"][a]["median_ns"], a);
        }
    }
}

#[test]
fn the_rk4_split_counts_the_held_evaluations_and_the_limit_stops() {
    // 5000 steps (5 s) of the passive Panda: it falls onto a joint limit and rests there, so
    // most steps end with a stop; without limits none does. RK4 evaluates q̈ four times a step.
    let out = armdyn(&[
        "bench",
        "--json",
        "--model",
        "panda",
        "--states",
        "5000",
        "--reps",
        "1",
        "--no-batch",
        "--algs",
        "aba,rk4_step,rk4_step_free",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    for a in ["rk4_step", "rk4_step_free"] {
        assert_eq!(v["algorithms"][a]["forward_dynamics_per_step"].as_f64(), Some(4.0), "{a}");
    }
    // The passive Panda falls onto its limits within the first second and rests there: held
    // (hybrid dynamics) in most evaluations, stopped by an impact on few steps.
    let held = v["algorithms"]["rk4_step"]["held_per_step"].as_f64().unwrap();
    assert!(held > 3.0 && held <= 4.0, "the resting Panda was held in only {held} of 4 evaluations per step");
    let stops = v["algorithms"]["rk4_step"]["limit_stops_per_step"].as_f64().unwrap();
    assert!(stops > 0.0 && stops < 0.05, "the Panda was stopped {stops} times per step");
    for key in ["held_per_step", "limit_stops_per_step"] {
        assert_eq!(v["algorithms"]["rk4_step_free"][key].as_f64(), Some(0.0), "{key}");
    }
}

#[test]
fn threads_reports_throughput_for_one_and_k_threads() {
    let v = bench_json(&["--model", "random:3", "--algs", "rnea,aba", "--threads", "2"]);
    let rows = v["throughput"].as_array().expect("throughput is an array");
    let threads: Vec<u64> = rows.iter().map(|r| r["threads"].as_u64().unwrap()).collect();
    assert_eq!(threads, [1, 2]);
    for r in rows {
        for a in ["rnea", "aba"] {
            assert_positive(&r["evals_per_s"][a], &format!("throughput {} threads {a}", r["threads"]));
        }
    }
}

#[test]
fn the_batch_section_has_the_f64_and_lane_timings_of_every_batch_algorithm() {
    let v = bench_json(&["--model", "panda", "--algs", "rnea,crba,aba,gravity", "--threads", "2"]);
    let b = &v["batch"];
    assert_eq!(b["lanes"].as_u64(), Some(armdyn::scalar::LANES as u64));
    // --states 20 caps the batch section's default of 4096 states
    assert_eq!(b["states"].as_u64(), Some(20));
    for a in ["rnea", "crba", "aba", "gravity"] {
        let e = &b["algorithms"][a];
        for key in
            ["scalar_ns_per_state", "simd_ns_per_state", "simd_over_scalar", "simd_threads_ns_per_state"]
        {
            assert_positive(&e[key], &format!("batch.algorithms.{a}.{key}"));
        }
        let ratio = e["simd_ns_per_state"].as_f64().unwrap() / e["scalar_ns_per_state"].as_f64().unwrap();
        assert!((ratio - e["simd_over_scalar"].as_f64().unwrap()).abs() < 1e-12, "{a}: {e}");
        assert_eq!(e["threads"].as_u64(), Some(2));
    }
    // --batch-states sets its size; --no-batch leaves it out
    let v = bench_json(&["--model", "ur5", "--algs", "crba", "--batch-states", "9"]);
    assert_eq!(v["batch"]["states"].as_u64(), Some(9));
    assert!(v["batch"]["algorithms"]["crba"]["simd_threads_ns_per_state"].is_null());
    assert!(bench_json(&["--model", "ur5", "--algs", "crba", "--no-batch"]).get("batch").is_none());
}

#[test]
fn table_output_names_every_algorithm() {
    let out = armdyn(&["bench", "--model", "planar2", "--states", "10", "--reps", "1", "--threads", "2"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    for a in DEFAULT_ALGS {
        assert!(text.lines().any(|l| l.starts_with(a)), "no row for {a} in\n{text}");
    }
    assert!(text.contains("2 thread(s)"), "no throughput table in\n{text}");
}

#[test]
fn bad_arguments_are_named() {
    for (args, expect) in [
        (vec!["--algs", "rnea,foo"], "unknown algorithm 'foo'"),
        (vec!["--states", "0"], "--states"),
        (vec!["--reps", "0"], "--reps"),
        (vec!["--threads", "0"], "--threads"),
        (vec!["--model", "random:x"], "must be a positive integer"),
        (vec!["--model", "random:0"], "must be a positive integer"),
        (vec!["--model", "nosuchmodel"], "nosuchmodel"),
    ] {
        let out = armdyn(&[&["bench", "--states", "5", "--reps", "1"], args.as_slice()].concat());
        assert!(!out.status.success(), "{args:?} should fail");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(expect), "{args:?}: error '{err}' does not mention '{expect}'");
    }
}
