//! The moment-matched log-normal model: an alternative to clipping that keeps every synthetic
//! curve positive while keeping the measured mean and covariance (docs/theory.md eq. 10).
//!
//! Clipping a Gaussian draw at zero (docs/theory.md eq. 7) raises the mean and lowers the variance
//! of every band whose distribution reaches zero — dark classes such as asphalt in the short-wave
//! infrared. Instead, draw y ~ N(μ, Σ_L) and return x = exp(y). A multivariate log-normal has
//!
//! ```text
//! E[x_b]         = exp(μ_b + Σ_L,bb / 2)
//! Cov(x_a, x_b)  = E[x_a]·E[x_b]·(exp(Σ_L,ab) − 1)
//! ```
//!
//! so choosing
//!
//! ```text
//! Σ_L,ab = ln(1 + Σ_ab / (m_a·m_b))        μ_b = ln m_b − Σ_L,bb / 2
//! ```
//!
//! reproduces the measured mean m and covariance Σ exactly — provided Σ_L is positive
//! semi-definite. It need not be (the element-wise logarithm does not preserve definiteness),
//! so its negative eigenvalues are set to zero like round-off (eq. 3); [`reflectance_moments`]
//! gives the exact moments of the model that remains, and the expansion reports the size of the
//! discarded part. Σ_L is a full B×B matrix, so this model always takes the O(B³) eigen path.

use faer::{Mat, MatRef};

use super::basis::PrincipalBasis;
use crate::error::{Error, Result};
use crate::spectral::Wavelengths;

/// Smallest value of 1 + Σ_ab/(m_a m_b) taken: below it the pair cannot be matched by any
/// log-normal (a correlation more negative than the two bands' spreads allow).
const MIN_RATIO: f64 = 1e-6;

/// Log-space location μ and covariance Σ_L that match `mean` and `cov`, and the number of band
/// pairs whose ratio had to be raised to [`MIN_RATIO`].
pub fn log_space_moments(
    mean: &[f64],
    cov: MatRef<'_, f64>,
    wavelengths: &Wavelengths,
) -> Result<(Vec<f64>, Mat<f64>, usize)> {
    // Values are finite (a `CurveFamily` refuses NaN), so "not positive" is `<= 0`.
    if let Some(b) = mean.iter().position(|&m| m <= 0.0) {
        return Err(Error::invalid(format!(
            "the log-normal model needs a positive mean reflectance in every band, but the mean \
             at {} µm is {}: use the gaussian model (with clipping) for this class",
            wavelengths.as_slice()[b],
            mean[b]
        )));
    }
    let n = mean.len();
    let mut raised = 0;
    let log_cov = Mat::from_fn(n, n, |a, b| {
        let ratio = 1.0 + cov[(a, b)] / (mean[a] * mean[b]);
        if ratio < MIN_RATIO {
            if a >= b {
                raised += 1;
            }
            MIN_RATIO.ln()
        } else {
            ratio.ln()
        }
    });
    let mu = (0..n)
        .map(|b| mean[b].ln() - log_cov[(b, b)] / 2.0)
        .collect();
    Ok((mu, log_cov, raised))
}

/// Exact mean and covariance of x = exp(y), y ~ N(μ, E Λ Eᵀ) with the retained basis.
pub fn reflectance_moments(mu: &[f64], basis: &PrincipalBasis) -> (Vec<f64>, Mat<f64>) {
    let n = mu.len();
    // Σ' = E Λ Eᵀ from the retained eigenpairs.
    let s = basis.covariance();
    let mean: Vec<f64> = (0..n).map(|b| (mu[b] + s[(b, b)] / 2.0).exp()).collect();
    let cov = Mat::from_fn(n, n, |a, b| mean[a] * mean[b] * s[(a, b)].exp_m1());
    (mean, cov)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One band, m = 0.1, σ² = 0.0004: Σ_L = ln(1 + 0.04) and μ = ln 0.1 − Σ_L/2; going back
    /// gives m and σ² again.
    #[test]
    fn one_band_round_trip() {
        let wl = Wavelengths::new(vec![1.0]).unwrap();
        let cov = Mat::from_fn(1, 1, |_, _| 0.0004);
        let (mu, lc, raised) = log_space_moments(&[0.1], cov.as_ref(), &wl).unwrap();
        assert_eq!(raised, 0);
        assert!((lc[(0, 0)] - 1.04f64.ln()).abs() < 1e-15);
        assert!((mu[0] - (0.1f64.ln() - 1.04f64.ln() / 2.0)).abs() < 1e-15);
        let basis = PrincipalBasis::from_covariance(lc.as_ref()).unwrap();
        let (m, c) = reflectance_moments(&mu, &basis);
        assert!((m[0] - 0.1).abs() < 1e-15 && (c[(0, 0)] - 0.0004).abs() < 1e-15);
    }

    #[test]
    fn non_positive_mean_is_refused_with_its_band() {
        let wl = Wavelengths::new(vec![1.0, 2.0]).unwrap();
        let cov = Mat::<f64>::zeros(2, 2);
        let e = log_space_moments(&[0.1, 0.0], cov.as_ref(), &wl)
            .unwrap_err()
            .to_string();
        assert!(e.contains("2 µm") && e.contains("gaussian"), "{e}");
    }
}
