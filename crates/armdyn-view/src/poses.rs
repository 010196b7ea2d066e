//! The moving part of a page: each displayed sample's body poses and end-effector position, by
//! the library's forward kinematics (one source of truth: the page does no kinematics), and the
//! view that frames them (floor, camera).
//!
//! ```text
//! pose of body i at sample r:  world_M_i(q_r) = joint_placement(i) after forward_kinematics(q_r)
//! end effector:                 world_M_frame(q_r) = frame_placement(end-effector frame)
//! up = −g/|g| (z without gravity); floor: the plane ⟂ up through the lowest point (or the base)
//! ```

use armdyn::spatial::{Se3, Vec3};
use armdyn::{forward_kinematics, frame_placement, joint_placement, Data, Model};
use serde::Serialize;

use crate::motion::Motion;
use crate::scene::{arr, Pose, Scene};

/// Body poses and end-effector positions of every displayed sample.
pub(crate) struct Poses {
    /// Per sample, per body: x, y, z, qx, qy, qz, qw.
    pub bodies: Vec<f64>,
    /// Per sample: the end effector's x, y, z.
    pub tip: Vec<f64>,
    /// Every joint origin and frame at every sample, for the view.
    points: Vec<Vec3>,
}

/// Forward kinematics of every displayed sample.
///
/// # Errors
/// A q of the wrong length or with a non-finite entry ([`armdyn::Error`], naming the joint).
pub(crate) fn compute(model: &Model, motion: &Motion, scene: &Scene) -> Result<Poses, armdyn::Error> {
    let n = model.nv();
    let tip_frame = scene.end_effector.frame_index;
    let mut data = Data::new(model);
    let mut out =
        Poses { bodies: Vec::with_capacity(motion.len() * n * 7), tip: Vec::new(), points: Vec::new() };
    // a sphere around each shape: the end points of its three diameters along the world axes
    let around = |points: &mut Vec<Vec3>, x: &Se3, bounds: &[(Vec3, f64)]| {
        for (c, r) in bounds {
            let centre = x.rot * c + x.trans;
            for k in 0..3 {
                let mut d = Vec3::zeros();
                d[k] = *r;
                points.extend([centre + d, centre - d]);
            }
        }
    };
    around(&mut out.points, &Se3::identity(), &scene.bounds[n]);
    for r in 0..motion.len() {
        forward_kinematics(model, &mut data, motion.q_at(r))?;
        for i in 0..n {
            let x = joint_placement(model, &data, i)?;
            let p = Pose::of(&x);
            out.bodies.extend(p.p.iter().chain(p.q.iter()));
            out.points.push(x.trans);
            around(&mut out.points, &x, &scene.bounds[i]);
        }
        let tip = frame_placement(model, &data, tip_frame)?.trans;
        out.tip.extend(arr(&tip));
        for f in 0..model.frames().len() {
            out.points.push(frame_placement(model, &data, f)?.trans);
        }
    }
    Ok(out)
}

/// Where the page's camera starts and where its floor lies.
#[derive(Debug, Serialize, PartialEq)]
pub(crate) struct View {
    /// The up direction, −g/|g|.
    pub up: [f64; 3],
    /// A length for the drawing's sizes: the largest extent of the motion (m).
    pub size: f64,
    /// The floor grid's centre (on the floor plane) and its half-width (m).
    pub floor: [f64; 3],
    pub floor_half_width: f64,
    /// The camera's position and the point it looks at.
    pub camera: [f64; 3],
    pub target: [f64; 3],
}

/// Frames every point of the motion (and the world origin, where the base is): looks at the
/// centre of their bounding box from 1.8 times its size; a motion in a plane is seen face on,
/// a little from above.
pub(crate) fn view(model: &Model, poses: &Poses) -> View {
    let g = model.gravity();
    let up = if g.norm() > 0.0 { -g / g.norm() } else { Vec3::z() };
    let (mut lo, mut hi) = (Vec3::zeros(), Vec3::zeros());
    for p in &poses.points {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let extent = hi - lo;
    let size = extent.amax().max(0.05);
    let centre = (lo + hi) / 2.0;
    // horizontal axes: world x (or y) made perpendicular to up, and up × that
    let x = if up.cross(&Vec3::x()).norm() > 0.5 { Vec3::x() } else { Vec3::y() };
    let h1 = (x - up * up.dot(&x)).normalize();
    let h2 = up.cross(&h1);
    let flat = (0..3).find(|&k| extent[k] < 1e-6 * size);
    let dir = match flat {
        Some(k) => {
            let mut normal = Vec3::zeros();
            normal[k] = 1.0;
            if normal.dot(&up).abs() > 0.9 {
                // moving in the horizontal plane: from above, a little aside
                up + h1 * 0.25 - h2 * 0.35
            } else {
                normal + up * 0.15 + up.cross(&normal) * 0.1
            }
        }
        None => h1 * 1.1 - h2 * 0.9 + up * 0.6,
    };
    let camera = centre + dir.normalize() * 1.8 * size;
    // the floor: through the lowest point, or the base (the world origin) if that is lower
    let lowest = poses.points.iter().map(|p| p.dot(&up)).fold(0.0f64, f64::min);
    let floor = centre - up * (centre.dot(&up) - lowest);
    View {
        up: arr(&up),
        size,
        floor: arr(&floor),
        floor_half_width: (1.5 * size).max(0.5),
        camera: arr(&camera),
        target: arr(&centre),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_planar_arm_under_gravity_along_minus_y_is_seen_face_on() {
        let model = armdyn::load_model("planar2").unwrap();
        let motion = Motion::pose(&[0.5, 0.5]);
        let scene = crate::scene::build(&model, &[]).unwrap();
        let poses = compute(&model, &motion, &scene).unwrap();
        let v = view(&model, &poses);
        assert_eq!(v.up, [0.0, 1.0, 0.0]);
        let d = Vec3::from(v.camera) - Vec3::from(v.target);
        assert!(d.z > 0.9 * d.norm(), "the camera looks along the plane's normal z: {d}");
        assert!(v.floor[1] <= 0.0, "the floor is below the base: {:?}", v.floor);
    }

    #[test]
    fn each_body_pose_is_the_librarys_forward_kinematics() {
        let model = armdyn::load_model("ur5").unwrap();
        let q = [0.1, -0.7, 1.1, 0.2, -0.3, 0.4];
        let scene = crate::scene::build(&model, &[]).unwrap();
        let poses = compute(&model, &Motion::pose(&q), &scene).unwrap();
        let mut data = Data::new(&model);
        forward_kinematics(&model, &mut data, &q).unwrap();
        for i in 0..6 {
            let x = joint_placement(&model, &data, i).unwrap();
            let p = &poses.bodies[7 * i..7 * i + 7];
            assert_eq!(&p[..3], x.trans.as_slice());
            let r =
                nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(p[6], p[3], p[4], p[5]));
            assert!((r.to_rotation_matrix().matrix() - x.rot).amax() < 1e-14);
        }
    }
}
