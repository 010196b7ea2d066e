//! Floating bases on the command line (issue #28): `--root free-flyer` on every subcommand that
//! takes `--model`, `armdyn eval` with q of nq entries, `fext` and `--centroidal`, against the
//! library; `linearize` in the tangent space and `simulate --integrator implicit-euler` on
//! solo12; the subcommands whose modules refuse multi-dof models print the library's error.

use armdyn::model::JointKind;
use armdyn::spatial::{Force, Vec3};
use armdyn::*;
use serde_json::Value;

mod common;

fn eval(args: &[&str], stdin: &str) -> common::Run {
    let mut all = vec!["eval"];
    all.extend_from_slice(args);
    common::armdyn_in(&std::env::temp_dir(), &all, stdin.as_bytes())
}

fn vector(v: &Value) -> Vec<f64> {
    v.as_array().unwrap_or_else(|| panic!("not an array: {v}")).iter().map(|x| x.as_f64().unwrap()).collect()
}

fn same(got: &[f64], want: &[f64], what: &str) {
    assert_eq!(got.len(), want.len(), "{what}: length");
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(g.to_bits() == w.to_bits(), "{what}[{k}]: CLI {g:e}, library {w:e}");
    }
}

/// `eval` on solo12 (its own free-flyer) and on ur5 under `--root free-flyer`: q of nq entries,
/// `fext` and `--centroidal`, the same bits as the library.
#[test]
fn eval_takes_nq_coordinates_external_forces_and_prints_the_centroidal_momentum() {
    for (spec, root) in [("solo12", "fixed"), ("ur5", "free-flyer")] {
        let model = spec::load_model_with_root(spec, spec::parse_root(root).unwrap()).unwrap();
        assert_eq!(model.joints()[0].kind, JointKind::FreeFlyer, "{spec}");
        let (nq, nv, nj) = (model.nq(), model.nv(), model.joints().len());
        let mut rng = armdyn::testing::SplitMix64::new(3);
        let q = armdyn::testing::random_configuration(&model, &mut rng);
        let qd: Vec<f64> = (0..nv).map(|k| 0.1 * k as f64 - 0.5).collect();
        let qdd: Vec<f64> = (0..nv).map(|k| 0.2 - 0.05 * k as f64).collect();
        let rows: Vec<[f64; 6]> = (0..nj).map(|j| [1.0, -2.0, 0.5 * j as f64, 0.1, 0.2, -0.3]).collect();
        let line = serde_json::json!({"q": q, "qd": qd, "qdd": qdd, "tau": qdd, "fext": rows}).to_string();
        let r = eval(&["--model", spec, "--root", root, "--centroidal", "--friction", "none"], &line);
        assert_eq!(r.code, Some(0), "{spec}: {}", r.stderr);
        let out: Value = serde_json::from_str(r.stdout.trim()).unwrap();
        let mut data = Data::new(&model);
        let forces: Vec<Force> = rows
            .iter()
            .map(|r| Force::new(Vec3::new(r[3], r[4], r[5]), Vec3::new(r[0], r[1], r[2])))
            .collect();
        let tau =
            rnea_with_forces(&model, &mut data, &q, &qd, &qdd, &forces, Friction::None).unwrap().clone();
        same(&vector(&out["tau"]), tau.as_slice(), &format!("{spec}: tau with fext"));
        let a = aba_with_forces(&model, &mut data, &q, &qd, &qdd, &forces, Friction::None).unwrap().clone();
        same(&vector(&out["qdd"]), a.as_slice(), &format!("{spec}: qdd with fext"));
        // eval's g is all_terms' (its own gravity pass, not `gravity`'s operation order)
        all_terms(&model, &mut data, &q, &qd).unwrap();
        same(&vector(&out["g"]), data.gravity_torque.as_slice(), &format!("{spec}: g"));
        assert_eq!(out["M"].as_array().unwrap().len(), nv, "{spec}: M is nv × nv");
        let mut cm = Centroidal::new(&model);
        let h = centroidal_momentum(&model, &mut data, &mut cm, &q, &qd).unwrap().to_array();
        same(&vector(&out["com"]), cm.com.as_slice(), &format!("{spec}: com"));
        let linear_first: Vec<f64> = algorithms::frame_motion::LINEAR_FIRST.iter().map(|&k| h[k]).collect();
        same(&vector(&out["centroidal_momentum"]), &linear_first, &format!("{spec}: centroidal_momentum"));
        // without fext: the plain record (the lanes path) gives the library's rnea
        let plain = serde_json::json!({"q": q, "qd": qd, "qdd": qdd}).to_string();
        let r = eval(&["--model", spec, "--root", root, "--friction", "none"], &plain);
        assert_eq!(r.code, Some(0), "{spec}: {}", r.stderr);
        let out: Value = serde_json::from_str(r.stdout.trim()).unwrap();
        let tau = rnea(&model, &mut data, &q, &qd, &qdd, Friction::None).unwrap().clone();
        same(&vector(&out["tau"]), tau.as_slice(), &format!("{spec}: tau"));
        assert!(out.get("com").is_none(), "{spec}: com without --centroidal");
        // the same lines with fext through the lanes path (no other option)
        let r = eval(&["--model", spec, "--root", root, "--friction", "none"], &format!("{line}\n{plain}\n"));
        assert_eq!(r.code, Some(0), "{spec}: {}", r.stderr);
        let outs: Vec<Value> = r.stdout.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
        let tau_f =
            rnea_with_forces(&model, &mut data, &q, &qd, &qdd, &forces, Friction::None).unwrap().clone();
        same(&vector(&outs[0]["tau"]), tau_f.as_slice(), &format!("{spec}: tau with fext (lanes path)"));
        same(&vector(&outs[1]["tau"]), tau.as_slice(), &format!("{spec}: tau (lanes path)"));
        assert_eq!(nq, nv + 1, "{spec}");
    }
}

#[test]
fn eval_errors_name_the_argument_and_the_joint() {
    let bad = |line: &str, expect: &[&str]| {
        let r = eval(&["--model", "solo12"], line);
        assert_eq!(r.code, Some(1), "{line}: {}", r.stdout);
        for e in expect {
            assert!(r.stderr.contains(e), "{line}: {e} not in {}", r.stderr);
        }
        assert!(!r.stderr.contains("panicked"), "{}", r.stderr);
    };
    let nv_zeros = format!("[{}]", vec!["0"; 18].join(","));
    bad(&format!("{{\"q\": {nv_zeros}}}"), &["line 1", "q"]);
    let mut q = vec!["0"; 19];
    q[6] = "2";
    bad(&format!("{{\"q\": [{}]}}", q.join(",")), &["line 1", "root_joint"]);
    q[6] = "1";
    let q = q.join(",");
    bad(&format!("{{\"q\": [{q}], \"qdd\": {nv_zeros}, \"fext\": [[0,0,0,0,0,0]]}}"), &["line 1", "fext"]);
    bad(&format!("{{\"q\": [{q}], \"fext\": [[0,0,0,0,0]]}}"), &["line 1"]);
    bad(&format!("{{\"q\": [{q}], \"fext\": [[0,0,0,0,0,0]]}}"), &["line 1", "qdd or tau"]);
}

/// Every subcommand with `--model` takes `--root`; those whose library modules refuse
/// multi-dof models print that error (exit status 1), never a panic.
#[test]
fn every_model_subcommand_takes_root_and_the_refusing_ones_say_why() {
    let dir = common::temp_dir("floating-refusals");
    let info = common::ok(&dir, &["info", "--model", "ur5", "--root", "free-flyer", "--json"]);
    let info: Value = serde_json::from_str(&info).unwrap();
    assert_eq!(info["nv"], 12, "{info}");
    // the simulator (its stops on the one-axis joints) and the bench run on a floating base
    let out = common::ok(&dir, &["simulate", "--duration", "0.01", "--model", "ur5", "--root", "free-flyer"]);
    assert!(out.contains("10 steps"), "{out}");
    let out = common::ok(
        &dir,
        &["bench", "--states", "10", "--reps", "1", "--model", "ur5", "--root", "free-flyer"],
    );
    assert!(out.contains("nv = 12") && out.contains("aba_derivatives"), "{out}");
    let refusals: [(&[&str], &str); 3] = [
        (&["symbolic"], "the symbolic closed forms"),
        (&["identify", "--base-parameters"], "the identification"),
        (&["view"], "the 3-D page"),
    ];
    for (args, module) in refusals {
        let mut all = args.to_vec();
        all.extend(["--model", "ur5", "--root", "free-flyer"]);
        let err = common::fails(&dir, &all, 1);
        assert!(err.contains(module) && err.contains("root_joint"), "{all:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let err = common::fails(&dir, &["info", "--model", "random:3", "--root", "free-flyer"], 1);
    assert!(err.contains("random model"), "{err}");
    let err = common::fails(&dir, &["info", "--model", "ur5", "--root", "ball"], 2);
    assert!(err.contains("free-flyer"), "{err}");
}

/// solo12's configuration: the trunk at 0.3 m, turned a little, the legs bent (nq = 19).
fn solo12_q() -> Vec<f64> {
    let (s, c) = (0.3f64.sin(), 0.3f64.cos());
    let mut q = vec![0.1, -0.2, 0.3, 0.0, 0.0, s, c];
    for _ in 0..4 {
        q.extend([0.1, 0.8, -1.6]);
    }
    q
}

fn list(v: &[f64]) -> String {
    v.iter().map(|x| format!("{x:?}")).collect::<Vec<_>>().join(",")
}

/// `armdyn linearize --model solo12` takes q of nq = 19 entries and prints the library's
/// tangent-space A, B, Ad, Bd (36 × 36, 36 × 18) bit for bit, says the state is tangent and
/// names its 36 rows; a q of nv entries is a usage error naming nq.
#[test]
fn linearize_on_solo12_is_in_the_tangent_space() {
    let dir = common::temp_dir("floating-linearize");
    let model = load_model("solo12").unwrap();
    let (q, qd): (Vec<f64>, Vec<f64>) = (solo12_q(), (0..18).map(|k| 0.1 * (k as f64).sin()).collect());
    let (qs, qds) = (list(&q), list(&qd));
    for integrator in ["implicit-euler", "rk4"] {
        let args = [
            "linearize",
            "--model",
            "solo12",
            "--q",
            &qs,
            "--qd",
            &qds,
            "--dt",
            "0.002",
            "--integrator",
            integrator,
        ];
        let out: Value = serde_json::from_str(&common::ok(&dir, &args)).unwrap();
        assert_eq!((out["nq"].as_u64(), out["nv"].as_u64()), (Some(19), Some(18)), "{out}");
        assert!(out["state"].as_str().unwrap().contains("tangent"), "{}", out["state"]);
        let names: Vec<&str> =
            out["state_names"].as_array().unwrap().iter().map(|x| x.as_str().unwrap()).collect();
        assert_eq!(names.len(), 36);
        assert_eq!(
            (names[0], names[5], names[6], names[18], names[35]),
            ("q.root_joint.vx", "q.root_joint.wz", "q.FL_HAA", "qd.root_joint.vx", "qd.HR_KFE")
        );
        let step = match integrator {
            "rk4" => armdyn::simulate::Integrator::Rk4,
            _ => armdyn::simulate::Integrator::ImplicitEuler,
        };
        let zeros = vec![0.0; 18];
        let point = armdyn::linearize::Point::Acceleration(&zeros);
        let lin = armdyn::linearize::linearize(&model, &q, &qd, point, Friction::Full, Some((step, 0.002)))
            .unwrap();
        let s = lin.step.unwrap();
        let rows = |key: &str, m: &nalgebra::DMatrix<f64>| {
            let got: Vec<Vec<f64>> = out[key].as_array().unwrap().iter().map(vector).collect();
            assert_eq!((got.len(), got[0].len()), m.shape(), "{key}");
            for (r, row) in got.iter().enumerate() {
                same(row, &m.row(r).iter().copied().collect::<Vec<_>>(), key);
            }
        };
        rows("A", &lin.a);
        rows("B", &lin.b);
        rows("Ad", &s.ad);
        rows("Bd", &s.bd);
        same(&vector(&out["x_next"]), &s.x_next, "x_next");
        assert_eq!(s.x_next.len(), 37);
    }
    let err = common::fails(&dir, &["linearize", "--model", "solo12", "--q", &list(&[0.0; 18])], 2);
    assert!(err.contains("--q") && err.contains("nq = 19"), "{err}");
    let mut bad = q.clone();
    bad[6] = 2.0;
    let err = common::fails(&dir, &["linearize", "--model", "solo12", "--q", &list(&bad)], 1);
    assert!(err.contains("root_joint"), "{err}");
}

/// `armdyn simulate --model solo12 --integrator implicit-euler`: the trajectory is the library's
/// (the final q, the quaternion unit), Newton's evaluations are printed.
#[test]
fn simulate_solo12_with_implicit_euler() {
    let dir = common::temp_dir("floating-implicit");
    let q = solo12_q();
    let args = [
        "simulate",
        "--model",
        "solo12",
        "--integrator",
        "implicit-euler",
        "--dt",
        "0.001",
        "--duration",
        "0.2",
        "--q0",
        &list(&q),
        "--out",
        "solo",
    ];
    let out = common::ok(&dir, &args);
    assert!(out.contains("implicit-euler") && out.contains("200 steps"), "{out}");
    let csv = std::fs::read_to_string(dir.join("solo.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let last: Vec<f64> = csv.lines().last().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    let model = load_model("solo12").unwrap();
    let settings = armdyn::simulate::Settings {
        integrator: armdyn::simulate::Integrator::ImplicitEuler,
        dt: 0.001,
        ..Default::default()
    };
    let mut sim =
        armdyn::simulate::Simulator::new(&model, settings, armdyn::simulate::Input::Zero, &q, &[0.0; 18])
            .unwrap();
    sim.advance_to(0.2).unwrap();
    let at =
        |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("{name} in {header:?}"));
    let quat: Vec<f64> =
        ["qx", "qy", "qz", "qw"].iter().map(|c| last[at(&format!("q_root_joint.{c}"))]).collect();
    assert!((quat.iter().map(|x| x * x).sum::<f64>().sqrt() - 1.0).abs() < 1e-9, "{quat:?}");
    let z = last[at("q_root_joint.z")];
    assert!((z - sim.q()[2]).abs() < 1e-9 * (1.0 + z.abs()), "CLI z {z}, library {}", sim.q()[2]);
}

/// MuJoCo Menagerie's Go2 (a free joint and 12 motors): `info` lists its actuators and its
/// `home` keyframe (q of nq entries, the quaternion x y z w); `simulate` from the key under PD
/// with one `--kp` (the base unactuated) brings the legs to a setpoint configuration while the
/// robot falls freely (no contacts): z(1 s) = z(0) − ½ g (1 s)² for the centre of mass; the
/// motors with the key's controls run; a sinusoidal reference is refused naming the free joint.
#[test]
fn go2_from_mjcf_is_driven_by_its_actuators_and_held_by_pd() {
    let dir = common::temp_dir("floating-go2");
    let go2 =
        concat!(env!("CARGO_MANIFEST_DIR"), "/../armdyn/tests/data/mujoco/menagerie/unitree_go2/go2.xml");
    let info = common::info_json(&dir, go2);
    assert_eq!(info["actuators"].as_array().unwrap().len(), 12, "{}", info["actuators"]);
    assert_eq!(info["keyframes"][0]["name"], "home");
    let key = vector(&info["keyframes"][0]["q"]);
    assert_eq!(&key[..7], &[0.0, 0.0, 0.27, 0.0, 0.0, 0.0, 1.0]);
    let warnings = info["warnings"].to_string();
    assert!(!warnings.contains("not applied (armdyn's actuators"), "{warnings}");
    let legs = [0.1, 0.6, -1.4];
    let setpoint: Vec<String> = [0.0, 0.0, 0.27, 0.0, 0.0, 0.0, 1.0]
        .into_iter()
        .chain((0..12).map(|k| legs[k % 3]))
        .map(|x| x.to_string())
        .collect();
    let setpoint = setpoint.join(",");
    let args = [
        "simulate",
        "--model",
        go2,
        "--keyframe",
        "home",
        "--controller",
        "pd",
        "--setpoint",
        &setpoint,
        "--kp",
        "60",
        "--kd",
        "3",
        "--friction",
        "none",
        "--duration",
        "1",
        "--out",
        "pd",
    ];
    let out = common::ok(&dir, &args);
    assert!(out.contains("1000 steps"), "{out}");
    let csv = std::fs::read_to_string(dir.join("pd.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let last: Vec<f64> = csv.lines().last().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    let column =
        |name: &str| last[header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("{name}"))];
    for (k, leg) in ["FL", "FR", "RL", "RR"].iter().enumerate() {
        for (joint, target) in ["hip", "thigh", "calf"].iter().zip(legs) {
            let q = column(&format!("q_{leg}_{joint}_joint"));
            assert!((q - target).abs() < 1e-6, "{leg}_{joint} (leg {k}): {q}");
        }
    }
    // the centre of mass falls freely (internal torques only): by the library, from the rows
    let model = load_model(go2).unwrap();
    let mut data = Data::new(&model);
    let nq = model.nq();
    let q_at =
        |row: &str| -> Vec<f64> { row.split(',').skip(1).take(nq).map(|x| x.parse().unwrap()).collect() };
    let c0 = center_of_mass(&model, &mut data, &q_at(csv.lines().nth(1).unwrap())).unwrap();
    let c1 = center_of_mass(&model, &mut data, &q_at(csv.lines().last().unwrap())).unwrap();
    let fall = c0.z - c1.z;
    // (to RK4's truncation at 1 ms under the legs' PD: 1.7e-8 relative)
    let drift = (c1.x - c0.x).abs() + (c1.y - c0.y).abs();
    assert!(
        (fall - 0.5 * 9.81).abs() < 1e-6 * fall && drift < 1e-6 * fall,
        "fell {fall} m, drifted {drift} m"
    );
    let out = common::ok(
        &dir,
        &[
            "simulate",
            "--model",
            go2,
            "--keyframe",
            "home",
            "--controller",
            "actuators",
            "--duration",
            "0.05",
            "--out",
            "motors",
        ],
    );
    assert!(out.contains("50 steps"), "{out}");
    let err = common::fails(
        &dir,
        &[
            "simulate",
            "--model",
            go2,
            "--controller",
            "computed-torque",
            "--amplitude",
            "0.1",
            "--frequency",
            "1",
        ],
        1,
    );
    assert!(err.contains("time-varying reference") && err.contains("base_joint"), "{err}");
}
