//! Joint kinds: their sizes (nq, nv), their motion X_J(q) and motion subspace S, and their
//! configuration spaces (Pinocchio `joint-*.hpp` and `liegroup/`; spatial_v2 `jcalc.m`).
//!
//! | kind | nq | nv | q | q̇ (in the joint's own frame) | space |
//! |---|---|---|---|---|---|
//! | revolute, continuous | 1 | 1 | angle (rad) | rate about the axis | ℝ |
//! | prismatic | 1 | 1 | displacement (m) | rate along the axis | ℝ |
//! | spherical | 4 | 3 | unit quaternion (x, y, z, w) | angular velocity ω | SO(3) |
//! | free-flyer | 7 | 6 | position (x, y, z), unit quaternion (x, y, z, w) | linear velocity v, then ω | SE(3) |
//! | planar | 4 | 3 | (x, y, cos θ, sin θ) | v_x, v_y, ω_z | SE(2) |
//!
//! As Pinocchio: quaternions are scalar last (Eigen's storage order), and the velocity of a
//! multi-dof joint is the child's twist relative to the parent expressed in the child (joint)
//! frame, linear part first for the free-flyer and the planar joint. A planar joint moves in
//! the plane normal to its axis (the joint frame's xy plane for the axis z). Continuous joints
//! keep one angle (not Pinocchio's (cos, sin) pair).
//!
//! A quaternion (or a planar joint's (cos θ, sin θ)) in q must have norm 1 within
//! [`UNIT_TOLERANCE`]; the algorithms refuse any other, and inside the tolerance use the rotation
//! of the normalised value (exactly for a quaternion, to second order for a planar pair).

use crate::scalar::Real;
use crate::spatial::{skew, Mat3, Se3, Vec3, M3, V3};

/// How far from 1 the norm of a quaternion (or of a planar joint's (cos θ, sin θ)) in q may be.
/// Beyond it the algorithms refuse the configuration ([`crate::AlgorithmError::NotUnit`]);
/// [`crate::Model::normalize`] makes any non-zero one unit.
pub const UNIT_TOLERANCE: f64 = 1e-9;

/// The kind of a joint in a description.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum JointKind {
    /// Rotation about an axis, with position limits.
    Revolute,
    /// Rotation about an axis without position limits (one angle, not a (cos, sin) pair).
    Continuous,
    /// Translation along an axis.
    Prismatic,
    /// No motion: the child link is merged into the parent body.
    Fixed,
    /// Free rotation about a point (ball joint): q a unit quaternion (x, y, z, w), q̇ the angular
    /// velocity in the joint frame.
    Spherical,
    /// Free motion (a floating base): q = (position, unit quaternion x y z w), q̇ = (linear
    /// velocity, angular velocity) of the joint frame, both in the joint frame (URDF `floating`).
    FreeFlyer,
    /// Motion in the plane normal to the axis: q = (x, y, cos θ, sin θ), q̇ = (v_x, v_y, ω) in the
    /// joint frame (URDF `planar`).
    Planar,
}

impl JointKind {
    /// The URDF spelling (`floating` for the free-flyer; `spherical` has none in URDF).
    pub fn as_str(&self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
            JointKind::Fixed => "fixed",
            JointKind::Spherical => "spherical",
            JointKind::FreeFlyer => "floating",
            JointKind::Planar => "planar",
        }
    }
    /// Whether the joint rotates about one axis (revolute or continuous).
    pub fn is_rotational(&self) -> bool {
        matches!(self, JointKind::Revolute | JointKind::Continuous)
    }
    /// Whether the joint has one axis and one coordinate (revolute, continuous, prismatic).
    pub fn is_one_axis(&self) -> bool {
        matches!(self, JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic)
    }
    /// The number of configuration coordinates.
    pub fn nq(&self) -> usize {
        match self {
            JointKind::Fixed => 0,
            JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic => 1,
            JointKind::Spherical | JointKind::Planar => 4,
            JointKind::FreeFlyer => 7,
        }
    }
    /// The number of velocity coordinates (degrees of freedom).
    pub fn nv(&self) -> usize {
        match self {
            JointKind::Fixed => 0,
            JointKind::Revolute | JointKind::Continuous | JointKind::Prismatic => 1,
            JointKind::Spherical | JointKind::Planar => 3,
            JointKind::FreeFlyer => 6,
        }
    }
    /// The unit motions of the joint's degrees of freedom, in order, in its motion frame: for
    /// each, `(prismatic, axis)`. (One-axis joints: their own axis, not listed here.)
    pub(crate) fn dof_axes(&self) -> &'static [(bool, [f64; 3])] {
        const X: [f64; 3] = [1.0, 0.0, 0.0];
        const Y: [f64; 3] = [0.0, 1.0, 0.0];
        const Z: [f64; 3] = [0.0, 0.0, 1.0];
        match self {
            JointKind::Spherical => &[(false, X), (false, Y), (false, Z)],
            JointKind::FreeFlyer => &[(true, X), (true, Y), (true, Z), (false, X), (false, Y), (false, Z)],
            JointKind::Planar => &[(true, X), (true, Y), (false, Z)],
            _ => &[],
        }
    }
    /// Where the unit-norm part of q sits in the joint's coordinates: `(offset, length)`.
    pub(crate) fn unit_part(&self) -> Option<(usize, usize)> {
        match self {
            JointKind::Spherical => Some((0, 4)),
            JointKind::FreeFlyer => Some((3, 4)),
            JointKind::Planar => Some((2, 2)),
            _ => None,
        }
    }
}

/// The rotation of the quaternion `(x, y, z, w)` divided by its norm:
/// `R = I + s w [v]× + s [v]×²` with `s = 2 / |q|²`.
#[inline(always)]
pub(crate) fn quaternion_rotation<S: Real>(x: S, y: S, z: S, w: S) -> M3<S> {
    let s = S::from_f64(2.0) / (x * x + y * y + z * z + w * w);
    let (xx, yy, zz) = (s * x * x, s * y * y, s * z * z);
    let (xy, xz, yz) = (s * x * y, s * x * z, s * y * z);
    let (wx, wy, wz) = (s * w * x, s * w * y, s * w * z);
    let one = S::one();
    M3::new(
        one - (yy + zz),
        xy - wz,
        xz + wy,
        xy + wz,
        one - (xx + zz),
        yz - wx,
        xz - wy,
        yz + wx,
        one - (xx + yy),
    )
}

/// `X_J(q)` of a multi-dof joint in its motion frame, from its coordinates `q` (nq entries).
#[inline(always)]
pub(crate) fn motion_transform<S: Real>(kind: JointKind, q: &[S]) -> Se3<S> {
    match kind {
        JointKind::Spherical => Se3 { rot: quaternion_rotation(q[0], q[1], q[2], q[3]), trans: V3::zeros() },
        JointKind::FreeFlyer => {
            Se3 { rot: quaternion_rotation(q[3], q[4], q[5], q[6]), trans: V3::new(q[0], q[1], q[2]) }
        }
        JointKind::Planar => {
            // (c, s) / r to second order: (c, s) (3 − r²) / 2
            let r2 = q[2] * q[2] + q[3] * q[3];
            let k = (S::from_f64(3.0) - r2) * S::from_f64(0.5);
            let (c, s) = (q[2] * k, q[3] * k);
            let (o, l) = (S::zero(), S::one());
            Se3 { rot: M3::new(c, -s, o, s, c, o, o, o, l), trans: V3::new(q[0], q[1], o) }
        }
        _ => Se3::identity(),
    }
}

// ---- configuration spaces (f64) ----

/// `exp(ω)` of SO(3) as a matrix (Rodrigues).
pub(crate) fn exp3(w: &Vec3) -> Mat3 {
    let t2 = w.norm_squared();
    let t = t2.sqrt();
    let k = skew(w);
    let (a, b) =
        if t < 1e-4 { (1.0 - t2 / 6.0, 0.5 - t2 / 24.0) } else { (t.sin() / t, (1.0 - t.cos()) / t2) };
    Mat3::identity() + k * a + k * k * b
}

/// `log(R)` of SO(3), the angle in [0, π].
pub(crate) fn log3(r: &Mat3) -> Vec3 {
    let q = nalgebra::UnitQuaternion::from_matrix(r);
    let (v, w) = (q.vector().into_owned(), q.scalar());
    let (v, w) = if w < 0.0 { (-v, -w) } else { (v, w) };
    let n = v.norm();
    if n < 1e-12 {
        return v * 2.0;
    }
    let angle = 2.0 * n.atan2(w);
    v * (angle / n)
}

/// `V(φ) = I + (1 − cos θ)/θ² [φ]× + (θ − sin θ)/θ³ [φ]×²`, the left Jacobian of SO(3).
pub(crate) fn v3(w: &Vec3) -> Mat3 {
    let t2 = w.norm_squared();
    let t = t2.sqrt();
    let k = skew(w);
    let (b, c) = if t < 1e-4 {
        (0.5 - t2 / 24.0, 1.0 / 6.0 - t2 / 120.0)
    } else {
        ((1.0 - t.cos()) / t2, (t - t.sin()) / (t2 * t))
    };
    Mat3::identity() + k * b + k * k * c
}

/// The quaternion (x, y, z, w) of a rotation matrix.
pub(crate) fn quaternion_of(r: &Mat3) -> [f64; 4] {
    let q = nalgebra::UnitQuaternion::from_matrix(r);
    [q.i, q.j, q.k, q.w]
}

/// Makes the quaternion `q` (x, y, z, w) the one of its two signs closest to `reference`.
fn same_side(q: [f64; 4], reference: &[f64]) -> [f64; 4] {
    let d: f64 = (0..4).map(|k| q[k] * reference[k]).sum();
    if d < 0.0 {
        q.map(|x| -x)
    } else {
        q
    }
}

/// The pose `(R, p)` of a multi-dof joint's coordinates (f64).
fn pose(kind: JointKind, q: &[f64]) -> Se3 {
    motion_transform(kind, q)
}

/// `q ⊕ v`: the configuration reached from `q` along `v` for one unit of time (Pinocchio
/// `integrate`; the multi-dof joints move by the exponential in their own frame,
/// `X_J ← X_J · Exp(v)`). `out` has nq entries.
pub(crate) fn integrate(kind: JointKind, q: &[f64], v: &[f64], out: &mut [f64]) {
    match kind {
        JointKind::Spherical => {
            let r = pose(kind, q).rot * exp3(&Vec3::new(v[0], v[1], v[2]));
            out.copy_from_slice(&same_side(quaternion_of(&r), q));
        }
        JointKind::FreeFlyer => {
            let m = pose(kind, q);
            let (rho, phi) = (Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5]));
            let p = m.trans + m.rot * (v3(&phi) * rho);
            let r = m.rot * exp3(&phi);
            out[..3].copy_from_slice(p.as_slice());
            out[3..].copy_from_slice(&same_side(quaternion_of(&r), &q[3..]));
        }
        JointKind::Planar => {
            let m = pose(kind, q);
            let w = v[2];
            let (s, c) = w.sin_cos();
            let (a, b) = if w.abs() < 1e-4 {
                (1.0 - w * w / 6.0, w / 2.0 - w * w * w / 24.0)
            } else {
                (s / w, (1.0 - c) / w)
            };
            let d = Vec3::new(a * v[0] - b * v[1], b * v[0] + a * v[1], 0.0);
            let p = m.trans + m.rot * d;
            let (c0, s0) = (m.rot[(0, 0)], m.rot[(1, 0)]);
            out.copy_from_slice(&[p.x, p.y, c0 * c - s0 * s, s0 * c + c0 * s]);
        }
        _ => {
            for ((o, q), v) in out.iter_mut().zip(q).zip(v) {
                *o = q + v;
            }
        }
    }
}

/// `q1 ⊖ q0`: the velocity `v` with `q0 ⊕ v = q1` (Pinocchio `difference`; rotations by the
/// logarithm, angle in [0, π]). `out` has nv entries.
pub(crate) fn difference(kind: JointKind, q0: &[f64], q1: &[f64], out: &mut [f64]) {
    match kind {
        JointKind::Spherical => {
            let w = log3(&(pose(kind, q0).rot.transpose() * pose(kind, q1).rot));
            out.copy_from_slice(w.as_slice());
        }
        JointKind::FreeFlyer => {
            let (m0, m1) = (pose(kind, q0), pose(kind, q1));
            let phi = log3(&(m0.rot.transpose() * m1.rot));
            let d = m0.rot.transpose() * (m1.trans - m0.trans);
            let rho = v3(&phi).try_inverse().unwrap_or_else(Mat3::identity) * d;
            out[..3].copy_from_slice(rho.as_slice());
            out[3..].copy_from_slice(phi.as_slice());
        }
        JointKind::Planar => {
            let (m0, m1) = (pose(kind, q0), pose(kind, q1));
            let r = m0.rot.transpose() * m1.rot;
            let w = r[(1, 0)].atan2(r[(0, 0)]);
            let d = m0.rot.transpose() * (m1.trans - m0.trans);
            let (s, c) = w.sin_cos();
            let (a, b) = if w.abs() < 1e-4 {
                (1.0 - w * w / 6.0, w / 2.0 - w * w * w / 24.0)
            } else {
                (s / w, (1.0 - c) / w)
            };
            // [a −b; b a]⁻¹ = [a b; −b a] / (a² + b²)
            let n = a * a + b * b;
            out.copy_from_slice(&[(a * d.x + b * d.y) / n, (a * d.y - b * d.x) / n, w]);
        }
        _ => {
            for ((o, a), b) in out.iter_mut().zip(q0).zip(q1) {
                *o = b - a;
            }
        }
    }
}

/// The neutral configuration (Pinocchio `neutral`): zero, the identity rotation.
pub(crate) fn neutral(kind: JointKind, out: &mut [f64]) {
    out.fill(0.0);
    match kind {
        JointKind::Spherical => out[3] = 1.0,
        JointKind::FreeFlyer => out[6] = 1.0,
        JointKind::Planar => out[2] = 1.0,
        _ => {}
    }
}

/// Divides the unit part (quaternion, planar (cos θ, sin θ)) by its norm; `false` when it is
/// zero or not finite (then nothing changes).
pub(crate) fn normalize(kind: JointKind, q: &mut [f64]) -> bool {
    let Some((at, len)) = kind.unit_part() else { return true };
    let part = &mut q[at..at + len];
    let n = part.iter().map(|x| x * x).sum::<f64>().sqrt();
    if !(n.is_finite() && n > 0.0) {
        return false;
    }
    part.iter_mut().for_each(|x| *x /= n);
    true
}

/// The tangent-space Jacobians of `integrate(q, v)` of one joint (Pinocchio `dIntegrate`):
/// with respect to q (`wrt_q`, the map of a perturbation at q to one at q ⊕ v) or to v; nv × nv
/// into `out` (row-major).
pub(crate) fn integrate_jacobian(kind: JointKind, v: &[f64], wrt_q: bool, out: &mut [f64]) {
    let nv = kind.nv().max(1);
    out.fill(0.0);
    let mut set = |r: usize, c: usize, x: f64| out[r * nv + c] = x;
    match kind {
        JointKind::Spherical => {
            let w = Vec3::new(v[0], v[1], v[2]);
            let m = if wrt_q { exp3(&w).transpose() } else { v3(&-w) };
            for r in 0..3 {
                for c in 0..3 {
                    set(r, c, m[(r, c)]);
                }
            }
        }
        JointKind::FreeFlyer => {
            // Exp(v)⁻¹ adjoint (wrt q) or the right Jacobian of SE(3) (wrt v), blocks [[A, B], [0, A]]
            let (rho, phi) = (Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5]));
            let (a, b) = if wrt_q {
                let r = exp3(&phi);
                let p = v3(&phi) * rho;
                (r.transpose(), -r.transpose() * skew(&p))
            } else {
                (v3(&-phi), se3_right_jacobian_q(&rho, &phi))
            };
            for r in 0..3 {
                for c in 0..3 {
                    set(r, c, a[(r, c)]);
                    set(r + 3, c + 3, a[(r, c)]);
                    set(r, c + 3, b[(r, c)]);
                }
            }
        }
        JointKind::Planar => {
            let w = v[2];
            let (s, c) = w.sin_cos();
            if wrt_q {
                // Ad(Exp(v)⁻¹) of SE(2): [[Rᵀ, Rᵀ J p], [0, 1]], J p = (−p_y, p_x), p the translation of Exp(v)
                let (a, b) = if w.abs() < 1e-4 {
                    (1.0 - w * w / 6.0, w / 2.0 - w * w * w / 24.0)
                } else {
                    (s / w, (1.0 - c) / w)
                };
                let p = [a * v[0] - b * v[1], b * v[0] + a * v[1]];
                let rt = [[c, s], [-s, c]];
                let jp = [-p[1], p[0]];
                for r in 0..2 {
                    set(r, 0, rt[r][0]);
                    set(r, 1, rt[r][1]);
                    set(r, 2, rt[r][0] * jp[0] + rt[r][1] * jp[1]);
                }
                set(2, 2, 1.0);
            } else {
                // right Jacobian of SE(2)
                let (a, b, da, db) = if w.abs() < 1e-4 {
                    (1.0 - w * w / 6.0, w / 2.0 - w * w * w / 24.0, -w / 3.0, 0.5 - w * w / 8.0)
                } else {
                    (s / w, (1.0 - c) / w, (w * c - s) / (w * w), (w * s - (1.0 - c)) / (w * w))
                };
                // Exp(v) = (Rz(w), V2(w) ρ); J_r = [[Rᵀ ∂(V2 ρ)/∂ρ, Rᵀ ∂(V2 ρ)/∂w], [0, 1]]
                let v2 = [[a, -b], [b, a]];
                let dv = [da * v[0] - db * v[1], db * v[0] + da * v[1]];
                let rt = [[c, s], [-s, c]];
                for r in 0..2 {
                    for k in 0..2 {
                        set(r, k, rt[r][0] * v2[0][k] + rt[r][1] * v2[1][k]);
                    }
                    set(r, 2, rt[r][0] * dv[0] + rt[r][1] * dv[1]);
                }
                set(2, 2, 1.0);
            }
        }
        _ => {
            for k in 0..nv.min(v.len().max(1)) {
                set(k, k, 1.0);
            }
        }
    }
}

/// The upper-right block of the right Jacobian of SE(3) at `ξ = (ρ, φ)`: `J_r(ξ) = J_l(−ξ)`,
/// whose block is Barfoot's `Q(−ρ, −φ)` (*State Estimation for Robotics*, 2017, eq. 7.86).
fn se3_right_jacobian_q(rho: &Vec3, phi: &Vec3) -> Mat3 {
    let (p, f) = (-rho, -phi);
    let (px, fx) = (skew(&p), skew(&f));
    let t2 = f.norm_squared();
    let t = t2.sqrt();
    let (c1, c2, c3) = if t < 1e-3 {
        (1.0 / 6.0 - t2 / 120.0, 1.0 / 24.0 - t2 / 720.0, 1.0 / 120.0 - t2 / 2520.0)
    } else {
        let (s, c) = t.sin_cos();
        let t4 = t2 * t2;
        ((t - s) / (t2 * t), (t2 + 2.0 * c - 2.0) / (2.0 * t4), (2.0 * t - 3.0 * s + t * c) / (2.0 * t4 * t))
    };
    // Q(ρ, φ) = ½ ρx + c1 (φx ρx + ρx φx + φx ρx φx) + c2 (φx φx ρx + ρx φx φx − 3 φx ρx φx)
    //           + c3 (φx ρx φx φx + φx φx ρx φx)
    px * 0.5
        + (fx * px + px * fx + fx * px * fx) * c1
        + (fx * fx * px + px * fx * fx - fx * px * fx * 3.0) * c2
        + (fx * px * fx * fx + fx * fx * px * fx) * c3
}

/// A random configuration of one joint: one-axis joints uniform in `[lower, upper]`, rotations
/// uniform on SO(3) (Shoemake) or on the circle, translations uniform in `[lower, upper]` per
/// coordinate. `uniform(lo, hi)` draws.
pub(crate) fn random(
    kind: JointKind,
    lower: f64,
    upper: f64,
    uniform: &mut dyn FnMut(f64, f64) -> f64,
    out: &mut [f64],
) {
    use std::f64::consts::TAU;
    let quaternion = |uniform: &mut dyn FnMut(f64, f64) -> f64| {
        let (u1, u2, u3) = (uniform(0.0, 1.0), uniform(0.0, TAU), uniform(0.0, TAU));
        let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
        [a * u2.sin(), a * u2.cos(), b * u3.sin(), b * u3.cos()]
    };
    match kind {
        JointKind::Spherical => out.copy_from_slice(&quaternion(uniform)),
        JointKind::FreeFlyer => {
            for o in &mut out[..3] {
                *o = uniform(lower, upper);
            }
            out[3..].copy_from_slice(&quaternion(uniform));
        }
        JointKind::Planar => {
            out[0] = uniform(lower, upper);
            out[1] = uniform(lower, upper);
            let (s, c) = uniform(-std::f64::consts::PI, std::f64::consts::PI).sin_cos();
            out[2] = c;
            out[3] = s;
        }
        _ => out[0] = uniform(lower, upper),
    }
}
