//! Sample moments of a curve family (docs/theory.md §2): the mean vector (eq. 1), the centred data
//! matrix, the per-band standard deviation and the covariance (eq. 2), all with the 1/(N−1)
//! convention.
//!
//! Sums run over the curves in file order, so every moment is a pure function of the family.

use faer::{Accum, Mat, MatRef, Par};

use crate::spectral::CurveFamily;

/// (eq. 1) Mean vector m = (1/N) Σₖ xₖ, one value per band.
pub fn mean_vector(family: &CurveFamily) -> Vec<f64> {
    let n = family.n_curves();
    let mut m = vec![0.0; family.n_bands()];
    for i in 0..n {
        for (acc, &x) in m.iter_mut().zip(family.curve(i)) {
            *acc += x;
        }
    }
    let inv = 1.0 / n as f64;
    m.iter_mut().for_each(|v| *v *= inv);
    m
}

/// The centred data matrix X_c (N×B): row k is xₖ − m.
pub fn centred_matrix(family: &CurveFamily, mean: &[f64]) -> Mat<f64> {
    Mat::from_fn(family.n_curves(), family.n_bands(), |k, b| {
        family.curve(k)[b] - mean[b]
    })
}

/// Per-band sample standard deviation σ_b = √(Σₖ (xₖ_b − m_b)² / (N−1)) (the square root of
/// the diagonal of eq. 2). Zero for every band when N = 1.
pub fn band_std(family: &CurveFamily, mean: &[f64]) -> Vec<f64> {
    let n = family.n_curves();
    let mut s = vec![0.0; family.n_bands()];
    for i in 0..n {
        for ((acc, &x), &m) in s.iter_mut().zip(family.curve(i)).zip(mean) {
            *acc += (x - m) * (x - m);
        }
    }
    let denom = (n.max(2) - 1) as f64;
    s.iter_mut().for_each(|v| *v = (*v / denom).sqrt());
    s
}

/// (eq. 2) Covariance Σ = X_cᵀ X_c / (N−1) (B×B) from the centred matrix. Computed sequentially
/// so that the result does not depend on the number of threads.
pub fn covariance_from_centred(centred: MatRef<'_, f64>) -> Mat<f64> {
    let n = centred.nrows();
    let b = centred.ncols();
    let mut cov = Mat::<f64>::zeros(b, b);
    faer::linalg::matmul::matmul(
        cov.as_mut(),
        Accum::Replace,
        centred.transpose(),
        centred,
        1.0 / (n.max(2) - 1) as f64,
        Par::Seq,
    );
    cov
}

/// (eqs. 1–2) Mean vector and covariance of a family in one call.
pub fn mean_and_covariance(family: &CurveFamily) -> (Vec<f64>, Mat<f64>) {
    let m = mean_vector(family);
    let xc = centred_matrix(family, &m);
    (m.clone(), covariance_from_centred(xc.as_ref()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectral::Wavelengths;

    /// Three curves on two bands, moments worked by hand:
    /// m = (2, 10/3); deviations (−1, −1/3), (0, −1/3), (1, 2/3).
    #[test]
    fn hand_worked_moments() {
        let wl = Wavelengths::new(vec![0.5, 0.6]).unwrap();
        let f = CurveFamily::new(
            wl,
            vec!["a".into(), "b".into(), "c".into()],
            vec![1.0, 3.0, 2.0, 3.0, 3.0, 4.0],
        )
        .unwrap();
        let (m, cov) = mean_and_covariance(&f);
        assert!((m[0] - 2.0).abs() < 1e-15 && (m[1] - 10.0 / 3.0).abs() < 1e-15);
        // Σ₀₀ = (1 + 0 + 1)/2 = 1; Σ₀₁ = (1/3 + 0 + 2/3)/2 = 1/2; Σ₁₁ = (1/9 + 1/9 + 4/9)/2 = 1/3.
        assert!((cov[(0, 0)] - 1.0).abs() < 1e-15);
        assert!((cov[(0, 1)] - 0.5).abs() < 1e-15 && (cov[(1, 0)] - 0.5).abs() < 1e-15);
        assert!((cov[(1, 1)] - 1.0 / 3.0).abs() < 1e-15);
        let s = band_std(&f, &m);
        assert!((s[0] - 1.0).abs() < 1e-15 && (s[1] - (1.0f64 / 3.0).sqrt()).abs() < 1e-15);
    }
}
