//! `Lanes<L>`: L independent f64 values, one state per SIMD lane.
//!
//! The algorithms are generic over [`Real`]; evaluated on `Lanes<L>` they compute L states at
//! once, each arithmetic operation one vector instruction over the L lanes (or two, or four,
//! when L is wider than the CPU's vectors). Nothing in an algorithm body changes: the model's
//! constants are broadcast into every lane by [`Real::from_f64`], joint angles go through the
//! branch-free fdlibm kernel lane by lane ([`Real::sin_cos_slice`]), and the two value-dependent
//! steps act per lane: the Coulomb direction is a lane mask ([`Real::select_by_sign`]), and the
//! finiteness and singularity checks fail when any lane fails (the batch layer then evaluates
//! that group's states one by one, so the error names the state and the joint exactly as the
//! scalar path does).
//!
//! ```text
//! Lanes<L>([x_0, …, x_{L−1}])      x_k: the value of state k of the group
//! a ∘ b = [a_0 ∘ b_0, …, a_{L−1} ∘ b_{L−1}]        ∘ ∈ {+, −, ×, ÷, fused ×+}
//! ```
//!
//! Each lane undergoes exactly the IEEE operations the f64 path performs, in the same order, so
//! a lane's result is bit for bit the f64 result of its state (tested in `tests/lanes.rs`).
//!
//! The type is plain safe Rust over `[f64; L]`: element-wise loops the compiler turns into
//! vector instructions for the target CPU (no `unsafe`, no nightly `std::simd`), with the
//! portable scalar code as the fallback on CPUs without vector units. [`LANES`] is the width the
//! batch functions use, chosen when the crate is compiled: 8 where the target has AVX-512F (one
//! 512-bit register, or two 256-bit ones on CPUs that prefer them), else 4 (two SSE2 or one AVX2
//! register); inverse and forward dynamics use [`WIDE_LANES`], 8 on every AVX build (two AVX2
//! registers per value). Other widths work too (`Lanes<2>`, `Lanes<16>`).

use std::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

use num_traits::{One, Zero};

use super::{sin_cos_kernel, Real, SIN_COS_LIMIT};

/// The lane count of [`F64x`] and of the batch functions ([`WIDE_LANES`] for RNEA and ABA): 8
/// with AVX-512F, else 4.
#[cfg(target_feature = "avx512f")]
pub const LANES: usize = 8;
/// The lane count of [`F64x`] and of the batch functions ([`WIDE_LANES`] for RNEA and ABA): 8
/// with AVX-512F, else 4.
#[cfg(not(target_feature = "avx512f"))]
pub const LANES: usize = 4;

/// The lane count of the batch kernels that declare
/// [`Kernel::WIDE`](crate::batch::kernel::Kernel::WIDE) (inverse and forward dynamics: RNEA,
/// ABA): 8 on every AVX build, as [`LANES`] is with AVX-512F; [`LANES`] without AVX.
///
/// On AVX2 without AVX-512 (where [`LANES`] is 4) these kernels run 8 states per group, two
/// 256-bit registers per value: the work of a group that does not grow with its lanes (the
/// joint loop and its branches on the joint kind, the model's constants broadcast into lanes,
/// addresses, the finiteness and pivot tests, the transposes' setup) is shared by 8 states
/// instead of 4. On a 2-vCPU AMD EPYC (Zen 3, AVX2) RNEA and ABA take 0.75–0.80 of their 4-lane time and 0.75
/// of its instructions (docs/performance.md); the mass matrix and the gravity torque ran 20–25 %
/// and up to 20 % slower at 8 there, and stay at [`LANES`].
#[cfg(target_feature = "avx")]
pub const WIDE_LANES: usize = 8;
/// The lane count of the batch kernels that declare
/// [`Kernel::WIDE`](crate::batch::kernel::Kernel::WIDE) (see the AVX form): [`LANES`] without AVX.
#[cfg(not(target_feature = "avx"))]
pub const WIDE_LANES: usize = LANES;

/// The lane type the batch functions evaluate in: [`LANES`] states at once.
pub type F64x = Lanes<LANES>;

/// L f64 values evaluated together, one state per lane (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lanes<const L: usize>(pub [f64; L]);

impl<const L: usize> Lanes<L> {
    /// Every lane `x`.
    #[inline(always)]
    pub fn splat(x: f64) -> Self {
        Self([x; L])
    }
    /// Lane `k` of the result is `f(k)`.
    #[inline(always)]
    pub fn from_fn(f: impl FnMut(usize) -> f64) -> Self {
        Self(std::array::from_fn(f))
    }
    #[inline(always)]
    fn zip(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        Self(std::array::from_fn(|k| f(self.0[k], other.0[k])))
    }
}

impl<const L: usize> Default for Lanes<L> {
    fn default() -> Self {
        Self::splat(0.0)
    }
}

macro_rules! lane_op {
    ($tr:ident, $f:ident, $tra:ident, $fa:ident, $op:tt) => {
        impl<const L: usize> $tr for Lanes<L> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, rhs: Self) -> Self {
                self.zip(rhs, |a, b| a $op b)
            }
        }
        impl<const L: usize> $tra for Lanes<L> {
            #[inline(always)]
            fn $fa(&mut self, rhs: Self) {
                *self = *self $op rhs;
            }
        }
    };
}
lane_op!(Add, add, AddAssign, add_assign, +);
lane_op!(Sub, sub, SubAssign, sub_assign, -);
lane_op!(Mul, mul, MulAssign, mul_assign, *);
lane_op!(Div, div, DivAssign, div_assign, /);

impl<const L: usize> Neg for Lanes<L> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Self(self.0.map(|a| -a))
    }
}

impl<const L: usize> Zero for Lanes<L> {
    #[inline(always)]
    fn zero() -> Self {
        Self::splat(0.0)
    }
    fn is_zero(&self) -> bool {
        self.0.iter().all(|x| *x == 0.0)
    }
}

impl<const L: usize> One for Lanes<L> {
    #[inline(always)]
    fn one() -> Self {
        Self::splat(1.0)
    }
}

impl<const L: usize> Real for Lanes<L> {
    const LANES: usize = {
        assert!(L >= 1, "Lanes<L> needs at least one lane");
        L
    };
    #[inline(always)]
    fn from_f64(x: f64) -> Self {
        Self::splat(x)
    }
    #[inline(always)]
    fn lane(self, k: usize) -> f64 {
        self.0[k]
    }
    /// A mask of L comparisons, then one reduction: no branch per lane (with a branch-free
    /// `pred`, one vector comparison and a mask test).
    #[inline(always)]
    fn any_lane(self, other: Self, pred: impl Fn(f64, f64) -> bool) -> bool {
        let mask: [bool; L] = std::array::from_fn(|k| pred(self.0[k], other.0[k]));
        mask.iter().fold(false, |any, m| any | m)
    }
    #[inline(always)]
    fn max_value(self, other: Self) -> Self {
        self.zip(other, f64::max)
    }
    /// A lane mask per comparison, then a blend: no branch.
    #[inline(always)]
    fn select_by_sign(self, positive: Self, negative: Self, zero: Self) -> Self {
        Self::from_fn(|k| {
            let v = self.0[k];
            let n = if v < 0.0 { negative.0[k] } else { zero.0[k] };
            if v > 0.0 {
                positive.0[k]
            } else {
                n
            }
        })
    }
    /// f64's [`Real::mul_add`] in every lane (one fused instruction where the CPU has FMA).
    #[inline(always)]
    fn mul_add(self, a: Self, b: Self) -> Self {
        Self::from_fn(|k| Real::mul_add(self.0[k], a.0[k], b.0[k]))
    }
    /// [`super::sin_cos`] in every lane.
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let (mut s, mut c) = (Self::zero(), Self::zero());
        Self::sin_cos_slice(
            std::slice::from_ref(&self),
            std::slice::from_mut(&mut s),
            std::slice::from_mut(&mut c),
        );
        (s, c)
    }
    /// The branch-free kernel over all lanes of all entries (vectorised by the compiler), then
    /// libm for the rare lanes it does not cover (NaN, |x| ≥ 1e5), as [`super::sin_cos_slice`].
    #[inline(always)]
    fn sin_cos_slice(x: &[Self], s: &mut [Self], c: &mut [Self]) {
        for ((x, s), c) in x.iter().zip(s.iter_mut()).zip(c.iter_mut()) {
            (s.0, c.0) = sin_cos_kernel(&x.0);
        }
        for ((x, s), c) in x.iter().zip(s.iter_mut()).zip(c.iter_mut()) {
            for k in 0..L {
                let v = x.0[k];
                if v.is_nan() || v.abs() >= SIN_COS_LIMIT {
                    (s.0[k], c.0[k]) = v.sin_cos();
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_operation_is_the_f64_operation_lane_by_lane() {
        // (signed zeros and overflow included; no NaN, whose payload bits the constant folding of
        // the f64 side need not reproduce)
        let a = std::hint::black_box(Lanes::<4>([1.5, -2.0, 0.0, 3e300]));
        let b = std::hint::black_box(Lanes::<4>([0.25, 7.0, -0.5, 1e10]));
        let c = Lanes::<4>([2.0, 0.5, 1.0, -1.0]);
        for k in 0..4 {
            let (x, y, z) = (a.0[k], b.0[k], c.0[k]);
            assert_eq!((a + b).0[k].to_bits(), (x + y).to_bits());
            assert_eq!((a - b).0[k].to_bits(), (x - y).to_bits());
            assert_eq!((a * b).0[k].to_bits(), (x * y).to_bits());
            assert_eq!((a / b).0[k].to_bits(), (x / y).to_bits());
            assert_eq!((-a).0[k].to_bits(), (-x).to_bits());
            assert_eq!(Real::mul_add(a, b, c).0[k].to_bits(), Real::mul_add(x, y, z).to_bits());
            let (s, co) = Real::sin_cos(a);
            let (s1, c1) = Real::sin_cos(x);
            assert_eq!((s.0[k].to_bits(), co.0[k].to_bits()), (s1.to_bits(), c1.to_bits()));
        }
    }

    #[test]
    fn the_coulomb_direction_is_chosen_per_lane() {
        let v = Lanes::<4>([2.0, -1.0, 0.0, f64::NAN]);
        let r = v.select_by_sign(Lanes::splat(10.0), Lanes::splat(-20.0), Lanes::splat(0.5));
        assert_eq!(r.0, [10.0, -20.0, 0.5, 0.5]);
    }

    #[test]
    fn sin_cos_covers_the_lanes_the_kernel_does_not() {
        let x = Lanes::<4>([0.3, 2e5, f64::NAN, -1e6]);
        let (s, c) = Real::sin_cos(x);
        for k in 0..4 {
            let (s1, c1) = super::super::sin_cos(x.0[k]);
            assert_eq!(s.0[k].to_bits(), s1.to_bits());
            assert_eq!(c.0[k].to_bits(), c1.to_bits());
        }
    }
}
