//! Bandpass means of a curve family (docs/theory.md eq. 11).

use crate::error::{Error, Result};
use crate::spectral::CurveFamily;

/// (eq. 11) Bandpass mean of every curve: r̄ᵢ = (1/P) Σ rᵢ(λ) over the P grid points with
/// a ≤ λ ≤ b.
///
/// Refused, each with a message that names the bandpass:
/// - `a ≥ b` (a usage error);
/// - a bandpass reaching beyond the family's range by more than one grid spacing at that end
///   (the texture would be compared with a part of its bandpass the family does not cover);
/// - P = 0: no grid point inside (the message gives the grid spacing near the bandpass).
pub fn bandpass_mean(family: &CurveFamily, a: f64, b: f64) -> Result<Vec<f64>> {
    let r = bandpass_indices(family, a, b)?;
    let p = r.len() as f64;
    Ok((0..family.n_curves())
        .map(|i| family.curve(i)[r.clone()].iter().sum::<f64>() / p)
        .collect())
}

/// The grid indices inside `[a, b]`, after the checks described at [`bandpass_mean`].
pub fn bandpass_indices(family: &CurveFamily, a: f64, b: f64) -> Result<std::ops::Range<usize>> {
    let wl = family.wavelengths();
    if !(a.is_finite() && b.is_finite()) {
        return Err(Error::usage(format!(
            "bandpass {a}:{b} µm: expected two finite wavelengths"
        )));
    }
    if a >= b {
        return Err(Error::usage(format!(
            "bandpass {a}:{b} µm: the lower edge must be below the upper edge"
        )));
    }
    // One grid spacing of slack at each end, so 0.4:0.7 works on a grid starting at 0.4005.
    let slack_lo = wl.spacing_near(wl.first());
    let slack_hi = wl.spacing_near(wl.last());
    if a < wl.first() - slack_lo || b > wl.last() + slack_hi {
        return Err(Error::invalid(format!(
            "bandpass {a}–{b} µm reaches outside the family's range {}: choose a bandpass \
             within {}–{} µm",
            wl.describe(),
            wl.first(),
            wl.last()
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
    Ok(r)
}
