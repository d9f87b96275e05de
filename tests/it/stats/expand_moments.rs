//! Issue 3, "done when": M = 20 000 curves from real classes with ≥ 30 samples reproduce the
//! measured mean (within 5σ/√M on every band whose mean is at least 4σ above zero) and the
//! covariance (relative Frobenius error below 0.05).
//!
//! The bounds are computed from the measured σ of each band, not tuned: with B ≤ 180 bands the
//! chance that an unbiased mean strays beyond 5 standard errors anywhere is about B·5.7e-7 < 1e-4,
//! and clipping moves a band whose mean is ≥ 4σ by at most 7e-6 σ (σ·φ(4) − μ·Φ(−4)). The seeds are
//! fixed, so each test is deterministic; a broken expansion fails it.

use crate::support::expand::{band_mean_std, spectra};
use mottle::spectral::CurveFamily;
use mottle::stats::{Clip, DecompositionPath, Expansion, QualityReport};

const M: usize = 20_000;

/// Check the mean bound on the bands whose measured mean is ≥ 4σ; return how many were checked.
fn assert_mean_within_bound(
    measured: &CurveFamily,
    family: &CurveFamily,
    all_bands: bool,
) -> usize {
    let (mu, sd) = band_mean_std(measured);
    let (got, _) = band_mean_std(family);
    let wl = measured.wavelengths().as_slice();
    let (mut checked, mut worst) = (0, 0.0f64);
    for b in 0..measured.n_bands() {
        if all_bands || mu[b] >= 4.0 * sd[b] {
            let bound = 5.0 * sd[b] / (M as f64).sqrt();
            let err = (got[b] - mu[b]).abs();
            assert!(
                err < bound,
                "band {} µm: mean error {err:.3e} ≥ 5σ/√M = {bound:.3e}",
                wl[b]
            );
            worst = worst.max(err / bound);
            checked += 1;
        }
    }
    eprintln!("{checked} bands checked; the largest mean error is {worst:.2} of its bound");
    checked
}

fn covariance_error(measured: &CurveFamily, family: &CurveFamily) -> f64 {
    let e = QualityReport::of(family, Some(measured))
        .unwrap()
        .against
        .unwrap()
        .covariance_relative_frobenius;
    eprintln!("covariance relative Frobenius error {e:.4}");
    e
}

#[test]
fn npv_bark_33_curves_reproduce_mean_and_covariance() {
    let measured = spectra("earthlib/npv_bark.csv");
    assert_eq!((measured.n_curves(), measured.n_bands()), (33, 180));
    let e = Expansion::from_family(&measured).unwrap();
    assert_eq!(e.path(), DecompositionPath::ThinSvd);
    let family = e.draw(M, 3, Clip::Zero).unwrap();
    // 111 of the 180 bands have a mean ≥ 4σ; the others reach zero and are biased by clipping.
    assert_eq!(assert_mean_within_bound(&measured, &family, false), 111);
    let err = covariance_error(&measured, &family);
    assert!(err < 0.05, "covariance relative Frobenius error {err}");
}

#[test]
fn bare_sand_39_curves_reproduce_mean_and_covariance() {
    let measured = spectra("earthlib/bare_sand.csv");
    assert_eq!(measured.n_curves(), 39);
    let family = Expansion::from_family(&measured)
        .unwrap()
        .draw(M, 4, Clip::Zero)
        .unwrap();
    assert_eq!(assert_mean_within_bound(&measured, &family, false), 180);
    let err = covariance_error(&measured, &family);
    assert!(err < 0.05, "covariance relative Frobenius error {err}");
}

/// Sidewalk (60 curves) has no band 4σ above zero, so its clipped mean is biased everywhere;
/// the raw draws (`Clip::None`) must still be unbiased on every band, and the clipped family's
/// covariance within 0.05.
#[test]
fn sidewalk_60_curves_raw_draws_are_unbiased_everywhere() {
    let measured = spectra("earthlib/built_sidewalk.csv");
    let e = Expansion::from_family(&measured).unwrap();
    let raw = e.draw(M, 5, Clip::None).unwrap();
    assert_eq!(assert_mean_within_bound(&measured, &raw, true), 180);
    assert!(covariance_error(&measured, &raw) < 0.05);
    let clipped = e.draw(M, 5, Clip::Zero).unwrap();
    let err = covariance_error(&measured, &clipped);
    assert!(err < 0.05, "covariance relative Frobenius error {err}");
}
