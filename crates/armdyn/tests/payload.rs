//! Payloads (issue #33): attaching and detaching a tool exactly, and estimating an unknown tool's
//! ten inertial parameters from a short noisy log, physically consistent, with standard
//! deviations that describe the errors.

mod log_support;

use armdyn::error::PayloadError;
use armdyn::identify::{estimate_payload, payload_parameters, Log, Method, PayloadOptions};
use armdyn::simulate::excitation::Fourier;
use armdyn::spatial::{Mat3, Vec3};
use armdyn::testing::SplitMix64;
use armdyn::*;
use log_support::record;

/// The arms and the frame of each that carries the tool (the flange).
const ARMS: [(&str, &str); 3] =
    [("panda", "panda_link8"), ("ur5", "tool0"), ("kinova", "j2s6s200_end_effector")];

/// A random tool: 0.5–3 kg, its centre of mass 2–8 cm off the flange axis and 3–15 cm along it,
/// the full inertia of a rotated box of 4–20 cm sides.
fn tool(rng: &mut SplitMix64) -> (f64, Vec3, Mat3) {
    let mass = rng.uniform(0.5, 3.0);
    let (r, phi) = (rng.uniform(0.02, 0.08), rng.uniform(0.0, std::f64::consts::TAU));
    let com = Vec3::new(r * phi.cos(), r * phi.sin(), rng.uniform(0.03, 0.15));
    let (a, b, c) = (rng.uniform(0.04, 0.2), rng.uniform(0.04, 0.2), rng.uniform(0.04, 0.2));
    let moments = Vec3::new(b * b + c * c, a * a + c * c, a * a + b * b) * (mass / 12.0);
    let rot = rng.rotation();
    let inertia = rot * Mat3::from_diagonal(&moments) * rot.transpose();
    (mass, com, (inertia + inertia.transpose()) * 0.5)
}

#[test]
fn attaching_then_detaching_a_payload_restores_the_model_bit_for_bit() {
    let mut rng = SplitMix64::new(1);
    for (arm, frame) in ARMS {
        let model = load_model(arm).unwrap();
        let (m1, c1, i1) = tool(&mut rng);
        let (m2, c2, i2) = tool(&mut rng);
        let loaded = model.clone().with_payload(frame, m1, c1, i1).unwrap();
        // a second payload on a moving joint's own frame
        let last = model.joint_names()[model.nv() - 1].to_string();
        let loaded = loaded.with_payload(&last, m2, c2, i2).unwrap();
        assert_eq!(loaded.payloads().len(), 2);
        assert!((loaded.total_mass() - model.total_mass() - m1 - m2).abs() < 1e-12);
        let back = loaded.without_payload();
        assert!(back.payloads().is_empty());
        // every field, derived ones included, as Debug prints them (shortest round-trip floats)
        assert_eq!(format!("{back:?}"), format!("{model:?}"), "{arm}");
        let (q, qd, qdd) = (vec![0.3; model.nv()], vec![-0.7; model.nv()], vec![1.1; model.nv()]);
        let (mut d0, mut d1) = (Data::new(&model), Data::new(&back));
        let t0 = rnea(&model, &mut d0, &q, &qd, &qdd, Friction::Full).unwrap().clone();
        let t1 = rnea(&back, &mut d1, &q, &qd, &qdd, Friction::Full).unwrap().clone();
        assert!(t0.iter().zip(t1.iter()).all(|(a, b)| a.to_bits() == b.to_bits()), "{arm}");
    }
}

/// A payload on a frame is the same body as a link of that mass fixed there (the model's own
/// fixed-joint merging): the torques agree, and the parallel-axis composition is exact.
#[test]
fn a_payload_adds_the_torques_of_its_rigid_body() {
    let model = load_model("ur5").unwrap();
    let (mass, com, inertia) = tool(&mut SplitMix64::new(3));
    let loaded = model.clone().with_payload("tool0", mass, com, inertia).unwrap();
    // the payload's own gravity torque, from its Jacobian: Δg = −m J_v(c)ᵀ g
    let q = [0.3, -0.8, 1.1, -0.4, 0.7, 0.2];
    let mut data = Data::new(&model);
    let g0 = gravity(&model, &mut data, &q).unwrap().clone();
    let mut data_l = Data::new(&loaded);
    let g1 = gravity(&loaded, &mut data_l, &q).unwrap().clone();
    forward_kinematics(&model, &mut data, &q).unwrap();
    let tool0 = frame_placement(&model, &data, model.frame_index("tool0").unwrap()).unwrap();
    let c_world = tool0.act_point(&com);
    let jac =
        frame_jacobian(&model, &mut data, &q, model.frame_index("tool0").unwrap(), ReferenceFrame::World)
            .unwrap()
            .clone();
    let gvec = model.gravity();
    for i in 0..6 {
        // the world Jacobian (linear rows at the world origin) moved to the centre of mass:
        // v_c = v_0 + ω × c
        let w = Vec3::new(jac[(0, i)], jac[(1, i)], jac[(2, i)]);
        let v = Vec3::new(jac[(3, i)], jac[(4, i)], jac[(5, i)]) + w.cross(&c_world);
        let expected = -mass * v.dot(&gvec);
        assert!((g1[i] - g0[i] - expected).abs() < 1e-10, "joint {i}: {} vs {expected}", g1[i] - g0[i]);
    }
}

#[test]
fn payload_errors_name_the_culprit() {
    let model = load_model("ur5").unwrap();
    let ok = Mat3::from_diagonal(&Vec3::new(1e-3, 1e-3, 1e-3));
    let err = |frame: &str, mass: f64, com: Vec3, inertia: Mat3| {
        model.clone().with_payload(frame, mass, com, inertia).unwrap_err().to_string()
    };
    assert!(err("nowhere", 1.0, Vec3::zeros(), ok).contains("'nowhere'"));
    let base = model.base_link().to_string();
    assert!(err(&base, 1.0, Vec3::zeros(), ok).contains("fixed to the base"));
    assert!(err("tool0", -1.0, Vec3::zeros(), ok).contains("payload mass = -1 kg on frame 'tool0'"));
    assert!(err("tool0", f64::NAN, Vec3::zeros(), ok).contains("payload mass = NaN"));
    assert!(err("tool0", 1.0, Vec3::new(0.0, f64::NAN, 0.0), ok).contains("payload on frame 'tool0'"));
    assert!(err("tool0", 1.0, Vec3::zeros(), -ok).contains("positive semi-definite"));
    let flat = Mat3::from_diagonal(&Vec3::new(1e-3, 1e-3, 5e-3));
    assert!(err("tool0", 1.0, Vec3::zeros(), flat).contains("triangle"));
    // estimation: an unknown frame, a log too short, a log that never moves the frame
    let log = |rows: usize, moving: bool| {
        let mut log = Log { t: vec![], q: vec![], qd: vec![], qdd: vec![], tau: vec![], notes: vec![] };
        for k in 0..rows {
            log.t.push(k as f64 * 0.01);
            log.q.push(vec![0.1 * k as f64 * moving as u8 as f64; 6]);
            log.qd.push(vec![0.0; 6]);
            log.qdd.push(vec![0.0; 6]);
            log.tau.push(vec![1.0; 6]);
        }
        log
    };
    let estimate =
        |frame: &str, log: &Log| estimate_payload(&model, log, frame, PayloadOptions::default()).unwrap_err();
    assert!(matches!(
        estimate("nowhere", &log(100, true)),
        Error::Algorithm(AlgorithmError::UnknownFrame { .. })
    ));
    match estimate("tool0", &log(1, true)) {
        Error::Payload(p) => assert!(matches!(*p, PayloadError::TooFewSamples { samples: 1, .. }), "{p}"),
        e => panic!("{e}"),
    }
    let mut short = log(50, true);
    short.qd[7][2] = f64::NAN;
    let e = estimate("tool0", &short).to_string();
    assert!(e.contains("sample 7 of the log (t = 0.07 s): qd[2] is NaN (joint 'elbow_joint')"), "{e}");
    short.qd[7][2] = 0.0;
    short.tau[9].pop();
    assert!(matches!(
        estimate("tool0", &short),
        Error::Algorithm(AlgorithmError::Dimension { arg: "log.tau", .. })
    ));
    // at rest with gravity the mass and first moments are seen, the rotational inertia is not
    let rest = estimate_payload(&model, &log(100, false), "tool0", PayloadOptions::default()).unwrap();
    assert!(rest.unseen.iter().any(|n| n == "I_zz"), "{:?}", rest.unseen);
    assert!(rest.std[4..].iter().any(Option::is_none));
    assert!(rest.physically_consistent);
    let zero_g = model.clone().with_gravity(Vec3::zeros()).unwrap();
    let still = estimate_payload(&zero_g, &log(100, false), "tool0", PayloadOptions::default()).unwrap_err();
    assert!(still.to_string().contains("does not move frame 'tool0'"), "{still}");
}

/// Issue #33's criterion: the Panda, UR5 and Kinova carrying tools of 0.5–3 kg, 1 % noise on τ,
/// 10 s at 1 kHz: mass within 2 %, centre of mass within 5 mm, physically consistent in every
/// trial, and the reported standard deviations describe the errors (coverage over seeds).
#[test]
fn payloads_are_estimated_within_2_percent_and_5_mm_with_honest_standard_deviations() {
    let (mut z2, mut inside, mut count) = (0.0, 0, 0);
    let mut rng = SplitMix64::new(33);
    for seed in 0..4 {
        for (arm, frame) in ARMS {
            let model = load_model(arm).unwrap();
            let (mass, com, inertia) = tool(&mut rng);
            let real = model.clone().with_payload(frame, mass, com, inertia).unwrap();
            let excitation = Fourier::new(&model, 5, 0.1, 100 + seed);
            let log = record(&real, &excitation, 10.0, 1e-3, 0.01, seed);
            let est = estimate_payload(&model, &log, frame, PayloadOptions::default()).unwrap();
            let mass_error = (est.mass.0 - mass).abs() / mass;
            let com_error = (est.com.0 - com).norm();
            println!(
                "{arm} seed {seed}: mass {mass:.3} kg, error {:.2e} (σ {:.1e}); com error {:.2e} m; cond {:.1}; {:?}",
                mass_error,
                est.mass.1.unwrap() / mass,
                com_error,
                est.condition_number,
                est.warnings
            );
            assert!(est.physically_consistent, "{arm} seed {seed}");
            assert!(mass_error < 0.02, "{arm} seed {seed}: mass {} vs {mass}", est.mass.0);
            assert!(com_error < 5e-3, "{arm} seed {seed}: com {:?} vs {com:?}", est.com.0);
            assert!(est.unseen.is_empty(), "{arm}: {:?}", est.unseen);
            // the physical estimate is the least-squares optimum (the truth is physical)
            let fit = est.physical.as_ref().unwrap();
            assert!(fit.rms <= 1.1 * fit.least_squares_rms, "{arm} seed {seed}: {fit:?}");
            // the errors of the ten parameters, in units of their reported standard deviations
            let truth = payload_parameters(mass, com, inertia);
            for k in 0..10 {
                let z = (est.least_squares[k] - truth[k]) / est.std[k].unwrap();
                z2 += z * z;
                inside += (z.abs() < 2.0) as usize;
                count += 1;
            }
        }
    }
    let (rms_z, coverage) = ((z2 / count as f64).sqrt(), inside as f64 / count as f64);
    println!("{count} parameter errors: RMS of error/σ {rms_z:.3}, within 2σ {coverage:.3}");
    assert!((0.75..1.3).contains(&rms_z), "RMS of error/σ = {rms_z}");
    assert!((0.88..=1.0).contains(&coverage), "2σ coverage {coverage}");
}

/// The arm's friction re-fitted alongside: the model's friction is wrong (the catalogue's), the
/// real arm's is recovered with the payload.
#[test]
fn the_arm_friction_is_refitted_alongside_the_payload() {
    let catalogue = load_model("ur5").unwrap();
    let damping = [2.0, 1.5, 1.2, 0.5, 0.4, 0.3];
    let coulomb = [3.0, 2.5, 2.0, 1.0, 0.8, 0.5];
    let arm = catalogue.clone().with_friction(&damping, &coulomb).unwrap();
    let (mass, com, inertia) = tool(&mut SplitMix64::new(5));
    let real = arm.clone().with_payload("tool0", mass, com, inertia).unwrap();
    let log = record(&real, &Fourier::new(&catalogue, 5, 0.1, 4), 10.0, 1e-3, 0.01, 8);
    let options = PayloadOptions { method: Method::Physical, friction: Friction::Full };
    let est = estimate_payload(&catalogue, &log, "tool0", options).unwrap();
    assert_eq!(est.names.len(), 22);
    assert!((est.mass.0 - mass).abs() < 0.02 * mass, "{} vs {mass}", est.mass.0);
    for k in 0..6 {
        assert!(
            (est.parameters[10 + k] - damping[k]).abs() < 0.05 * damping[k],
            "b_{k}: {}",
            est.parameters[10 + k]
        );
        assert!(
            (est.parameters[16 + k] - coulomb[k]).abs() < 0.05 * coulomb[k],
            "tc_{k}: {}",
            est.parameters[16 + k]
        );
    }
    // the estimate as a model: the arm with the payload and the re-fitted friction
    let model = est.model(&catalogue).unwrap();
    assert_eq!(model.payloads().len(), 1);
    assert!((model.joints()[0].damping - damping[0]).abs() < 0.1);
    // without the friction columns the wrong friction spoils the payload
    let blind = estimate_payload(&catalogue, &log, "tool0", PayloadOptions::default()).unwrap();
    assert!(blind.fit.relative_error > 3.0 * est.fit.relative_error);
}

/// Noise-free data: every method recovers the tool to round-off, and ols, wls and physical agree.
#[test]
fn exact_data_give_the_tool_exactly_by_every_method() {
    let model = load_model("panda").unwrap();
    let (mass, com, inertia) = tool(&mut SplitMix64::new(9));
    let real = model.clone().with_payload("panda_hand_tcp", mass, com, inertia).unwrap();
    let log = record(&real, &Fourier::new(&model, 5, 0.1, 3), 10.0, 1e-2, 0.0, 0);
    let truth = payload_parameters(mass, com, inertia);
    for method in [Method::Ols, Method::Wls, Method::Physical] {
        let options = PayloadOptions { method, friction: Friction::None };
        let est = estimate_payload(&model, &log, "panda_hand_tcp", options).unwrap();
        for k in 0..10 {
            assert!(
                (est.parameters[k] - truth[k]).abs() < 1e-8 * (1.0 + truth[k].abs()),
                "{method:?} {}: {} vs {}",
                est.names[k],
                est.parameters[k],
                truth[k]
            );
        }
        assert!(est.physically_consistent);
        assert!(est.fit.relative_error < 1e-10, "{method:?}: {}", est.fit.relative_error);
        assert!(est.arm_alone_relative_error > 1e-2);
    }
}

/// The payload written into the arm's URDF as a link (`urdf_payload::with_payload_link`) loads
/// back as `Model::with_payload` of the same tool: the same torques, to round-off.
#[test]
fn the_urdf_with_the_payload_as_a_link_gives_the_same_torques() {
    let mut rng = SplitMix64::new(12);
    for (arm, frame) in ARMS.iter().chain(&[("panda", "panda_joint7"), ("ur5", "wrist_3_link")]) {
        let robot = armdyn::builtin::robots::find(arm).unwrap();
        let model = load_model(arm).unwrap();
        let (mass, com, inertia) = tool(&mut rng);
        let attached = model.clone().with_payload(frame, mass, com, inertia).unwrap();
        let text = armdyn::loaders::urdf_payload::with_payload_link(
            robot.urdf, arm, frame, "payload", mass, com, inertia,
        )
        .unwrap();
        let back = armdyn::loaders::urdf::from_str(&text, "with_payload.urdf").unwrap();
        assert_eq!(back.joint_names(), model.joint_names());
        let (mut d0, mut d1) = (Data::new(&attached), Data::new(&back));
        for _ in 0..5 {
            let (q, qd, qdd, _) = armdyn::random::random_state(&model, &mut rng);
            let t0 = rnea(&attached, &mut d0, &q, &qd, &qdd, Friction::Full).unwrap().clone();
            let t1 = rnea(&back, &mut d1, &q, &qd, &qdd, Friction::Full).unwrap().clone();
            for i in 0..model.nv() {
                assert!(
                    (t0[i] - t1[i]).abs() < 1e-10 * (1.0 + t0[i].abs()),
                    "{arm} {frame} joint {i}: {t0} vs {t1}"
                );
            }
        }
        // a second payload gets a name of its own
        let twice =
            armdyn::loaders::urdf_payload::with_payload_link(&text, arm, frame, "payload", 1.0, com, inertia)
                .unwrap();
        assert!(twice.contains("<link name=\"payload_2\">"));
        assert!(armdyn::loaders::urdf::from_str(&twice, "twice.urdf").is_ok());
    }
    let err = armdyn::loaders::urdf_payload::with_payload_link(
        armdyn::builtin::robots::find("ur5").unwrap().urdf,
        "ur5",
        "nowhere",
        "payload",
        1.0,
        Vec3::zeros(),
        Mat3::zeros(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("'nowhere'"), "{err}");
}

/// The payload excitation stays within the joint and velocity limits and conditions the
/// payload's regressor better than the seeded Fourier series it starts from.
#[test]
fn the_payload_excitation_is_within_the_limits_and_better_conditioned() {
    for (arm, frame) in ARMS {
        let model = load_model(arm).unwrap();
        let e = armdyn::identify::payload_excitation(&model, frame, 5, 0.1, 1).unwrap();
        println!(
            "{arm}: condition number {:.3} (seeded start {:.3})",
            e.condition_number, e.start_condition_number
        );
        assert!(e.condition_number < 0.7 * e.start_condition_number, "{arm}: {e:?}");
        assert!(e.condition_number < 3.0, "{arm}: {}", e.condition_number);
        let n = model.nv();
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for k in 0..=10_000 {
            e.fourier.eval(k as f64 * 1e-3, &mut q, &mut qd, &mut qdd);
            for (j, joint) in model.joints().iter().enumerate() {
                let l = joint.limits;
                assert!(
                    l.lower.is_none_or(|lo| q[j] >= lo) && l.upper.is_none_or(|hi| q[j] <= hi),
                    "{arm} joint {j}: {}",
                    q[j]
                );
                assert!(l.velocity.is_none_or(|v| qd[j].abs() <= v), "{arm} joint {j}: q̇ {}", qd[j]);
            }
        }
        // seeded: the same search again gives the same trajectory
        assert_eq!(armdyn::identify::payload_excitation(&model, frame, 5, 0.1, 1).unwrap(), e);
    }
    let model = load_model("ur5").unwrap();
    assert!(matches!(
        armdyn::identify::payload_excitation(&model, "nowhere", 5, 0.1, 1),
        Err(Error::Algorithm(AlgorithmError::UnknownFrame { .. }))
    ));
}

/// A log from arrays is the log of the same samples as CSV: the same checks, the same
/// derivatives, bit for bit.
#[test]
fn a_log_from_samples_is_the_log_from_the_same_csv() {
    let model = load_model("ur5").unwrap();
    let log = record(&model, &Fourier::new(&model, 5, 0.1, 1), 1.0, 1e-3, 0.01, 2);
    let names = model.joint_names();
    let mut csv = String::from("t");
    for p in ["q", "tau"] {
        for j in &names {
            csv += &format!(",{p}_{j}");
        }
    }
    csv += "\n";
    for r in 0..log.t.len() {
        csv += &format!("{}", log.t[r]);
        for x in log.q[r].iter().chain(&log.tau[r]) {
            csv += &format!(",{x}");
        }
        csv += "\n";
    }
    let from_csv = Log::from_csv(&csv, "log.csv", &model).unwrap();
    let from_samples =
        Log::from_samples("log", &model, log.t.clone(), log.q.clone(), None, None, log.tau.clone()).unwrap();
    assert_eq!(from_csv, from_samples);
    assert_eq!(from_samples.notes.len(), 2);
    // samples it refuses (τ zero, a row of it for every time), naming the culprit
    let refused = |t: Vec<f64>, q: Vec<Vec<f64>>| {
        let tau = vec![vec![0.0; 6]; t.len()];
        Log::from_samples("log", &model, t, q, None, None, tau).unwrap_err()
    };
    let e = refused(vec![0.0, 0.1, 0.1], vec![vec![0.0; 6]; 3]);
    assert!(e.to_string().contains("log sample 2: time 0.1 does not increase"), "{e}");
    let mut q = vec![vec![0.0; 6]; 3];
    q[1][4] = f64::INFINITY;
    let e = refused(vec![0.0, 0.1, 0.2], q);
    assert!(
        e.to_string().contains("log sample 1: column 'q_wrist_2_joint': 'inf' is not a finite number"),
        "{e}"
    );
    let e = refused(vec![0.0, 0.1], vec![vec![0.0; 6]; 2]);
    assert!(e.to_string().contains("2 data rows: at least 3"), "{e}");
    let e = refused(vec![0.0, 0.1, 0.2], vec![vec![0.0; 5]; 3]);
    assert!(
        matches!(e, Error::Algorithm(AlgorithmError::Dimension { arg: "q", expected: 6, got: 5 })),
        "{e}"
    );
}
