//! Rigid transforms `a_m_b` and their action on points, motions and forces.

use super::{cross, mat_mat, mat_tr_vec, mat_vec, rpy, Force, Motion, Vec3, M3, V3};
use crate::scalar::Real;

/// A rigid transform `a_m_b` (pose of frame b in frame a): `p_a = rot · p_b + trans`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se3<S: Real = f64> {
    /// Rotation `ᵃR_b` (columns: b's axes in a).
    pub rot: M3<S>,
    /// Translation: b's origin in a.
    pub trans: V3<S>,
}

impl<S: Real> Default for Se3<S> {
    fn default() -> Self {
        Self::identity()
    }
}

impl<S: Real> Se3<S> {
    /// The identity transform.
    #[inline(always)]
    pub fn identity() -> Self {
        Self { rot: M3::identity(), trans: V3::zeros() }
    }
    /// Builds a transform from rotation and translation.
    #[inline(always)]
    pub fn new(rot: M3<S>, trans: V3<S>) -> Self {
        Self { rot, trans }
    }
    /// A pure translation.
    pub fn from_translation(trans: V3<S>) -> Self {
        Self { rot: M3::identity(), trans }
    }
    /// A pure rotation.
    pub fn from_rotation(rot: M3<S>) -> Self {
        Self { rot, trans: V3::zeros() }
    }
    /// The inverse `b_m_a`.
    #[inline(always)]
    pub fn inverse(&self) -> Se3<S> {
        let rt = self.rot.transpose();
        Se3 { rot: rt, trans: -mat_vec(&rt, &self.trans) }
    }
    /// Maps a point given in b to a.
    #[inline(always)]
    pub fn act_point(&self, p: &V3<S>) -> V3<S> {
        mat_vec(&self.rot, p) + self.trans
    }
    /// Maps a motion expressed in b into a: `ω_a = R ω_b`, `v_a = R v_b + t × ω_a`.
    #[inline(always)]
    pub fn act_motion(&self, m: &Motion<S>) -> Motion<S> {
        let w = mat_vec(&self.rot, &m.w);
        Motion { w, v: mat_vec(&self.rot, &m.v) + cross(&self.trans, &w) }
    }
    /// Maps a motion expressed in a into b: `ω_b = Rᵀ ω_a`, `v_b = Rᵀ (v_a − t × ω_a)`.
    #[inline(always)]
    pub fn inv_act_motion(&self, m: &Motion<S>) -> Motion<S> {
        Motion { w: mat_tr_vec(&self.rot, &m.w), v: mat_tr_vec(&self.rot, &(m.v - cross(&self.trans, &m.w))) }
    }
    /// Maps a force expressed in b into a: `f_a = R f_b`, `n_a = R n_b + t × f_a`.
    #[inline(always)]
    pub fn act_force(&self, f: &Force<S>) -> Force<S> {
        let fa = mat_vec(&self.rot, &f.f);
        Force { n: mat_vec(&self.rot, &f.n) + cross(&self.trans, &fa), f: fa }
    }
    /// Maps a force expressed in a into b: `f_b = Rᵀ f_a`, `n_b = Rᵀ (n_a − t × f_a)`.
    #[inline(always)]
    pub fn inv_act_force(&self, f: &Force<S>) -> Force<S> {
        Force { n: mat_tr_vec(&self.rot, &(f.n - cross(&self.trans, &f.f))), f: mat_tr_vec(&self.rot, &f.f) }
    }
}

impl Se3 {
    /// URDF `<origin xyz rpy>`.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy_: [f64; 3]) -> Self {
        Self { rot: rpy(rpy_[0], rpy_[1], rpy_[2]), trans: Vec3::from(xyz) }
    }
    /// A transform of f64 lifted into `S` (a constant).
    #[inline(always)]
    pub fn lift<S: Real>(&self) -> Se3<S> {
        Se3 { rot: crate::scalar::lift33(&self.rot), trans: crate::scalar::lift3(&self.trans) }
    }
}

impl<S: Real> std::ops::Mul for Se3<S> {
    type Output = Se3<S>;
    /// Composition `a_m_b * b_m_c = a_m_c`.
    #[inline(always)]
    #[allow(clippy::suspicious_arithmetic_impl)] // t = R t' + t: a sum inside a product, by definition
    fn mul(self, o: Se3<S>) -> Se3<S> {
        Se3 { rot: mat_mat(&self.rot, &o.rot), trans: mat_vec(&self.rot, &o.trans) + self.trans }
    }
}
