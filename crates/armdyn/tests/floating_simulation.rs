//! The simulator on the configuration manifold (nq ≠ nv) and external wrenches: physics checks.
//!
//! - a free body spinning near its intermediate axis flips (the tennis-racket effect) while its
//!   energy, linear momentum and world angular momentum stay constant; quaternions stay unit;
//!   RK4 and Dormand–Prince keep their order on SE(3) (the RKMK correction);
//! - b1-z1 (a quadruped with an arm, free-flyer root) in zero gravity, driven by joint torques:
//!   total linear momentum and angular momentum about the centre of mass constant, computed from
//!   the bodies' world poses and their time derivatives (central differences along the motion);
//! - b1-z1 dropped from rest: its centre of mass falls freely, c(t) = c(0) − ½ g t² ẑ;
//! - a wrench on a frame: the analytical acceleration of a free body, the same q̈ as
//!   `aba_with_forces` on a random tree, the energy balance with the wrench's work, bad input.

use armdyn::loaders::urdf;
use armdyn::model::{Inertial, JointKind, JointSpec, ModelBuilder};
use armdyn::simulate::{
    Input, Integrator, JointLimits, Settings, Simulator, Wrench, WrenchSeries, WrenchSource,
};
use armdyn::spatial::{Force, Mat3, Se3, Vec3};
use armdyn::testing::{random_model, random_state, RandomModelOptions, SplitMix64};
use armdyn::{aba_with_forces, center_of_mass, forward_kinematics, joint_placement, Data, Friction, Model};

/// Principal inertias of the free body (kg m²): three distinct, the intermediate about y.
const PRINCIPAL: [f64; 3] = [1.0, 2.0, 3.0];

/// A single free body (mass 2 kg, principal inertias [`PRINCIPAL`] about its centre of mass,
/// which is the body frame's origin) on a free-flyer, with a fixed link `tool` at (0.3, −0.2,
/// 0.1) in the body frame; no gravity.
fn free_body() -> Model {
    let mut b = ModelBuilder::new("free_body");
    let inertia = Mat3::from_diagonal(&Vec3::from(PRINCIPAL));
    b.add_link("body", Some(Inertial { mass: 2.0, com: Vec3::zeros(), inertia }));
    b.add_link("tool", None);
    let mut tool = JointSpec::new("tool_mount", JointKind::Fixed, "body", "tool", Vec3::z());
    tool.origin = Se3::from_translation(Vec3::new(0.3, -0.2, 0.1));
    b.add_joint(tool);
    b.root_joint(JointKind::FreeFlyer).gravity(Vec3::zeros());
    b.build().unwrap()
}

fn b1_z1() -> Model {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/pinocchio-floating/urdf");
    let options = urdf::LoadOptions { root: JointKind::FreeFlyer, ..Default::default() };
    urdf::from_file_with(dir.join("b1-z1.urdf"), &options).unwrap()
}

/// The rotation of a unit quaternion (x, y, z, w).
fn rotation(q: &[f64]) -> Mat3 {
    let uq = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[3], q[0], q[1], q[2]));
    uq.to_rotation_matrix().into_inner()
}

/// The free body's energy, linear momentum and angular momentum about its centre of mass, world
/// axes, from its state (q, v): `T = ½ m |v|² + ½ ωᵀ I ω`, `p = m R v`, `L = R I ω`.
fn free_body_invariants(q: &[f64], v: &[f64]) -> (f64, Vec3, Vec3) {
    let (r, lin, w) = (rotation(&q[3..7]), Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5]));
    let i = Mat3::from_diagonal(&Vec3::from(PRINCIPAL));
    (0.5 * 2.0 * lin.norm_squared() + 0.5 * w.dot(&(i * w)), r * lin * 2.0, r * (i * w))
}

mod common;
use common::free_run_settings as settings;

/// Spinning at 2 rad/s about the intermediate axis with a 1 % perturbation, the body turns over
/// (its y axis goes from along the angular momentum to against it and back) while every
/// invariant holds. RK4 at h = 1 ms: the local error is O(h⁵ ω⁵) ≈ 3e-14 per step, 1e-9 over
/// 30 000 steps if it never cancelled; the bound is 1e-9 (relative). Quaternion norms within
/// 1e-12 over the 30 000 steps.
#[test]
fn free_body_flips_about_its_intermediate_axis_conserving_energy_and_momentum() {
    let model = free_body();
    assert_eq!((model.nq(), model.nv()), (7, 6));
    let mut q0 = model.neutral();
    q0[..3].copy_from_slice(&[0.5, -1.0, 2.0]);
    let v0 = [0.3, -0.1, 0.2, 0.02, 2.0, 0.02];
    let (e0, p0, l0) = free_body_invariants(&q0, &v0);
    let mut sim = Simulator::new(&model, settings(Integrator::Rk4, 1e-3), Input::Zero, &q0, &v0).unwrap();
    let (mut worst_e, mut worst_p, mut worst_l, mut worst_norm) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let (mut min_align, mut max_align_after) = (1.0f64, -1.0f64);
    let mut balance = 0.0f64;
    sim.run(30.0, |s| -> armdyn::Result<()> {
        let (e, p, l) = free_body_invariants(s.q, s.qd);
        worst_e = worst_e.max((e - e0).abs() / e0);
        worst_p = worst_p.max((p - p0).norm() / p0.norm());
        worst_l = worst_l.max((l - l0).norm() / l0.norm());
        worst_norm = worst_norm.max((s.q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt() - 1.0).abs());
        // the simulator's own energy agrees with the closed form, and its balance closes
        assert!((s.energy() - e).abs() < 1e-12 * e0, "t = {}: {} vs {e}", s.t, s.energy());
        balance = balance.max((s.energy() - e0 - (s.actuator_work - s.friction_work)).abs());
        let align = (rotation(&s.q[3..7]) * Vec3::y()).dot(&l0) / l0.norm();
        min_align = min_align.min(align);
        if min_align < -0.9 {
            max_align_after = max_align_after.max(align);
        }
        Ok(())
    })
    .unwrap();
    assert!(min_align < -0.99, "the body did not flip: min alignment {min_align}");
    assert!(max_align_after > 0.99, "the body did not flip back: {max_align_after}");
    assert!(
        worst_e < 1e-9 && worst_p < 1e-9 && worst_l < 1e-9,
        "drift: T {worst_e:e}, p {worst_p:e}, L {worst_l:e}"
    );
    assert!(worst_norm < 1e-12, "quaternion norm off by {worst_norm:e}");
    assert!(balance < 1e-9 * e0, "energy balance {balance:e}");
    // the position moves along the (constant) world velocity
    let p_end = Vec3::new(sim.q()[0], sim.q()[1], sim.q()[2]);
    let expect = Vec3::new(0.5, -1.0, 2.0) + p0 / 2.0 * 30.0;
    assert!((p_end - expect).norm() < 1e-9, "{p_end} vs {expect}");
}

/// The final configuration error (the tangent distance to a fine reference) of the free body over
/// 2 s, at steps h and h/2: the ratio is 2^order within 25 % (RK4 4, Euler 1; Dormand–Prince, run
/// with a fixed output step as its maximum and tight tolerances, agrees with the reference).
#[test]
fn the_lie_group_integrators_keep_their_order_on_se3() {
    let model = free_body();
    let q0 = model.neutral();
    let v0 = [0.3, -0.1, 0.2, 0.4, 2.0, -0.7];
    let end = |integrator: Integrator, dt: f64| {
        let mut sim = Simulator::new(&model, settings(integrator, dt), Input::Zero, &q0, &v0).unwrap();
        sim.advance_to(2.0).unwrap();
        (sim.q().to_vec(), sim.qd().to_vec())
    };
    let reference = end(Integrator::Rk4, 1.0 / 3200.0);
    let error = |(q, v): (Vec<f64>, Vec<f64>)| {
        let mut d = vec![0.0; 6];
        model.difference(&reference.0, &q, &mut d).unwrap();
        let dv: f64 = v.iter().zip(&reference.1).map(|(a, b)| (a - b).powi(2)).sum();
        (d.iter().map(|x| x * x).sum::<f64>() + dv).sqrt()
    };
    for (integrator, h, order) in [(Integrator::Rk4, 0.02, 4), (Integrator::Euler, 1e-3, 1)] {
        let (coarse, fine) = (error(end(integrator, h)), error(end(integrator, h / 2.0)));
        let ratio = (coarse / fine).log2();
        assert!(
            (ratio - order as f64).abs() < 0.25 * order as f64,
            "{integrator:?}: order {ratio} ({coarse:e}, {fine:e})"
        );
    }
    let mut tight = settings(Integrator::Dopri5, 0.1);
    (tight.atol, tight.rtol) = (1e-12, 1e-12);
    let mut sim = Simulator::new(&model, tight, Input::Zero, &q0, &v0).unwrap();
    sim.advance_to(2.0).unwrap();
    let e = error((sim.q().to_vec(), sim.qd().to_vec()));
    assert!(e < 1e-9, "dopri5 off the reference by {e:e}");
}

/// The bodies' world poses at q, from the forward kinematics: per joint (R, p) of its frame.
fn poses(model: &Model, data: &mut Data, q: &[f64]) -> Vec<Se3> {
    forward_kinematics(model, data, q).unwrap();
    (0..model.joints().len()).map(|j| joint_placement(model, data, j).unwrap()).collect()
}

/// Total linear momentum and angular momentum about the centre of mass, world axes,
/// `Σ m_i ċ_i` and `Σ (R_i I_i R_iᵀ ω_i + m_i (c_i − c) × ċ_i)`, with ċ_i and ω_i the central
/// differences of the bodies' world poses along `q ⊕ ±ε v` (independent of the library's
/// velocity recursions).
fn momentum(model: &Model, data: &mut Data, q: &[f64], v: &[f64]) -> (Vec3, Vec3) {
    let eps = 1e-6;
    let (mut qp, mut qm) = (vec![0.0; model.nq()], vec![0.0; model.nq()]);
    let (vp, vm): (Vec<f64>, Vec<f64>) =
        (v.iter().map(|x| x * eps).collect(), v.iter().map(|x| -x * eps).collect());
    model.integrate(q, &vp, &mut qp).unwrap();
    model.integrate(q, &vm, &mut qm).unwrap();
    let (now, plus, minus) = (poses(model, data, q), poses(model, data, &qp), poses(model, data, &qm));
    let com = |x: &Se3, j: usize| x.act_point(&model.joints()[j].body.com());
    let mass: f64 = model.total_mass();
    let c = (0..now.len()).map(|j| com(&now[j], j) * model.joints()[j].body.mass).sum::<Vec3>() / mass;
    let (mut p, mut l) = (Vec3::zeros(), Vec3::zeros());
    for j in 0..now.len() {
        let m = model.joints()[j].body.mass;
        let cd = (com(&plus[j], j) - com(&minus[j], j)) / (2.0 * eps);
        // ω^ = Ṙ Rᵀ, Ṙ by central difference
        let w_hat = (plus[j].rot - minus[j].rot) / (2.0 * eps) * now[j].rot.transpose();
        let w = Vec3::new(
            w_hat[(2, 1)] - w_hat[(1, 2)],
            w_hat[(0, 2)] - w_hat[(2, 0)],
            w_hat[(1, 0)] - w_hat[(0, 1)],
        ) / 2.0;
        let i_world = now[j].rot * model.joints()[j].body.inertia_com() * now[j].rot.transpose();
        p += cd * m;
        l += i_world * w + (com(&now[j], j) - c).cross(&cd) * m;
    }
    (p, l)
}

/// b1-z1 in zero gravity, its legs and its arm's first three joints driven by constant torques
/// from a random velocity: the joints move (tens of radians: the light wrist and gripper spin),
/// the momenta stay constant. RK4 over 1 s: the drift is the integrator's, order 4 (measured
/// 3.6e-6 at 1 ms, 2.3e-7 at 0.5 ms, relative to m_total max|v0|), so the step is 0.25 ms and
/// the bound 1e-7 (expected 1.4e-8); the central differences are good to ~ε² + 1e-16/ε ≈ 1e-10.
#[test]
fn floating_arm_in_zero_gravity_keeps_its_momentum() {
    let model = b1_z1().with_gravity(Vec3::zeros()).unwrap();
    let (q0, mut v0, _, _) = random_state(&model, &mut SplitMix64::new(3));
    v0.iter_mut().for_each(|x| *x *= 0.1);
    // the legs' and the arm's first three joints driven (the wrist and the light gripper free)
    let mut tau = vec![0.0; model.nv()];
    for (k, j) in model.joints().iter().enumerate().skip(1) {
        if ["hip", "thigh", "calf", "joint1", "joint2", "joint3"].iter().any(|p| j.name.contains(p)) {
            tau[j.idx_v] = if k % 2 == 0 { 2.0 } else { -1.5 };
        }
    }
    let mut data = Data::new(&model);
    let (p0, l0) = momentum(&model, &mut data, &q0, &v0);
    let scale = model.joints().iter().map(|j| j.body.mass).sum::<f64>()
        * v0.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut sim =
        Simulator::new(&model, settings(Integrator::Rk4, 2.5e-4), Input::Constant(tau), &q0, &v0).unwrap();
    let mut worst = 0.0f64;
    sim.run(1.0, |s| -> armdyn::Result<()> {
        let (p, l) = momentum(&model, &mut data, s.q, s.qd);
        worst = worst.max((p - p0).norm().max((l - l0).norm()) / scale);
        Ok(())
    })
    .unwrap();
    let mut moved = vec![0.0; model.nv()];
    model.difference(&q0, sim.q(), &mut moved).unwrap();
    let joint_motion = moved[6..].iter().fold(0.0f64, |m, x| m.max(x.abs()));
    assert!(joint_motion > 0.5, "the joints hardly moved: {joint_motion}");
    assert!(worst < 1e-7, "momentum drift {worst:e} of {scale}");
    assert!(p0.norm() > 1e-3 * scale && l0.norm() > 1e-3 * scale, "a trivial momentum: {p0} {l0}");
}

/// b1-z1 dropped from rest, joints free: the centre of mass falls freely, c(t) = c(0) − ½ g t² ẑ,
/// within 1e-9 m over 0.5 s (RK4, 1 ms; only gravity is external, and the joint motion it starts
/// is internal).
#[test]
fn quadruped_with_arm_dropped_falls_freely() {
    let model = b1_z1();
    let g = -model.gravity().z;
    let (q0, _, _, _) = random_state(&model, &mut SplitMix64::new(8));
    let v0 = vec![0.0; model.nv()];
    let mut data = Data::new(&model);
    let c0 = center_of_mass(&model, &mut data, &q0).unwrap();
    let mut sim = Simulator::new(&model, settings(Integrator::Rk4, 1e-3), Input::Zero, &q0, &v0).unwrap();
    let mut worst = 0.0f64;
    sim.run(0.5, |s| -> armdyn::Result<()> {
        let c = center_of_mass(&model, &mut data, s.q).unwrap();
        let expect = c0 - Vec3::z() * (0.5 * g * s.t * s.t);
        worst = worst.max((c - expect).norm());
        Ok(())
    })
    .unwrap();
    assert!(worst < 1e-9, "centre of mass off free fall by {worst:e} m");
}

/// A constant wrench (world axes, at the `tool` frame's origin r) on the free body at rest in a
/// rotated pose: after one Euler step h the velocity is h q̈ with the Newton–Euler closed form
/// `a_c = f / m`, `ω̇ = I_w⁻¹ (n + R r × f)`, expressed in the body frame (the free-flyer's
/// velocity coordinates): `(Rᵀ a_c, Rᵀ ω̇)`.
#[test]
fn a_wrench_on_a_free_body_gives_the_newton_euler_acceleration() {
    let model = free_body();
    let mut q0 = model.neutral();
    let rot = nalgebra::UnitQuaternion::from_euler_angles(0.4, -0.7, 1.1);
    q0[3..7].copy_from_slice(&[rot.i, rot.j, rot.k, rot.w]);
    let (n, f) = (Vec3::new(0.5, -1.0, 0.25), Vec3::new(3.0, 1.0, -2.0));
    let mut s = settings(Integrator::Euler, 1e-3);
    s.wrench = Some(Wrench { frame: "tool".into(), source: WrenchSource::Constant(Force { n, f }) });
    let mut sim = Simulator::new(&model, s, Input::Zero, &q0, &[0.0; 6]).unwrap();
    sim.advance_to(1e-3).unwrap();
    let r = rotation(&q0[3..7]);
    let i_w = r * Mat3::from_diagonal(&Vec3::from(PRINCIPAL)) * r.transpose();
    let (a_c, w_dot) =
        (f / 2.0, i_w.try_inverse().unwrap() * (n + (r * Vec3::new(0.3, -0.2, 0.1)).cross(&f)));
    let expect: Vec<f64> =
        (r.transpose() * a_c).iter().chain((r.transpose() * w_dot).iter()).copied().collect();
    let got: Vec<f64> = sim.qd().iter().map(|x| x / 1e-3).collect();
    let scale = expect.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for k in 0..6 {
        assert!((got[k] - expect[k]).abs() < 1e-12 * scale, "q̈[{k}] {} vs {}", got[k], expect[k]);
    }
}

/// On a random tree (one-axis joints) the wrench's Jᵀ route gives aba_with_forces' q̈ with the
/// wrench carried into the joint's frame, `f_j = Rᵀ f`, `n_j = Rᵀ (n + (p − t) × f)`, to 1e-9 of
/// the largest entry; and a wrench series that ramps keeps the energy balance closed.
#[test]
fn the_wrench_is_aba_with_forces_in_the_joint_frame_and_its_work_is_counted() {
    let model = random_model(&RandomModelOptions::everything(7, 11)).unwrap();
    let frame = model.frames().iter().rposition(|fr| fr.joint.is_some()).unwrap();
    let (name, joint) = (model.frames()[frame].name.clone(), model.frames()[frame].joint.unwrap());
    let (q, qd, _, tau) = random_state(&model, &mut SplitMix64::new(4));
    let (n, f) = (Vec3::new(0.7, -0.2, 0.4), Vec3::new(-1.0, 2.5, 0.8));
    let h = 1e-6;
    let mut s = settings(Integrator::Euler, h);
    s.wrench = Some(Wrench { frame: name.clone(), source: WrenchSource::Constant(Force { n, f }) });
    let mut sim = Simulator::new(&model, s, Input::Constant(tau.clone()), &q, &qd).unwrap();
    sim.advance_to(h).unwrap();
    let got: Vec<f64> = sim.qd().iter().zip(&qd).map(|(a, b)| (a - b) / h).collect();
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &q).unwrap();
    let x = joint_placement(&model, &data, joint).unwrap();
    let p = armdyn::frame_placement(&model, &data, frame).unwrap().trans;
    let mut fext = vec![Force::zero(); model.joints().len()];
    fext[joint] = Force { f: x.rot.transpose() * f, n: x.rot.transpose() * (n + (p - x.trans).cross(&f)) };
    let expect = aba_with_forces(&model, &mut data, &q, &qd, &tau, &fext, Friction::None).unwrap().clone();
    let scale = expect.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    for k in 0..model.nv() {
        // (the difference quotient carries the rounding of q̇ over h: ~1e-16 |q̇| / h)
        assert!((got[k] - expect[k]).abs() < 1e-9 * scale, "q̈[{k}] {} vs {}", got[k], expect[k]);
    }
    // the energy balance with a ramped wrench (its work in W_τ)
    let series =
        WrenchSeries::from_csv("t,fx,fy,fz,nx,ny,nz\n0,0,0,0,0,0,0\n1,3,-2,1,0.5,0.2,-0.4\n", "ramp")
            .unwrap();
    let mut s = settings(Integrator::Rk4, 1e-3);
    s.wrench = Some(Wrench { frame: name, source: WrenchSource::Series(series) });
    let mut sim = Simulator::new(&model, s, Input::Zero, &q, &qd).unwrap();
    let (mut e0, mut worst, mut work) = (None, 0.0f64, 0.0f64);
    sim.run(1.0, |s| -> armdyn::Result<()> {
        let e0 = *e0.get_or_insert(s.energy());
        worst = worst.max((s.energy() - e0 - s.actuator_work).abs());
        work = s.actuator_work;
        Ok(())
    })
    .unwrap();
    assert!(work.abs() > 1e-3, "the wrench did no work: {work}");
    assert!(worst < 1e-6, "energy balance off by {worst:e} (work {work})");
}

/// A wrench on an unknown frame, on the fixed base, or not finite, and a malformed wrench CSV:
/// typed errors naming the culprit.
#[test]
fn bad_wrenches_are_typed_errors() {
    let model = armdyn::builtin::planar2(&Default::default()).unwrap();
    let try_with = |frame: &str, w: Force| {
        let wrench = Some(Wrench { frame: frame.into(), source: WrenchSource::Constant(w) });
        let s = Settings { wrench, ..Default::default() };
        Simulator::new(&model, s, Input::Zero, &[0.1, 0.2], &[0.0, 0.0]).err().unwrap().to_string()
    };
    let fine = Force { n: Vec3::zeros(), f: Vec3::x() };
    assert!(try_with("nowhere", fine).contains("nowhere"), "{}", try_with("nowhere", fine));
    let base = model.base_link().to_string();
    let e = try_with(&base, fine);
    assert!(e.contains("fixed base") && e.contains(&base), "{e}");
    let link = model.frames().iter().rfind(|f| f.joint.is_some()).unwrap().name.clone();
    let e = try_with(&link, Force { n: Vec3::zeros(), f: Vec3::new(0.0, f64::NAN, 0.0) });
    assert!(e.contains("wrench[1]") && e.contains("NaN"), "{e}");
    for (csv, what) in [
        ("t,fx,fy,fz,nx,ny\n0,1,2,3,4,5\n", "nz"),
        ("t,fx,fy,fz,nx,ny,nz,gx\n0,1,2,3,4,5,6,7\n", "gx"),
        ("t,fx,fy,fz,nx,ny,nz\n0,1,2,3,4,5\n", "w.csv:2"),
        ("t,fx,fy,fz,nx,ny,nz\n0,1,2,3,4,5,x\n", "'x'"),
        ("t,fx,fy,fz,nx,ny,nz\n1,1,2,3,4,5,6\n0,1,2,3,4,5,6\n", "w.csv:3"),
    ] {
        let e = WrenchSeries::from_csv(csv, "w.csv").unwrap_err().to_string();
        assert!(e.contains("w.csv") && e.contains(what), "{csv:?}: {e}");
    }
}

/// b1-z1 in zero gravity with inelastic joint-limit stops, its legs and arm driven by constant
/// torques into their limits from rest: the stops act on the one-axis joints through their
/// `idx_q`/`idx_v` (every joint stays within its limits at every sample, exactly; joints are
/// stopped and held), the free-flyer is never stopped, the quaternion stays unit, and the energy
/// balance `E(t) − E(0) = W_τ − W_f − W_s` closes to the integrator's error (RK4, 0.5 ms, 1 s:
/// measured 1.9e-10 of the 64 J of work, most of it removed by ~4800 stops; bound 1e-8).
#[test]
fn floating_arm_stops_on_its_joint_limits_and_its_energy_balance_closes() {
    let model = b1_z1().with_gravity(Vec3::zeros()).unwrap();
    // the base at 0.5 m, every limited joint at the middle of its range
    let mut q0 = model.neutral();
    q0[2] = 0.5;
    for j in model.joints().iter().filter(|j| j.kind.nq() == 1) {
        if let (Some(lo), Some(hi)) = (j.limits.lower, j.limits.upper) {
            q0[j.idx_q] = 0.5 * (lo + hi);
        }
    }
    let v0 = vec![0.0; model.nv()];
    let mut tau = vec![0.0; model.nv()];
    for (k, j) in model.joints().iter().enumerate().skip(1) {
        if ["hip", "thigh", "calf", "joint1", "joint2", "joint3"].iter().any(|p| j.name.contains(p)) {
            tau[j.idx_v] = if k % 2 == 0 { 3.0 } else { -3.0 };
        }
    }
    let s = Settings { joint_limits: JointLimits::InelasticStop, ..settings(Integrator::Rk4, 5e-4) };
    let mut sim = Simulator::new(&model, s.clone(), Input::Constant(tau), &q0, &v0).unwrap();
    let (mut outside, mut balance, mut work, mut norm) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let (mut e0, mut removed) = (None, 0.0);
    sim.run(1.0, |s| -> armdyn::Result<()> {
        let e0 = *e0.get_or_insert(s.energy());
        removed = s.impact_work;
        for j in model.joints().iter().filter(|j| j.kind.nq() == 1) {
            let x = s.q[j.idx_q];
            let (lo, hi) =
                (j.limits.lower.unwrap_or(f64::NEG_INFINITY), j.limits.upper.unwrap_or(f64::INFINITY));
            outside = outside.max(lo - x).max(x - hi);
        }
        balance = balance.max((s.energy() - e0 - (s.actuator_work - s.friction_work - s.impact_work)).abs());
        work = work.max(s.actuator_work.abs());
        norm = norm.max((s.q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt() - 1.0).abs());
        Ok(())
    })
    .unwrap();
    let stats = sim.stats();
    assert!(outside <= 0.0, "a joint {outside:e} past its limit");
    assert!(stats.limit_stops >= 4 && stats.held_evaluations > 0, "{stats:?}");
    assert!(removed > 0.0, "the stops removed no energy");
    assert!(balance < 1e-8 * work, "energy balance {balance:e} of {work} J");
    assert!(norm < 1e-12, "quaternion norm off by {norm:e}");
    // a start outside a one-axis joint's limits is refused, naming it
    let mut bad = q0.clone();
    let calf = model.joints().iter().find(|j| j.name.contains("calf")).unwrap();
    bad[calf.idx_q] = calf.limits.upper.unwrap() + 0.1;
    let e = Simulator::new(&model, s, Input::Zero, &bad, &v0).err().unwrap().to_string();
    assert!(e.contains(&calf.name), "{e}");
}

/// What the simulator does not offer on the manifold is refused by name: computed torque with a
/// time-varying reference; a PD setpoint of nv entries (a configuration has nq). (Implicit Euler
/// is offered: `floating_implicit_euler.rs`.)
#[test]
fn the_manifold_simulator_refuses_what_it_does_not_offer() {
    let model = b1_z1();
    let (q, qd, _, _) = random_state(&model, &mut SplitMix64::new(2));
    let refuse = |s: Settings, input: Input, what: &str| {
        let e = Simulator::new(&model, s, input, &q, &qd).err().unwrap().to_string();
        assert!(e.contains(what) && e.contains("root_joint"), "{e}");
    };
    let gains = armdyn::simulate::Gains { kp: vec![1.0; model.nv()], kd: vec![1.0; model.nv()] };
    let pd = armdyn::simulate::Controller::Pd { gains: gains.clone(), setpoint: vec![0.0; model.nv()] };
    let e = Simulator::new(&model, settings(Integrator::Rk4, 1e-3), Input::Controller(pd), &q, &qd)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("setpoint") && e.contains(&model.nq().to_string()), "{e}");
    let pd = armdyn::simulate::Controller::Pd { gains: gains.clone(), setpoint: model.neutral() };
    assert!(Simulator::new(&model, settings(Integrator::Rk4, 1e-3), Input::Controller(pd), &q, &qd).is_ok());
    let n = model.nv();
    let reference = armdyn::simulate::Reference::Sinusoid {
        offset: vec![0.0; n],
        amplitude: vec![0.1; n],
        frequency: vec![1.0; n],
        phase: vec![0.0; n],
    };
    let ct = armdyn::simulate::Controller::ComputedTorque { gains, reference };
    refuse(settings(Integrator::Rk4, 1e-3), Input::Controller(ct), "time-varying reference");
    // a configuration of nv entries, a non-unit quaternion: typed errors naming q0 and the joint
    let e = Simulator::new(&model, settings(Integrator::Rk4, 1e-3), Input::Zero, &qd, &qd)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("q0"), "{e}");
    let mut bad = q.clone();
    bad[3] += 0.1;
    let e = Simulator::new(&model, settings(Integrator::Rk4, 1e-3), Input::Zero, &bad, &qd)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("q0") && e.contains("root_joint"), "{e}");
}
