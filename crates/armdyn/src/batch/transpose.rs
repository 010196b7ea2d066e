//! The transposes into and out of lanes, in 8 × 8 blocks of AVX-512 shuffles.
//!
//! A group of L = 8 states is packed from, and unpacked into, L contiguous rows of `width`
//! numbers (state l's row at `l·width..(l+1)·width`):
//!
//! ```text
//! pack:    lanes[k·8 + l] = rows[l·width + k]        k < width, l < 8
//! unpack:  rows[l·width + k] = lanes[k·8 + l]
//! ```
//! where `lanes[k·8 + l]` is lane l of the group's k-th `Lanes<8>` value. Element by
//! element, either direction reads or writes with a stride of 64 bytes, which the compiler can
//! only turn into gather instructions (about 2.5 cycles per number measured for the mass
//! matrix); here each block of 8 columns is 8 loads, the 24 shuffles of an 8 × 8 transpose and
//! 8 stores, and the last block of `width mod 8` columns uses masked loads and stores, so
//! nothing outside the rows is touched. The numbers are moved, never computed: the result is
//! the element-wise transpose bit for bit (tested against it for every width up to 70).
//!
//! The only `unsafe` code of the crate: the `std::arch` intrinsics, which are compiled only
//! where AVX-512F is enabled for the whole build (`cfg(target_feature = "avx512f")`), and
//! pointer loads and stores whose bounds are checked before the loop (see the `SAFETY` notes).
#![allow(unsafe_code)]

use crate::scalar::Lanes;
use std::arch::x86_64::{
    __m512d, _mm512_loadu_pd, _mm512_mask_loadu_pd, _mm512_mask_storeu_pd, _mm512_permutex2var_pd,
    _mm512_set_epi64, _mm512_setzero_pd, _mm512_shuffle_f64x2, _mm512_storeu_pd, _mm512_unpackhi_pd,
    _mm512_unpacklo_pd,
};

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

/// The mask of the first `r ≤ 8` elements.
#[inline(always)]
fn first(r: usize) -> u8 {
    (((1u16) << r) - 1) as u8
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pack_and_unpack_are_the_element_wise_transposes() {
        for width in 0..=70 {
            let rows: Vec<f64> = (0..8 * width).map(|k| k as f64 + 0.5).collect();
            let mut lanes = vec![Lanes::<8>::splat(f64::NAN); width];
            pack8(&rows, &mut lanes, width);
            for k in 0..width {
                for l in 0..8 {
                    assert_eq!(lanes[k].0[l].to_bits(), rows[l * width + k].to_bits(), "width {width}");
                }
            }
            // one guard value past the rows: the masked stores must not touch it
            let mut back = vec![f64::NAN; 8 * width + 1];
            back[8 * width] = -1.0;
            unpack8(&lanes, &mut back, width);
            assert_eq!(back[8 * width], -1.0);
            for (a, b) in back[..8 * width].iter().zip(&rows) {
                assert_eq!(a.to_bits(), b.to_bits(), "width {width}");
            }
        }
    }
}
