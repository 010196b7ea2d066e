//! Packing L states into lanes and back: the transposes between L rows of a batch (row-major,
//! one state per row) and the lane layout (`Lanes<L>`, one state per lane).

use crate::scalar::Lanes;

#[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
use super::transpose;

/// `x` (L rows of `width`, row-major) into `out[k].0[l] = x[l·width + k]`. With AVX-512 and
/// L = 8, in 8 × 8 blocks of shuffles, with AVX and L = 4, 8, … in 4 × 4 blocks ([`super::transpose`]);
/// else row by row, each a contiguous read (strided reads become slow gather instructions).
#[inline]
pub(super) fn pack<const L: usize>(x: &[f64], out: &mut [Lanes<L>], width: usize) {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
    if L == 8 {
        return transpose::pack8(x, out, width);
    }
    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    if L.is_multiple_of(4) {
        return transpose::pack4(x, out, width);
    }
    for (l, row) in x.chunks_exact(width.max(1)).enumerate() {
        for (o, v) in out.iter_mut().zip(row) {
            o.0[l] = *v;
        }
    }
}

/// The inverse of [`pack`]: `rows[l·width + k] = y[k].0[l]`. With AVX-512 and L = 8, in 8 × 8
/// blocks of shuffles ([`super::transpose`]: about 4× faster than the gathers below for the mass
/// matrix), with AVX and L = 4, 8, … in 4 × 4 blocks; else row by row (each row a contiguous write;
/// the compiler gathers the reads).
#[inline]
pub(super) fn unpack<const L: usize>(y: &[Lanes<L>], rows: &mut [f64], width: usize) {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
    if L == 8 {
        return transpose::unpack8(y, rows, width);
    }
    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    if L.is_multiple_of(4) {
        return transpose::unpack4(y, rows, width);
    }
    for (l, row) in rows.chunks_exact_mut(width.max(1)).enumerate() {
        for (o, v) in row.iter_mut().zip(y) {
            *o = v.0[l];
        }
    }
}
