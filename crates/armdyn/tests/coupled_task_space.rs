//! The task-space and remaining algorithms on models with coupled joints (issue #30), in the
//! reduced coordinates, each against its definition computed independently: on random coupled
//! trees (followers in any branch, chains, multipliers of either sign, offsets) and
//! `panda_with_hand`,
//!
//! - the full-tree quantity of the same tree with every joint independent, at
//!   `q_full = G q + c`, `q̇_full = G q̇`, `q̈_full = G q̈`, projected by an explicit G: the frame
//!   motions equal, `J = J_full G`, `J̇ = J̇_full G`, `H_b = Σ_i G_ib H_full,i G`,
//!   `A_g = A_g,full G`, `τ_gc = Gᵀ τ_gc,full` (and every frame on a follower's branch shows that
//!   G is not the identity there: the test fails if the projection is dropped);
//! - central differences in the reduced coordinates: `J̇ = d/dt J(q + t q̇)`, `H_k = ∂J/∂q_k`,
//!   `d/dt (J q̇) = J q̈ + J̇ q̇` along a trajectory, `l = m ċ`, `τ_gc = −∂P_gc/∂q`;
//! - the reduced dense M: `Λ⁻¹ = J M⁻¹ Jᵀ`, `Λ = (J M⁻¹ Jᵀ)⁻¹`, `J̄ = M⁻¹ Jᵀ Λ`, `J N = 0`,
//!   `Λ ẍ + μ + p = F` through forward dynamics, `cholesky_factor`'s solve against M;
//! - the operational-space controller driving the hand of `panda_with_hand` to a distant pose.

use armdyn::algorithms::cholesky::{cholesky_factor, cholesky_solve_in_place};
use armdyn::algorithms::passive::{gravity_compensation, gravity_compensation_energy};
use armdyn::loaders::urdf::{LoadOptions, Mimic};
use armdyn::simulate::task_space::{rotation_vector, PoseTarget};
use armdyn::simulate::{Controller, Input, Integrator, Settings, Simulator};
use armdyn::spatial::Motion;
use armdyn::testing::{random_model, random_state, RandomModelOptions, SplitMix64};
use armdyn::*;
use nalgebra::{DMatrix, DVector, Matrix6xX};

mod common;
use common::coupling::{g_matrix, rebuild_without_couplings};
use common::{central_gradient, central_points, tol};
mod hygiene;
use hygiene::with_gravity_compensation;

const REFERENCES: [ReferenceFrame; 3] =
    [ReferenceFrame::World, ReferenceFrame::LocalWorldAligned, ReferenceFrame::Local];

/// A coupled model, the same tree with every joint independent, and G.
struct Pair {
    model: Model,
    free: Model,
    g: DMatrix<f64>,
}

/// Random coupled trees (gravity compensation on every body) and the hand (its mimic joint
/// loaded as an independent joint for the free model, the same tree).
fn pairs() -> Vec<Pair> {
    let mut out: Vec<Pair> = (0..12u64)
        .map(|seed| random_model(&RandomModelOptions::coupled(10, seed)).unwrap())
        .filter(|m| m.is_coupled())
        .take(5)
        .map(|model| {
            let model = with_gravity_compensation(model);
            let free = with_gravity_compensation(rebuild_without_couplings(&model));
            let g = g_matrix(&model);
            Pair { model, free, g }
        })
        .collect();
    let model = load_model("panda_with_hand").unwrap();
    let free = builtin::robots::load_with(
        "panda_with_hand",
        &LoadOptions { mimic: Mimic::Ignore, ..Default::default() },
    )
    .unwrap()
    .unwrap();
    let g = g_matrix(&model);
    out.push(Pair { model, free, g });
    assert_eq!(out.len(), 6);
    for p in &out {
        assert!(p.free.nv() == p.model.nv_full() && !p.free.is_coupled(), "{}", p.model.name);
    }
    out
}

/// The frame of every joint (the same joint index in both models).
fn joint_frames(p: &Pair) -> Vec<(TaskFrame, TaskFrame)> {
    (0..p.model.joints().len())
        .map(|j| (TaskFrame::of_joint(&p.model, j).unwrap(), TaskFrame::of_joint(&p.free, j).unwrap()))
        .collect()
}

fn assert_close(what: &str, got: &[f64], want: &[f64], tol: f64) {
    assert_eq!(got.len(), want.len(), "{what}: lengths");
    let s = 1.0 + want.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for (k, (g, w)) in got.iter().zip(want).enumerate() {
        assert!((g - w).abs() <= tol * s, "{what}[{k}]: {g:e}, expected {w:e} (tolerance {:e})", tol * s);
    }
}

fn six(m: &Motion) -> [f64; 6] {
    m.to_array()
}

/// A 6 × n matrix as a DMatrix.
fn dense(m: &Matrix6xX<f64>) -> DMatrix<f64> {
    DMatrix::from_column_slice(6, m.ncols(), m.as_slice())
}

/// J and J̇ of `frame` at (q, q̇).
fn jacobians(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    frame: &TaskFrame,
    rf: ReferenceFrame,
) -> (DMatrix<f64>, DMatrix<f64>) {
    let (mut data, mut jac) = (Data::new(model), FrameJacobians::new(model));
    frame_jacobian_time_variation(model, &mut data, &mut jac, q, qd, frame, rf).unwrap();
    (dense(&jac.jacobian), dense(&jac.jacobian_dot))
}

#[test]
fn every_task_space_quantity_is_the_full_trees_projected_by_g() {
    // frames whose J_full G differs from J_full's independent columns: the projection matters
    let mut projected = 0;
    for p in pairs() {
        let (model, free, g) = (&p.model, &p.free, &p.g);
        let (mut dc, mut df) = (Data::new(model), Data::new(free));
        let (mut hc, mut hf) = (KinematicHessian::new(model), KinematicHessian::new(free));
        let mut rng = SplitMix64::new(7);
        // the independent joints' full dofs: J_full's columns there are J without the followers
        let independent: Vec<usize> = (0..model.joints().len())
            .filter(|&k| model.is_independent(&model.joints()[k]))
            .flat_map(|k| {
                let i = model.full_index(k).1;
                i..i + model.joints()[k].kind.nv()
            })
            .collect();
        assert_eq!(independent.len(), model.nv(), "{}", model.name);
        for _ in 0..2 {
            let (q, qd, qdd, _) = random_state(model, &mut rng);
            let (qf, vf, af) = (
                model.full_configuration(&q).unwrap(),
                model.full_velocity(&qd).unwrap(),
                model.full_velocity(&qdd).unwrap(),
            );
            for (fc, ff) in joint_frames(&p) {
                for rf in REFERENCES {
                    let what = |k: &str| format!("{} {} {rf:?}: {k}", model.name, fc.name(model));
                    let (v, vfree) = (
                        frame_velocity(model, &mut dc, &q, &qd, &fc, rf).unwrap(),
                        frame_velocity(free, &mut df, &qf, &vf, &ff, rf).unwrap(),
                    );
                    assert_close(&what("twist"), &six(&v), &six(&vfree), tol::ALGEBRAIC);
                    let a = frame_acceleration(model, &mut dc, &q, &qd, &qdd, &fc, rf).unwrap();
                    let afree = frame_acceleration(free, &mut df, &qf, &vf, &af, &ff, rf).unwrap();
                    assert_close(&what("spatial acceleration"), &six(&a), &six(&afree), tol::ALGEBRAIC);
                    let c = frame_classical_acceleration(model, &mut dc, &q, &qd, &qdd, &fc, rf).unwrap();
                    let cfree = frame_classical_acceleration(free, &mut df, &qf, &vf, &af, &ff, rf).unwrap();
                    assert_close(&what("classical acceleration"), &six(&c), &six(&cfree), tol::ALGEBRAIC);
                    let b = frame_bias_acceleration(model, &mut dc, &q, &qd, &fc, rf).unwrap();
                    let bfree = frame_bias_acceleration(free, &mut df, &qf, &vf, &ff, rf).unwrap();
                    assert_close(&what("bias acceleration"), &six(&b), &six(&bfree), tol::ALGEBRAIC);
                    // J = J_full G, J̇ = J̇_full G
                    let (j, jd) = jacobians(model, &q, &qd, &fc, rf);
                    let (jf, jdf) = jacobians(free, &qf, &vf, &ff, rf);
                    assert_close(&what("J"), j.as_slice(), (&jf * g).as_slice(), tol::ALGEBRAIC);
                    assert_close(&what("J̇"), jd.as_slice(), (&jdf * g).as_slice(), tol::ALGEBRAIC);
                    if (&jf * g - jf.select_columns(&independent)).amax() > 1e-3 {
                        projected += 1;
                    }
                    // H_b = Σ_i G_ib H_full,i G
                    let h = kinematic_hessian(model, &mut dc, &mut hc, &q, &fc, rf).unwrap().h.clone();
                    let h_full = kinematic_hessian(free, &mut df, &mut hf, &qf, &ff, rf).unwrap();
                    for (b, hb) in h.iter().enumerate() {
                        let mut want = DMatrix::zeros(6, model.nv());
                        for (i, hi) in h_full.h.iter().enumerate() {
                            want += dense(hi) * g * g[(i, b)];
                        }
                        assert_close(
                            &what(&format!("H_{b}")),
                            hb.as_slice(),
                            want.as_slice(),
                            tol::ALGEBRAIC,
                        );
                    }
                }
            }
            // A_g = A_g,full G, h_g = A_g,full q̇_full
            let (mut cc, mut cf) = (Centroidal::new(model), Centroidal::new(free));
            let a_g = dense(centroidal_map(model, &mut dc, &mut cc, &q).unwrap());
            let a_full = dense(centroidal_map(free, &mut df, &mut cf, &qf).unwrap());
            assert_close(
                &format!("{}: A_g", model.name),
                a_g.as_slice(),
                (&a_full * g).as_slice(),
                tol::ALGEBRAIC,
            );
            let h = centroidal_momentum(model, &mut dc, &mut cc, &q, &qd).unwrap();
            let hfree = centroidal_momentum(free, &mut df, &mut cf, &qf, &vf).unwrap();
            assert_close(
                &format!("{}: h_g", model.name),
                &[h.n.x, h.n.y, h.n.z, h.f.x, h.f.y, h.f.z],
                &[hfree.n.x, hfree.n.y, hfree.n.z, hfree.f.x, hfree.f.y, hfree.f.z],
                tol::ALGEBRAIC,
            );
            // τ_gc = Gᵀ τ_gc,full, P_gc the same
            let (mut tau, mut forces) = (vec![0.0; model.nv()], vec![[0.0; 6]; model.nv_full()]);
            let (mut tau_f, mut forces_f) = (vec![0.0; free.nv()], vec![[0.0; 6]; free.nv()]);
            gravity_compensation(model, &mut dc, &q, &mut tau, &mut forces).unwrap();
            gravity_compensation(free, &mut df, &qf, &mut tau_f, &mut forces_f).unwrap();
            let want = g.transpose() * DVector::from_column_slice(&tau_f);
            assert_close(&format!("{}: τ_gc", model.name), &tau, want.as_slice(), tol::ALGEBRAIC);
            let (e, ef) = (
                gravity_compensation_energy(model, &mut dc, &q).unwrap(),
                gravity_compensation_energy(free, &mut df, &qf).unwrap(),
            );
            assert_close(&format!("{}: P_gc", model.name), &[e], &[ef], tol::ALGEBRAIC);
        }
    }
    assert!(projected > 20, "only {projected} frames move with a follower");
}

/// J of `frame` at q (reduced).
fn j_at(model: &Model, q: &[f64], frame: &TaskFrame, rf: ReferenceFrame) -> DMatrix<f64> {
    jacobians(model, q, &vec![0.0; model.nv()], frame, rf).0
}

#[test]
fn the_task_space_quantities_are_derivatives_in_the_reduced_coordinates() {
    let h = 1e-5;
    for p in pairs() {
        let model = &p.model;
        let n = model.nv();
        let mut data = Data::new(model);
        let mut hess = KinematicHessian::new(model);
        let (q, qd, qdd, _) = random_state(model, &mut SplitMix64::new(21));
        for (frame, _) in joint_frames(&p) {
            for rf in REFERENCES {
                let what = |k: &str| format!("{} {} {rf:?}: {k}", model.name, frame.name(model));
                let (j, jd) = jacobians(model, &q, &qd, &frame, rf);
                // J̇ = d/dt J(q + t q̇)
                let (qp, qm) = central_points(&q, &qd, h);
                let numeric = (j_at(model, &qp, &frame, rf) - j_at(model, &qm, &frame, rf)) / (2.0 * h);
                assert_close(&what("J̇"), jd.as_slice(), numeric.as_slice(), tol::FINITE_DIFFERENCE);
                // H_k = ∂J/∂q_k, and Σ_k H_k q̇_k = J̇
                let hk = kinematic_hessian(model, &mut data, &mut hess, &q, &frame, rf).unwrap().h.clone();
                let mut sum = DMatrix::zeros(6, n);
                for (k, hk) in hk.iter().enumerate() {
                    let e: Vec<f64> = (0..n).map(|i| f64::from(u8::from(i == k))).collect();
                    let (qp, qm) = central_points(&q, &e, h);
                    let numeric = (j_at(model, &qp, &frame, rf) - j_at(model, &qm, &frame, rf)) / (2.0 * h);
                    assert_close(
                        &what(&format!("H_{k}")),
                        hk.as_slice(),
                        numeric.as_slice(),
                        tol::FINITE_DIFFERENCE,
                    );
                    sum += dense(hk) * qd[k];
                }
                assert_close(&what("Σ H_k q̇_k"), sum.as_slice(), jd.as_slice(), tol::ALGEBRAIC);
                // d/dt (J q̇) along q(t) = q + t q̇ + ½ t² q̈: J q̈ + J̇ q̇, the spatial acceleration
                // in World and Local, the classical in LocalWorldAligned; the bias J̇ q̇ there
                let at = |t: f64| -> DVector<f64> {
                    let qt: Vec<f64> = (0..n).map(|i| q[i] + t * qd[i] + 0.5 * t * t * qdd[i]).collect();
                    let vt: Vec<f64> = (0..n).map(|i| qd[i] + t * qdd[i]).collect();
                    j_at(model, &qt, &frame, rf) * DVector::from_column_slice(&vt)
                };
                let numeric = (at(h) - at(-h)) / (2.0 * h);
                let analytic = &j * DVector::from_column_slice(&qdd) + &jd * DVector::from_column_slice(&qd);
                assert_close(
                    &what("J q̈ + J̇ q̇"),
                    analytic.as_slice(),
                    numeric.as_slice(),
                    tol::FINITE_DIFFERENCE,
                );
                let a = match rf {
                    ReferenceFrame::LocalWorldAligned => {
                        let b = frame_bias_acceleration(model, &mut data, &q, &qd, &frame, rf).unwrap();
                        let jdqd = &jd * DVector::from_column_slice(&qd);
                        assert_close(&what("bias = J̇ q̇"), &six(&b), jdqd.as_slice(), tol::ALGEBRAIC);
                        frame_classical_acceleration(model, &mut data, &q, &qd, &qdd, &frame, rf).unwrap()
                    }
                    _ => frame_acceleration(model, &mut data, &q, &qd, &qdd, &frame, rf).unwrap(),
                };
                assert_close(&what("acceleration"), &six(&a), analytic.as_slice(), tol::ALGEBRAIC);
            }
        }
        // l = m ċ: the linear momentum by the centre of mass moving along q̇
        let mut cm = Centroidal::new(model);
        let hg = centroidal_momentum(model, &mut data, &mut cm, &q, &qd).unwrap();
        let (qp, qm) = central_points(&q, &qd, h);
        let cdot = (center_of_mass(model, &mut data, &qp).unwrap()
            - center_of_mass(model, &mut data, &qm).unwrap())
            / (2.0 * h);
        let l = cdot * cm.mass;
        assert_close(
            &format!("{}: l = m ċ", model.name),
            hg.f.as_slice(),
            l.as_slice(),
            tol::FINITE_DIFFERENCE,
        );
        // τ_gc = −∂P_gc/∂q
        if !model.gravity_compensation().is_empty() {
            let (mut tau, mut forces) = (vec![0.0; n], vec![[0.0; 6]; model.nv_full()]);
            gravity_compensation(model, &mut data, &q, &mut tau, &mut forces).unwrap();
            let grad = central_gradient(&q, h, |x| {
                gravity_compensation_energy(model, &mut Data::new(model), x).unwrap()
            });
            assert_close(
                &format!("{}: τ_gc = −∇P_gc", model.name),
                &tau,
                (-grad).as_slice(),
                tol::FINITE_DIFFERENCE,
            );
        }
    }
}

#[test]
fn the_operational_space_quantities_are_those_of_the_reduced_dense_mass_matrix() {
    let mut checked = 0;
    for p in pairs() {
        let model = &p.model;
        let n = model.nv();
        let mut data = Data::new(model);
        let mut rng = SplitMix64::new(31);
        let (q, qd, _, tau0) = random_state(model, &mut rng);
        let m = crba(model, &mut data, &q).unwrap().clone();
        let minv = m.clone().try_inverse().unwrap();
        // cholesky_factor: L Lᵀ = the reduced M, its solve M⁻¹ b
        cholesky_factor(model, &mut data).unwrap();
        let mut x = DVector::from_column_slice(&tau0);
        cholesky_solve_in_place(&data, &mut x);
        assert_close(
            &format!("{}: M⁻¹ b by cholesky_factor", model.name),
            x.as_slice(),
            (&minv * DVector::from_column_slice(&tau0)).as_slice(),
            tol::SOLVE,
        );
        for task in [Task::Pose, Task::Position] {
            let d = task.dim();
            let mut osim = OperationalSpace::new(model, task);
            for (frame, _) in joint_frames(&p) {
                for rf in REFERENCES {
                    let what = |k: &str| format!("{} {} {rf:?} {task:?}: {k}", model.name, frame.name(model));
                    let jf = j_at(model, &q, &frame, rf);
                    let j = DMatrix::from_fn(d, n, |r, c| jf[(task.row(r), c)]);
                    let dense_li = &j * &minv * j.transpose();
                    let li =
                        osim_inertia_inverse(model, &mut data, &mut osim, &q, &frame, rf).unwrap().clone();
                    assert_close(&what("Λ⁻¹"), li.as_slice(), dense_li.as_slice(), tol::SOLVE);
                    assert_eq!(li, li.transpose(), "{}", what("Λ⁻¹ symmetric"));
                    // Λ = (J M⁻¹ Jᵀ)⁻¹ where J has full row rank (σ_min of the task rows)
                    let sigma = j.clone().svd(false, false).singular_values.min();
                    if n < d || sigma < 0.05 {
                        continue;
                    }
                    let os = operational_space(model, &mut data, &mut osim, &q, &qd, &frame, rf).unwrap();
                    let lambda = dense_li.clone().try_inverse().unwrap();
                    assert_close(&what("Λ"), os.lambda.as_slice(), lambda.as_slice(), 1e-7);
                    let jbar = &minv * j.transpose() * &os.lambda;
                    assert_close(&what("J̄"), os.jbar.as_slice(), jbar.as_slice(), 1e-8);
                    assert_close(&what("J N"), (&j * &os.null_space).as_slice(), &vec![0.0; d * n], 1e-8);
                    // Λ ẍ + μ + p = F with q̈ = FD(q, q̇, Jᵀ F) and ẍ = J q̈ + a_b
                    let f = DVector::from_fn(d, |_, _| rng.normal());
                    let tau = j.transpose() * &f;
                    let (lam, mu, pp, bias) =
                        (os.lambda.clone(), os.mu.clone(), os.p.clone(), os.bias_acceleration.to_array());
                    let qdd = aba(model, &mut data, &q, &qd, tau.as_slice(), Friction::None).unwrap().clone();
                    let xdd = &j * &qdd + DVector::from_fn(d, |r, _| bias[task.row(r)]);
                    assert_close(&what("Λ ẍ + μ + p"), (&lam * xdd + mu + pp).as_slice(), f.as_slice(), 1e-6);
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 40, "{checked} tasks checked");
}

/// The hand of `panda_with_hand` driven by the operational-space controller from the Panda's
/// ready posture to a pose 0.5 m and 90° away: it converges, the fingers (one coordinate, both
/// moving) stay where the posture holds them, and the null-space torque changes nothing at the
/// hand.
#[test]
fn the_controller_drives_the_coupled_hand_to_a_distant_pose() {
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
    let model = load_model("panda_with_hand").unwrap();
    let hand = TaskFrame::by_name(&model, "panda_hand_tcp").unwrap();
    let ready = [0.0, -FRAC_PI_4, 0.0, -3.0 * FRAC_PI_4, 0.0, FRAC_PI_2, FRAC_PI_4, 0.02];
    let far = [1.2, 0.3, -0.4, -1.6, 0.5, 2.2, -0.3, 0.02];
    let mut data = Data::new(&model);
    let pose = |data: &mut Data, q: &[f64]| {
        forward_kinematics(&model, data, q).unwrap();
        hand.placement(data)
    };
    let (target, start) = (pose(&mut data, &far), pose(&mut data, &ready));
    assert!((target.trans - start.trans).norm() > 0.5);
    assert!(rotation_vector(&(target.rot * start.rot.transpose())).norm() > 1.5);
    let controller =
        |posture: &[f64]| common::panda_hand::controller(hand, PoseTarget::Fixed(target), posture);
    let c = controller(&ready);
    let input = Input::Controller(Controller::TaskSpace(Box::new(c.clone())));
    let settings = Settings { integrator: Integrator::Rk4, ..Settings::default() };
    let mut sim = Simulator::new(&model, settings, input, &ready, &[0.0; 8]).unwrap();
    let (mut last, mut finger) = ((0.0, 0.0), (f64::INFINITY, f64::NEG_INFINITY));
    sim.run(3.0, |s| -> Result<()> {
        last = c.pose_error(&model, &mut data, s.t, s.q)?;
        finger = (finger.0.min(s.q[7]), finger.1.max(s.q[7]));
        Ok(())
    })
    .unwrap();
    assert!(last.0 < 1e-5 && last.1 < 1e-5, "at 3 s: {:e} m, {:e} rad", last.0, last.1);
    assert!(finger.0 > 0.015 && finger.1 < 0.025, "the finger opening went through {finger:?}");
    // Nᵀ τ_0 moves nothing at the hand: two postures, one hand acceleration
    let (q, qd) = ([0.3, -0.5, 0.2, -2.0, 0.4, 1.8, 0.1, 0.01], [0.2, -0.1, 0.3, 0.1, -0.2, 0.4, 0.1, 0.05]);
    let mut accel = Vec::new();
    for posture in [ready, [1.0, 0.2, -1.0, -1.5, 1.0, 1.0, -1.0, 0.035]] {
        let mut c = controller(&posture);
        c.damping = 1e-9;
        let mut work = armdyn::simulate::task_space::TaskSpaceWork::new(&model);
        let mut tau = vec![0.0; 8];
        c.torque(&model, &mut data, &mut work, Friction::None, 0.0, &q, &qd, &mut tau).unwrap();
        let qdd = aba(&model, &mut data, &q, &qd, &tau, Friction::None).unwrap().clone();
        let rf = ReferenceFrame::LocalWorldAligned;
        accel.push((
            frame_classical_acceleration(&model, &mut data, &q, &qd, qdd.as_slice(), &hand, rf).unwrap(),
            tau,
        ));
    }
    let (a, b) = (&accel[0], &accel[1]);
    assert!((a.1[0] - b.1[0]).abs() > 1.0, "the postures differ in torque");
    let d = (a.0.w - b.0.w).norm() + (a.0.v - b.0.v).norm();
    assert!(d < 1e-8, "the hand's acceleration changed by {d:e}");
}

#[test]
fn implicit_euler_runs_the_controller_on_the_coupled_hand_with_newton_quadratic() {
    // the law's Jacobian by differences plus the friction's Gᵀ B G (a follower's damping on its
    // primary's diagonal, times k²): a wrong Newton matrix converges linearly, if at all
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};
    let model = load_model("panda_with_hand").unwrap();
    let hand = TaskFrame::by_name(&model, "panda_hand_tcp").unwrap();
    let ready = [0.0, -FRAC_PI_4, 0.0, -3.0 * FRAC_PI_4, 0.0, FRAC_PI_2, FRAC_PI_4, 0.02];
    let near = [0.3, -0.6, 0.1, -2.2, 0.2, 1.7, 0.6, 0.02];
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &near).unwrap();
    let c = common::panda_hand::controller(hand, PoseTarget::Fixed(hand.placement(&data)), &ready);
    let input = Input::Controller(Controller::TaskSpace(Box::new(c.clone())));
    let settings = Settings {
        integrator: Integrator::ImplicitEuler,
        dt: 1e-3,
        friction: Friction::Full,
        ..Settings::default()
    };
    let mut sim = Simulator::new(&model, settings, input, &ready, &[0.0; 8]).unwrap();
    let start = c.pose_error(&model, &mut data, 0.0, &ready).unwrap();
    sim.advance_to(1.0).unwrap();
    let end = c.pose_error(&model, &mut data, 1.0, sim.q()).unwrap();
    let s = sim.stats();
    assert!(s.evaluations <= 5 * s.steps, "{s:?}");
    assert!(end.0 < 0.05 * start.0 && end.1 < 0.05 * start.1, "from {start:?} to {end:?}");
}
