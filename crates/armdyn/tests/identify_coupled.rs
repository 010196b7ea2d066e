//! Identification and payload estimation on models with coupled joints (issue #30): the log and
//! the regressor in the reduced coordinates (`Y = Gᵀ Y_full`; the friction and armature columns
//! of joint j `k_j φ(k_j x_r)` in its primary's row r), the parameters per joint of the tree. On
//! the built-in `panda_with_hand` (`panda_finger_joint2` = 1 · `panda_finger_joint1`) and on
//! random coupled trees: the regressor against the inverse dynamics and against G built by hand;
//! τ and the base parameters recovered to round-off from exact torques (ols, physical); the base
//! parameter count with the couplings against the same tree without; a follower's friction
//! through its primary's row; a payload on a follower's link with its uncertainty; the
//! excitations within every joint's limits; the CSV log's columns.

mod common;
mod log_support;

use common::coulomb::sign;
use common::coupling::rebuild_without_couplings;

use armdyn::algorithms::regressor::Regressor;
use armdyn::identify::{self, payload_parameters, Columns, Log, Method, PayloadOptions};
use armdyn::loaders::urdf::{self, LoadOptions, Mimic};
use armdyn::model::{Inertial, JointKind, JointSpec, ModelBuilder};
use armdyn::simulate::excitation::Fourier;
use armdyn::spatial::{Mat3, Se3, Vec3};
use armdyn::testing::{perturbed_model, random_model, random_state, RandomModelOptions, SplitMix64};
use armdyn::*;
use log_support::record;
use nalgebra::{DMatrix, DVector};

/// Every column: bodies, viscous and Coulomb friction, armature.
const ALL: Columns = Columns { viscous: true, coulomb: true, armature: true };

fn hand(mimic: Mimic) -> Model {
    let robot = builtin::robots::find("panda_with_hand").unwrap();
    urdf::from_str_with(robot.urdf, "panda.urdf", &LoadOptions { mimic, ..Default::default() }).unwrap()
}

/// The hand with armature on every joint (the URDF has none), so that its columns are exercised.
fn hand_with_armature() -> Model {
    let model = hand(Mimic::Couple);
    let armature: Vec<f64> = (0..model.joints().len()).map(|j| 0.01 + 0.002 * j as f64).collect();
    model.with_armature(&armature).unwrap()
}

/// The `k`-th random tree of 8 joints with coupled joints among the seeds from 0 (followers in
/// other branches, chains, multipliers of either sign).
fn random_coupled(k: u64) -> Model {
    (0..)
        .map(|seed| random_model(&RandomModelOptions::coupled(8, seed)).unwrap())
        .filter(Model::is_coupled)
        .nth(k as usize)
        .unwrap()
}

/// G (nv_full × nv) from the couplings, by hand.
fn g_matrix(model: &Model) -> DMatrix<f64> {
    let mut g = DMatrix::zeros(model.nv_full(), model.nv());
    for (k, j) in model.joints().iter().enumerate() {
        g[(model.full_index(k).1, j.idx_v)] = model.coupling_of(&j.name).map_or(1.0, |c| c.multiplier);
    }
    g
}

/// A log of `real` at `samples` random states (the reduced coordinates), with its exact torques
/// (rnea with friction and armature).
fn random_log(real: &Model, samples: usize, seed: u64) -> Log {
    let mut rng = SplitMix64::new(seed);
    let mut data = Data::new(real);
    let mut log = Log { t: vec![], q: vec![], qd: vec![], qdd: vec![], tau: vec![], notes: vec![] };
    for k in 0..samples {
        let (q, qd, qdd, _) = random_state(real, &mut rng);
        let tau = rnea(real, &mut data, &q, &qd, &qdd, Friction::Full).unwrap().as_slice().to_vec();
        log.t.push(0.01 * k as f64);
        log.q.push(q);
        log.qd.push(qd);
        log.qdd.push(qdd);
        log.tau.push(tau);
    }
    log
}

fn relative(got: &DVector<f64>, expected: &DVector<f64>) -> f64 {
    (got - expected).amax() / (1.0 + expected.amax())
}

/// The identification regressor with every column is the inverse dynamics with friction and
/// armature, `Y p = rnea(q, q̇, q̈)` in the reduced coordinates, and its friction and armature
/// blocks are `Gᵀ diag(φ(G x))` with G built by hand: dropping the projection (a follower's
/// coefficients in no row, or in its primary's row without the multiplier) fails both.
#[test]
fn the_regressor_with_friction_and_armature_is_the_coupled_inverse_dynamics() {
    let mut worst = 0.0f64;
    let models: Vec<Model> = std::iter::once(hand_with_armature())
        .chain((0..8).map(|s| perturbed_model(&random_coupled(s), s).unwrap()))
        .collect();
    for (m, model) in models.iter().enumerate() {
        let (n, nj) = (model.nv(), model.joints().len());
        let p = ALL.parameters(model);
        let g = g_matrix(model);
        let (mut data, mut reg) = (Data::new(model), Regressor::new(model));
        let mut block = DMatrix::zeros(n, ALL.count(model));
        let mut rng = SplitMix64::new(40 + m as u64);
        for _ in 0..5 {
            let (q, qd, qdd, _) = random_state(model, &mut rng);
            identify::regressor_row_block(model, &mut data, &mut reg, ALL, &q, &qd, &qdd, &mut block)
                .unwrap();
            let tau = rnea(model, &mut data, &q, &qd, &qdd, Friction::Full).unwrap().clone();
            let err = relative(&(&block * &p), &tau);
            worst = worst.max(err);
            assert!(err < 1e-12, "model {m}: Y p − rnea off by {err:e}");
            // the three blocks against Gᵀ diag(φ(G x)) of the full tree
            let (v_full, a_full) =
                (&g * DVector::from_column_slice(&qd), &g * DVector::from_column_slice(&qdd));
            for (b, phi) in [v_full.clone(), v_full.map(sign), a_full].into_iter().enumerate() {
                let expected = g.transpose() * DMatrix::from_diagonal(&phi);
                let got = block.columns(10 * nj + b * nj, nj);
                let err = (got - &expected).amax();
                assert!(err < 1e-14 * (1.0 + expected.amax()), "model {m}, block {b}: off by {err:e}");
            }
        }
    }
    println!("Y p against rnea with friction and armature: worst relative error {worst:.2e}");
}

/// Exact torques of a perturbed arm at random states: ols reproduces them to round-off and its
/// base parameters are the perturbed arm's `E p`; the physical fit is consistent and predicts
/// held-out states; on the hand and on random coupled trees.
#[test]
fn identifying_a_coupled_model_recovers_the_torques_and_the_base_parameters() {
    let cases: Vec<(String, Model, u64)> =
        std::iter::once(("panda_with_hand".to_string(), hand_with_armature(), 3))
            .chain((0..6).map(|s| (format!("random coupled tree {s}"), random_coupled(s), s)))
            .collect();
    for (name, catalogue, seed) in cases {
        let real = perturbed_model(&catalogue, seed).unwrap();
        let p_real = ALL.parameters(&real);
        let samples = 4 * ALL.count(&catalogue) / catalogue.nv() + 50;
        let log = random_log(&real, samples, seed);
        let ols = identify::identify(&catalogue, &log, ALL, Method::Ols).unwrap();
        let beta_real = ols.base.of(&p_real);
        let (tau_err, beta_err) = (ols.fit.relative_error, relative(&ols.beta, &beta_real));
        println!(
            "{name}: {} parameters, {} base; ols relative torque error {tau_err:.2e}, base parameters off by {beta_err:.2e} (condition {:.2e})",
            ols.names.len(),
            ols.base.len(),
            ols.fit.condition_number
        );
        assert!(tau_err < 1e-10, "{name}: relative torque error {tau_err:e}");
        assert!(beta_err < 1e-8, "{name}: base parameters off by {beta_err:e}");
        assert!(relative(&ols.base.of(&ols.parameters), &beta_real) < 1e-8, "{name}: E p̂ ≠ β̂");
        let physical = identify::identify(&catalogue, &log, ALL, Method::Physical).unwrap();
        let model = identify::model_with_parameters(&catalogue, ALL, &physical.parameters)
            .unwrap_or_else(|e| panic!("{name}: the physical set is not consistent: {e}"));
        let held_out = random_log(&real, 20, seed + 100);
        let mut data = Data::new(&model);
        let (mut num, mut den) = (0.0, 0.0);
        for r in 0..held_out.t.len() {
            let tau =
                rnea(&model, &mut data, &held_out.q[r], &held_out.qd[r], &held_out.qdd[r], Friction::Full)
                    .unwrap();
            num += (tau - DVector::from_column_slice(&held_out.tau[r])).norm_squared();
            den += held_out.tau[r].iter().map(|x| x * x).sum::<f64>();
        }
        let held = (num / den).sqrt();
        println!(
            "  physical: relative torque error {:.2e}, held out {held:.2e}",
            physical.fit.relative_error
        );
        assert!(physical.fit.relative_error < 1e-6 && held < 1e-6, "{name}: physical {held:e}");
    }
}

/// The base parameter counts of the hand with its fingers coupled (nv 8), the same tree with
/// every joint independent (`mimic="ignore"`, nv 9) and the Panda without the fingers, and on
/// random trees with and without their couplings: a coupling merges combinations that the
/// follower's own row told apart.
#[test]
fn couplings_merge_base_parameters() {
    let columns = Columns::from_friction(Friction::Full);
    let count = |m: &Model| identify::base_parameters(m, columns, 60, 7).unwrap();
    let (coupled, free, arm) = (hand(Mimic::Couple), hand(Mimic::Ignore), load_model("panda").unwrap());
    let (bc, bf, ba) = (count(&coupled), count(&free), count(&arm));
    println!(
        "base parameters: panda {} of {}, panda_with_hand coupled {} of {}, independent fingers {} of {}",
        ba.len(),
        columns.count(&arm),
        bc.len(),
        columns.count(&coupled),
        bf.len(),
        columns.count(&free)
    );
    let names = columns.names(&coupled);
    for (what, b) in [("coupled", &bc), ("independent", &bf)] {
        for line in b.names(&names).iter().filter(|n| n.contains("_8") || n.contains("_9")) {
            println!("  {what}: {line}");
        }
    }
    assert_eq!(columns.count(&coupled), columns.count(&free), "the same parameters, per joint of the tree");
    // 5 fewer with the coupling: the two finger rows become one (the gripper's one coordinate),
    // so what only their difference told apart merges: the fingers' friction (b_8 + b_9,
    // tc_8 + tc_9), their first moments along the hand axis (mc_z_9 − mc_z_8 only), and link 7's
    // first moments across it (mc_x_7, mc_y_7 fold into mc_x_8, mc_y_8, mc_x_9, mc_y_9)
    assert_eq!((ba.len(), bc.len(), bf.len()), (57, 64, 69));
    // the two fingers' friction is one combination, b_8 + b_9 (k = 1): columns proportional
    let e = bc.map(columns.count(&coupled));
    let col = |name: &str| e.column(names.iter().position(|n| n == name).unwrap()).into_owned();
    assert!((col("b_9") - col("b_8")).amax() < 1e-12 && col("b_8").amax() > 0.5, "b_8, b_9 combine");
    assert!((col("tc_9") - col("tc_8")).amax() < 1e-12, "tc_8, tc_9 combine");
    for seed in 0..6 {
        let model = random_coupled(seed);
        let free = rebuild_without_couplings(&model);
        let (c, f) = (count(&model).len(), count(&free).len());
        println!(
            "random coupled tree {seed}: {} couplings, base parameters {c} (without the couplings {f})",
            model.couplings().len()
        );
        // at least a follower's friction merges with its primary's (b_i + k² b_j)
        assert!(c < f, "seed {seed}: {c} ≥ {f}");
    }
}

/// A three-joint arm whose third joint follows the second with k = −2 from another branch: the
/// follower's friction acts in its primary's row, `b_2 + k² b_3` and `τc_2 + |k| τc_3`, which the
/// base parameters combine and the fit recovers exactly; without the projection its columns would
/// be zero (or carry k instead of k²) and the check fails.
#[test]
fn a_followers_friction_is_identified_through_its_primary() {
    let k = -2.0;
    let mut b = ModelBuilder::new("follower");
    let body = |m: f64, x: f64| Inertial {
        mass: m,
        com: Vec3::new(x, 0.05, -0.02),
        inertia: Mat3::from_diagonal(&Vec3::new(0.02, 0.03, 0.04)),
    };
    b.add_link("base", None).add_link("l1", Some(body(2.0, 0.1))).add_link("l2", Some(body(1.0, 0.3)));
    b.add_link("l3", Some(body(0.7, 0.2)));
    let at = |x: f64| Se3::from_translation(Vec3::new(x, 0.0, 0.1));
    b.add_joint(
        JointSpec::new("j1", JointKind::Revolute, "base", "l1", Vec3::z()).damping(0.3).friction(0.1),
    );
    b.add_joint(
        JointSpec::new("j2", JointKind::Revolute, "l1", "l2", Vec3::y())
            .origin(at(0.4))
            .damping(0.5)
            .friction(0.4),
    );
    b.add_joint(
        JointSpec::new("j3", JointKind::Revolute, "l1", "l3", Vec3::x())
            .origin(at(-0.3))
            .damping(0.2)
            .friction(0.25),
    );
    b.couple("j3", "j2", k, 0.1);
    let real = b.build().unwrap();
    assert_eq!((real.nv(), real.nv_full()), (2, 3));
    let columns = Columns::from_friction(Friction::Full);
    let names = columns.names(&real);
    let at_name = |v: &DVector<f64>, name: &str| v[names.iter().position(|n| n == name).unwrap()];
    let base = identify::base_parameters(&real, columns, 60, 3).unwrap();
    let e = base.map(columns.count(&real));
    let column = |name: &str| e.column(names.iter().position(|n| n == name).unwrap()).into_owned();
    assert!((column("b_3") - column("b_2") * (k * k)).amax() < 1e-12, "b_3 enters as k² b_2's column");
    assert!((column("tc_3") - column("tc_2") * k.abs()).amax() < 1e-12, "tc_3 enters as |k| tc_2's column");
    assert!(column("b_2").amax() > 0.1, "b_2 is seen");
    let log = random_log(&real, 200, 5);
    let id = identify::identify(&real, &log, columns, Method::Ols).unwrap();
    let p = &id.parameters;
    let (b_combination, tc_combination) =
        (at_name(p, "b_2") + k * k * at_name(p, "b_3"), at_name(p, "tc_2") + k.abs() * at_name(p, "tc_3"));
    println!(
        "b_2 + k² b_3 = {b_combination} (real 1.3), tc_2 + |k| tc_3 = {tc_combination} (real 0.9); b_1 = {}",
        at_name(p, "b_1")
    );
    assert!((b_combination - 1.3).abs() < 1e-10 && (tc_combination - 0.9).abs() < 1e-10);
    assert!((at_name(p, "b_1") - 0.3).abs() < 1e-10 && (at_name(p, "tc_1") - 0.1).abs() < 1e-10);
    assert!(id.fit.relative_error < 1e-12, "{:e}", id.fit.relative_error);
}

/// A tool on the right finger (moved by the coupled `panda_finger_joint2`) and one on the hand:
/// estimated from exact torques to round-off, and from 1 % noise within a few of the reported
/// standard deviations, physically consistent; with the friction re-fitted, the fingers'
/// combination b_8 + b_9 is recovered and their split is reported unseen.
#[test]
fn a_payload_on_a_coupled_model_is_estimated_with_its_uncertainty() {
    let arm = hand(Mimic::Couple);
    let (mass, com) = (0.4, Vec3::new(0.01, 0.02, 0.03));
    let inertia = Mat3::new(4e-4, 2e-5, -1e-5, 2e-5, 5e-4, 3e-5, -1e-5, 3e-5, 3e-4);
    let truth = DVector::from_row_slice(&payload_parameters(mass, com, inertia));
    for frame in ["panda_rightfinger", "panda_hand"] {
        let real = arm.clone().with_payload(frame, mass, com, inertia).unwrap();
        let excitation = identify::payload_excitation(&arm, frame, 5, 0.1, 2).unwrap().fourier;
        for (noise, seed) in [(0.0, 0), (0.01, 4)] {
            let log = record(&real, &excitation, 10.0, 0.005, noise, seed);
            let est = identify::estimate_payload(&arm, &log, frame, PayloadOptions::default()).unwrap();
            let (m_std, c_std) = (est.mass.1.unwrap(), est.com.1.unwrap());
            let (m_err, c_err) = ((est.mass.0 - mass).abs(), est.com.0 - com);
            println!(
                "{frame}, noise {noise}: mass {:.6} ± {m_std:.1e} kg (error {m_err:.1e}), com error {:.1e} m (σ {:.1e}); condition {:.2e}, unseen {:?}",
                est.mass.0,
                c_err.amax(),
                c_std.amax(),
                est.condition_number,
                est.unseen
            );
            assert!(est.physically_consistent, "{frame}: {:?}", est.warnings);
            if noise == 0.0 {
                assert!(m_err < 1e-8 && c_err.amax() < 1e-8, "{frame}: {m_err:e}, {:e}", c_err.amax());
                assert!(relative(&est.least_squares.rows(0, 10).into_owned(), &truth) < 1e-6, "{frame}");
            } else {
                assert!(m_err <= 4.0 * m_std && m_std < 0.02 * mass, "{frame}: {m_err:e} vs σ {m_std:e}");
                for a in 0..3 {
                    assert!(
                        c_err[a].abs() <= 4.0 * c_std[a] && c_std[a] < 5e-3,
                        "{frame} com {a}: {c_err:?} vs {c_std:?}"
                    );
                }
            }
            // the estimate's torques are the real arm's
            let predicted = est.predict(&arm, &log.q, &log.qd, &log.qdd).unwrap();
            let err = identify::relative_rms(&predicted, &log.tau);
            assert!(err < if noise == 0.0 { 1e-9 } else { 2.0 * noise }, "{frame}: {err:e}");
        }
    }
    // the arm's friction re-fitted alongside a payload on the hand
    let n = arm.joints().len();
    let mut rng = SplitMix64::new(9);
    let damping: Vec<f64> = (0..n).map(|_| rng.uniform(0.2, 1.0)).collect();
    let coulomb: Vec<f64> = (0..n).map(|_| rng.uniform(0.1, 0.5)).collect();
    let real = arm
        .clone()
        .with_friction(&damping, &coulomb)
        .unwrap()
        .with_payload("panda_hand", mass, com, inertia)
        .unwrap();
    let excitation = identify::payload_excitation(&arm, "panda_hand", 5, 0.1, 2).unwrap().fourier;
    let log = record(&real, &excitation, 10.0, 0.005, 0.0, 0);
    let options = PayloadOptions { method: Method::Physical, friction: Friction::Full };
    let est = identify::estimate_payload(&arm, &log, "panda_hand", options).unwrap();
    let p = est.parameters.as_slice();
    let (b, tc) = (&p[10..10 + n], &p[10 + n..10 + 2 * n]);
    for j in 0..7 {
        assert!(
            (b[j] - damping[j]).abs() < 1e-6 && (tc[j] - coulomb[j]).abs() < 1e-6,
            "joint {j}: {} {}",
            b[j],
            tc[j]
        );
    }
    let (sum_b, sum_tc) = (b[7] + b[8], tc[7] + tc[8]);
    println!(
        "fingers: b_8 + b_9 = {sum_b} (real {}), tc_8 + tc_9 = {sum_tc} (real {}); unseen {:?}",
        damping[7] + damping[8],
        coulomb[7] + coulomb[8],
        est.unseen
    );
    assert!(
        (sum_b - damping[7] - damping[8]).abs() < 1e-6 && (sum_tc - coulomb[7] - coulomb[8]).abs() < 1e-6
    );
    assert_eq!(est.unseen, ["b_8", "b_9", "tc_8", "tc_9"]);
    assert!((est.mass.0 - mass).abs() < 1e-6, "{}", est.mass.0);
    let carrying = est.model(&arm).unwrap();
    let predicted: Vec<Vec<f64>> = {
        let mut data = Data::new(&carrying);
        (0..log.t.len())
            .map(|r| {
                rnea(&carrying, &mut data, &log.q[r], &log.qd[r], &log.qdd[r], Friction::Full)
                    .unwrap()
                    .as_slice()
                    .to_vec()
            })
            .collect()
    };
    assert!(identify::relative_rms(&predicted, &log.tau) < 1e-6);
}

/// Every joint of the tree within its position and velocity limits along an identification
/// excitation of the hand (the fingers' range [0, 0.04] m) and a payload excitation on a
/// follower's link; random coupled trees' too.
#[test]
fn excitations_keep_every_joint_within_its_limits() {
    let model = hand(Mimic::Couple);
    let payload = identify::payload_excitation(&model, "panda_rightfinger", 4, 0.1, 3).unwrap();
    println!(
        "payload excitation on panda_rightfinger: condition {:.3} (start {:.3})",
        payload.condition_number, payload.start_condition_number
    );
    assert!(
        payload.condition_number.is_finite() && payload.condition_number <= payload.start_condition_number
    );
    let mut cases = vec![(model.clone(), Fourier::new(&model, 5, 0.1, 1)), (model, payload.fourier)];
    cases.extend((0..6).map(|s| {
        let m = random_coupled(s);
        let f = Fourier::new(&m, 5, 0.1, s);
        (m, f)
    }));
    for (c, (model, fourier)) in cases.iter().enumerate() {
        let n = model.nv();
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let period = std::f64::consts::TAU / fourier.omega;
        for s in 0..=400 {
            fourier.eval(period * s as f64 / 400.0, &mut q, &mut qd, &mut qdd);
            let (q_full, v_full) = (model.full_configuration(&q).unwrap(), model.full_velocity(&qd).unwrap());
            for (k, j) in model.joints().iter().enumerate() {
                let (iq, iv) = model.full_index(k);
                let (lo, hi) =
                    (j.limits.lower.unwrap_or(f64::NEG_INFINITY), j.limits.upper.unwrap_or(f64::INFINITY));
                assert!(
                    q_full[iq] >= lo - 1e-12 && q_full[iq] <= hi + 1e-12,
                    "case {c}, {}: q {} outside [{lo}, {hi}]",
                    j.name,
                    q_full[iq]
                );
                if let Some(v) = j.limits.velocity {
                    assert!(
                        v_full[iv].abs() <= v * (1.0 + 1e-12),
                        "case {c}, {}: q̇ {} beyond {v}",
                        j.name,
                        v_full[iv]
                    );
                }
            }
        }
    }
}

/// A CSV log of a coupled model has the independent joints' columns (the simulator's layout): a
/// coupled joint needs none, and a missing column's error lists the eight expected.
#[test]
fn a_coupled_models_csv_log_has_the_independent_joints_columns() {
    let model = hand(Mimic::Couple);
    let joints: Vec<&str> = model.joint_names().into_iter().filter(|j| *j != "panda_finger_joint2").collect();
    let header: Vec<String> =
        ["q", "qd", "tau"].iter().flat_map(|p| joints.iter().map(move |j| format!("{p}_{j}"))).collect();
    let mut text = format!("t,{}\n", header.join(","));
    for k in 0..5 {
        let row: Vec<String> = (0..24).map(|c| format!("{}", 0.01 * (c + k) as f64)).collect();
        text += &format!("{},{}\n", 0.01 * k as f64, row.join(","));
    }
    let log = Log::from_csv(&text, "hand.csv", &model).unwrap();
    assert_eq!((log.q[0].len(), log.qd[0].len(), log.qdd[0].len(), log.tau[0].len()), (8, 8, 8, 8));
    let without = text.replacen("q_panda_finger_joint1", "q_elsewhere", 1);
    let err = Log::from_csv(&without, "hand.csv", &model).unwrap_err().to_string();
    assert!(err.contains("q_panda_finger_joint1") && !err.contains("panda_finger_joint2"), "{err}");
    // a log of the full tree's length is refused naming the column
    let mut long = log.clone();
    long.q[1].push(0.0);
    let err = identify::identify(&model, &long, Columns::default(), Method::Ols).unwrap_err().to_string();
    assert!(err.contains("log.q"), "{err}");
}
