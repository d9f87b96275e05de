//! The quality report of docs/theory.md §7 (eqs. 27–28) for a curve family, optionally against
//! the measured curves it should reproduce: per-band mean error (max and RMS), relative Frobenius
//! error of the covariance, fraction of clipped values, effective rank, N and B.
//!
//! The covariance comparison forms a B×B difference only when that is the cheap way. With Â
//! (M×B) and A (N×B) the centred family and reference scaled by 1/√(M−1) and 1/√(N−1),
//! Σ_F = ÂᵀÂ and Σ_G = AᵀA. When B ≤ M the family's B×B Gram matrix is needed anyway (for the
//! effective rank), and the difference is taken directly. When B > M — a few hundred synthetic
//! curves on thousands of bands — it uses
//!
//! ```text
//! ‖Σ_F − Σ_G‖²_F = ‖ÂᵀÂ‖² − 2‖ÂAᵀ‖² + ‖AᵀA‖²
//! ```
//!
//! where each Gram norm is taken on the smaller of the two Gram matrices (‖XᵀX‖_F = ‖XXᵀ‖_F),
//! at O(M²B + N²B + MNB) instead of O((M + N)·B²). All products run with `Par::Seq`, so the
//! report does not depend on the thread count.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self, ComputeEigenvectors};
use faer::{Accum, Mat, MatRef, Par};

use super::basis::RANK_TOLERANCE;
use super::moments::{band_std, centred_matrix, mean_vector};
use crate::error::{Error, Result};
use crate::spectral::CurveFamily;

/// docs/theory.md §7 figures of one family.
#[derive(Debug, Clone, serde::Serialize)]
pub struct QualityReport {
    /// Number of curves N of the family.
    pub curves: usize,
    /// Number of bands B.
    pub bands: usize,
    /// Eigenvalues of the family's covariance above 1e-12 of the largest.
    pub effective_rank: usize,
    /// Fraction of values exactly 0 — what `--clip zero` (and `unit`) produce.
    pub zero_fraction: f64,
    /// Fraction of values exactly 1 — what `--clip unit` produces at the top.
    pub one_fraction: f64,
    /// Comparison with the measured curves, when given.
    pub against: Option<Comparison>,
}

/// How far a family's moments are from those of the measured curves.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Comparison {
    /// Number of measured curves.
    pub curves: usize,
    /// Effective rank of the measured covariance.
    pub effective_rank: usize,
    /// max_b |m̂_b − m_b| (reflectance).
    pub mean_error_max: f64,
    /// Wavelength (µm) of that largest mean error.
    pub mean_error_max_at_um: f64,
    /// √(mean_b (m̂_b − m_b)²).
    pub mean_error_rms: f64,
    /// max_b |m̂_b − m_b| / σ_b over bands with σ_b > 0 (σ of the measured curves).
    pub mean_error_max_sigma: f64,
    /// ‖Σ̂ − Σ‖_F / ‖Σ‖_F.
    pub covariance_relative_frobenius: f64,
}

impl QualityReport {
    /// Report on `family`, compared with `reference` (which must be on the same grid) if given.
    pub fn of(family: &CurveFamily, reference: Option<&CurveFamily>) -> Result<Self> {
        let m = family.n_curves();
        let values = family.values();
        let total = values.len().max(1) as f64;
        let zero_fraction = values.iter().filter(|&&v| v == 0.0).count() as f64 / total;
        let one_fraction = values.iter().filter(|&&v| v == 1.0).count() as f64 / total;

        let mean = mean_vector(family);
        let fam = scaled_centred(family, &mean);
        let fam_gram = smaller_gram(fam.as_ref());
        let effective_rank = rank_of_gram(fam_gram.as_ref())?;

        let against = match reference {
            None => None,
            Some(g) => {
                if g.wavelengths() != family.wavelengths() {
                    return Err(Error::invalid(format!(
                        "the measured curves ({}) are not on the family's grid ({}): resample them \
                         first",
                        g.wavelengths().describe(),
                        family.wavelengths().describe()
                    )));
                }
                if g.n_curves() < 2 {
                    return Err(Error::invalid(format!(
                        "comparing moments needs at least 2 measured curves, got {}",
                        g.n_curves()
                    )));
                }
                let g_mean = mean_vector(g);
                let g_std = band_std(g, &g_mean);
                let wl = family.wavelengths().as_slice();
                let (mut max, mut at, mut sq, mut max_sigma) = (0.0f64, wl[0], 0.0, 0.0f64);
                for b in 0..family.n_bands() {
                    let d = (mean[b] - g_mean[b]).abs();
                    sq += d * d;
                    if d > max {
                        max = d;
                        at = wl[b];
                    }
                    if g_std[b] > 0.0 {
                        max_sigma = max_sigma.max(d / g_std[b]);
                    }
                }
                let refm = scaled_centred(g, &g_mean);
                let ref_gram = smaller_gram(refm.as_ref());
                let rel = if family.n_bands() <= m {
                    // fam_gram is Σ_F (B×B); form Σ_G and subtract.
                    let sigma_g = gram_bxb(refm.as_ref());
                    let (mut d, mut nn) = (0.0, 0.0);
                    for j in 0..sigma_g.ncols() {
                        for i in 0..sigma_g.nrows() {
                            d += (fam_gram[(i, j)] - sigma_g[(i, j)]).powi(2);
                            nn += sigma_g[(i, j)].powi(2);
                        }
                    }
                    if nn > 0.0 {
                        (d / nn).sqrt()
                    } else {
                        f64::INFINITY
                    }
                } else {
                    let ff = frobenius_sq(fam_gram.as_ref());
                    let gg = frobenius_sq(ref_gram.as_ref());
                    let fg = cross_frobenius_sq(fam.as_ref(), refm.as_ref());
                    if gg > 0.0 {
                        ((ff - 2.0 * fg + gg).max(0.0) / gg).sqrt()
                    } else {
                        f64::INFINITY
                    }
                };
                Some(Comparison {
                    curves: g.n_curves(),
                    effective_rank: rank_of_gram(ref_gram.as_ref())?,
                    mean_error_max: max,
                    mean_error_max_at_um: at,
                    mean_error_rms: (sq / family.n_bands() as f64).sqrt(),
                    mean_error_max_sigma: max_sigma,
                    covariance_relative_frobenius: rel,
                })
            }
        };
        Ok(QualityReport {
            curves: m,
            bands: family.n_bands(),
            effective_rank,
            zero_fraction,
            one_fraction,
            against,
        })
    }

    /// Human-readable report, one figure a line.
    pub fn to_text(&self) -> String {
        let mut s = format!(
            "curves (N)            {}\nbands (B)             {}\neffective rank        {} \
             (covariance eigenvalues above 1e-12 of the largest)\nclipped at 0          {}\n\
             capped at 1           {}\n",
            self.curves,
            self.bands,
            self.effective_rank,
            percent(self.zero_fraction),
            percent(self.one_fraction)
        );
        if let Some(c) = &self.against {
            s.push_str(&format!(
                "measured curves       {} (effective rank {})\nmean error, max       {:.3e} at \
                 {} µm ({:.3} σ of the measured curves at most)\nmean error, RMS       {:.3e}\n\
                 covariance error      {:.4} (relative Frobenius norm)\n",
                c.curves,
                c.effective_rank,
                c.mean_error_max,
                c.mean_error_max_at_um,
                c.mean_error_max_sigma,
                c.mean_error_rms,
                c.covariance_relative_frobenius
            ));
        }
        s
    }
}

fn percent(f: f64) -> String {
    format!("{:.4} % of values", 100.0 * f)
}

/// Centred data scaled by 1/√(N−1), so that XᵀX is the covariance (eq. 2).
fn scaled_centred(family: &CurveFamily, mean: &[f64]) -> Mat<f64> {
    let mut x = centred_matrix(family, mean);
    let s = 1.0 / ((family.n_curves().max(2) - 1) as f64).sqrt();
    for j in 0..x.ncols() {
        for v in x.col_mut(j).iter_mut() {
            *v *= s;
        }
    }
    x
}

/// The smaller of XᵀX and XXᵀ: same non-zero eigenvalues and same Frobenius norm.
fn smaller_gram(x: MatRef<'_, f64>) -> Mat<f64> {
    let (n, b) = x.shape();
    let (lhs, rhs) = if b <= n {
        (x.transpose(), x)
    } else {
        (x, x.transpose())
    };
    let k = n.min(b);
    let mut g = Mat::<f64>::zeros(k, k);
    faer::linalg::matmul::matmul(g.as_mut(), Accum::Replace, lhs, rhs, 1.0, Par::Seq);
    g
}

/// XᵀX (B×B) whatever the shape.
fn gram_bxb(x: MatRef<'_, f64>) -> Mat<f64> {
    let b = x.ncols();
    let mut g = Mat::<f64>::zeros(b, b);
    faer::linalg::matmul::matmul(g.as_mut(), Accum::Replace, x.transpose(), x, 1.0, Par::Seq);
    g
}

/// ‖X Yᵀ‖²_F = ⟨XᵀX, YᵀY⟩.
fn cross_frobenius_sq(x: MatRef<'_, f64>, y: MatRef<'_, f64>) -> f64 {
    let mut p = Mat::<f64>::zeros(x.nrows(), y.nrows());
    faer::linalg::matmul::matmul(p.as_mut(), Accum::Replace, x, y.transpose(), 1.0, Par::Seq);
    frobenius_sq(p.as_ref())
}

fn frobenius_sq(a: MatRef<'_, f64>) -> f64 {
    let mut s = 0.0;
    for j in 0..a.ncols() {
        for v in a.col(j).iter() {
            s += v * v;
        }
    }
    s
}

/// Eigenvalues of a Gram matrix above [`RANK_TOLERANCE`] of the largest.
fn rank_of_gram(g: MatRef<'_, f64>) -> Result<usize> {
    let n = g.nrows();
    if n == 0 {
        return Ok(0);
    }
    let par = Par::Seq;
    let mut s = faer::diag::Diag::<f64>::zeros(n);
    let req =
        evd::self_adjoint_evd_scratch::<f64>(n, ComputeEigenvectors::No, par, Default::default());
    evd::self_adjoint_evd(
        g,
        s.as_mut(),
        None,
        par,
        MemStack::new(&mut MemBuffer::new(req)),
        Default::default(),
    )
    .map_err(|e| {
        Error::invalid(format!(
            "the {n}×{n} eigenvalue problem did not converge ({e:?})"
        ))
    })?;
    let largest = (0..n).map(|i| s[i]).fold(0.0, f64::max);
    Ok((0..n)
        .filter(|&i| largest > 0.0 && s[i] > RANK_TOLERANCE * largest)
        .count())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectral::Wavelengths;

    fn fam(values: Vec<f64>, n: usize) -> CurveFamily {
        let b = values.len() / n;
        let wl = Wavelengths::new((0..b).map(|k| 0.4 + 0.1 * k as f64).collect()).unwrap();
        CurveFamily::new(wl, (0..n).map(|i| format!("c{i}")).collect(), values).unwrap()
    }

    /// Hand-worked: reference (0,0),(2,2) has m = (1,1), Σ = [[2,2],[2,2]] (rank 1);
    /// family (0,1),(2,1) has m = (1,1), Σ̂ = [[2,0],[0,0]]. ‖Σ̂ − Σ‖ = ‖[[0,−2],[−2,−2]]‖ = √12,
    /// ‖Σ‖ = √16, so the relative error is √(12/16).
    #[test]
    fn hand_worked_comparison() {
        let g = fam(vec![0.0, 0.0, 2.0, 2.0], 2);
        let f = fam(vec![0.0, 1.0, 2.0, 1.0], 2);
        let r = QualityReport::of(&f, Some(&g)).unwrap();
        let c = r.against.unwrap();
        assert_eq!(c.mean_error_max, 0.0);
        assert!((c.covariance_relative_frobenius - (12.0f64 / 16.0).sqrt()).abs() < 1e-15);
        assert_eq!((r.effective_rank, c.effective_rank), (1, 1));
        assert_eq!(r.zero_fraction, 0.25);
    }

    /// Both ways of computing the error equal the explicit B×B difference written out here.
    #[test]
    fn factor_form_equals_explicit_difference() {
        use crate::stats::moments::mean_and_covariance;
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(5);
        // Wide (B > M: the Gram identity) and tall (B ≤ M: the direct difference).
        for &(m, n, b) in &[(7usize, 4usize, 30usize), (40, 25, 6), (5, 60, 12)] {
            let fv: Vec<f64> = (0..m * b).map(|_| rng.random::<f64>()).collect();
            let gv: Vec<f64> = (0..n * b).map(|_| rng.random::<f64>()).collect();
            let (f, g) = (fam(fv, m), fam(gv, n));
            let (_, cf) = mean_and_covariance(&f);
            let (_, cg) = mean_and_covariance(&g);
            let (mut d, mut nn) = (0.0, 0.0);
            for i in 0..b {
                for j in 0..b {
                    d += (cf[(i, j)] - cg[(i, j)]).powi(2);
                    nn += cg[(i, j)].powi(2);
                }
            }
            let want = (d / nn).sqrt();
            let got = QualityReport::of(&f, Some(&g)).unwrap().against.unwrap();
            assert!(
                (got.covariance_relative_frobenius - want).abs() < 1e-12 * want,
                "{m} {n} {b}"
            );
            assert_eq!(
                QualityReport::of(&f, None).unwrap().effective_rank,
                (m - 1).min(b)
            );
        }
    }
}
