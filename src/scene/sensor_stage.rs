//! The sensor stage of `[sensor]`: what the instrument does to the ideal cube after the
//! optics of the scene — its point spread function (PSF, docs/theory.md eq. 50–51), its noise
//! (eq. 52) and its quantisation to digital numbers (eq. 53). All three are off unless the
//! scene asks for them; the renderer applies them in that order to every cube product that
//! takes the sensor (`render::products::sensor_cube`).

use std::path::Path;

use super::bands::read_wavelength_table;
use crate::error::{Error, Result};

/// A Gaussian PSF is cut off this many σ either side of its centre (the weights beyond are
/// below 3.4·10⁻⁴ of the peak; the kept ones are normalised to sum 1).
pub const PSF_CUTOFF_SIGMA: f64 = 4.0;

/// FWHM = this × σ for a Gaussian (2·√(2 ln 2)).
pub const FWHM_PER_SIGMA: f64 = 2.354_820_045_030_949_4;

/// `[sensor]`'s `psf`, `noise`, `noise_seed` and `quantise`, checked.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SensorStage {
    pub psf: Option<Psf>,
    pub noise: Option<Noise>,
    /// The seed of the noise draws (`noise_seed`, default: `[render] seed`).
    pub noise_seed: u64,
    pub quantisation: Option<Quantisation>,
}

impl SensorStage {
    /// Whether the stage changes any value (then the ideal cube is written beside the sensed
    /// one).
    pub fn is_on(&self) -> bool {
        self.psf.is_some() || self.noise.is_some() || self.quantisation.is_some()
    }
}

/// The standard deviation of the noise added to a value (eq. 52).
#[derive(Debug, Clone, PartialEq)]
pub enum Noise {
    /// σ per band, in the product's units (`nedl`, or a `table` interpolated to the band
    /// centres).
    PerBand(Vec<f32>),
    /// σ = |value| / SNR for every value (`snr`): signal-dependent noise of one SNR.
    Snr(f32),
}

/// Digital numbers DN = round(gain·value + offset), saturated to 0…65534 (65535 = nodata),
/// stored as uint16 (eq. 53).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quantisation {
    pub gain: f64,
    pub offset: f64,
}

/// A point spread function on the pixel grid: `width × height` weights (both odd, centred on
/// the middle one), summing to 1; a separable one also keeps its 1-D weights.
#[derive(Debug, Clone, PartialEq)]
pub struct Psf {
    width: usize,
    height: usize,
    /// Row-major, `weights[j·width + i]` for the offset (i − width/2, j − height/2).
    weights: Vec<f32>,
    /// The 1-D weights w with weights[j·width + i] = w[i]·w[j] (the Gaussian).
    separable: Option<Vec<f32>>,
    /// What it is, for headers and messages (`gaussian fwhm = 1.5 px`).
    pub description: String,
}

impl Psf {
    /// A Gaussian of `fwhm` pixels: w(k) ∝ exp(−k²/2s²) at the integer offsets
    /// |k| ≤ ⌈4σ⌉, σ = FWHM/2.3548, normalised to sum 1, with s such that the kernel's
    /// variance Σ k²·w(k) is σ² (eq. 50).
    pub fn gaussian(fwhm: f64) -> Result<Psf> {
        if !(fwhm.is_finite() && fwhm > 0.0) {
            return Err(Error::invalid(format!(
                "psf fwhm = {fwhm}: expected a finite width > 0 in pixels"
            )));
        }
        let sigma = fwhm / FWHM_PER_SIGMA;
        let radius = (PSF_CUTOFF_SIGMA * sigma).ceil().max(1.0);
        if radius > 1e5 {
            return Err(Error::invalid(format!(
                "psf fwhm = {fwhm} pixels: expected a PSF narrower than the image"
            )));
        }
        let radius = radius as i64;
        let sampled = |s: f64| -> Vec<f64> {
            let raw: Vec<f64> = (-radius..=radius)
                .map(|k| (-((k * k) as f64) / (2.0 * s * s)).exp())
                .collect();
            let sum: f64 = raw.iter().sum();
            raw.iter().map(|v| v / sum).collect()
        };
        let variance = |w: &[f64]| -> f64 {
            w.iter()
                .zip(-radius..=radius)
                .map(|(v, k)| v * (k * k) as f64)
                .sum()
        };
        // Sampling narrows a narrow Gaussian (by 0.5 % in σ at FWHM 1.5 px): the parameter is
        // set (bisection; the variance grows with it) so that the kernel's variance is σ².
        let (mut lo, mut hi) = (1e-3 * sigma, 2.0 * sigma);
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if variance(&sampled(mid)) < sigma * sigma {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let w = sampled(0.5 * (lo + hi));
        let n = w.len();
        let weights = (0..n * n).map(|k| (w[k / n] * w[k % n]) as f32).collect();
        Ok(Psf {
            width: n,
            height: n,
            weights,
            separable: Some(w.iter().map(|&v| v as f32).collect()),
            description: format!("gaussian fwhm = {fwhm} px"),
        })
    }

    /// A PSF given as an image of `width × height` non-negative weights (row-major), both odd;
    /// normalised to sum 1 (eq. 51). `source` names it in messages.
    pub fn from_weights(width: usize, height: usize, weights: &[f64], source: &str) -> Result<Psf> {
        if width.is_multiple_of(2) || height.is_multiple_of(2) {
            return Err(Error::invalid(format!(
                "{source}: the PSF kernel is {width}×{height} pixels: expected an odd width and \
                 height, so that it has a centre pixel"
            )));
        }
        if let Some((k, v)) = weights
            .iter()
            .enumerate()
            .find(|(_, v)| !(v.is_finite() && **v >= 0.0))
        {
            return Err(Error::invalid(format!(
                "{source}: PSF kernel pixel (col {}, row {}) is {v}: expected finite weights ≥ 0",
                k % width,
                k / width
            )));
        }
        let sum: f64 = weights.iter().sum();
        if sum <= 0.0 {
            return Err(Error::invalid(format!(
                "{source}: the PSF kernel is empty (all of its {width}×{height} weights are 0): \
                 expected some weight > 0"
            )));
        }
        Ok(Psf {
            width,
            height,
            weights: weights.iter().map(|v| (v / sum) as f32).collect(),
            separable: None,
            description: format!("kernel {source} ({width}×{height} px)"),
        })
    }

    pub fn width(&self) -> usize {
        self.width
    }
    pub fn height(&self) -> usize {
        self.height
    }
    /// Columns either side of the centre.
    pub fn radius_x(&self) -> usize {
        self.width / 2
    }
    /// Rows either side of the centre.
    pub fn radius_y(&self) -> usize {
        self.height / 2
    }
    /// The normalised weights, row-major.
    pub fn weights(&self) -> &[f32] {
        &self.weights
    }
    /// The 1-D weights of a separable PSF.
    pub fn separable(&self) -> Option<&[f32]> {
        self.separable.as_deref()
    }

    /// Check that the PSF fits a `width × height` image (`what` names the PSF's key).
    pub fn check_fits(&self, width: usize, height: usize, what: &str) -> Result<()> {
        if self.width > width || self.height > height {
            return Err(Error::invalid(format!(
                "{what}: the PSF ({}) spans {}×{} pixels, wider than the {width}×{height} image: \
                 expected a PSF no larger than the image",
                self.description, self.width, self.height
            )));
        }
        Ok(())
    }
}

/// σ per band from a table of (wavelength µm, NEdL), linearly interpolated at the band
/// `centres` (µm); the table must cover them. `source` names the table in messages.
pub fn noise_at_bands(table: &[(f64, f64)], centres: &[f64], source: &str) -> Result<Vec<f32>> {
    let (Some(first), Some(last)) = (table.first(), table.last()) else {
        return Err(Error::invalid(format!(
            "{source}: the noise table has no rows"
        )));
    };
    if let Some(w) = table.windows(2).find(|w| w[1].0 <= w[0].0) {
        return Err(Error::invalid(format!(
            "{source}: wavelength {} µm follows {} µm: expected increasing wavelengths",
            w[1].0, w[0].0
        )));
    }
    if let Some((w, v)) = table.iter().find(|(_, v)| !(v.is_finite() && *v >= 0.0)) {
        return Err(Error::invalid(format!(
            "{source}: NEdL {v} at {w} µm: expected a finite value ≥ 0"
        )));
    }
    let (lo, hi) = (centres[0], centres[centres.len() - 1]);
    if lo < first.0 || hi > last.0 {
        return Err(Error::invalid(format!(
            "{source}: the noise table covers {}–{} µm but the sensor bands span {lo}–{hi} µm: \
             expected a table covering every band centre",
            first.0, last.0
        )));
    }
    Ok(centres
        .iter()
        .map(|&c| {
            let k = table
                .partition_point(|(w, _)| *w < c)
                .max(1)
                .min(table.len() - 1);
            let (a, b) = (table[k - 1], table[k]);
            if c <= a.0 {
                return a.1 as f32;
            }
            let t = (c - a.0) / (b.0 - a.0);
            (a.1 + t * (b.1 - a.1)) as f32
        })
        .collect())
}

/// Read a noise table: a CSV with a header row, then (wavelength, NEdL) rows. The wavelength
/// unit comes from the first header cell (`wavelength_nm`, `um` …) or, without one, from the
/// unit rule of docs/theory.md §1; NEdL is in the product's units. Returns (µm, NEdL) rows.
pub fn read_noise_table(path: &Path) -> Result<Vec<(f64, f64)>> {
    let table =
        read_wavelength_table(path, 2..=2, "`wavelength,nedl`", "no rows after the header")?;
    Ok(table
        .column(0)
        .zip(table.column(1))
        .map(|(w, v)| (table.unit.to_um(w), v))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gaussian_has_the_asked_width_and_sums_to_one() {
        let p = Psf::gaussian(1.5).unwrap();
        let w = p.separable().unwrap();
        let sigma = 1.5 / FWHM_PER_SIGMA;
        assert_eq!(w.len(), 2 * (4.0 * sigma).ceil() as usize + 1);
        let sum: f64 = w.iter().map(|&v| v as f64).sum();
        assert!((sum - 1.0).abs() < 1e-6);
        let r = p.radius_x() as f64;
        let var: f64 = w
            .iter()
            .enumerate()
            .map(|(k, &v)| (k as f64 - r).powi(2) * v as f64)
            .sum();
        assert!((var.sqrt() / sigma - 1.0).abs() < 1e-6, "σ {}", var.sqrt());
        assert!(Psf::gaussian(0.0).is_err() && Psf::gaussian(f64::NAN).is_err());
    }

    #[test]
    fn a_table_is_interpolated_at_the_band_centres_and_must_cover_them() {
        let t = [(0.4, 0.1), (0.6, 0.3), (1.0, 0.3)];
        let s = noise_at_bands(&t, &[0.4, 0.5, 0.8, 1.0], "n.csv").unwrap();
        let want = [0.1, 0.2, 0.3, 0.3];
        for (a, b) in s.iter().zip(want) {
            assert!((*a as f64 - b).abs() < 1e-7, "{s:?}");
        }
        let e = noise_at_bands(&t, &[0.35, 0.5], "n.csv")
            .unwrap_err()
            .to_string();
        assert!(e.contains("0.4–1 µm") && e.contains("0.35–0.5 µm"), "{e}");
    }

    #[test]
    fn a_kernel_must_be_odd_non_negative_and_not_empty() {
        assert!(Psf::from_weights(3, 3, &[0.0; 9], "k").is_err());
        assert!(Psf::from_weights(2, 3, &[1.0; 6], "k").is_err());
        let mut w = [1.0; 9];
        w[4] = -1.0;
        assert!(Psf::from_weights(3, 3, &w, "k").is_err());
        let p = Psf::from_weights(3, 1, &[1.0, 2.0, 1.0], "k").unwrap();
        assert_eq!(p.weights(), &[0.25, 0.5, 0.25]);
        assert!(p.check_fits(3, 1, "psf").is_ok() && p.check_fits(2, 5, "psf").is_err());
    }
}
