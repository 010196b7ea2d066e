//! Rigid-body spatial inertias and articulated-body inertias.

use super::{
    cross, mat_mat, mat_tr_vec, mat_vec, rotate_symmetric, skew, Force, Mat3, Motion, Se3, Vec3, M3, V3,
};
use crate::scalar::Real;

/// A rigid-body spatial inertia about a frame origin, stored as `(m, h = m c, Ī)`:
/// mass, first moment, and the rotational inertia about the frame **origin**
/// (`Ī = I_c + m [c]×[c]×ᵀ`, with `I_c` about the centre of mass).
///
/// As a 6×6 matrix on `[ω; v]`: `I = [[Ī, [h]×], [[h]×ᵀ, m 1]]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia<S: Real = f64> {
    /// Mass m (kg).
    pub mass: S,
    /// First moment h = m c (kg·m).
    pub h: V3<S>,
    /// Rotational inertia about the frame origin Ī (kg·m²), symmetric.
    pub i_o: M3<S>,
}

impl<S: Real> Default for Inertia<S> {
    fn default() -> Self {
        Self::zero()
    }
}

impl<S: Real> Inertia<S> {
    /// The zero inertia (a massless body).
    #[inline(always)]
    pub fn zero() -> Self {
        Self { mass: S::zero(), h: V3::zeros(), i_o: M3::zeros() }
    }
    /// Spatial momentum `I v = [Ī ω + h × v; m v − h × ω]`.
    #[inline(always)]
    pub fn mul_motion(&self, m: &Motion<S>) -> Force<S> {
        Force {
            n: mat_vec(&self.i_o, &m.w) + cross(&self.h, &m.v),
            f: m.v * self.mass - cross(&self.h, &m.w),
        }
    }
    /// `I e_k`, column k of the 6×6 matrix `[[Ī, [h]×], [−[h]×, m 1]]` in (ω, v) order: the
    /// momentum of a unit rotation about axis k (k < 3: `(Ī e_k; e_k × h)`) or of a unit
    /// translation along axis k − 3 (`(h × e_k; m e_k)`). Reads and sign changes only.
    #[inline(always)]
    pub fn column(&self, k: usize) -> Force<S> {
        let (io, h, o) = (&self.i_o, &self.h, S::zero());
        match k {
            0 => Force { n: V3::new(io[(0, 0)], io[(1, 0)], io[(2, 0)]), f: V3::new(o, -h.z, h.y) },
            1 => Force { n: V3::new(io[(0, 1)], io[(1, 1)], io[(2, 1)]), f: V3::new(h.z, o, -h.x) },
            2 => Force { n: V3::new(io[(0, 2)], io[(1, 2)], io[(2, 2)]), f: V3::new(-h.y, h.x, o) },
            3 => Force { n: V3::new(o, h.z, -h.y), f: V3::new(self.mass, o, o) },
            4 => Force { n: V3::new(-h.z, o, h.x), f: V3::new(o, self.mass, o) },
            _ => Force { n: V3::new(h.y, -h.x, o), f: V3::new(o, o, self.mass) },
        }
    }
    /// `I [e_z; 0]`, the momentum of a unit rotation about z: `(Ī e_z; e_z × h)`.
    #[inline(always)]
    pub fn times_z_rotation(&self) -> Force<S> {
        let io = &self.i_o;
        Force { n: V3::new(io[(0, 2)], io[(1, 2)], io[(2, 2)]), f: V3::new(-self.h.y, self.h.x, S::zero()) }
    }
    /// `I [0; e_z]`, the momentum of a unit translation along z: `(h × e_z; m e_z)`.
    #[inline(always)]
    pub fn times_z_translation(&self) -> Force<S> {
        Force { n: V3::new(self.h.y, -self.h.x, S::zero()), f: V3::new(S::zero(), S::zero(), self.mass) }
    }
    /// Kinetic energy `½ vᵀ I v`.
    pub fn kinetic_energy(&self, m: &Motion<S>) -> S {
        S::from_f64(0.5) * m.dot(&self.mul_motion(m))
    }
    /// Expresses an inertia given in frame b in frame a, with `x = a_m_b`:
    /// `m_a = m`, `h_a = R h + m t`, `Ī_a = R Ī Rᵀ + 2 S(R h, t) + m S(t)`,
    /// where `S(x, y) = (x·y) 1 − ½(x yᵀ + y xᵀ)` and `S(t) = S(t, t)`.
    #[inline(always)]
    pub fn transformed(&self, x: &Se3<S>) -> Inertia<S> {
        let rh = mat_vec(&x.rot, &self.h);
        let t = &x.trans;
        let m = self.mass;
        let mut i_o = rotate_symmetric(&x.rot, &self.i_o);
        // 2 S(rh, t) + m S(t): diagonal d − (2 rh_a t_a + m t_a²), off-diagonal −(rh_a t_b + t_a rh_b + m t_a t_b)
        let mt = t * m;
        let p = rh * S::from_f64(2.0) + mt;
        let d = p.dot(t);
        let e01 = rh[0] * t[1] + t[0] * rh[1] + mt[0] * t[1];
        let e02 = rh[0] * t[2] + t[0] * rh[2] + mt[0] * t[2];
        let e12 = rh[1] * t[2] + t[1] * rh[2] + mt[1] * t[2];
        i_o[(0, 0)] += d - p[0] * t[0];
        i_o[(1, 1)] += d - p[1] * t[1];
        i_o[(2, 2)] += d - p[2] * t[2];
        i_o[(0, 1)] -= e01;
        i_o[(1, 0)] -= e01;
        i_o[(0, 2)] -= e02;
        i_o[(2, 0)] -= e02;
        i_o[(1, 2)] -= e12;
        i_o[(2, 1)] -= e12;
        Inertia { mass: m, h: rh + mt, i_o }
    }
}

impl Inertia {
    /// Builds the inertia of a body of `mass` with centre of mass `com` and rotational inertia
    /// `inertia_com` about the centre of mass, all in this frame.
    pub fn from_com(mass: f64, com: Vec3, inertia_com: Mat3) -> Self {
        let cx = skew(&com);
        Self { mass, h: com * mass, i_o: inertia_com - cx * cx * mass }
    }
    /// A point mass at `p`.
    pub fn point_mass(mass: f64, p: Vec3) -> Self {
        Self::from_com(mass, p, Mat3::zeros())
    }
    /// Centre of mass `c = h / m` (zero for a massless body).
    pub fn com(&self) -> Vec3 {
        if self.mass > 0.0 {
            self.h / self.mass
        } else {
            Vec3::zeros()
        }
    }
    /// Rotational inertia about the centre of mass `I_c = Ī − m [c]×[c]×ᵀ`.
    pub fn inertia_com(&self) -> Mat3 {
        let c = self.com();
        let cx = skew(&c);
        self.i_o + cx * cx * self.mass
    }
    /// The 6×6 matrix, row-major, angular first.
    pub fn to_matrix(&self) -> [[f64; 6]; 6] {
        let hx = skew(&self.h);
        let mut out = [[0.0; 6]; 6];
        for r in 0..3 {
            for c in 0..3 {
                out[r][c] = self.i_o[(r, c)];
                out[r][c + 3] = hx[(r, c)];
                out[r + 3][c] = hx[(c, r)];
            }
            out[r + 3][r + 3] = self.mass;
        }
        out
    }
    /// This inertia as an `Inertia<S>`, borrowed when `S` is f64 (no copy: the type test is
    /// decided at compile time), else lifted.
    #[inline(always)]
    pub fn lifted<S: Real>(&self) -> std::borrow::Cow<'_, Inertia<S>> {
        match (self as &dyn std::any::Any).downcast_ref::<Inertia<S>>() {
            Some(same) => std::borrow::Cow::Borrowed(same),
            None => std::borrow::Cow::Owned(self.lift()),
        }
    }
    /// An inertia of f64 lifted into `S` (a constant).
    #[inline(always)]
    pub fn lift<S: Real>(&self) -> Inertia<S> {
        Inertia {
            mass: S::from_f64(self.mass),
            h: crate::scalar::lift3(&self.h),
            i_o: crate::scalar::lift33(&self.i_o),
        }
    }
}

impl<S: Real> std::ops::Add for Inertia<S> {
    type Output = Inertia<S>;
    #[inline(always)]
    fn add(self, o: Inertia<S>) -> Inertia<S> {
        Inertia { mass: self.mass + o.mass, h: self.h + o.h, i_o: self.i_o + o.i_o }
    }
}
impl<S: Real> std::ops::AddAssign for Inertia<S> {
    #[inline(always)]
    fn add_assign(&mut self, o: Inertia<S>) {
        self.mass += o.mass;
        self.h += o.h;
        self.i_o += o.i_o;
    }
}

/// A 6×6 symmetric articulated-body inertia `[[A, B], [Bᵀ, D]]` acting on `[ω; v]`
/// (Featherstone 2008, §7.1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArticulatedInertia<S: Real = f64> {
    /// Angular–angular block (symmetric).
    pub a: M3<S>,
    /// Angular–linear block.
    pub b: M3<S>,
    /// Linear–linear block (symmetric).
    pub d: M3<S>,
}

impl<S: Real> Default for ArticulatedInertia<S> {
    fn default() -> Self {
        Self { a: M3::zeros(), b: M3::zeros(), d: M3::zeros() }
    }
}

impl<S: Real> ArticulatedInertia<S> {
    /// The 6×6 matrix of a rigid-body inertia: `A = Ī`, `B = [h]×`, `D = m 1`.
    #[inline(always)]
    pub fn from_rigid(i: &Inertia<S>) -> Self {
        Self { a: i.i_o, b: skew(&i.h), d: M3::identity() * i.mass }
    }
    /// `self + I` for a rigid-body inertia of f64 constants, `I = [[Ī, [h]×], [[h]×ᵀ, m 1]]`,
    /// entry by entry: the structural zeros of I add nothing, and its constants are broadcast
    /// where they are added (no lifted copy of I is built first).
    #[inline(always)]
    pub fn plus_rigid(&self, i: &Inertia<f64>) -> Self {
        let c = S::from_f64;
        let mut r = *self;
        for k in 0..3 {
            for j in 0..3 {
                r.a[(k, j)] += c(i.i_o[(k, j)]);
            }
            r.d[(k, k)] += c(i.mass);
        }
        // [h]× = [[0, −h_z, h_y], [h_z, 0, −h_x], [−h_y, h_x, 0]]
        r.b[(0, 1)] -= c(i.h.z);
        r.b[(0, 2)] += c(i.h.y);
        r.b[(1, 0)] += c(i.h.z);
        r.b[(1, 2)] -= c(i.h.x);
        r.b[(2, 0)] -= c(i.h.y);
        r.b[(2, 1)] += c(i.h.x);
        r
    }
    /// `I^A v = (A ω + B v, Bᵀ ω + D v)`.
    #[inline(always)]
    pub fn mul_motion(&self, m: &Motion<S>) -> Force<S> {
        Force {
            n: mat_vec(&self.a, &m.w) + mat_vec(&self.b, &m.v),
            f: mat_tr_vec(&self.b, &m.w) + mat_vec(&self.d, &m.v),
        }
    }
    /// Expresses an inertia given in the child frame b in the parent frame a, `x = a_m_b`:
    /// rotate every block by R, then shift the origin by t:
    /// `D' = D`, `B' = B + [t]× D`, `A' = A + [t]× Bᵀ − B' [t]×`.
    #[inline(always)]
    pub fn transformed(&self, x: &Se3<S>) -> Self {
        let r = &x.rot;
        let a = rotate_symmetric(r, &self.a);
        let b = mat_mat(&mat_mat(r, &self.b), &r.transpose());
        let d = rotate_symmetric(r, &self.d);
        let t = &x.trans;
        // B' = B + [t]× D: column j is b_j + t × d_j
        let b2 = M3::from_columns(&[
            b.column(0) + cross(t, &d.column(0).into()),
            b.column(1) + cross(t, &d.column(1).into()),
            b.column(2) + cross(t, &d.column(2).into()),
        ]);
        // [t]× Bᵀ has columns t × (row j of B); B' [t]× = −([t]× B'ᵀ)ᵀ
        let k1 = M3::from_columns(&[
            cross(t, &b.row(0).transpose()),
            cross(t, &b.row(1).transpose()),
            cross(t, &b.row(2).transpose()),
        ]);
        let k2 = M3::from_columns(&[
            cross(t, &b2.row(0).transpose()),
            cross(t, &b2.row(1).transpose()),
            cross(t, &b2.row(2).transpose()),
        ]);
        let e = |i: usize, j: usize| a[(i, j)] + k1[(i, j)] + k2[(j, i)];
        let (a00, a01, a02, a11, a12, a22) = (e(0, 0), e(0, 1), e(0, 2), e(1, 1), e(1, 2), e(2, 2));
        Self { a: M3::new(a00, a01, a02, a01, a11, a12, a02, a12, a22), b: b2, d }
    }
}

impl<S: Real> std::ops::AddAssign for ArticulatedInertia<S> {
    #[inline(always)]
    fn add_assign(&mut self, o: Self) {
        self.a += o.a;
        self.b += o.b;
        self.d += o.d;
    }
}
