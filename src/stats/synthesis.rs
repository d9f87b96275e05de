//! The back-transform of docs/theory.md eq. 6 for a block of curves: x_c = location + Σⱼ
//! z_cj·√λⱼ·eⱼ.
//!
//! Hand-written rather than a BLAS-style matrix product (faer's `matmul`) on purpose: a tuned
//! matrix product splits the inner sum differently depending on the matrix sizes, so curve 7 of
//! a 10 000-curve family would not be bit-identical to curve 7 drawn alone — and the renderer
//! draws single curves by (seed, index). Here every output element is the same sequence of IEEE
//! operations whatever the block size: start at location_b, then add z_cj·L_jb for j = 0, 1, …
//! in that order (Rust never fuses a multiply and an add on its own, so the vector and scalar
//! parts agree too). Register blocking over 8 bands × 4 curves (each loading read once for 4
//! curves) and cache blocking over (basis rows × bands) keep it within a small factor of a BLAS
//! product for the ranks that occur here.

/// Bands per register tile.
const LANES: usize = 8;
/// Basis rows per cache block.
const ROW_BLOCK: usize = 64;
/// Bands per cache block (`ROW_BLOCK × BAND_BLOCK × 8` bytes = 512 KiB of loadings).
const BAND_BLOCK: usize = 1024;

/// Fill `out` (C curves × B bands, row-major) with `location + z · loadings`, where `z` is C×r
/// row-major and `loadings` r×B row-major (row j = √λⱼ·eⱼ). B is `location.len()`.
///
/// On x86-64 CPUs with AVX2 the same loop is compiled for 4-wide vectors; multiplications and
/// additions are separate IEEE operations either way (no fused multiply-add), so both versions
/// give the same bits (tested).
pub fn synthesise(location: &[f64], loadings: &[f64], z: &[f64], out: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        unsafe { synthesise_avx2(location, loadings, z, out) };
        return;
    }
    synthesise_portable(location, loadings, z, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn synthesise_avx2(location: &[f64], loadings: &[f64], z: &[f64], out: &mut [f64]) {
    synthesise_body(location, loadings, z, out);
}

/// [`synthesise`] for the baseline instruction set.
pub fn synthesise_portable(location: &[f64], loadings: &[f64], z: &[f64], out: &mut [f64]) {
    synthesise_body(location, loadings, z, out);
}

#[inline(always)]
fn synthesise_body(location: &[f64], loadings: &[f64], z: &[f64], out: &mut [f64]) {
    let b = location.len();
    if b == 0 {
        return;
    }
    let c_count = out.len() / b;
    let r = loadings.len() / b;
    debug_assert_eq!(out.len(), c_count * b);
    debug_assert_eq!(z.len(), c_count * r);
    if r == 0 {
        for row in out.chunks_exact_mut(b) {
            row.copy_from_slice(location);
        }
        return;
    }
    let mut zt = [0.0; ROW_BLOCK * CURVES];
    for j0 in (0..r).step_by(ROW_BLOCK) {
        let j1 = (j0 + ROW_BLOCK).min(r);
        let rows = &loadings[j0 * b..j1 * b];
        // The sums start at the location (first row block) or at what the blocks before added.
        let start = (j0 == 0).then_some(location);
        for t0 in (0..b).step_by(BAND_BLOCK) {
            let bands = t0..(t0 + BAND_BLOCK).min(b);
            let mut curves = out.chunks_exact_mut(CURVES * b);
            for (g, group) in (&mut curves).enumerate() {
                // The group's draws for rows j0..j1, interleaved: zt[j·CURVES + q].
                for (q, zq) in z[g * CURVES * r..].chunks(r).take(CURVES).enumerate() {
                    for (j, &v) in zq[j0..j1].iter().enumerate() {
                        zt[j * CURVES + q] = v;
                    }
                }
                let zt = &zt[..(j1 - j0) * CURVES];
                accumulate_group(group, bands.clone(), b, rows, zt, start);
            }
            let done = c_count - c_count % CURVES;
            for (c, oc) in curves.into_remainder().chunks_exact_mut(b).enumerate() {
                let zc = &z[(done + c) * r + j0..(done + c) * r + j1];
                let start = start.map(|l| &l[bands.clone()]);
                accumulate(&mut oc[bands.clone()], t0, b, rows, zc, start);
            }
        }
    }
}

/// out[i] = s[i] + Σⱼ z[j]·rows[j·stride + offset + i], j ascending, for one band block of one
/// curve, where s is `start` (the same band block of the location) or else `out` itself.
#[inline(always)]
fn accumulate(
    out: &mut [f64],
    offset: usize,
    stride: usize,
    rows: &[f64],
    z: &[f64],
    start: Option<&[f64]>,
) {
    if let Some(s) = start {
        out.copy_from_slice(s);
    }
    let n = out.len();
    let full = n - n % LANES;
    let mut i = 0;
    while i < full {
        let mut acc = [0.0f64; LANES];
        acc.copy_from_slice(&out[i..i + LANES]);
        for (j, &zj) in z.iter().enumerate() {
            let l = &rows[j * stride + offset + i..j * stride + offset + i + LANES];
            for k in 0..LANES {
                acc[k] += zj * l[k];
            }
        }
        out[i..i + LANES].copy_from_slice(&acc);
        i += LANES;
    }
    for (ii, o) in out.iter_mut().enumerate().skip(full) {
        let mut acc = *o;
        for (j, &zj) in z.iter().enumerate() {
            acc += zj * rows[j * stride + offset + ii];
        }
        *o = acc;
    }
}

/// Curves per register tile of [`accumulate_group`]: each loading read serves this many curves.
const CURVES: usize = 4;

/// [`accumulate`] for [`CURVES`] curves at once (`out`: their B values each, one after the
/// other) over `bands`, with `zt[j·CURVES + q]` the draw of curve q for row j: every loading
/// read from memory is used for the [`CURVES`] curves while it is in a register. Each output
/// value is still its own accumulator that adds z·L for j ascending, the same operations as
/// [`accumulate`] in the same order, so the bits are those of one curve at a time. The sums start
/// at `start` (the location, for the first block of basis rows: no separate pass copies it into
/// `out`) or else at what `out` holds.
#[inline(always)]
fn accumulate_group(
    out: &mut [f64],
    bands: std::ops::Range<usize>,
    stride: usize,
    rows: &[f64],
    zt: &[f64],
    start: Option<&[f64]>,
) {
    let n = bands.len();
    let full = bands.start + n - n % LANES;
    let mut i = bands.start;
    while i < full {
        let mut acc = [[0.0f64; LANES]; CURVES];
        for (q, a) in acc.iter_mut().enumerate() {
            a.copy_from_slice(match start {
                Some(s) => &s[i..i + LANES],
                None => &out[q * stride + i..q * stride + i + LANES],
            });
        }
        for (j, zj) in zt.chunks_exact(CURVES).enumerate() {
            let l = &rows[j * stride + i..j * stride + i + LANES];
            for (a, &zq) in acc.iter_mut().zip(zj) {
                for k in 0..LANES {
                    a[k] += zq * l[k];
                }
            }
        }
        for (q, a) in acc.iter().enumerate() {
            out[q * stride + i..q * stride + i + LANES].copy_from_slice(a);
        }
        i += LANES;
    }
    for q in 0..CURVES {
        for t in full..bands.end {
            let mut acc = start.map_or(out[q * stride + t], |s| s[t]);
            for (j, zj) in zt.chunks_exact(CURVES).enumerate() {
                acc += zj[q] * rows[j * stride + t];
            }
            out[q * stride + t] = acc;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: the plain triple loop in the documented order.
    fn naive(location: &[f64], loadings: &[f64], z: &[f64], c_count: usize) -> Vec<f64> {
        let b = location.len();
        let r = loadings.len() / b;
        let mut out = vec![0.0; c_count * b];
        for c in 0..c_count {
            for k in 0..b {
                let mut acc = location[k];
                for j in 0..r {
                    acc += z[c * r + j] * loadings[j * b + k];
                }
                out[c * b + k] = acc;
            }
        }
        out
    }

    /// Bit-identical to the naive loop (and the vector version to the portable one) for sizes
    /// that cross every block boundary, and each curve alone equals the same curve in the block.
    #[test]
    fn equals_naive_order_bit_for_bit() {
        for &(b, r, c) in &[
            (3usize, 1usize, 2usize),
            (1030, 70, 3),
            (17, 130, 5),
            (2100, 5, 1),
            (2151, 19, 11),
            (1031, 65, 8),
        ] {
            let location: Vec<f64> = (0..b).map(|k| 0.1 + 1e-3 * k as f64).collect();
            let loadings: Vec<f64> = (0..r * b)
                .map(|i| ((i * 7919 % 1000) as f64 / 1000.0 - 0.5) * 0.01)
                .collect();
            let z: Vec<f64> = (0..c * r)
                .map(|i| ((i * 104729 % 997) as f64 / 997.0) - 0.5)
                .collect();
            let mut out = vec![0.0; c * b];
            synthesise(&location, &loadings, &z, &mut out);
            assert_eq!(out, naive(&location, &loadings, &z, c));
            let mut portable = vec![0.0; c * b];
            synthesise_portable(&location, &loadings, &z, &mut portable);
            assert_eq!(out, portable);
            for ci in 0..c {
                let mut one = vec![0.0; b];
                synthesise(&location, &loadings, &z[ci * r..(ci + 1) * r], &mut one);
                assert_eq!(one, out[ci * b..(ci + 1) * b]);
            }
        }
    }
}
