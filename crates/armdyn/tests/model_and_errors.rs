//! Model building (fixed-joint merging, armature), kinematics (Jacobians by finite differences)
//! and the errors of the public API.

use armdyn::model::{Inertial, JointKind, JointSpec, ModelBuilder};
use armdyn::spatial::{Inertia, Mat3, Se3, Vec3};
use armdyn::testing::{random_inertial, random_model, random_state, RandomModelOptions, SplitMix64};
use armdyn::*;

mod common;
use common::{assert_same_placement, central_points, kilogram_at, tol};

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * (1.0 + a.abs().max(b.abs()))
}

/// Three-link chain; link `extra` is welded by a fixed joint to `l1` (offset, rotated).
fn with_fixed(merge: bool) -> Model {
    let mut rng = SplitMix64::new(11);
    let (i0, i1, ie, i2) = (
        random_inertial(&mut rng),
        random_inertial(&mut rng),
        random_inertial(&mut rng),
        random_inertial(&mut rng),
    );
    let weld = Se3::new(rng.rotation(), Vec3::new(0.2, -0.1, 0.3));
    let mut b = ModelBuilder::new("fixed");
    b.add_link("base", None);
    b.add_link("l0", Some(i0));
    let l1 = if merge {
        // Combine l1 and extra by hand: the exact inertia of the union, in l1's frame.
        let sum = Inertia::from_com(i1.mass, i1.com, i1.inertia)
            + Inertia::from_com(ie.mass, ie.com, ie.inertia).transformed(&weld);
        Inertial { mass: sum.mass, com: sum.com(), inertia: sum.inertia_com() }
    } else {
        i1
    };
    b.add_link("l1", Some(l1));
    b.add_link("l2", Some(i2));
    b.add_joint(
        JointSpec::new("j0", JointKind::Revolute, "base", "l0", Vec3::new(0.3, 0.4, 0.5))
            .origin(Se3::from_xyz_rpy([0.0, 0.1, 0.2], [0.1, 0.2, 0.3])),
    );
    b.add_joint(
        JointSpec::new("j1", JointKind::Continuous, "l0", "l1", Vec3::y())
            .origin(Se3::from_xyz_rpy([0.4, 0.0, 0.1], [0.0, 0.5, 0.0])),
    );
    let j2_origin = Se3::from_xyz_rpy([0.1, 0.3, 0.0], [0.3, 0.0, -0.2]);
    if merge {
        b.add_joint(JointSpec::new("j2", JointKind::Prismatic, "l1", "l2", Vec3::x()).origin(j2_origin));
    } else {
        b.add_link("extra", Some(ie));
        b.add_joint(JointSpec::new("weld", JointKind::Fixed, "l1", "extra", Vec3::zeros()).origin(weld));
        // j2 hangs off the welded link: its origin in `extra` is weld⁻¹ · j2_origin.
        b.add_joint(
            JointSpec::new("j2", JointKind::Prismatic, "extra", "l2", Vec3::x())
                .origin(weld.inverse() * j2_origin),
        );
    }
    b.build().unwrap()
}

#[test]
fn merging_a_fixed_joint_gives_the_same_dynamics() {
    let (a, b) = (with_fixed(false), with_fixed(true));
    assert_eq!(a.nv(), 3);
    assert!(a.frame_index("weld").is_some() && a.frame_index("extra").is_some());
    let (mut da, mut db) = (Data::new(&a), Data::new(&b));
    let mut rng = SplitMix64::new(12);
    for _ in 0..10 {
        let (q, qd, qdd, _) = random_state(&a, &mut rng);
        let ta = rnea(&a, &mut da, &q, &qd, &qdd, Friction::None).unwrap().clone();
        let tb = rnea(&b, &mut db, &q, &qd, &qdd, Friction::None).unwrap().clone();
        let ma = crba(&a, &mut da, &q).unwrap().clone();
        let mb = crba(&b, &mut db, &q).unwrap().clone();
        for k in 0..3 {
            assert!(close(ta[k], tb[k], tol::ALGEBRAIC), "tau {ta} vs {tb}");
            for l in 0..3 {
                assert!(close(ma[(k, l)], mb[(k, l)], tol::ALGEBRAIC));
            }
        }
        assert_same_placement(&a, "l2", &b, "l2", &q);
    }
}

#[test]
fn armature_adds_exactly_its_diagonal_to_the_mass_matrix() {
    let with = random_model(&RandomModelOptions::everything(9, 21)).unwrap();
    let armature: Vec<f64> = with.joints().iter().map(|j| j.armature).collect();
    assert!(armature.iter().all(|&a| a > 0.0));
    let without = with.clone().with_armature(&[0.0; 9]).unwrap();
    let (mut dw, mut d0) = (Data::new(&with), Data::new(&without));
    let mut rng = SplitMix64::new(22);
    let (q, ..) = random_state(&with, &mut rng);
    let mw = crba(&with, &mut dw, &q).unwrap().clone();
    let m0 = crba(&without, &mut d0, &q).unwrap().clone();
    let diff = mw - m0;
    for r in 0..9 {
        for c in 0..9 {
            let expected = if r == c { armature[r] } else { 0.0 };
            assert!(
                (diff[(r, c)] - expected).abs() < 1e-12,
                "M difference at ({r},{c}) = {} expected {expected}",
                diff[(r, c)]
            );
        }
    }
}

/// Jacobians against central differences of the frame pose along q̇.
#[test]
fn jacobians_match_finite_differences_of_poses() {
    for seed in 0..4 {
        let model = random_model(&RandomModelOptions::everything(8, 40 + seed)).unwrap();
        let n = model.nv();
        let mut data = Data::new(&model);
        let mut rng = SplitMix64::new(41);
        let (q, qd, ..) = random_state(&model, &mut rng);
        let h = 1e-6;
        let (qp, qm) = central_points(&q, &qd, h);
        let v = nalgebra::DVector::from_vec(qd.clone());
        for f in 0..model.frames().len() {
            forward_kinematics(&model, &mut data, &qp).unwrap();
            let pp = frame_placement(&model, &data, f).unwrap();
            forward_kinematics(&model, &mut data, &qm).unwrap();
            let pm = frame_placement(&model, &data, f).unwrap();
            forward_kinematics(&model, &mut data, &q).unwrap();
            let p0 = frame_placement(&model, &data, f).unwrap();
            let lin = (pp.trans - pm.trans) / (2.0 * h);
            let dr = (pp.rot - pm.rot) / (2.0 * h) * p0.rot.transpose();
            let ang =
                Vec3::new(dr[(2, 1)] - dr[(1, 2)], dr[(0, 2)] - dr[(2, 0)], dr[(1, 0)] - dr[(0, 1)]) * 0.5;
            let twist =
                frame_jacobian(&model, &mut data, &q, f, ReferenceFrame::LocalWorldAligned).unwrap() * &v;
            for k in 0..3 {
                assert!(close(twist[k], ang[k], 1e-6), "frame {f} angular {k}: {} vs {}", twist[k], ang[k]);
                assert!(
                    close(twist[k + 3], lin[k], 1e-6),
                    "frame {f} linear {k}: {} vs {}",
                    twist[k + 3],
                    lin[k]
                );
            }
            let local = frame_jacobian(&model, &mut data, &q, f, ReferenceFrame::Local).unwrap() * &v;
            let w_local = p0.rot.transpose() * ang;
            assert!(
                (Vec3::new(local[0], local[1], local[2]) - w_local).norm() < 1e-6 * (1.0 + w_local.norm())
            );
        }
        for i in 0..n {
            forward_kinematics(&model, &mut data, &qp).unwrap();
            let cp = joint_placement(&model, &data, i).unwrap().act_point(&model.joints()[i].body.com());
            forward_kinematics(&model, &mut data, &qm).unwrap();
            let cm = joint_placement(&model, &data, i).unwrap().act_point(&model.joints()[i].body.com());
            let cdot = body_com_jacobian(&model, &mut data, &q, i).unwrap() * &v;
            let fd = (cp - cm) / (2.0 * h);
            assert!((Vec3::new(cdot[0], cdot[1], cdot[2]) - fd).norm() < 1e-6 * (1.0 + fd.norm()), "COM {i}");
        }
    }
}

#[test]
fn wrong_lengths_and_non_finite_inputs_are_named() {
    let model = builtin::planar2(&Default::default()).unwrap();
    let mut data = Data::new(&model);
    let e = rnea(&model, &mut data, &[0.0], &[0.0, 0.0], &[0.0, 0.0], Friction::None).unwrap_err();
    assert_eq!(e.to_string(), "q has length 1, but the model has nv = 2");
    let e = aba(&model, &mut data, &[0.0, 0.0], &[0.0, 0.0], &[1.0, 2.0, 3.0], Friction::None).unwrap_err();
    assert_eq!(e.to_string(), "tau has length 3, but the model has nv = 2");
    let e = coriolis(&model, &mut data, &[0.0, 0.0], &[0.0, f64::NAN]).unwrap_err();
    assert_eq!(e.to_string(), "qd[1] is NaN (joint 'joint2'): inputs must be finite");
    let e = crba(&model, &mut data, &[f64::INFINITY, 0.0]).unwrap_err();
    assert!(e.to_string().starts_with("q[0] is inf (joint 'joint1')"), "{e}");
    // Errors leave nothing half-written that a later call could mistake for a result.
    assert!(rnea(&model, &mut data, &[0.0, 0.0], &[0.0, 0.0], &[0.0, 0.0], Friction::None).is_ok());
}

#[test]
fn massless_end_warns_at_load_and_fails_forward_dynamics_by_name() {
    let mut b = ModelBuilder::new("massless");
    b.add_link("base", None);
    b.add_link("arm", Some(kilogram_at(0.5)));
    b.add_link("hand", None);
    b.add_joint(JointSpec::new("shoulder", JointKind::Revolute, "base", "arm", Vec3::z()));
    b.add_joint(
        JointSpec::new("wrist", JointKind::Revolute, "arm", "hand", Vec3::z())
            .origin(Se3::from_translation(Vec3::new(1.0, 0.0, 0.0))),
    );
    let model = b.build().unwrap();
    assert_eq!(model.warnings().len(), 1);
    assert!(model.warnings()[0].contains("joint 'wrist' moves no mass"), "{:?}", model.warnings());
    let mut data = Data::new(&model);
    let z = [0.0, 0.0];
    let e = aba(&model, &mut data, &z, &z, &z, Friction::None).unwrap_err();
    assert!(matches!(&e, AlgorithmError::SingularMassMatrix { joint, .. } if joint == "wrist"), "{e}");
    let e = armdyn::algorithms::cholesky::forward_dynamics_cholesky(
        &model,
        &mut data,
        &z,
        &z,
        &z,
        Friction::None,
    )
    .unwrap_err();
    assert!(matches!(&e, AlgorithmError::SingularMassMatrix { joint, .. } if joint == "wrist"), "{e}");
    assert!(e.to_string().contains("'wrist'"));
}

#[test]
fn builder_rejects_bad_descriptions_by_name() {
    let inertial = Some(Inertial { mass: 1.0, com: Vec3::zeros(), inertia: Mat3::identity() * 0.1 });
    let base = || {
        let mut b = ModelBuilder::new("t");
        b.add_link("base", None);
        b.add_link("a", inertial);
        b
    };
    let msg = |b: &ModelBuilder| b.build().unwrap_err().to_string();
    let mut b = base();
    b.add_joint(JointSpec::new("j", JointKind::Revolute, "base", "nowhere", Vec3::z()));
    assert!(msg(&b).contains("joint 'j': child link 'nowhere' does not exist"), "{}", msg(&b));
    let mut b = base();
    b.add_joint(JointSpec::new("j", JointKind::Revolute, "base", "a", Vec3::zeros()));
    assert!(msg(&b).contains("joint 'j': axis"), "{}", msg(&b));
    let mut b = base();
    b.add_link("a", None);
    assert!(msg(&b).contains("duplicate link name 'a'"));
    let mut b = base();
    b.add_link("c", inertial);
    b.add_joint(JointSpec::new("j", JointKind::Revolute, "base", "a", Vec3::z()));
    assert!(msg(&b).contains("several root links (base, c)"), "{}", msg(&b));
    let mut b = base();
    b.add_link("c", inertial);
    b.add_joint(JointSpec::new("j1", JointKind::Revolute, "base", "a", Vec3::z()));
    b.add_joint(JointSpec::new("j2", JointKind::Revolute, "c", "a", Vec3::z()));
    assert!(msg(&b).contains("link 'a' has two parent joints, 'j1' and 'j2'"), "{}", msg(&b));
    let mut b = ModelBuilder::new("loop");
    b.add_link("base", None);
    b.add_link("a", inertial);
    b.add_link("c", inertial);
    b.add_joint(JointSpec::new("j0", JointKind::Revolute, "base", "base2", Vec3::z()));
    let _ = b;
    let mut b = ModelBuilder::new("loop");
    b.add_link("base", None);
    b.add_link("a", inertial);
    b.add_link("c", inertial);
    b.add_joint(JointSpec::new("ja", JointKind::Revolute, "c", "a", Vec3::z()));
    b.add_joint(JointSpec::new("jc", JointKind::Revolute, "a", "c", Vec3::z()));
    assert!(msg(&b).contains("not connected to the root 'base'"), "{}", msg(&b));
    let mut b = base();
    b.add_link("neg", Some(Inertial { mass: -1.0, com: Vec3::zeros(), inertia: Mat3::identity() }));
    assert!(msg(&b).contains("link 'neg': negative mass -1"), "{}", msg(&b));
    // 1 kg at the origin with the principal moments `d`
    let principal =
        |d: Vec3| Some(Inertial { mass: 1.0, com: Vec3::zeros(), inertia: Mat3::from_diagonal(&d) });
    // (judged on the moving body the link is: alone on its joint here)
    let mut b = base();
    b.add_link("tri", principal(Vec3::new(0.1, 0.1, 0.5)));
    b.add_joint(JointSpec::new("ja", JointKind::Revolute, "base", "a", Vec3::z()));
    b.add_joint(JointSpec::new("jt", JointKind::Revolute, "a", "tri", Vec3::z()));
    assert!(msg(&b).contains("link 'tri': principal moments"), "{}", msg(&b));
    let mut b = base();
    b.add_link("npsd", principal(Vec3::new(-0.1, 0.1, 0.1)));
    assert!(msg(&b).contains("link 'npsd': inertia tensor is not positive semi-definite"), "{}", msg(&b));
    let mut b = base();
    b.add_joint(JointSpec::new("j", JointKind::Fixed, "base", "a", Vec3::z()));
    assert!(msg(&b).contains("no moving joints"), "{}", msg(&b));
}

/// Regression: the Pinocchio double pendulum's URDF has `lower = upper = 0`; `armdyn bench`
/// (its rk4_step) refused to start because q0 was "outside its limits [0, 0]".
#[test]
fn empty_position_limits_mean_unlimited_with_a_warning() {
    let mut b = ModelBuilder::new("empty-limits");
    b.add_link("base", None);
    b.add_link("a", Some(kilogram_at(0.5)));
    b.add_joint(JointSpec::new("j", JointKind::Revolute, "base", "a", Vec3::y()).position_limits(0.0, 0.0));
    let model = b.build().unwrap();
    let j = &model.joints()[0];
    assert_eq!((j.limits.lower, j.limits.upper), (None, None));
    assert!(
        model.warnings().iter().any(|w| w.contains("joint 'j': position limits [0, 0] are empty")),
        "{:?}",
        model.warnings()
    );
    let settings = armdyn::simulate::Settings::default();
    let mut sim =
        armdyn::simulate::Simulator::new(&model, settings, armdyn::simulate::Input::Zero, &[0.5], &[0.0])
            .unwrap();
    sim.advance_to(0.01).unwrap();
}
