//! MuJoCo's generalized coordinates (`qpos`, `qvel`, `qacc`, `qfrc_*`) ↔ armdyn's (q, q̇, q̈, τ)
//! for a model the MJCF loader built.
//!
//! Joint by joint, in the model's joint order (MuJoCo's):
//!
//! ```text
//! hinge, slide:  q = qpos, q̇ = qvel, q̈ = qacc, τ = qfrc
//! ball:          q = (x, y, z, w) of qpos's (w, x, y, z); q̇ = qvel = ω, q̈ = qacc, τ = qfrc
//!                (ω in the body frame on both sides)
//! free:          q = (p, x, y, z, w) of qpos's (p, w, x, y, z); with R = R(quaternion),
//!                MuJoCo:  qvel = (ṗ in world axes, ω in the body frame)
//!                armdyn:  q̇   = (Rᵀ ṗ, ω)                      (both in the body frame)
//!                         q̈   = (Rᵀ p̈ − ω × Rᵀ ṗ, ω̇)           (q̈ = T qacc + Ṫ qvel)
//!                         τ   = (Rᵀ f, n)  of qfrc = (f in world axes, n in the body frame)
//! ```
//!
//! i.e. q̇ = T qvel with T = diag(Rᵀ, I₃) on a free joint (and 1 elsewhere), τ = T⁻ᵀ qfrc = T qfrc
//! (T is orthogonal). So M_mj = Tᵀ M T, `qfrc_bias` = Tᵀ (C q̇ + g + M Ṫ qvel) and MuJoCo's
//! inverse dynamics is Tᵀ RNEA(q, T qvel, T qacc + Ṫ qvel). MuJoCo's armature and damping on a
//! free joint are the same in both coordinates (Tᵀ a I T = a I).
//!
//! The free joint's placement must be the identity in the world (the loader puts every free
//! joint there, since MuJoCo's `qpos` of a free joint is its body's pose in the world).

use crate::error::{AlgorithmError, Result};
use crate::model::{JointKind, Model};
use crate::spatial::{quaternion_rotation, Vec3};

/// A state and a generalized force in MuJoCo's coordinates (`mjData`'s `qpos` with nq entries,
/// `qvel`, `qacc` and a force such as `qfrc_applied` or `qfrc_inverse` with nv).
#[derive(Clone, Debug, PartialEq)]
pub struct MujocoCoordinates {
    /// `qpos` (quaternions w x y z; a free joint's position and orientation in the world).
    pub qpos: Vec<f64>,
    /// `qvel` (a free joint's linear velocity in world axes, then ω in the body frame).
    pub qvel: Vec<f64>,
    /// `qacc`, the time derivative of `qvel`.
    pub qacc: Vec<f64>,
    /// A generalized force, the dual of `qvel` (a free joint's force in world axes, then the
    /// torque in the body frame).
    pub qfrc: Vec<f64>,
}

/// A state and a generalized force in armdyn's coordinates: q (nq, quaternions x y z w), q̇,
/// q̈ and τ (nv, a free-flyer's linear and angular parts both in its body frame).
#[derive(Clone, Debug, PartialEq)]
pub struct ArmdynCoordinates {
    /// The configuration q.
    pub q: Vec<f64>,
    /// The velocity q̇.
    pub qd: Vec<f64>,
    /// The acceleration q̈.
    pub qdd: Vec<f64>,
    /// The generalized force τ.
    pub tau: Vec<f64>,
}

/// Converts MuJoCo's (`qpos`, `qvel`, `qacc`, `qfrc`) into armdyn's (q, q̇, q̈, τ) (see the
/// module docs for the formulas). Allocates the result.
///
/// # Errors
/// [`AlgorithmError::ConfigurationDimension`] (`qpos`), [`AlgorithmError::Dimension`] (`qvel`,
/// `qacc`, `qfrc`), [`AlgorithmError::NonFinite`] or [`AlgorithmError::NotUnit`] naming the
/// argument and the joint; [`AlgorithmError::Unsupported`] for a planar joint (MuJoCo has none)
/// or a free-flyer not at the world origin.
///
/// ```
/// use armdyn::loaders::mjcf::{self, MujocoCoordinates};
/// let xml = r#"<mujoco><worldbody><body name="box"><freejoint name="root"/>
///   <geom type="box" size="0.1 0.2 0.3" mass="1"/></body></worldbody></mujoco>"#;
/// let model = mjcf::from_str(xml, "box.xml").unwrap();
/// let h = std::f64::consts::FRAC_1_SQRT_2; // a quarter turn about z
/// let mj = MujocoCoordinates {
///     qpos: vec![1.0, 2.0, 3.0, h, 0.0, 0.0, h],
///     qvel: vec![1.0, 0.0, 0.0, 0.0, 0.0, 0.0], // moving along world x
///     qacc: vec![0.0; 6],
///     qfrc: vec![0.0; 6],
/// };
/// let ad = mjcf::coordinates_from_mujoco(&model, &mj).unwrap();
/// assert_eq!(&ad.q[3..], &[0.0, 0.0, h, h]); // x y z w
/// assert!((ad.qd[1] + 1.0).abs() < 1e-15); // world x is the body's −y
/// let back = mjcf::coordinates_to_mujoco(&model, &ad).unwrap();
/// assert!(back.qvel.iter().zip(&mj.qvel).all(|(a, b)| (a - b).abs() < 1e-15));
/// ```
pub fn coordinates_from_mujoco(model: &Model, mj: &MujocoCoordinates) -> Result<ArmdynCoordinates> {
    check_joints(model)?;
    let mut q = mj.qpos.clone();
    if q.len() == model.nq() {
        for j in model.joints() {
            if let Some(at) = quaternion_at(j.kind) {
                q[j.idx_q + at..j.idx_q + at + 4].rotate_left(1); // w x y z → x y z w
            }
        }
    }
    model.check_configuration("qpos", &q)?;
    model.check_vectors(&[("qvel", &mj.qvel), ("qacc", &mj.qacc), ("qfrc", &mj.qfrc)])?;
    let (mut qd, mut qdd, mut tau) = (mj.qvel.clone(), mj.qacc.clone(), mj.qfrc.clone());
    for j in model.joints().iter().filter(|j| j.kind == JointKind::FreeFlyer) {
        let (p, v) = (j.idx_q, j.idx_v);
        let rt = rotation(&q[p + 3..p + 7]).transpose();
        let omega = Vec3::new(qd[v + 3], qd[v + 4], qd[v + 5]);
        let lin = rt * Vec3::new(qd[v], qd[v + 1], qd[v + 2]);
        let acc = rt * Vec3::new(qdd[v], qdd[v + 1], qdd[v + 2]) - omega.cross(&lin);
        let force = rt * Vec3::new(tau[v], tau[v + 1], tau[v + 2]);
        qd[v..v + 3].copy_from_slice(lin.as_slice());
        qdd[v..v + 3].copy_from_slice(acc.as_slice());
        tau[v..v + 3].copy_from_slice(force.as_slice());
    }
    Ok(ArmdynCoordinates { q, qd, qdd, tau })
}

/// Converts armdyn's (q, q̇, q̈, τ) into MuJoCo's (`qpos`, `qvel`, `qacc`, `qfrc`), the inverse
/// of [`coordinates_from_mujoco`]. Allocates the result.
///
/// # Errors
/// As [`coordinates_from_mujoco`], naming `q`, `qd`, `qdd` and `tau`.
pub fn coordinates_to_mujoco(model: &Model, ad: &ArmdynCoordinates) -> Result<MujocoCoordinates> {
    check_joints(model)?;
    model.check_configuration("q", &ad.q)?;
    model.check_vectors(&[("qd", &ad.qd), ("qdd", &ad.qdd), ("tau", &ad.tau)])?;
    let mut qpos = ad.q.clone();
    let (mut qvel, mut qacc, mut qfrc) = (ad.qd.clone(), ad.qdd.clone(), ad.tau.clone());
    for j in model.joints() {
        let (p, v) = (j.idx_q, j.idx_v);
        if j.kind == JointKind::FreeFlyer {
            let r = rotation(&qpos[p + 3..p + 7]);
            let omega = Vec3::new(qvel[v + 3], qvel[v + 4], qvel[v + 5]);
            let lin = Vec3::new(qvel[v], qvel[v + 1], qvel[v + 2]);
            let acc = r * (Vec3::new(qacc[v], qacc[v + 1], qacc[v + 2]) + omega.cross(&lin));
            let force = r * Vec3::new(qfrc[v], qfrc[v + 1], qfrc[v + 2]);
            qvel[v..v + 3].copy_from_slice((r * lin).as_slice());
            qacc[v..v + 3].copy_from_slice(acc.as_slice());
            qfrc[v..v + 3].copy_from_slice(force.as_slice());
        }
        if let Some(at) = quaternion_at(j.kind) {
            qpos[p + at..p + at + 4].rotate_right(1); // x y z w → w x y z
        }
    }
    Ok(MujocoCoordinates { qpos, qvel, qacc, qfrc })
}

/// The rotation of the quaternion (x, y, z, w) divided by its norm (as the algorithms take it).
fn rotation(quat: &[f64]) -> crate::spatial::Mat3 {
    let n = quat.iter().map(|x| x * x).sum::<f64>().sqrt();
    quaternion_rotation(quat[3] / n, quat[0] / n, quat[1] / n, quat[2] / n)
}

/// Where a joint's quaternion starts in its coordinates.
fn quaternion_at(kind: JointKind) -> Option<usize> {
    match kind {
        JointKind::Spherical => Some(0),
        JointKind::FreeFlyer => Some(3),
        _ => None,
    }
}

/// Every joint one MuJoCo has, every free-flyer at the world origin.
fn check_joints(model: &Model) -> std::result::Result<(), AlgorithmError> {
    for j in model.joints() {
        let off_origin = j.kind == JointKind::FreeFlyer
            && (j.parent.is_some() || j.placement != crate::spatial::Se3::identity());
        let module = match j.kind {
            JointKind::Planar => "MuJoCo's coordinates (MuJoCo has no planar joint)",
            _ if off_origin => "MuJoCo's coordinates (of a free-flyer not at the world origin)",
            _ => continue,
        };
        return Err(AlgorithmError::Unsupported { module, joint: j.name.clone(), kind: j.kind.as_str() });
    }
    Ok(())
}
