//! The pixel-major → band-major transposition of `f32` values behind the BIL and BSQ writers,
//! eight bands of eight pixels at a time in AVX2 registers.
//!
//! A render hands its cubes over pixel by pixel (a record of all bands per pixel), while BIL
//! and BSQ files want each band's values of a line side by side. Moved one value at a time,
//! that is a load and a store per value, each store into another band's row of the line — a
//! quarter of a 2048²-pixel render's CPU time. Here eight pixels' next eight bands are loaded
//! as eight vectors, transposed in registers (the usual unpack / shuffle / lane-permute
//! sequence), and stored as eight 32-byte runs, one per band: an eighth of the loads and
//! stores. Values move as bits (no arithmetic), so the bytes are exactly those of the scalar
//! path, which handles what does not fill a block of eight (and CPUs without AVX2).

use std::ops::Range;

use super::interleave::transpose_planes;

/// Bands `bands` of one line's pixels `px` (each `bands.end` values or more) written as
/// little-endian `f32`: band k's values of the pixels, in order, from byte `(k − bands.start) ·
/// plane + at` of `dst`.
pub(super) fn transpose_f32_planes(
    px: &[&[f32]],
    bands: Range<usize>,
    plane: usize,
    at: usize,
    dst: &mut [u8],
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        unsafe { transpose_avx2(px, bands, plane, at, dst) };
        return;
    }
    transpose_scalar(px, bands, plane, at, dst);
}

/// One value at a time: the writers' generic transposition
/// ([`transpose_planes`](super::interleave::transpose_planes)) with `f32`'s little-endian bytes
/// (the reference, and the rest of the blocks of eight).
fn transpose_scalar(px: &[&[f32]], bands: Range<usize>, plane: usize, at: usize, dst: &mut [u8]) {
    transpose_planes(px, bands, plane, at, dst, &|v: f32| v.to_le_bytes());
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn transpose_avx2(px: &[&[f32]], bands: Range<usize>, plane: usize, at: usize, dst: &mut [u8]) {
    use std::arch::x86_64::*;
    let k0 = bands.start;
    let whole_bands = k0 + (bands.len() / 8) * 8;
    let whole_pixels = (px.len() / 8) * 8;
    for (g, group) in px[..whole_pixels].chunks_exact(8).enumerate() {
        let x0 = g * 8;
        for k in (k0..whole_bands).step_by(8) {
            // Row i: pixel x0 + i, bands k..k + 8.
            let row = |i: usize| {
                let v: &[f32; 8] = group[i][k..k + 8].try_into().expect("eight bands");
                // SAFETY: `v` is eight readable f32 (an unaligned load).
                unsafe { _mm256_loadu_ps(v.as_ptr()) }
            };
            let r = [
                row(0),
                row(1),
                row(2),
                row(3),
                row(4),
                row(5),
                row(6),
                row(7),
            ];
            // 8 × 8 transpose: pairs, then quads within 128-bit lanes, then the lanes.
            let t0 = _mm256_unpacklo_ps(r[0], r[1]);
            let t1 = _mm256_unpackhi_ps(r[0], r[1]);
            let t2 = _mm256_unpacklo_ps(r[2], r[3]);
            let t3 = _mm256_unpackhi_ps(r[2], r[3]);
            let t4 = _mm256_unpacklo_ps(r[4], r[5]);
            let t5 = _mm256_unpackhi_ps(r[4], r[5]);
            let t6 = _mm256_unpacklo_ps(r[6], r[7]);
            let t7 = _mm256_unpackhi_ps(r[6], r[7]);
            let s0 = _mm256_shuffle_ps::<0x44>(t0, t2);
            let s1 = _mm256_shuffle_ps::<0xEE>(t0, t2);
            let s2 = _mm256_shuffle_ps::<0x44>(t1, t3);
            let s3 = _mm256_shuffle_ps::<0xEE>(t1, t3);
            let s4 = _mm256_shuffle_ps::<0x44>(t4, t6);
            let s5 = _mm256_shuffle_ps::<0xEE>(t4, t6);
            let s6 = _mm256_shuffle_ps::<0x44>(t5, t7);
            let s7 = _mm256_shuffle_ps::<0xEE>(t5, t7);
            // Column j: band k + j of the eight pixels.
            let columns = [
                _mm256_permute2f128_ps::<0x20>(s0, s4),
                _mm256_permute2f128_ps::<0x20>(s1, s5),
                _mm256_permute2f128_ps::<0x20>(s2, s6),
                _mm256_permute2f128_ps::<0x20>(s3, s7),
                _mm256_permute2f128_ps::<0x31>(s0, s4),
                _mm256_permute2f128_ps::<0x31>(s1, s5),
                _mm256_permute2f128_ps::<0x31>(s2, s6),
                _mm256_permute2f128_ps::<0x31>(s3, s7),
            ];
            for (j, c) in columns.into_iter().enumerate() {
                let o = (k + j - k0) * plane + at + 4 * x0;
                let out: &mut [u8; 32] = (&mut dst[o..o + 32]).try_into().expect("32 bytes");
                // SAFETY: `out` is 32 writable bytes (an unaligned store); x86 is little-endian,
                // so these are the values' `to_le_bytes`.
                unsafe { _mm256_storeu_ps(out.as_mut_ptr().cast(), c) };
            }
        }
        // The bands after the last block of eight, for these eight pixels (their rows start
        // `whole_bands − k0` planes in).
        let first_row = (whole_bands - k0) * plane + at + 4 * x0;
        transpose_scalar(group, whole_bands..bands.end, plane, first_row, dst);
    }
    // The pixels after the last group of eight, every band.
    let rest = &px[whole_pixels..];
    if !rest.is_empty() {
        transpose_scalar(rest, bands.clone(), plane, at + 4 * whole_pixels, dst);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every layout of a few awkward sizes (bands and pixels not multiples of eight, a band
    /// range not starting at 0, NaN payloads and signed zeros) equals the value-at-a-time path.
    #[test]
    fn the_vector_path_writes_the_bytes_of_the_scalar_path() {
        for (n_px, n_bands, k0) in [(8, 8, 0), (17, 199, 0), (16, 23, 5), (3, 12, 2), (24, 7, 0)] {
            let records: Vec<Vec<f32>> = (0..n_px)
                .map(|x| {
                    (0..n_bands)
                        .map(|k| match (x + k) % 11 {
                            0 => f32::from_bits(0x7FC0_1234 + k as u32), // a NaN with a payload
                            1 => -0.0,
                            _ => (x * 1000 + k) as f32 * 0.37,
                        })
                        .collect()
                })
                .collect();
            let px: Vec<&[f32]> = records.iter().map(Vec::as_slice).collect();
            let bands = k0..n_bands;
            let plane = 4 * n_px + 12; // rows with a gap after each, as in a BSQ part
            let at = 4;
            let mut fast = vec![0xAAu8; bands.len() * plane + at];
            let mut slow = fast.clone();
            transpose_f32_planes(&px, bands.clone(), plane, at, &mut fast);
            transpose_scalar(&px, bands.clone(), plane, at, &mut slow);
            assert_eq!(fast, slow, "{n_px} pixels, bands {bands:?}");
            // And the scalar path itself: band k of pixel x at its place.
            for (x, p) in px.iter().enumerate() {
                for k in bands.clone() {
                    let o = (k - k0) * plane + at + 4 * x;
                    assert_eq!(slow[o..o + 4], p[k].to_le_bytes());
                }
            }
        }
    }
}
