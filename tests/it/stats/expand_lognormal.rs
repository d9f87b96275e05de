//! The alternative to clipping: the moment-matched log-normal model keeps every curve positive
//! and, on real dark classes, keeps the measured mean and covariance far better than a clipped
//! Gaussian.

use crate::support::expand::{band_mean_std, spectra};
use mottle::spectral::CurveFamily;
use mottle::stats::moments::mean_and_covariance;
use mottle::stats::{Clip, DecompositionPath, Expansion, ExpansionOptions, Model, QualityReport};

fn lognormal(f: &CurveFamily) -> Expansion {
    let opts = ExpansionOptions {
        model: Model::LogNormal,
        ..Default::default()
    };
    Expansion::with_options(f, &opts).unwrap()
}

/// Exact (population) moments of the model against the measured ones: (max |Δm|/σ, relative
/// Frobenius error of the covariance).
fn exact_errors(e: &Expansion, measured: &CurveFamily) -> (f64, f64) {
    let (m, c) = mean_and_covariance(measured);
    let (mm, mc) = e.model_moments();
    let (_, sd) = band_mean_std(measured);
    let mean_sigma = (0..m.len())
        .map(|b| (mm[b] - m[b]).abs() / sd[b])
        .fold(0.0, f64::max);
    let (mut d, mut n) = (0.0, 0.0);
    for i in 0..m.len() {
        for j in 0..m.len() {
            d += (mc[(i, j)] - c[(i, j)]).powi(2);
            n += c[(i, j)].powi(2);
        }
    }
    (mean_sigma, (d / n).sqrt())
}

/// Earthlib asphalt (18 curves; only 19 of 180 bands are 4σ above zero): the exact moments of
/// the log-normal model match the measured ones to 1e-3, and every draw is positive unclipped.
#[test]
fn lognormal_matches_moments_and_stays_positive() {
    let measured = spectra("earthlib/built_asphalt.csv");
    let e = lognormal(&measured);
    assert_eq!(e.path(), DecompositionPath::Eigen);
    let (mean_sigma, cov) = exact_errors(&e, &measured);
    eprintln!("exact log-normal errors: mean {mean_sigma:.2e} σ, covariance {cov:.2e}");
    assert!(mean_sigma < 1e-3 && cov < 1e-3, "{mean_sigma} {cov}");
    let f = e.draw(2000, 9, Clip::None).unwrap();
    assert!(f.values().iter().all(|&v| v > 0.0));
    // The Gaussian model's exact moments are the measured ones (before clipping) — the same
    // check is a bound the reference can meet to round-off.
    let g = Expansion::from_family(&measured).unwrap();
    let (gm, gc) = exact_errors(&g, &measured);
    assert!(gm < 1e-12 && gc < 1e-12, "{gm} {gc}");
}

/// USGS asphalt tar roofing (8 curves, no band 4σ above zero), on a 10 nm grid (210 bands) to
/// keep the debug-build test short: with M = 20 000 curves and the same seed, the log-normal
/// family is closer to the measured mean and covariance than the clipped Gaussian family, whose
/// clipping bias is larger than the log-normal's sampling noise. (`docs/expansion.md` has the
/// figures on the full 2098-band grid.)
#[test]
fn lognormal_beats_clipping_on_a_dark_class() {
    use mottle::spectral::Wavelengths;
    let full = spectra("usgs_splib07/asphalt_tar_roofing.csv");
    let grid = Wavelengths::new((0..210).map(|k| 0.35 + 0.01 * k as f64).collect()).unwrap();
    let measured = full.resample(&grid).unwrap();
    let m = 20_000;
    let report = |f: &CurveFamily| QualityReport::of(f, Some(&measured)).unwrap();
    let clipped = Expansion::from_family(&measured)
        .unwrap()
        .draw(m, 10, Clip::Zero)
        .unwrap();
    let ln = lognormal(&measured);
    let positive = ln.draw(m, 10, Clip::Zero).unwrap();
    let (qc, ql) = (report(&clipped), report(&positive));
    let (c, l) = (qc.against.unwrap(), ql.against.unwrap());
    eprintln!(
        "clipped gaussian: {:.2} % clipped, mean max {:.2e} rms {:.2e}, covariance {:.4}",
        100.0 * qc.zero_fraction,
        c.mean_error_max,
        c.mean_error_rms,
        c.covariance_relative_frobenius
    );
    eprintln!(
        "lognormal:        {:.2} % clipped, mean max {:.2e} rms {:.2e}, covariance {:.4}",
        100.0 * ql.zero_fraction,
        l.mean_error_max,
        l.mean_error_rms,
        l.covariance_relative_frobenius
    );
    assert!(qc.zero_fraction > 0.01 && ql.zero_fraction == 0.0);
    assert!(l.mean_error_max < 0.5 * c.mean_error_max);
    assert!(l.mean_error_rms < 0.5 * c.mean_error_rms);
    assert!(l.covariance_relative_frobenius < 0.75 * c.covariance_relative_frobenius);
    let (mean_sigma, cov) = exact_errors(&ln, &measured);
    eprintln!("exact log-normal errors: mean {mean_sigma:.2e} σ, covariance {cov:.2e}");
    assert!(mean_sigma < 0.01 && cov < 0.01);
}
