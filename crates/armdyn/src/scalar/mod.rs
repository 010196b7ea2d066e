//! The number type the algorithms are written over.
//!
//! RNEA, CRBA, ABA, the gravity torque, the Coriolis matrix, the kinematics and the energies are
//! written once, generic over a [`Real`] (as Pinocchio's `ModelTpl<Scalar>`/`DataTpl<Scalar>`),
//! and the model's constants (f64) are lifted into it where they meet the state. `f64` is the
//! instantiation the public functions use; [`num_dual`]'s dual numbers give exact forward-mode
//! derivatives of the same code (`Dual64`, nested `Dual<Dual64>` for second derivatives), and
//! [`Lanes`] evaluates L states at once, one per SIMD lane ([`lanes`]).
//!
//! A `Real` needs the field operations, `mul_add`, `sin_cos`, lifting from f64, and for the
//! value-dependent steps the values it stands for: [`Real::LANES`] of them (1 for a scalar, L for
//! [`Lanes`]), read by [`Real::lane`] (the finiteness and singularity checks, which fail if any
//! lane fails), and [`Real::select_by_sign`], the one value-dependent *result* (the direction of
//! Coulomb friction), chosen lane by lane.

pub mod lanes;
pub use lanes::{F64x, Lanes, LANES, WIDE_LANES};

use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use num_dual::{Dual, DualNum};
use num_traits::{One, Zero};

/// A real number type the algorithms can be evaluated in (see the [module docs](self)).
pub trait Real:
    nalgebra::Scalar
    + Copy
    + Zero
    + One
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + DivAssign
    + Send
    + Sync
{
    /// How many values this number holds: 1 for f64 and dual numbers, L for [`Lanes<L>`].
    const LANES: usize = 1;
    /// A model constant or literal as this type (a dual number with zero derivative part; the
    /// same value in every lane).
    fn from_f64(x: f64) -> Self;
    /// The f64 value of lane `k < LANES` (a dual number's real part; a scalar's value).
    fn lane(self, k: usize) -> f64;
    /// Whether `pred(self, other)` holds in any lane (lane by lane on the values, without an
    /// early exit, so that lanes evaluate it as one vector comparison).
    #[inline(always)]
    fn any_lane(self, other: Self, pred: impl Fn(f64, f64) -> bool) -> bool {
        pred(self.lane(0), other.lane(0))
    }
    /// The larger value lane by lane (NaN loses, as `f64::max`); for dual numbers the one
    /// whose value is larger. Used for the scale of a singularity test, not for results.
    #[inline(always)]
    fn max_value(self, other: Self) -> Self {
        if other.lane(0).max(self.lane(0)) == self.lane(0) {
            self
        } else {
            other
        }
    }
    /// `positive` where this number's value is > 0, `negative` where it is < 0, `zero`
    /// elsewhere (0 and NaN), lane by lane.
    fn select_by_sign(self, positive: Self, negative: Self, zero: Self) -> Self {
        let v = self.lane(0);
        if v > 0.0 {
            positive
        } else if v < 0.0 {
            negative
        } else {
            zero
        }
    }
    /// `self · a + b`, fused where the type and the CPU allow it.
    fn mul_add(self, a: Self, b: Self) -> Self;
    /// `(sin self, cos self)`.
    fn sin_cos(self) -> (Self, Self);
    /// [`Real::sin_cos`] of every entry of `x` into `s` and `c` (equal lengths); a type may
    /// override it with a vectorised form.
    #[inline]
    fn sin_cos_slice(x: &[Self], s: &mut [Self], c: &mut [Self]) {
        for ((x, s), c) in x.iter().zip(s.iter_mut()).zip(c.iter_mut()) {
            (*s, *c) = x.sin_cos();
        }
    }
}

impl Real for f64 {
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn lane(self, _k: usize) -> f64 {
        self
    }
    #[inline(always)]
    fn max_value(self, other: f64) -> f64 {
        self.max(other)
    }
    /// One rounding and one instruction where the CPU has FMA, else two operations.
    #[inline(always)]
    fn mul_add(self, a: f64, b: f64) -> f64 {
        #[cfg(target_feature = "fma")]
        {
            f64::mul_add(self, a, b)
        }
        #[cfg(not(target_feature = "fma"))]
        {
            self * a + b
        }
    }
    /// [`sin_cos`] (fdlibm kernels, about one ulp).
    #[inline(always)]
    fn sin_cos(self) -> (f64, f64) {
        sin_cos(self)
    }
    #[inline(always)]
    fn sin_cos_slice(x: &[f64], s: &mut [f64], c: &mut [f64]) {
        sin_cos_slice(x, s, c)
    }
}

/// Forward-mode dual numbers `a + b ε` (ε² = 0) over any [`Real`] dual type: `Dual64`, and nested
/// `Dual<Dual64>` for second derivatives.
impl<T> Real for Dual<T>
where
    T: DualNum<Primitive = f64> + Copy + Send + Sync,
    Dual<T>: DualNum<Primitive = f64> + Copy,
{
    #[inline]
    fn from_f64(x: f64) -> Self {
        Dual::from(x)
    }
    #[inline]
    fn lane(self, _k: usize) -> f64 {
        num_dual::DualStruct::re(&self)
    }
    #[inline]
    fn mul_add(self, a: Self, b: Self) -> Self {
        self * a + b
    }
    #[inline]
    fn sin_cos(self) -> (Self, Self) {
        DualNum::sin_cos(&self)
    }
}

/// Returns `(sin x, cos x)` within about one ulp, faster than two libm calls.
///
/// ```text
/// x = n π/2 + y,  n = round(2x/π),  y by Cody–Waite reduction with π/2 split in 33 + 53 bits
/// sin y, cos y by the fdlibm kernels (degree-13/14 minimax polynomials on [−π/4, π/4])
/// (sin x, cos x) = rotate (sin y, cos y) by the quadrant n mod 4
/// ```
/// Used for every joint angle. The reduction is exact to ~1e-22 absolute for |x| < 1e5; beyond
/// that (and for NaN or infinity) it defers to `f64::sin_cos`.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    if x.is_nan() || x.abs() >= SIN_COS_LIMIT {
        return x.sin_cos();
    }
    sin_cos_reduced(x)
}

/// [`sin_cos`] of every entry of `x` into `s` and `c` (equal lengths), written without branches
/// so that the compiler evaluates several angles per SIMD instruction.
#[inline]
pub fn sin_cos_slice(x: &[f64], s: &mut [f64], c: &mut [f64]) {
    for ((x, s), c) in x.iter().zip(s.iter_mut()).zip(c.iter_mut()) {
        (*s, *c) = sin_cos_reduced(*x);
    }
    for ((x, s), c) in x.iter().zip(s.iter_mut()).zip(c.iter_mut()) {
        if x.is_nan() || x.abs() >= SIN_COS_LIMIT {
            (*s, *c) = x.sin_cos();
        }
    }
}

/// Where [`sin_cos`]'s argument reduction stops being exact.
pub(crate) const SIN_COS_LIMIT: f64 = 1e5;

/// The kernel of [`sin_cos`] for `|x| < 1e5`, branch-free: [`sin_cos_kernel`] on one value.
#[inline(always)]
pub(crate) fn sin_cos_reduced(x: f64) -> (f64, f64) {
    let ([s], [c]) = sin_cos_kernel(&[x]);
    (s, c)
}

/// `[f(0), …, f(L − 1)]`: one step of [`sin_cos_kernel`] over its values.
#[inline(always)]
fn map<const L: usize>(f: impl Fn(usize) -> f64) -> [f64; L] {
    std::array::from_fn(f)
}

/// The kernel of [`sin_cos`] for `|x| < 1e5`, branch-free, on L values at once (L = 1 for an
/// f64; L lanes for [`Lanes`]): each step is a loop over the values (structure of arrays), so
/// that it is one vector instruction for lanes, and lane k gets exactly the bits of L = 1.
// The constants are fdlibm's, in its published decimal form (each rounds to the intended double).
#[allow(clippy::excessive_precision)]
#[inline(always)]
pub(crate) fn sin_cos_kernel<const L: usize>(x: &[f64; L]) -> ([f64; L], [f64; L]) {
    const INV_PIO2: f64 = std::f64::consts::FRAC_2_PI;
    const PIO2_1: f64 = 1.57079632673412561417e+00;
    const PIO2_1T: f64 = 6.07710050650619224932e-11;
    const S1: f64 = -1.66666666666666324348e-01;
    const S2: f64 = 8.33333333332248946124e-03;
    const S3: f64 = -1.98412698298579493134e-04;
    const S4: f64 = 2.75573137070700676789e-06;
    const S5: f64 = -2.50507602534068634195e-08;
    const S6: f64 = 1.58969099521155010221e-10;
    const C1: f64 = 4.16666666666666019037e-02;
    const C2: f64 = -1.38888888888741095749e-03;
    const C3: f64 = 2.48015872894767294178e-05;
    const C4: f64 = -2.75573143513906633035e-07;
    const C5: f64 = 2.08757232129817482790e-09;
    const C6: f64 = -1.13596475577881948265e-11;
    const ROUND: f64 = 6755399441055744.0;
    // n = round(2x/π) by the 1.5·2⁵² trick: adding it rounds to an integer (ties to even), and
    // the low bits of t's mantissa are n mod 2⁵¹ in two's complement.
    let t = map::<L>(|k| x[k] * INV_PIO2 + ROUND);
    let f = map::<L>(|k| t[k] - ROUND);
    // r is exact (f has ≤ 17 bits, PIO2_1 33); y0 + y1 = x − f π/2 to ~86 bits.
    let r = map::<L>(|k| x[k] - f[k] * PIO2_1);
    let w = map::<L>(|k| f[k] * PIO2_1T);
    let y0 = map::<L>(|k| r[k] - w[k]);
    let y1 = map::<L>(|k| (r[k] - y0[k]) - w[k]);
    let z = map::<L>(|k| y0[k] * y0[k]);
    let v = map::<L>(|k| z[k] * y0[k]);
    let rs = map::<L>(|k| S2 + z[k] * (S3 + z[k] * (S4 + z[k] * (S5 + z[k] * S6))));
    let sin = map::<L>(|k| y0[k] - ((z[k] * (0.5 * y1[k] - v[k] * rs[k]) - y1[k]) - v[k] * S1));
    let rc = map::<L>(|k| z[k] * (C1 + z[k] * (C2 + z[k] * (C3 + z[k] * (C4 + z[k] * (C5 + z[k] * C6))))));
    let hz = map::<L>(|k| 0.5 * z[k]);
    let one_minus = map::<L>(|k| 1.0 - hz[k]);
    let cos = map::<L>(|k| one_minus[k] + (((1.0 - one_minus[k]) - hz[k]) + (z[k] * rc[k] - y0[k] * y1[k])));
    // Quadrant n mod 4: (sin, cos), (cos, −sin), (−sin, −cos), (−cos, sin). Done with bit
    // masks rather than a branch: joint angles fall in random quadrants, and a mispredicted branch
    // costs more than the whole polynomial.
    let mut s = [0.0; L];
    let mut c = [0.0; L];
    for k in 0..L {
        let q = t[k].to_bits();
        let swap = 0u64.wrapping_sub(q & 1); // all ones in the odd quadrants
        let (sb, cb) = (sin[k].to_bits(), cos[k].to_bits());
        let s_bits = (sb & !swap) | (cb & swap);
        let c_bits = (cb & !swap) | (sb & swap);
        s[k] = f64::from_bits(s_bits ^ ((q & 2) << 62)); // sine negated in quadrants 2, 3
        c[k] = f64::from_bits(c_bits ^ ((q.wrapping_add(1) & 2) << 62)); // cosine negated in 1, 2
    }
    (s, c)
}

/// Lifts a model constant (a 3-vector of f64) into `S`.
#[inline(always)]
pub(crate) fn lift3<S: Real>(v: &nalgebra::Vector3<f64>) -> nalgebra::Vector3<S> {
    nalgebra::Vector3::new(S::from_f64(v.x), S::from_f64(v.y), S::from_f64(v.z))
}

/// Lifts a model constant (a 3×3 matrix of f64) into `S`.
#[inline(always)]
pub(crate) fn lift33<S: Real>(m: &nalgebra::Matrix3<f64>) -> nalgebra::Matrix3<S> {
    // entry by entry (nalgebra's generic `map` goes through an iterator that wide types do not
    // always see through)
    let c = |i: usize, j: usize| S::from_f64(m[(i, j)]);
    nalgebra::Matrix3::new(c(0, 0), c(0, 1), c(0, 2), c(1, 0), c(1, 1), c(1, 2), c(2, 0), c(2, 1), c(2, 2))
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::Dual64;

    #[test]
    fn dual_sin_cos_carries_the_derivative() {
        let x = Dual64::new(0.7, 1.0);
        let (s, c) = Real::sin_cos(x);
        assert!((s.re - 0.7f64.sin()).abs() < 1e-15 && (s.eps - 0.7f64.cos()).abs() < 1e-15);
        assert!((c.re - 0.7f64.cos()).abs() < 1e-15 && (c.eps + 0.7f64.sin()).abs() < 1e-15);
        assert_eq!(Dual64::from_f64(2.5).eps, 0.0);
        assert_eq!(x.lane(0), 0.7);
    }

    #[test]
    fn f64_mul_add_is_the_product_plus_the_addend() {
        assert_eq!(Real::mul_add(3.0f64, 4.0, 5.0), 17.0);
    }
}
