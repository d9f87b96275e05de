//! Population means and standard deviations (docs/theory.md eqs. 12–14) and z-scores.

use rayon::prelude::*;

use crate::io::raster::{Raster, Samples};

/// The statistics of one texture band (for the docs/theory.md §7 report): μ_r, σ_r of the curves'
/// bandpass means and μ_t, σ_t of the texture's pixels.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct BandMoments {
    pub family_mean: f64,
    pub family_std: f64,
    pub texture_mean: f64,
    pub texture_std: f64,
}

/// (eq. 12) Population mean and standard deviation (divide by N) of a few values, two-pass.
pub fn mean_std(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    (mean, var.sqrt())
}

/// (eq. 14) Mean and population standard deviation of *all* pixels of band 0 of `raster`.
///
/// Integer textures are summed exactly in integers (Σv and Σv² fit a u128 for any 16-bit image
/// the readers accept), so the result does not depend on pixel order or thread count. Float
/// textures use two passes with per-row partial sums added in row order: deterministic too.
pub fn texture_mean_std(raster: &Raster) -> (f64, f64) {
    let n = raster.width() * raster.height();
    match raster.samples() {
        Samples::U8(v) => integer_mean_std(&histogram(&v[..n], 256)),
        Samples::U16(v) => integer_mean_std(&histogram(&v[..n], 65536)),
        Samples::F32(v) => float_mean_std(&v[..n], raster.width()),
    }
}

/// Pixel count of every digital count `0..levels`.
pub(crate) fn histogram<T: Copy + Into<u32> + Sync>(values: &[T], levels: usize) -> Vec<u64> {
    let mut h = vec![0u64; levels];
    for &v in values {
        h[v.into() as usize] += 1;
    }
    h
}

/// Mean and population standard deviation from a histogram of integer digital counts, exact up
/// to the final division: var = (n·Σv² − (Σv)²) / n².
pub(crate) fn integer_mean_std(hist: &[u64]) -> (f64, f64) {
    let (mut n, mut s, mut s2) = (0u128, 0u128, 0u128);
    for (v, &c) in hist.iter().enumerate() {
        let (v, c) = (v as u128, c as u128);
        n += c;
        s += c * v;
        s2 += c * v * v;
    }
    let nf = n as f64;
    let var_num = n * s2 - s * s; // ≥ 0 exactly (Cauchy–Schwarz)
    (s as f64 / nf, ((var_num as f64) / (nf * nf)).sqrt())
}

fn float_mean_std(v: &[f32], width: usize) -> (f64, f64) {
    let n = v.len() as f64;
    let rows = |f: &(dyn Fn(&[f32]) -> f64 + Sync)| -> f64 {
        let partial: Vec<f64> = v.par_chunks(width).map(f).collect();
        partial.iter().sum()
    };
    let mean = rows(&|r| r.iter().map(|&x| x as f64).sum()) / n;
    let var = rows(&|r| r.iter().map(|&x| (x as f64 - mean).powi(2)).sum()) / n;
    (mean, var.sqrt())
}

/// z-score (eqs. 13–14): (v − mean)/std, and 0 when std = 0.
#[inline]
pub fn z(v: f64, mean: f64, std: f64) -> f64 {
    if std > 0.0 { (v - mean) / std } else { 0.0 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integer_moments_match_the_two_pass_formula() {
        let vals: Vec<u8> = (0..1000u32).map(|i| ((i * 37) % 251) as u8).collect();
        let (m, s) = integer_mean_std(&histogram(&vals, 256));
        let f: Vec<f64> = vals.iter().map(|&v| v as f64).collect();
        let (m2, s2) = mean_std(&f);
        assert!(
            (m - m2).abs() < 1e-12 && (s - s2).abs() < 1e-12,
            "{m} {m2} {s} {s2}"
        );
    }

    #[test]
    fn constant_texture_has_zero_std_and_zero_z() {
        let (m, s) = integer_mean_std(&histogram(&[7u8; 16], 256));
        assert_eq!((m, s), (7.0, 0.0));
        assert_eq!(z(9.0, m, s), 0.0);
    }
}
