//! The number type the algorithms are written over.
//!
//! RNEA, CRBA, ABA, the gravity torque, the Coriolis matrix, the kinematics and the energies are
//! written once, generic over a [`Real`] (as Pinocchio's `ModelTpl<Scalar>`/`DataTpl<Scalar>`),
//! and the model's constants (f64) are lifted into it where they meet the state. `f64` is the
//! instantiation the public functions use; [`num_dual`]'s dual numbers give exact forward-mode
//! derivatives of the same code (`Dual64`, nested `Dual<Dual64>` for second derivatives);
//! later number types (SIMD lanes across states, a tracing type for code generation) plug in the
//! same way.
//!
//! A `Real` needs the field operations, `mul_add`, `sin_cos`, lifting from f64, and
//! [`Real::value`], the f64 the number stands for, which the value-dependent branches (the sign
//! of q̇ in Coulomb friction, the finiteness and singularity checks) read.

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
    /// A model constant or literal as this type (a dual number with zero derivative part).
    fn from_f64(x: f64) -> Self;
    /// The f64 value this number stands for (a dual number's real part).
    fn value(self) -> f64;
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
    fn value(self) -> f64 {
        self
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
    /// [`crate::spatial::sin_cos`] (fdlibm kernels, about one ulp).
    #[inline(always)]
    fn sin_cos(self) -> (f64, f64) {
        crate::spatial::sin_cos(self)
    }
    #[inline(always)]
    fn sin_cos_slice(x: &[f64], s: &mut [f64], c: &mut [f64]) {
        crate::spatial::sin_cos_slice(x, s, c)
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
    fn value(self) -> f64 {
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

/// Lifts a model constant (a 3-vector of f64) into `S`.
#[inline(always)]
pub(crate) fn lift3<S: Real>(v: &nalgebra::Vector3<f64>) -> nalgebra::Vector3<S> {
    nalgebra::Vector3::new(S::from_f64(v.x), S::from_f64(v.y), S::from_f64(v.z))
}

/// Lifts a model constant (a 3×3 matrix of f64) into `S`.
#[inline(always)]
pub(crate) fn lift33<S: Real>(m: &nalgebra::Matrix3<f64>) -> nalgebra::Matrix3<S> {
    m.map(S::from_f64)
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
        assert_eq!(x.value(), 0.7);
    }

    #[test]
    fn f64_mul_add_is_the_product_plus_the_addend() {
        assert_eq!(Real::mul_add(3.0f64, 4.0, 5.0), 17.0);
    }
}
