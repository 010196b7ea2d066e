//! Spatial (6-D) algebra: rigid transforms, motion and force vectors, rigid-body inertias.
//!
//! Conventions (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 2; Pinocchio's `spatial`):
//!
//! - Every 6-vector is ordered **angular first**: a motion is `[ω; v]`, a force is `[n; f]`.
//!   Both are expressed in some frame and taken about that frame's origin.
//! - [`Se3`] `a_m_b` is the pose of frame *b* in frame *a*: `p_a = R p_b + t`. Composition reads
//!   left to right: `world_m_i = world_m_parent * parent_m_i`.
//! - `act_*` maps a quantity expressed in *b* into *a*; `inv_act_*` maps it from *a* into *b*.
//!
//! Every type is generic over the number type ([`Real`], `f64` by default), so that the
//! algorithms run unchanged on dual numbers and other types. This module knows nothing of robots;
//! the robot model and the algorithms build on it.

use nalgebra::{Matrix3, Vector3};

use crate::scalar::Real;

mod inertia;
mod motion;
mod se3;

pub use inertia::{ArticulatedInertia, Inertia};
pub use motion::{Force, Motion};
pub use se3::Se3;

pub use crate::scalar::{sin_cos, sin_cos_slice};

/// 3-vector of `f64` (nalgebra).
pub type Vec3 = Vector3<f64>;
/// 3×3 matrix of `f64` (nalgebra).
pub type Mat3 = Matrix3<f64>;
/// 3-vector of any [`Real`].
pub type V3<S> = Vector3<S>;
/// 3×3 matrix of any [`Real`].
pub type M3<S> = Matrix3<S>;

/// `R v`, written out: the same operations nalgebra's product performs
/// (`r_i = (m_i0 v_0 + m_i1 v_1) + m_i2 v_2`), but inlined for every number type (nalgebra's
/// generic product stays a call for wide types such as [`crate::scalar::Lanes`]).
#[inline(always)]
pub fn mat_vec<S: Real>(m: &M3<S>, v: &V3<S>) -> V3<S> {
    V3::new(
        m[(0, 0)] * v.x + m[(0, 1)] * v.y + m[(0, 2)] * v.z,
        m[(1, 0)] * v.x + m[(1, 1)] * v.y + m[(1, 2)] * v.z,
        m[(2, 0)] * v.x + m[(2, 1)] * v.y + m[(2, 2)] * v.z,
    )
}

/// `Rᵀ v`, written out (column i of R dotted with v).
#[inline(always)]
pub fn mat_tr_vec<S: Real>(m: &M3<S>, v: &V3<S>) -> V3<S> {
    V3::new(
        m[(0, 0)] * v.x + m[(1, 0)] * v.y + m[(2, 0)] * v.z,
        m[(0, 1)] * v.x + m[(1, 1)] * v.y + m[(2, 1)] * v.z,
        m[(0, 2)] * v.x + m[(1, 2)] * v.y + m[(2, 2)] * v.z,
    )
}

/// `A B`, written out column by column (`(A B) e_j = A (B e_j)`).
#[inline(always)]
pub fn mat_mat<S: Real>(a: &M3<S>, b: &M3<S>) -> M3<S> {
    let c0 = mat_vec(a, &V3::new(b[(0, 0)], b[(1, 0)], b[(2, 0)]));
    let c1 = mat_vec(a, &V3::new(b[(0, 1)], b[(1, 1)], b[(2, 1)]));
    let c2 = mat_vec(a, &V3::new(b[(0, 2)], b[(1, 2)], b[(2, 2)]));
    M3::from_columns(&[c0, c1, c2])
}

/// `a × b`, written out.
#[inline(always)]
pub fn cross<S: Real>(a: &V3<S>, b: &V3<S>) -> V3<S> {
    V3::new(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x)
}

/// `a · b`, written out (`(a_0 b_0 + a_1 b_1) + a_2 b_2`).
#[inline(always)]
pub fn dot<S: Real>(a: &V3<S>, b: &V3<S>) -> S {
    a.x * b.x + a.y * b.y + a.z * b.z
}

/// Returns the skew-symmetric matrix `[a]×` with `[a]× b = a × b`.
#[inline]
pub fn skew<S: Real>(a: &V3<S>) -> M3<S> {
    let o = S::zero();
    M3::new(o, -a.z, a.y, a.z, o, -a.x, -a.y, a.x, o)
}

/// Rotation matrix about the x axis by `angle` (rad).
pub fn rot_x(angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    Mat3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// Rotation matrix about the y axis by `angle` (rad).
pub fn rot_y(angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    Mat3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// Rotation matrix about the z axis by `angle` (rad).
pub fn rot_z(angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The rotation of the unit quaternion `w + x i + y j + z k` (Hamilton's convention, scalar
/// first as written here; callers normalise):
///
/// ```text
/// R = [1 − 2(y² + z²), 2(xy − wz), 2(xz + wy); 2(xy + wz), 1 − 2(x² + z²), 2(yz − wx);
///      2(xz − wy), 2(yz + wx), 1 − 2(x² + y²)]
/// ```
pub fn quaternion_rotation(w: f64, x: f64, y: f64, z: f64) -> Mat3 {
    Mat3::new(
        1.0 - 2.0 * (y * y + z * z),
        2.0 * (x * y - w * z),
        2.0 * (x * z + w * y),
        2.0 * (x * y + w * z),
        1.0 - 2.0 * (x * x + z * z),
        2.0 * (y * z - w * x),
        2.0 * (x * z - w * y),
        2.0 * (y * z + w * x),
        1.0 - 2.0 * (x * x + y * y),
    )
}

/// Rotation matrix from URDF roll-pitch-yaw: `R = Rz(yaw) Ry(pitch) Rx(roll)` (fixed axes x, y, z).
pub fn rpy(roll: f64, pitch: f64, yaw: f64) -> Mat3 {
    rot_z(yaw) * rot_y(pitch) * rot_x(roll)
}

/// Rotation about a unit `axis` by `angle` (Rodrigues' formula).
pub fn axis_angle(axis: &Vec3, angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    let k = skew(axis);
    Mat3::identity() + k * s + k * k * (1.0 - c)
}

/// Returns a rotation `R` with `R e_z = axis` for a unit `axis`, exact for the six signed unit axes.
///
/// For `a_z ≥ 0` it is the smallest rotation taking `e_z` to `axis`
/// (`R = 1 + [k]× + [k]×²/(1 + c)`, `k = e_z × axis`, `c = a_z`). For `a_z < 0`, where `1/(1 + c)`
/// would lose accuracy, it is `F R'` with `F = diag(1, −1, −1)` (a half turn about x) and `R'`
/// the smallest rotation taking `e_z` to `F axis`.
pub fn rotation_z_to(axis: &Vec3) -> Mat3 {
    fn smallest(a: &Vec3) -> Mat3 {
        let kx = skew(&Vec3::new(-a.y, a.x, 0.0));
        Mat3::identity() + kx + kx * kx / (1.0 + a.z)
    }
    if axis.z >= 0.0 {
        smallest(axis)
    } else {
        let f = Mat3::from_diagonal(&Vec3::new(1.0, -1.0, -1.0));
        f * smallest(&(f * axis))
    }
}

/// Returns `R S Rᵀ` for a symmetric `S`, computing only one triangle of the symmetric result.
#[inline(always)]
pub fn rotate_symmetric<S: Real>(r: &M3<S>, s: &M3<S>) -> M3<S> {
    let a = mat_mat(r, s);
    let e = |i: usize, j: usize| a[(i, 0)] * r[(j, 0)] + a[(i, 1)] * r[(j, 1)] + a[(i, 2)] * r[(j, 2)];
    let (b00, b01, b02, b11, b12, b22) = (e(0, 0), e(0, 1), e(0, 2), e(1, 1), e(1, 2), e(2, 2));
    M3::new(b00, b01, b02, b01, b11, b12, b02, b12, b22)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((*seed >> 11) as f64) / ((1u64 << 53) as f64) * 2.0 - 1.0
    }
    fn v3(s: &mut u64) -> Vec3 {
        Vec3::new(lcg(s), lcg(s), lcg(s))
    }
    fn se3(s: &mut u64) -> Se3 {
        let axis = v3(s).normalize();
        Se3::new(axis_angle(&axis, 3.0 * lcg(s)), v3(s))
    }
    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12 * (1.0 + a.abs().max(b.abs()))
    }

    #[test]
    fn sin_cos_matches_libm_to_an_ulp() {
        let mut s = 99;
        let check = |x: f64| {
            let (a, b) = sin_cos(x);
            let (c, d) = x.sin_cos();
            assert!(
                (a - c).abs() <= 2.5e-16 && (b - d).abs() <= 2.5e-16,
                "x = {x:e}: ({a:e}, {b:e}) vs ({c:e}, {d:e})"
            );
            // the slice version, at every position of a short slice, is the same function
            let xs = [x, 0.3, x, -x, x, 2.0, x];
            let (mut s, mut co) = ([0.0; 7], [0.0; 7]);
            sin_cos_slice(&xs, &mut s, &mut co);
            for k in 0..7 {
                let (e, f) = sin_cos(xs[k]);
                assert!(s[k].to_bits() == e.to_bits() || (s[k].is_nan() && e.is_nan()), "x = {x:e}");
                assert!(co[k].to_bits() == f.to_bits() || (co[k].is_nan() && f.is_nan()), "x = {x:e}");
            }
        };
        for _ in 0..200_000 {
            check(lcg(&mut s) * 20.0);
            check(lcg(&mut s) * 1e4);
            check(lcg(&mut s) * 1e-3);
        }
        for k in -200..=200 {
            let x = k as f64 * std::f64::consts::FRAC_PI_2;
            check(x);
            check(x + 1e-9);
            check(x - 3e-13);
        }
        for x in [0.0, -0.0, 1e-300, -1e-300, 0.5, 1.0, 99_999.0, 1e5, 1e6, -3e7] {
            check(x);
        }
        let (a, b) = sin_cos(f64::NAN);
        assert!(a.is_nan() && b.is_nan());
    }

    #[test]
    fn inverse_composes_to_identity() {
        let mut s = 1;
        for _ in 0..100 {
            let x = se3(&mut s);
            let id = x * x.inverse();
            assert!((id.rot - Mat3::identity()).norm() < 1e-14);
            assert!(id.trans.norm() < 1e-14);
        }
    }

    #[test]
    fn power_is_frame_invariant_and_crf_is_minus_crm_transpose() {
        let mut s = 2;
        for _ in 0..100 {
            let x = se3(&mut s);
            let m = Motion::new(v3(&mut s), v3(&mut s));
            let f = Force::new(v3(&mut s), v3(&mut s));
            assert!(close(m.dot(&f), x.act_motion(&m).dot(&x.act_force(&f))));
            assert!(close(x.inv_act_motion(&x.act_motion(&m)).v.x, m.v.x));
            assert!(close(x.inv_act_force(&x.act_force(&f)).n.y, f.n.y));
            // (v ×* f) · m = −f · (v × m)
            let v = Motion::new(v3(&mut s), v3(&mut s));
            assert!(close(m.dot(&v.cross_force(&f)), -v.cross_motion(&m).dot(&f)));
        }
    }

    #[test]
    fn transformed_inertia_preserves_momentum_and_energy() {
        let mut s = 3;
        for _ in 0..100 {
            let x = se3(&mut s);
            let a = v3(&mut s);
            let l = Mat3::new(1.0 + a.x.abs(), 0.0, 0.0, a.y, 1.0, 0.0, a.z, 0.3, 1.0);
            let inertia = Inertia::from_com(2.0 + lcg(&mut s), v3(&mut s), l * l.transpose());
            let m = Motion::new(v3(&mut s), v3(&mut s));
            let ia = inertia.transformed(&x);
            let lhs = ia.mul_motion(&x.act_motion(&m));
            let rhs = x.act_force(&inertia.mul_motion(&m));
            assert!((lhs.n - rhs.n).norm() < 1e-12 && (lhs.f - rhs.f).norm() < 1e-12);
            assert!(close(ia.kinetic_energy(&x.act_motion(&m)), inertia.kinetic_energy(&m)));
            assert!((ia.inertia_com() - x.rot * inertia.inertia_com() * x.rot.transpose()).norm() < 1e-12);
        }
    }

    #[test]
    fn rotation_z_to_maps_z_to_axis() {
        let mut s = 4;
        let mut axes = vec![Vec3::x(), -Vec3::x(), Vec3::y(), -Vec3::y(), Vec3::z(), -Vec3::z()];
        for _ in 0..50 {
            axes.push(v3(&mut s).normalize());
        }
        for a in axes {
            let r = rotation_z_to(&a);
            assert!((r * Vec3::z() - a).norm() < 1e-14, "{a:?}");
            assert!((r.transpose() * r - Mat3::identity()).norm() < 1e-14);
            assert!((r.determinant() - 1.0).abs() < 1e-14);
        }
        // Regression: axes just above −e_z lost orthogonality (error ~ ε / (1 + c)).
        for tilt in [1e-3, 1e-5, 1e-7] {
            let a = Vec3::new(tilt, -0.5 * tilt, -1.0).normalize();
            let r = rotation_z_to(&a);
            assert!((r * Vec3::z() - a).norm() < 1e-14, "{a:?}");
            assert!((r.transpose() * r - Mat3::identity()).norm() < 1e-14, "{a:?}");
        }
        // Exact entries for the signed unit axes.
        assert_eq!(rotation_z_to(&Vec3::x()) * Vec3::z(), Vec3::x());
        assert_eq!(rotation_z_to(&-Vec3::y()) * Vec3::z(), -Vec3::y());
        assert_eq!(rotation_z_to(&-Vec3::z()) * Vec3::z(), -Vec3::z());
    }
}
