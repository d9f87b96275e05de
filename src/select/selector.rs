//! `TextureSelector`: one curve index per texture pixel (SPEC §3, equations 6-10 … 6-14).
//!
//! NOTE: this first version resolves every pixel by a plain argmin over the curves. It is the
//! reference the optimised version (look-up table for integer textures, binary search for float
//! ones) is tested against; the public API stays as it is.

use crate::error::{Error, Result};
use crate::io::raster::Raster;
use crate::spectral::CurveFamily;

/// One texture band: a single-band image and the bandpass `[a, b]` (µm) it was taken in.
#[derive(Debug, Clone)]
pub struct TextureBand {
    pub raster: Raster,
    pub bandpass: (f64, f64),
}

/// (6-10) Bandpass mean of every curve: r̄ᵢ = (1/P) Σ rᵢ(λ) over the P grid points with
/// a ≤ λ ≤ b. P = 0 is an error naming the bandpass and the grid spacing there.
pub fn bandpass_mean(family: &CurveFamily, a: f64, b: f64) -> Result<Vec<f64>> {
    let wl = family.wavelengths();
    if a >= b || a.is_nan() || b.is_nan() {
        return Err(Error::usage(format!(
            "bandpass {a}:{b} µm: the lower edge must be below the upper edge"
        )));
    }
    if b < wl.first() || a > wl.last() {
        return Err(Error::invalid(format!(
            "bandpass {a}–{b} µm lies outside the family's range {}",
            wl.describe()
        )));
    }
    let r = wl.indices_within(a, b);
    if r.is_empty() {
        return Err(Error::invalid(format!(
            "bandpass {a}–{b} µm contains no grid point of the family (grid spacing there is \
             {:.4} µm): widen the bandpass",
            wl.spacing_near((a + b) / 2.0)
        )));
    }
    let p = r.len() as f64;
    Ok((0..family.n_curves())
        .map(|i| family.curve(i)[r.clone()].iter().sum::<f64>() / p)
        .collect())
}

/// Population mean and standard deviation (divide by N), (6-11, 6-12).
pub(crate) fn mean_std(values: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = values.clone().count() as f64;
    let mean = values.clone().sum::<f64>() / n;
    let var = values.map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
    (mean, var.sqrt())
}

/// z-score (6-13, 6-14): 0 when σ = 0.
#[inline]
pub(crate) fn z(v: f64, mean: f64, std: f64) -> f64 {
    if std > 0.0 { (v - mean) / std } else { 0.0 }
}

/// Chooses, for every pixel of one or more co-registered texture bands, the curve whose
/// bandpass-mean z-scores are nearest the pixel's z-scores: argminᵢ Σₖ (Zᵢₖ − Zₖ)², ties to the
/// lowest i.
#[derive(Debug, Clone)]
pub struct TextureSelector {
    width: usize,
    height: usize,
    /// Chosen curve of every pixel, row-major.
    index: Vec<u32>,
    /// Per band: (μ_r, σ_r) of the curves' bandpass means and (μ_t, σ_t) of the texture.
    moments: Vec<BandMoments>,
}

/// The statistics of one texture band (for the SPEC §6 report).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BandMoments {
    pub family_mean: f64,
    pub family_std: f64,
    pub texture_mean: f64,
    pub texture_std: f64,
}

impl TextureSelector {
    /// Resolve every pixel of `bands` (all the same size) against `family`.
    pub fn new(family: &CurveFamily, bands: &[TextureBand]) -> Result<Self> {
        let first = bands
            .first()
            .ok_or_else(|| Error::usage("curve selection needs at least one texture band"))?;
        let (w, h) = (first.raster.width(), first.raster.height());
        let mut curve_z = Vec::new(); // per band: Zᵢ for every curve
        let mut moments = Vec::new();
        for band in bands {
            let r = &band.raster;
            if r.bands() != 1 {
                return Err(Error::invalid(format!(
                    "{}: texture has {} bands: choose one",
                    r.source().display(),
                    r.bands()
                )));
            }
            if (r.width(), r.height()) != (w, h) {
                return Err(Error::invalid(format!(
                    "{} is {}×{} but {} is {w}×{h}: texture bands must be the same size",
                    r.source().display(),
                    r.width(),
                    r.height(),
                    first.raster.source().display()
                )));
            }
            let means = bandpass_mean(family, band.bandpass.0, band.bandpass.1)?;
            let (fm, fs) = mean_std(means.iter().cloned());
            let pixels = (0..h).flat_map(|y| (0..w).map(move |x| (x, y)));
            let (tm, ts) = mean_std(pixels.map(|(x, y)| r.value(0, x, y)));
            curve_z.push(means.iter().map(|&m| z(m, fm, fs)).collect::<Vec<f64>>());
            moments.push(BandMoments {
                family_mean: fm,
                family_std: fs,
                texture_mean: tm,
                texture_std: ts,
            });
        }
        let mut index = Vec::with_capacity(w * h);
        for y in 0..h {
            for x in 0..w {
                let mut best = (f64::INFINITY, 0u32);
                for i in 0..family.n_curves() {
                    let d: f64 = bands
                        .iter()
                        .zip(&curve_z)
                        .zip(&moments)
                        .map(|((b, cz), m)| {
                            let zt = z(b.raster.value(0, x, y), m.texture_mean, m.texture_std);
                            (cz[i] - zt) * (cz[i] - zt)
                        })
                        .sum();
                    if d < best.0 {
                        best = (d, i as u32);
                    }
                }
                index.push(best.1);
            }
        }
        Ok(TextureSelector {
            width: w,
            height: h,
            index,
            moments,
        })
    }

    pub fn width(&self) -> usize {
        self.width
    }
    pub fn height(&self) -> usize {
        self.height
    }
    /// The chosen curve of pixel (col, row); O(1).
    #[inline]
    pub fn index_at(&self, col: usize, row: usize) -> u32 {
        self.index[row * self.width + col]
    }
    /// The whole index map, row-major.
    pub fn index_map(&self) -> &[u32] {
        &self.index
    }
    /// Statistics of each texture band, in the order given.
    pub fn moments(&self) -> &[BandMoments] {
        &self.moments
    }
}
