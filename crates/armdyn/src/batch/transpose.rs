//! The transposes into and out of lanes: 8 × 8 blocks of AVX-512 shuffles (L = 8), 4 × 4
//! blocks of AVX shuffles (L = 4 on the AVX2 machines, and L = 8 there, for the
//! [`WIDE`](super::kernel::Kernel::WIDE) kernels, one half of the lanes at a time).
//!
//! A group of L states is packed from, and unpacked into, L contiguous rows of `width`
//! numbers (state l's row at `l·width..(l+1)·width`):
//!
//! ```text
//! pack:    lanes[k·L + l] = rows[l·width + k]        k < width, l < L
//! unpack:  rows[l·width + k] = lanes[k·L + l]
//! ```
//! where `lanes[k·L + l]` is lane l of the group's k-th `Lanes<L>` value. Element by
//! element, either direction reads or writes with a stride of 8 L bytes, which the compiler can
//! only turn into gather instructions or single-element moves (about 2.5 cycles per number
//! measured for the mass matrix with L = 8); here each block of L columns is L loads, the
//! shuffles of an L × L transpose (24 for L = 8; for L = 4, 4 half-inserts and 4 in-lane unpacks) and L stores, and the last block
//! of `width mod L` columns uses masked loads and stores, so nothing outside the rows is
//! touched. The numbers are moved, never computed: the result is the element-wise transpose bit
//! for bit (tested against it for every width up to 70).
//!
//! The only `unsafe` code of the crate: the `std::arch` intrinsics, each set compiled only where
//! its instruction set is enabled for the whole build (`cfg(target_feature = "avx512f")`, `cfg(
//! target_feature = "avx")`), and pointer loads and stores whose bounds are checked before the
//! loop (see the `SAFETY` notes).
#![allow(unsafe_code)]

use crate::scalar::Lanes;
#[cfg(target_feature = "avx")]
use std::arch::x86_64::{
    __m128d, __m128i, __m256d, __m256i, _mm256_castpd128_pd256, _mm256_insertf128_pd, _mm256_maskstore_pd,
    _mm256_setr_epi64x, _mm256_storeu_pd, _mm256_unpackhi_pd, _mm256_unpacklo_pd, _mm_loadu_pd,
    _mm_maskload_pd, _mm_set_epi64x, _mm_setzero_pd,
};
#[cfg(target_feature = "avx512f")]
use std::arch::x86_64::{
    __m512d, _mm512_loadu_pd, _mm512_mask_loadu_pd, _mm512_mask_storeu_pd, _mm512_permutex2var_pd,
    _mm512_set_epi64, _mm512_setzero_pd, _mm512_shuffle_f64x2, _mm512_storeu_pd, _mm512_unpackhi_pd,
    _mm512_unpacklo_pd,
};

#[cfg(target_feature = "avx512f")]
/// The 8 × 8 transpose: `out[i]` lane `j` = `r[j]` lane `i`. Three rounds of shuffles: pairs
/// of 64-bit elements, of 128-bit pairs, of 256-bit halves.
#[inline(always)]
fn transpose8(r: [__m512d; 8]) -> [__m512d; 8] {
    // SAFETY: these intrinsics only need AVX-512F, which this module is compiled with.
    unsafe {
        // t[2p] = [r_2p[0], r_2p+1[0], r_2p[2], r_2p+1[2], …], t[2p+1] the odd elements
        let t: [__m512d; 8] = std::array::from_fn(|i| {
            let p = i & !1;
            if i % 2 == 0 {
                _mm512_unpacklo_pd(r[p], r[p + 1])
            } else {
                _mm512_unpackhi_pd(r[p], r[p + 1])
            }
        });
        // u[4h + j (+2)]: 128-bit pairs 0, 2 (1, 3) of t[4h + j] and t[4h + j + 2]
        let lo = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);
        let hi = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
        let u: [__m512d; 8] = std::array::from_fn(|i| {
            let (h, j) = (i / 4 * 4, i % 2);
            let (a, b) = (t[h + j], t[h + j + 2]);
            if i % 4 < 2 {
                _mm512_permutex2var_pd(a, lo, b)
            } else {
                _mm512_permutex2var_pd(a, hi, b)
            }
        });
        // out[j] = low halves of u[j] and u[j + 4], out[j + 4] the high halves
        std::array::from_fn(|i| {
            let j = i % 4;
            if i < 4 {
                _mm512_shuffle_f64x2::<0b01_00_01_00>(u[j], u[j + 4])
            } else {
                _mm512_shuffle_f64x2::<0b11_10_11_10>(u[j], u[j + 4])
            }
        })
    }
}

#[cfg(target_feature = "avx512f")]
/// The mask of the first `r ≤ 8` elements.
#[inline(always)]
fn first(r: usize) -> u8 {
    (((1u16) << r) - 1) as u8
}

#[cfg(target_feature = "avx512f")]
/// `rows[l·width + k] = y[k].0[l]` for k < width, l < L = 8.
///
/// # Panics
/// When L ≠ 8, `y` is shorter than `width` or `rows` than `8·width` (checked once, before
/// any access).
#[inline]
pub(crate) fn unpack8<const L: usize>(y: &[Lanes<L>], rows: &mut [f64], width: usize) {
    assert!(
        L == 8 && y.len() >= width && rows.len() >= 8 * width,
        "unpack8: buffers shorter than 8 × {width}"
    );
    let dst = rows.as_mut_ptr();
    for b in (0..width).step_by(8) {
        let r = (width - b).min(8);
        // SAFETY: y[b + i].0 (b + i < width, bounds-checked) is an array of L = 8 f64; the
        // store (masked to r elements) writes elements b .. b + r ≤ width of row l, inside
        // `rows` (8·width long). AVX-512F is enabled for this build.
        unsafe {
            let v: [__m512d; 8] = std::array::from_fn(|i| {
                if i < r {
                    _mm512_loadu_pd(y[b + i].0.as_ptr())
                } else {
                    _mm512_setzero_pd()
                }
            });
            let t = transpose8(v);
            for (l, t) in t.iter().enumerate() {
                let p = dst.add(l * width + b);
                if r == 8 {
                    _mm512_storeu_pd(p, *t);
                } else {
                    _mm512_mask_storeu_pd(p, first(r), *t);
                }
            }
        }
    }
}

#[cfg(target_feature = "avx512f")]
/// `y[k].0[l] = rows[l·width + k]` for k < width, l < L = 8 (the inverse of [`unpack8`]).
///
/// # Panics
/// As [`unpack8`].
#[inline]
pub(crate) fn pack8<const L: usize>(rows: &[f64], y: &mut [Lanes<L>], width: usize) {
    assert!(L == 8 && y.len() >= width && rows.len() >= 8 * width, "pack8: buffers shorter than 8 × {width}");
    let src = rows.as_ptr();
    for b in (0..width).step_by(8) {
        let r = (width - b).min(8);
        // SAFETY: the load (masked to r elements) reads elements b .. b + r ≤ width of row l,
        // inside `rows` (8·width long; masked-off elements are neither read nor faulted on);
        // y[b + i].0 (b + i < width, bounds-checked) is an array of L = 8 f64. AVX-512F is
        // enabled for this build.
        unsafe {
            let v: [__m512d; 8] = std::array::from_fn(|l| {
                let p = src.add(l * width + b);
                if r == 8 {
                    _mm512_loadu_pd(p)
                } else {
                    _mm512_mask_loadu_pd(_mm512_setzero_pd(), first(r), p)
                }
            });
            let t = transpose8(v);
            for (i, t) in t.iter().take(r).enumerate() {
                _mm512_storeu_pd(y[b + i].0.as_mut_ptr(), *t);
            }
        }
    }
}

/// The 4 × 4 transpose of four rows given as their 128-bit halves (`lo[j]` = elements 0, 1 of
/// row j, `hi[j]` = elements 2, 3): `out[i]` lane `j` = row j's element i. Each output is one
/// `vinsertf128` of two halves and one in-lane `vunpck{l,h}pd`, no lane-crossing permute
/// (`vperm2f128` is eight micro-ops on CPUs that split 256-bit operations in two halves):
///
/// ```text
/// x0 = [r0₀ r0₁ | r2₀ r2₁]   x1 = [r1₀ r1₁ | r3₀ r3₁]   out0 = unpacklo(x0, x1), out1 = unpackhi(x0, x1)
/// x2 = [r0₂ r0₃ | r2₂ r2₃]   x3 = [r1₂ r1₃ | r3₂ r3₃]   out2 = unpacklo(x2, x3), out3 = unpackhi(x2, x3)
/// ```
#[cfg(target_feature = "avx")]
#[inline(always)]
fn transpose4(lo: [__m128d; 4], hi: [__m128d; 4]) -> [__m256d; 4] {
    // SAFETY: these intrinsics only need AVX, which this build enables.
    unsafe {
        let pair = |a: __m128d, b: __m128d| _mm256_insertf128_pd::<1>(_mm256_castpd128_pd256(a), b);
        let (x0, x1) = (pair(lo[0], lo[2]), pair(lo[1], lo[3]));
        let (x2, x3) = (pair(hi[0], hi[2]), pair(hi[1], hi[3]));
        [
            _mm256_unpacklo_pd(x0, x1),
            _mm256_unpackhi_pd(x0, x1),
            _mm256_unpacklo_pd(x2, x3),
            _mm256_unpackhi_pd(x2, x3),
        ]
    }
}

/// The mask of the first `r ≤ 4` elements, as `_mm256_maskstore_pd` reads it (the sign bit of
/// each 64-bit element).
#[cfg(target_feature = "avx")]
#[inline(always)]
fn first4(r: usize) -> __m256i {
    let on = |k: usize| if k < r { -1 } else { 0 };
    // SAFETY: only needs AVX, which this build enables.
    unsafe { _mm256_setr_epi64x(on(0), on(1), on(2), on(3)) }
}

/// Half `h` (elements 2h, 2h + 1) of [`first4`]`(r)`, as `_mm_maskload_pd` reads it.
#[cfg(target_feature = "avx")]
#[inline(always)]
fn first4_half(r: usize, h: usize) -> __m128i {
    let on = |k: usize| if 2 * h + k < r { -1 } else { 0 };
    // SAFETY: only needs AVX, which this build enables.
    unsafe { _mm_set_epi64x(on(1), on(0)) }
}

/// `rows[l·width + k] = y[k].0[l]` for k < width, l < L, L a multiple of 4: each quarter of
/// 4 lanes (states 4h .. 4h + 4) in 4 × 4 blocks (L = 8 on AVX2: the two 256-bit halves of
/// each `Lanes<8>`).
///
/// # Panics
/// When L is not a positive multiple of 4, `y` is shorter than `width` or `rows` than
/// `L·width` (checked once, before any access).
#[cfg(target_feature = "avx")]
#[inline]
pub(crate) fn unpack4<const L: usize>(y: &[Lanes<L>], rows: &mut [f64], width: usize) {
    assert!(
        L.is_multiple_of(4) && L > 0 && y.len() >= width && rows.len() >= L * width,
        "unpack4: buffers shorter than {L} × {width}"
    );
    let dst = rows.as_mut_ptr();
    for quarter in 0..L / 4 {
        for b in (0..width).step_by(4) {
            let r = (width - b).min(4);
            // SAFETY: y[b + i].0 (b + i < width, bounds-checked) is an array of L f64, read as
            // the two halves of its lanes 4·quarter .. 4·quarter + 4 (< L); the store (masked to
            // r elements) writes elements b .. b + r ≤ width of row 4·quarter + l < L, inside
            // `rows` (L·width long). AVX is enabled for this build.
            unsafe {
                let half = |i: usize, h: usize| {
                    if i < r {
                        _mm_loadu_pd(y[b + i].0.as_ptr().add(4 * quarter + 2 * h))
                    } else {
                        _mm_setzero_pd()
                    }
                };
                let t = transpose4(std::array::from_fn(|i| half(i, 0)), std::array::from_fn(|i| half(i, 1)));
                for (l, t) in t.iter().enumerate() {
                    let p = dst.add((4 * quarter + l) * width + b);
                    if r == 4 {
                        _mm256_storeu_pd(p, *t);
                    } else {
                        _mm256_maskstore_pd(p, first4(r), *t);
                    }
                }
            }
        }
    }
}

/// `y[k].0[l] = rows[l·width + k]` for k < width, l < L, L a multiple of 4 (the inverse of
/// [`unpack4`]).
///
/// # Panics
/// As [`unpack4`].
#[cfg(target_feature = "avx")]
#[inline]
pub(crate) fn pack4<const L: usize>(rows: &[f64], y: &mut [Lanes<L>], width: usize) {
    assert!(
        L.is_multiple_of(4) && L > 0 && y.len() >= width && rows.len() >= L * width,
        "pack4: buffers shorter than {L} × {width}"
    );
    let src = rows.as_ptr();
    for quarter in 0..L / 4 {
        for b in (0..width).step_by(4) {
            let r = (width - b).min(4);
            // SAFETY: the loads (masked to r elements) read elements b .. b + r ≤ width of row
            // 4·quarter + l < L, inside `rows` (L·width long; masked-off elements are neither
            // read nor faulted on); y[b + i].0 (b + i < width, bounds-checked) is an array of L
            // f64, written at its lanes 4·quarter .. 4·quarter + 4 (< L). AVX is enabled for
            // this build.
            unsafe {
                let half = |l: usize, h: usize| {
                    let p = src.add((4 * quarter + l) * width + b + 2 * h);
                    if r == 4 {
                        _mm_loadu_pd(p)
                    } else {
                        _mm_maskload_pd(p, first4_half(r, h))
                    }
                };
                let t = transpose4(std::array::from_fn(|l| half(l, 0)), std::array::from_fn(|l| half(l, 1)));
                for (i, t) in t.iter().take(r).enumerate() {
                    _mm256_storeu_pd(y[b + i].0.as_mut_ptr().add(4 * quarter), *t);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `pack` and `unpack` for L lanes against the element-wise transposes, every width to 70.
    fn check<const L: usize>(
        pack: fn(&[f64], &mut [Lanes<L>], usize),
        unpack: fn(&[Lanes<L>], &mut [f64], usize),
    ) {
        for width in 0..=70 {
            let rows: Vec<f64> = (0..L * width).map(|k| k as f64 + 0.5).collect();
            let mut lanes = vec![Lanes::<L>::splat(f64::NAN); width];
            pack(&rows, &mut lanes, width);
            for k in 0..width {
                for l in 0..L {
                    assert_eq!(lanes[k].0[l].to_bits(), rows[l * width + k].to_bits(), "width {width}");
                }
            }
            // one guard value past the rows: the masked stores must not touch it
            let mut back = vec![f64::NAN; L * width + 1];
            back[L * width] = -1.0;
            unpack(&lanes, &mut back, width);
            assert_eq!(back[L * width], -1.0);
            for (a, b) in back[..L * width].iter().zip(&rows) {
                assert_eq!(a.to_bits(), b.to_bits(), "width {width}");
            }
        }
    }

    #[cfg(target_feature = "avx512f")]
    #[test]
    fn pack8_and_unpack8_are_the_element_wise_transposes() {
        check::<8>(pack8, unpack8);
    }

    #[cfg(target_feature = "avx")]
    #[test]
    fn pack4_and_unpack4_are_the_element_wise_transposes() {
        check::<4>(pack4, unpack4);
        // L = 8 in two quarters: the wide kernels' groups on AVX2 builds
        check::<8>(pack4, unpack4);
        check::<12>(pack4, unpack4);
    }
}
