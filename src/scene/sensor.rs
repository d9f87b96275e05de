//! The sensor: the output bands of a render and how a reflectance curve becomes a band value —
//! linear interpolation at the band centres, or a Gaussian spectral response when the bands have
//! a full width at half maximum (FWHM) (docs/theory.md eq. 26).

use crate::error::{Error, Result};
use crate::spectral::{CurveFamily, Wavelengths};

/// A band's Gaussian response is cut off this many FWHM either side of its centre (±3.53 σ,
/// where the response has fallen to 0.2 % of its peak). The cut-off window must lie inside the
/// curve's wavelength range.
pub const GAUSSIAN_HALF_WIDTH_FWHM: f64 = 1.5;

/// The output bands.
#[derive(Debug, Clone, PartialEq)]
pub struct Sensor {
    centres: Wavelengths,
    /// FWHM of each band, µm; `None` = point sampling (linear interpolation).
    fwhm: Option<Vec<f64>>,
}

impl Sensor {
    /// Bands at `centres`, point-sampled (linear interpolation of the curves).
    pub fn linear(centres: Wavelengths) -> Sensor {
        Sensor {
            centres,
            fwhm: None,
        }
    }

    /// Bands with Gaussian responses of the given FWHM (µm), one per centre.
    pub fn gaussian(centres: Wavelengths, fwhm: Vec<f64>) -> Result<Sensor> {
        if fwhm.len() != centres.len() {
            return Err(Error::invalid(format!(
                "{} band centres but {} FWHM values: expected one FWHM per band",
                centres.len(),
                fwhm.len()
            )));
        }
        if let Some((i, f)) = fwhm
            .iter()
            .enumerate()
            .find(|(_, f)| !(f.is_finite() && **f > 0.0))
        {
            return Err(Error::invalid(format!(
                "FWHM of band {} ({} µm) is {f}: expected a finite positive width",
                i + 1,
                centres.as_slice()[i]
            )));
        }
        Ok(Sensor {
            centres,
            fwhm: Some(fwhm),
        })
    }

    /// Band centres, µm.
    pub fn wavelengths(&self) -> &Wavelengths {
        &self.centres
    }
    /// Band FWHM, µm, when the bands have Gaussian responses.
    pub fn fwhm(&self) -> Option<&[f64]> {
        self.fwhm.as_deref()
    }
    pub fn n_bands(&self) -> usize {
        self.centres.len()
    }

    /// The wavelength range a curve must cover for every band to be computed.
    pub fn required_range(&self) -> (f64, f64) {
        match &self.fwhm {
            None => (self.centres.first(), self.centres.last()),
            Some(f) => {
                let c = self.centres.as_slice();
                let lo = c
                    .iter()
                    .zip(f)
                    .map(|(c, f)| c - GAUSSIAN_HALF_WIDTH_FWHM * f);
                let hi = c
                    .iter()
                    .zip(f)
                    .map(|(c, f)| c + GAUSSIAN_HALF_WIDTH_FWHM * f);
                (
                    lo.fold(f64::INFINITY, f64::min),
                    hi.fold(f64::NEG_INFINITY, f64::max),
                )
            }
        }
    }

    /// The weights that give this sensor's bands from a spectrum on `grid`: for band b, the
    /// (index into `grid`, weight) pairs whose `Σ wⱼ·s[j]` is its value — the same as
    /// [`Sensor::resample`] computes for a family (linear interpolation without FWHM, a band
    /// centre on a grid point taking that point alone; the Gaussian weights of
    /// [`gaussian_weights`] with FWHM). For spectra not held as a family: the texels of a
    /// reflectance image map.
    pub fn band_weights(&self, grid: &Wavelengths) -> Result<Vec<Vec<(usize, f64)>>> {
        if let Some(fwhm) = &self.fwhm {
            return self
                .centres
                .as_slice()
                .iter()
                .zip(fwhm)
                .enumerate()
                .map(|(b, (&c, &f))| {
                    gaussian_weights(grid, c, f)
                        .map(|w| w.into_iter().filter(|&(_, wj)| wj != 0.0).collect())
                        .map_err(|e| e.context(format!("sensor band {}", b + 1)))
                })
                .collect();
        }
        let src = grid.as_slice();
        let (lo, hi) = (src[0], src[src.len() - 1]);
        let tol = 1e-9 * hi.abs().max(1.0);
        if self.centres.first() < lo - tol || self.centres.last() > hi + tol {
            return Err(Error::invalid(format!(
                "cannot resample spectra defined on {} onto {}: that would extrapolate",
                grid.describe(),
                self.centres.describe()
            )));
        }
        // The stencil of `CurveFamily::resample`: left neighbour and the right one's weight.
        Ok(self
            .centres
            .as_slice()
            .iter()
            .map(|&w| {
                let w = w.clamp(lo, hi);
                if src.len() == 1 {
                    return vec![(0, 1.0)];
                }
                let j = src.partition_point(|&s| s <= w).clamp(1, src.len() - 1);
                let t = (w - src[j - 1]) / (src[j] - src[j - 1]);
                if t == 0.0 {
                    vec![(j - 1, 1.0)]
                } else {
                    vec![(j - 1, 1.0 - t), (j, t)]
                }
            })
            .collect())
    }

    /// Every curve of `family` as this sensor sees it. Without FWHM: linear interpolation at the
    /// centres ([`CurveFamily::resample`], no extrapolation). With FWHM: each band value is
    /// `Σⱼ wⱼ rⱼ` over the family's grid with the normalised Gaussian weights of
    /// [`gaussian_weights`]. A band that needs wavelengths outside the family's range is an
    /// error naming the band and both ranges.
    pub fn resample(&self, family: &CurveFamily) -> Result<CurveFamily> {
        let Some(fwhm) = &self.fwhm else {
            return family.resample(&self.centres);
        };
        let grid = family.wavelengths();
        let weights: Vec<Vec<(usize, f64)>> = self
            .centres
            .as_slice()
            .iter()
            .zip(fwhm)
            .enumerate()
            .map(|(b, (&c, &f))| {
                gaussian_weights(grid, c, f)
                    .map_err(|e| e.context(format!("sensor band {}", b + 1)))
            })
            .collect::<Result<_>>()?;
        let mut values = Vec::with_capacity(family.n_curves() * self.n_bands());
        for i in 0..family.n_curves() {
            let curve = family.curve(i);
            values.extend(
                weights
                    .iter()
                    .map(|w| w.iter().map(|&(j, wj)| wj * curve[j]).sum::<f64>()),
            );
        }
        CurveFamily::new(self.centres.clone(), family.names().to_vec(), values)
    }
}

/// Normalised weights `(grid index, weight)` that turn a curve sampled on `grid` into the value
/// seen by a band with a Gaussian response of centre `centre` and width `fwhm` (µm).
///
/// The band value is the Gaussian-weighted mean `∫ g(λ) r(λ) dλ / ∫ g(λ) dλ` over
/// `centre ± 1.5·FWHM`, where `g(λ) = exp(−(λ−c)²/2σ²)`, `σ = FWHM / (2√(2 ln 2))`, and `r` is
/// the curve linearly interpolated between its grid points. The integrals run over the curve's
/// own grid intervals inside the window (uneven spacing is handled: each interval gets its own
/// width), cut at the window ends, by Simpson's rule on each interval — where the interpolated
/// curve is linear and the integrand smooth — with at least two parts and parts no wider than
/// σ/16 (which matters only when the grid is coarse next to the band; on an ordinary 1–10 nm grid
/// under a 10 nm band that is a few nodes per interval). Every node's `r` is a
/// linear combination of two grid values, so the result is a short list of grid weights summing
/// to 1.
pub fn gaussian_weights(grid: &Wavelengths, centre: f64, fwhm: f64) -> Result<Vec<(usize, f64)>> {
    let g = grid.as_slice();
    let (lo, hi) = (
        centre - GAUSSIAN_HALF_WIDTH_FWHM * fwhm,
        centre + GAUSSIAN_HALF_WIDTH_FWHM * fwhm,
    );
    let tol = 1e-9 * g[g.len() - 1].abs().max(1.0);
    if !(fwhm.is_finite() && fwhm > 0.0) {
        return Err(Error::invalid(format!(
            "FWHM {fwhm} µm: expected a finite positive width"
        )));
    }
    if lo < g[0] - tol || hi > g[g.len() - 1] + tol || g.len() < 2 {
        return Err(Error::invalid(format!(
            "centre {centre} µm, FWHM {fwhm} µm needs {}–{} µm (±{GAUSSIAN_HALF_WIDTH_FWHM}·FWHM), \
             outside the curves' range {}",
            round_um(lo),
            round_um(hi),
            grid.describe()
        )));
    }
    let (lo, hi) = (lo.max(g[0]), hi.min(g[g.len() - 1]));
    let sigma = fwhm / (2.0 * (2.0 * std::f64::consts::LN_2).sqrt());
    // Breakpoints: window ends and the grid points strictly inside.
    let inside = grid.indices_within(lo, hi);
    let mut breaks = Vec::with_capacity(inside.len() + 2);
    breaks.push(lo);
    breaks.extend(g[inside].iter().copied().filter(|&x| x > lo && x < hi));
    breaks.push(hi);
    // Simpson's rule on every interval between breakpoints (the interpolated curve is linear
    // there, so g·r is smooth), with an even number of parts no wider than σ/16.
    let mut weights = vec![0.0; g.len()];
    let mut total = 0.0;
    for pair in breaks.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let parts = (((b - a) / (sigma / 16.0)).ceil() as usize)
            .max(2)
            .next_multiple_of(2);
        let h = (b - a) / parts as f64;
        for k in 0..=parts {
            let x = if k == parts { b } else { a + h * k as f64 };
            let simpson = if k == 0 || k == parts {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let z = (x - centre) / sigma;
            let w = (-0.5 * z * z).exp() * simpson * h / 3.0;
            total += w;
            // Linear interpolation stencil of x on the grid.
            let j = g.partition_point(|&s| s <= x).clamp(1, g.len() - 1);
            let t = ((x - g[j - 1]) / (g[j] - g[j - 1])).clamp(0.0, 1.0);
            weights[j - 1] += w * (1.0 - t);
            weights[j] += w * t;
        }
    }
    Ok(weights
        .into_iter()
        .enumerate()
        .filter(|&(_, w)| w > 0.0)
        .map(|(j, w)| (j, w / total))
        .collect())
}

/// A wavelength rounded to 1e-9 µm for messages (0.395, not 0.39499999999999996).
fn round_um(x: f64) -> f64 {
    (x * 1e9).round() / 1e9
}
