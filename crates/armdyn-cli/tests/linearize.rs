//! `armdyn eval --derivatives`, `armdyn linearize` and `armdyn simulate --integrator
//! implicit-euler`, tested by running the binary: keys by input, values equal to the library's,
//! the friction and gravity flags, the discrete matrices against central differences of the
//! simulator's step, the stiff UR5 that RK4 cannot integrate, and errors.

use armdyn::simulate::{Input, Integrator, JointLimits, Settings, Simulator};
use armdyn::{Data, Friction};
use serde_json::Value;

mod common;

/// Runs `armdyn args` with `stdin`; returns (stdout, stderr, exit code).
fn armdyn(args: &[&str], stdin: &str) -> (String, String, Option<i32>) {
    let r = common::armdyn_in(&std::env::temp_dir(), args, stdin.as_bytes());
    (r.stdout, r.stderr, r.code)
}

fn matrix(v: &Value) -> Vec<Vec<f64>> {
    v.as_array()
        .unwrap_or_else(|| panic!("not a list of rows: {v}"))
        .iter()
        .map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect())
        .collect()
}

fn assert_matrix(got: &Value, expected: &nalgebra::DMatrix<f64>, tol: f64, what: &str) {
    let got = matrix(got);
    assert_eq!(got.len(), expected.nrows(), "{what}: rows");
    for (i, row) in got.iter().enumerate() {
        assert_eq!(row.len(), expected.ncols(), "{what}: columns");
        for (j, x) in row.iter().enumerate() {
            let e = expected[(i, j)];
            assert!((x - e).abs() <= tol * (1.0 + e.abs()), "{what}[{i}][{j}]: {x} vs {e}");
        }
    }
}

const MODEL: &str = "planar2:b=0.3,fc=0.2";

#[test]
fn eval_derivatives_keys_follow_the_inputs() {
    let (out, err, code) = armdyn(
        &["eval", "--model", MODEL, "--derivatives"],
        "{\"q\": [0.3, 0.2]}\n{\"q\": [0.3, 0.2], \"qd\": [0.1, -0.2], \"qdd\": [0.5, 0.1]}\n\
         {\"q\": [0.3, 0.2], \"qd\": [0.1, -0.2], \"tau\": [1, 2]}\n",
    );
    assert_eq!(code, Some(0), "{err}");
    let lines: Vec<Value> = out.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    let keys = |v: &Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    let has = |v: &Value, k: &str| v.get(k).is_some();
    assert!(
        has(&lines[0], "dg_dq") && !has(&lines[0], "dtau_dq") && !has(&lines[0], "dqdd_dq"),
        "{:?}",
        keys(&lines[0])
    );
    assert!(has(&lines[1], "dtau_dq") && has(&lines[1], "dtau_dqd") && !has(&lines[1], "dqdd_dtau"));
    for k in ["dqdd_dq", "dqdd_dqd", "dqdd_dtau", "dg_dq"] {
        assert!(has(&lines[2], k), "{k} missing: {:?}", keys(&lines[2]));
    }
    assert!(!has(&lines[2], "dtau_dq"));
    // the values are the library's, with the default --friction full
    let model = armdyn::load_model(MODEL).unwrap();
    let (mut data, mut dv_ws) = (Data::new(&model), armdyn::Derivatives::new(&model));
    let (q, qd) = ([0.3, 0.2], [0.1, -0.2]);
    let d = armdyn::rnea_derivatives(&model, &mut data, &mut dv_ws, &q, &qd, &[0.5, 0.1], Friction::Full)
        .unwrap();
    assert_matrix(&lines[1]["dtau_dq"], d.dtau_dq, 1e-15, "dtau_dq");
    assert_matrix(&lines[1]["dtau_dqd"], d.dtau_dqd, 1e-15, "dtau_dqd");
    let d =
        armdyn::aba_derivatives(&model, &mut data, &mut dv_ws, &q, &qd, &[1.0, 2.0], Friction::Full).unwrap();
    assert_matrix(&lines[2]["dqdd_dq"], d.dqdd_dq, 1e-15, "dqdd_dq");
    assert_matrix(&lines[2]["dqdd_dqd"], d.dqdd_dqd, 1e-15, "dqdd_dqd");
    assert_matrix(&lines[2]["dqdd_dtau"], d.minv, 1e-15, "dqdd_dtau");
    let dg = armdyn::gravity_derivatives(&model, &mut data, &mut dv_ws, &q).unwrap();
    assert_matrix(&lines[0]["dg_dq"], dg, 1e-15, "dg_dq");
    // without --derivatives, none of the keys
    let (out, _, _) = armdyn(&["eval", "--model", MODEL], "{\"q\": [0.3, 0.2]}\n");
    assert!(!out.contains("dg_dq"));
}

#[test]
fn eval_derivatives_honour_friction_and_gravity() {
    let line = "{\"q\": [0.3, 0.2], \"qd\": [0.1, -0.2], \"qdd\": [0.5, 0.1]}\n";
    let run = |extra: &[&str]| -> Value {
        let mut args = vec!["eval", "--model", MODEL, "--derivatives"];
        args.extend_from_slice(extra);
        let (out, err, code) = armdyn(&args, line);
        assert_eq!(code, Some(0), "{err}");
        serde_json::from_str(out.trim()).unwrap()
    };
    let (none, viscous, full) =
        (run(&["--friction", "none"]), run(&["--friction", "viscous"]), run(&["--friction", "full"]));
    let (n, v, f) = (matrix(&none["dtau_dqd"]), matrix(&viscous["dtau_dqd"]), matrix(&full["dtau_dqd"]));
    for i in 0..2 {
        assert!((v[i][i] - n[i][i] - 0.3).abs() < 1e-14, "viscous adds b on the diagonal");
        assert_eq!(v[i], f[i], "Coulomb friction has zero derivative");
    }
    let free = run(&["--gravity", "0,0,0"]);
    assert!(matrix(&free["dg_dq"]).iter().flatten().all(|x| *x == 0.0));
}

/// Central differences of one simulator step with τ held (joint limits ignored).
fn step_jacobian(
    model: &armdyn::Model,
    integrator: Integrator,
    h: f64,
    x: &[f64],
    tau: &[f64],
) -> (nalgebra::DMatrix<f64>, nalgebra::DMatrix<f64>) {
    let n = model.nv();
    let step = |x: &[f64], tau: &[f64]| -> Vec<f64> {
        let s = Settings { integrator, dt: h, joint_limits: JointLimits::Ignore, ..Settings::default() };
        let mut sim = Simulator::new(model, s, Input::Constant(tau.to_vec()), &x[..n], &x[n..]).unwrap();
        sim.advance_to(h).unwrap();
        sim.q().iter().chain(sim.qd()).copied().collect()
    };
    // (a step large enough that the Newton tolerance of implicit Euler does not show)
    let e = 1e-4;
    let mut ad = nalgebra::DMatrix::zeros(2 * n, 2 * n);
    let mut bd = nalgebra::DMatrix::zeros(2 * n, n);
    for k in 0..2 * n {
        let (mut xp, mut xm) = (x.to_vec(), x.to_vec());
        xp[k] += e;
        xm[k] -= e;
        let (p, m) = (step(&xp, tau), step(&xm, tau));
        for i in 0..2 * n {
            ad[(i, k)] = (p[i] - m[i]) / (2.0 * e);
        }
    }
    for k in 0..n {
        let (mut tp, mut tm) = (tau.to_vec(), tau.to_vec());
        tp[k] += e;
        tm[k] -= e;
        let (p, m) = (step(x, &tp), step(x, &tm));
        for i in 0..2 * n {
            bd[(i, k)] = (p[i] - m[i]) / (2.0 * e);
        }
    }
    (ad, bd)
}

#[test]
fn linearize_gives_a_b_and_the_discrete_step_matrices() {
    let model = armdyn::load_model(MODEL).unwrap();
    let (q, qd, tau) = ([0.3, 0.2], [0.7, -0.4], [1.0, 2.0]);
    let (out, err, code) =
        armdyn(&["linearize", "--model", MODEL, "--q", "0.3,0.2", "--qd", "0.7,-0.4", "--tau", "1,2"], "");
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(out.trim()).unwrap();
    let (mut data, mut dv_ws) = (Data::new(&model), armdyn::Derivatives::new(&model));
    let d = armdyn::aba_derivatives(&model, &mut data, &mut dv_ws, &q, &qd, &tau, Friction::Full).unwrap();
    let (dq, dv, minv) = (d.dqdd_dq, d.dqdd_dqd, d.minv);
    let mut a = nalgebra::DMatrix::zeros(4, 4);
    let mut b = nalgebra::DMatrix::zeros(4, 2);
    a[(0, 2)] = 1.0;
    a[(1, 3)] = 1.0;
    a.view_mut((2, 0), (2, 2)).copy_from(dq);
    a.view_mut((2, 2), (2, 2)).copy_from(dv);
    b.view_mut((2, 0), (2, 2)).copy_from(minv);
    assert_matrix(&v["A"], &a, 1e-15, "A");
    assert_matrix(&v["B"], &b, 1e-15, "B");
    assert!(v.get("Ad").is_none());
    // discrete: every integrator's step Jacobian against central differences of that step
    let x = [q[0], q[1], qd[0], qd[1]];
    for (name, integrator) in [
        ("euler", Integrator::Euler),
        ("semi-implicit-euler", Integrator::SemiImplicitEuler),
        ("rk4", Integrator::Rk4),
        ("implicit-euler", Integrator::ImplicitEuler),
    ] {
        let (out, err, code) = armdyn(
            &[
                "linearize",
                "--model",
                MODEL,
                "--q",
                "0.3,0.2",
                "--qd",
                "0.7,-0.4",
                "--tau",
                "1,2",
                "--dt",
                "0.05",
                "--integrator",
                name,
            ],
            "",
        );
        assert_eq!(code, Some(0), "{name}: {err}");
        let v: Value = serde_json::from_str(out.trim()).unwrap();
        assert_eq!(v["integrator"], name);
        let (ad, bd) = step_jacobian(&model, integrator, 0.05, &x, &tau);
        assert_matrix(&v["Ad"], &ad, 1e-6, &format!("{name}: Ad"));
        assert_matrix(&v["Bd"], &bd, 1e-6, &format!("{name}: Bd"));
    }
}

#[test]
fn linearize_defaults_to_the_holding_torque_and_checks_its_arguments() {
    let (out, err, code) = armdyn(&["linearize", "--model", "ur5", "--q", "0,-1,1,0,0.5,0"], "");
    assert_eq!(code, Some(0), "{err}");
    let v: Value = serde_json::from_str(out.trim()).unwrap();
    assert!(v["qdd"].as_array().unwrap().iter().all(|x| x.as_f64().unwrap().abs() < 1e-9), "{}", v["qdd"]);
    assert_eq!(matrix(&v["A"]).len(), 12);
    assert_eq!(matrix(&v["B"])[0].len(), 6);
    let (_, err, code) = armdyn(&["linearize", "--model", "ur5", "--q", "0,1"], "");
    assert_eq!(code, Some(2));
    assert!(err.contains("--q has 2 entries, but the model has 6 joints"), "{err}");
    let (_, err, code) =
        armdyn(&["linearize", "--model", "planar2", "--q", "0,1", "--tau", "1,1", "--qdd", "0,0"], "");
    assert_eq!(code, Some(2), "{err}");
    let (_, err, code) = armdyn(&["linearize", "--model", "planar2", "--q", "0,1", "--dt", "0"], "");
    assert_eq!(code, Some(2));
    assert!(err.contains("--dt"), "{err}");
}

#[test]
fn implicit_euler_settles_the_stiff_ur5_and_rk4_diverges() {
    let dir = std::env::temp_dir().join(format!("armdyn-implicit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |integrator: &str| {
        let out = dir.join(integrator);
        let args = [
            "simulate",
            "--model",
            "ur5",
            "--controller",
            "pd-gravity",
            "--kp",
            "1e6",
            "--kd",
            "2e3",
            "--dt",
            "0.01",
            "--duration",
            "2",
            "--setpoint",
            "0,-1,1,0,0.3,0",
            "--integrator",
            integrator,
            "--out",
            out.to_str().unwrap(),
        ];
        let (_, err, code) = armdyn(&args, "");
        (err, code, std::fs::read_to_string(out.with_extension("csv")).unwrap_or_default())
    };
    let (err, code, csv) = run("implicit-euler");
    assert_eq!(code, Some(0), "{err}");
    let last: Vec<f64> = csv.lines().last().unwrap().split(',').map(|x| x.parse().unwrap()).collect();
    assert_eq!(last[0], 2.0);
    for (k, s) in [0.0, -1.0, 1.0, 0.0, 0.3, 0.0].iter().enumerate() {
        assert!((last[1 + k] - s).abs() < 1e-8, "q[{k}] = {} vs {s}", last[1 + k]);
        assert!(last[7 + k].abs() < 1e-8, "qd[{k}] = {}", last[7 + k]);
    }
    let (err, code, _) = run("rk4");
    assert_eq!(code, Some(1));
    assert!(err.contains("diverged"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
