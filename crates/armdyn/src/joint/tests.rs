//! The DH steps against the general transforms, the common-normal frames, and the real arms'
//! DH placements.

mod steps {
    use super::super::*;

    use crate::spatial::{axis_angle, Inertia, Se3};
    use crate::spatial::{rotation_z_to, sin_cos, Mat3, Vec3};
    use crate::testing::SplitMix64;

    fn close(a: &[f64], b: &[f64]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-13 * (1.0 + x.abs()))
    }

    /// A random twist: half of the time one of the special ones (as a URDF would write it).
    fn random_alpha(rng: &mut SplitMix64) -> f64 {
        use std::f64::consts::{FRAC_PI_2, PI};
        match rng.below(8) {
            0 => 0.0,
            1 => FRAC_PI_2,
            2 => -FRAC_PI_2,
            3 => PI,
            _ => rng.uniform(-3.0, 3.0),
        }
    }

    fn random_dhx(rng: &mut SplitMix64) -> DhX {
        let dh = Dh::new(
            random_alpha(rng),
            rng.uniform(-1.0, 1.0),
            rng.uniform(-3.0, 3.0),
            rng.uniform(-1.0, 1.0),
        );
        let q = rng.uniform(-3.0, 3.0);
        let (s, c) = sin_cos(dh.theta + q);
        dh.at(q, s, c, rng.uniform(0.0, 1.0) < 0.3)
    }

    fn v3(rng: &mut SplitMix64) -> Vec3 {
        Vec3::new(rng.normal(), rng.normal(), rng.normal())
    }

    #[test]
    fn dh_steps_equal_the_general_transform() {
        let mut rng = SplitMix64::new(7);
        for _ in 0..200 {
            let x = random_dhx(&mut rng);
            let g = x.to_se3();
            let f = Force::new(v3(&mut rng), v3(&mut rng));
            let m = Motion::new(v3(&mut rng), v3(&mut rng));
            assert!(close(&x.act_force(&f).to_array(), &g.act_force(&f).to_array()));
            assert!(close(&x.inv_act_motion(&m).to_array(), &g.inv_act_motion(&m).to_array()));
            let r = axis_angle(&v3(&mut rng).normalize(), rng.uniform(-3.0, 3.0));
            let ic = Mat3::from_diagonal(&Vec3::new(0.3, 0.4, 0.5));
            let inertia = Inertia::from_com(rng.uniform(0.1, 3.0), v3(&mut rng), r * ic * r.transpose());
            let a = x.act_inertia(&inertia);
            let b = inertia.transformed(&g);
            let plus = Inertia::from_com(0.7, v3(&mut rng), Mat3::from_diagonal(&Vec3::new(0.2, 0.3, 0.4)));
            let ab = x.act_inertia_plus(&inertia, &plus);
            let ba = plus + b;
            assert!((ab.mass - ba.mass).abs() < 1e-15);
            assert!(close(ab.h.as_slice(), ba.h.as_slice()));
            assert!(close(ab.i_o.as_slice(), ba.i_o.as_slice()), "{:?} vs {:?}", ab.i_o, ba.i_o);
            assert!((a.mass - b.mass).abs() < 1e-15);
            assert!(close(a.h.as_slice(), b.h.as_slice()));
            assert!(close(a.i_o.as_slice(), b.i_o.as_slice()), "{:?} vs {:?}", a.i_o, b.i_o);
            let parent = Se3::new(axis_angle(&v3(&mut rng).normalize(), 0.7), v3(&mut rng));
            let (a, b) = (x.compose_onto(&parent), parent * g);
            assert!(
                close(a.rot.as_slice(), b.rot.as_slice()) && close(a.trans.as_slice(), b.trans.as_slice())
            );
            // an articulated inertia: a rigid one minus a rank-one term, as in aba
            let u = Force::new(v3(&mut rng), v3(&mut rng));
            let mut ia = ArticulatedInertia::from_rigid(&inertia);
            let un = u.n * 0.1;
            let uf = u.f * 0.1;
            ia.a -= un * u.n.transpose() * 0.1;
            ia.b -= un * u.f.transpose() * 0.1;
            ia.d -= uf * u.f.transpose() * 0.1;
            let (p, q) = (x.act_articulated(&ia), ia.transformed(&g));
            for (m1, m2) in [(p.a, q.a), (p.b, q.b), (p.d, q.d)] {
                assert!(close(m1.as_slice(), m2.as_slice()), "{m1:?} vs {m2:?}");
            }
            let v = v3(&mut rng);
            assert!(close(x.rotate(&v).as_slice(), (g.rot * v).as_slice()));
            assert!(close(x.rotate_inv(&v).as_slice(), g.rot.tr_mul(&v).as_slice()));
        }
    }

    #[test]
    fn dh_form_is_recognised_and_general_placements_are_not() {
        let mut rng = SplitMix64::new(8);
        for _ in 0..100 {
            let dh = Dh::new(
                random_alpha(&mut rng),
                rng.uniform(-1.0, 1.0),
                rng.uniform(-3.0, 3.0),
                rng.uniform(-1.0, 1.0),
            );
            let back = Dh::from_se3(&dh.to_se3()).expect("a DH placement");
            assert!(close(back.to_se3().rot.as_slice(), dh.to_se3().rot.as_slice()));
            assert!(close(back.to_se3().trans.as_slice(), dh.to_se3().trans.as_slice()));
            let general = Se3::new(axis_angle(&v3(&mut rng).normalize(), 1.0), v3(&mut rng));
            assert!(Dh::from_se3(&general).is_none());
        }
    }

    #[test]
    fn common_normal_frames_give_dh_placements() {
        let mut rng = SplitMix64::new(9);
        for case in 0..300 {
            // two joints; the second's axis skew, intersecting, parallel or coincident with the first
            let a0 = v3(&mut rng).normalize();
            let mut a1 = v3(&mut rng).normalize();
            let mut p1 = v3(&mut rng);
            let r1 = axis_angle(&v3(&mut rng).normalize(), rng.uniform(-3.0, 3.0));
            match case % 4 {
                1 => p1 = a0 * rng.normal(),   // intersecting at a point of the first axis
                2 => a1 = r1.transpose() * a0, // parallel
                3 => {
                    a1 = r1.transpose() * a0;
                    p1 = a0 * rng.normal(); // coincident
                }
                _ => {}
            }
            let placement = [Se3::new(rotation_z_to(&a0), v3(&mut rng)), Se3::new(r1, p1)];
            let c = internal_frames(&[a0, a1], &placement, &[None, Some(0)]);
            for (k, ck) in c.iter().enumerate() {
                let axis = [a0, a1][k];
                assert!(close((ck.rot * Vec3::z()).as_slice(), axis.as_slice()));
                assert!(ck.trans.cross(&axis).norm() < 1e-12, "origin off the axis");
            }
            let x1 = c[0].inverse() * placement[1] * c[1];
            assert!(Dh::from_se3(&x1).is_some(), "case {case}: {x1:?}");
        }
    }
}
#[cfg(test)]
mod reference_arms {
    /// Every joint but the root of the real arms gets a DH placement, so their crba takes the
    /// fast path (a regression here costs speed, not accuracy).
    #[test]
    fn real_arms_have_dh_placements_after_the_root() {
        let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/robots");
        for robot in ["panda_fixed_fingers", "ur5_robot", "kinova", "xarm7", "z1", "talos_left_arm"] {
            let m = crate::load_model(&format!("{dir}/{robot}.urdf")).unwrap();
            assert!(m.jm[0].dh.is_none(), "{robot}: the root keeps a general placement");
            assert!(m.jm[1..].iter().all(|j| j.dh.is_some()), "{robot}: {:?}", m.jm);
            assert!(m.dh_chain, "{robot}");
        }
        // random chains (as in tests/invariants.rs) take it too, prismatic joints and every
        // special twist included
        use crate::testing::{random_model, RandomModelOptions};
        let mut kinds = std::collections::HashSet::new();
        let mut with_prismatic = 0;
        for seed in 400..408 {
            let mut o = RandomModelOptions::everything(12, seed);
            o.tree = false;
            o.aligned_axes = seed % 2 == 0;
            let m = random_model(&o).unwrap();
            assert!(m.dh_chain, "seed {seed}");
            with_prismatic += usize::from(!m.revolute_only);
            kinds.extend(m.jm.iter().filter_map(|j| j.dh).map(|d| format!("{:?}", d.twist)));
        }
        assert!(with_prismatic >= 4, "{with_prismatic} of 8 chains with a prismatic joint");
        // (the common normal is z × u, so sin α > 0 for skew axes: MinusHalfPi does not arise
        // from these frames, and is covered by the step tests above)
        for k in ["Zero", "HalfPi", "Pi", "General"] {
            assert!(kinds.contains(k), "no {k} twist among {kinds:?}");
        }
        // the Panda with its two fingers is a tree (the general path)
        let m = crate::load_model(&format!("{dir}/panda.urdf")).unwrap();
        assert!(!m.is_chain() && !m.dh_chain);
    }
}
