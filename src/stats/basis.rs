//! The principal basis of a covariance (docs/theory.md eqs. 3 and 8): Σ = E Λ Eᵀ, kept as the
//! eigenpairs whose eigenvalue is above [`RANK_TOLERANCE`] times the largest.
//!
//! Two ways to get it, both from faer (a maintained, pure-Rust linear-algebra crate):
//!
//! - [`DecompositionPath::Eigen`]: form the B×B covariance and take its symmetric
//!   eigendecomposition — O(B³), the only choice for a transformed covariance (log-normal model).
//! - [`DecompositionPath::ThinSvd`]: the thin SVD of the centred N×B data X_c = U S Vᵀ gives
//!   λⱼ = sⱼ²/(N−1) and eⱼ = vⱼ at O(N²B) — docs/theory.md eq. 8, taken when N − 1 < B.
//!
//! Both run with `Par::Seq`, so the basis does not depend on the number of threads, and every
//! vector gets the same sign convention (see `orient`), so the two
//! paths return the same basis up to round-off wherever the eigenvalues are distinct.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{self, ComputeEigenvectors};
use faer::linalg::svd::{self, ComputeSvdVectors};
use faer::{Mat, MatRef, Par};

use crate::error::{Error, Result};

/// Eigenvalues at or below this fraction of the largest count as zero: they are dropped from the
/// basis and do not count towards the effective rank (docs/theory.md §7).
pub const RANK_TOLERANCE: f64 = 1e-12;

/// How the basis was computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DecompositionPath {
    /// Thin SVD of the centred data matrix (rank-deficient fast path, O(N²B)).
    ThinSvd,
    /// Symmetric eigendecomposition of the B×B covariance (O(B³)).
    Eigen,
}

impl DecompositionPath {
    /// The path docs/theory.md §2 prescribes for N curves on B bands: the thin SVD when N − 1 < B.
    pub fn for_shape(n_curves: usize, n_bands: usize) -> Self {
        if n_curves.saturating_sub(1) < n_bands {
            DecompositionPath::ThinSvd
        } else {
            DecompositionPath::Eigen
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            DecompositionPath::ThinSvd => "thin SVD of the centred curves",
            DecompositionPath::Eigen => "eigendecomposition of the covariance",
        }
    }
}

/// The retained eigenpairs of a covariance, largest eigenvalue first.
#[derive(Debug, Clone)]
pub struct PrincipalBasis {
    /// λ₁ ≥ λ₂ ≥ … ≥ λ_r > RANK_TOLERANCE·λ₁.
    eigenvalues: Vec<f64>,
    /// r unit vectors of length B, row-major: `vectors[j*B..(j+1)*B]` is eⱼ.
    vectors: Vec<f64>,
    n_bands: usize,
    path: DecompositionPath,
    /// Sum of |λ| over the negative eigenvalues that were set to zero, divided by the sum of the
    /// positive ones. Round-off for a sample covariance; real for a transformed one.
    negative_mass: f64,
}

impl PrincipalBasis {
    /// (eq. 3) Basis of a symmetric B×B covariance (only its lower triangle is read).
    pub fn from_covariance(cov: MatRef<'_, f64>) -> Result<Self> {
        let n = cov.nrows();
        let par = Par::Seq;
        let mut s = faer::diag::Diag::<f64>::zeros(n);
        let mut u = Mat::<f64>::zeros(n, n);
        let req = evd::self_adjoint_evd_scratch::<f64>(
            n,
            ComputeEigenvectors::Yes,
            par,
            Default::default(),
        );
        evd::self_adjoint_evd(
            cov,
            s.as_mut(),
            Some(u.as_mut()),
            par,
            MemStack::new(&mut MemBuffer::new(req)),
            Default::default(),
        )
        .map_err(|e| {
            Error::invalid(format!(
                "the eigendecomposition of the {n}×{n} covariance did not converge ({e:?})"
            ))
        })?;
        // faer returns eigenvalues in nondecreasing order: walk them from the largest.
        let pairs = (0..n)
            .rev()
            .map(|j| (s[j], u.col(j).iter().copied().collect::<Vec<_>>()));
        Ok(Self::retain(pairs, n, DecompositionPath::Eigen))
    }

    /// Basis of the covariance X_cᵀX_c/(N−1) of the centred N×B matrix via its thin SVD:
    /// λⱼ = sⱼ²/(N−1), eⱼ = vⱼ (docs/theory.md eq. 8), without forming the B×B matrix.
    pub fn from_centred(centred: MatRef<'_, f64>) -> Result<Self> {
        let (n, b) = centred.shape();
        let k = n.min(b);
        let par = Par::Seq;
        let mut s = faer::diag::Diag::<f64>::zeros(k);
        let mut v = Mat::<f64>::zeros(b, k);
        let req = svd::svd_scratch::<f64>(
            n,
            b,
            ComputeSvdVectors::No,
            ComputeSvdVectors::Thin,
            par,
            Default::default(),
        );
        svd::svd(
            centred,
            s.as_mut(),
            None,
            Some(v.as_mut()),
            par,
            MemStack::new(&mut MemBuffer::new(req)),
            Default::default(),
        )
        .map_err(|e| {
            Error::invalid(format!(
                "the singular value decomposition of the {n}×{b} centred curves did not converge \
                 ({e:?})"
            ))
        })?;
        let denom = (n.max(2) - 1) as f64;
        // Singular values come in nonincreasing order.
        let pairs = (0..k).map(|j| (s[j] * s[j] / denom, v.col(j).iter().copied().collect()));
        Ok(Self::retain(pairs, b, DecompositionPath::ThinSvd))
    }

    /// Keep the eigenpairs above the tolerance (given largest first), fix signs, set round-off
    /// negatives to zero (docs/theory.md eq. 3).
    fn retain(
        pairs: impl Iterator<Item = (f64, Vec<f64>)>,
        n_bands: usize,
        path: DecompositionPath,
    ) -> Self {
        let pairs: Vec<(f64, Vec<f64>)> = pairs.collect();
        let largest = pairs.iter().map(|p| p.0).fold(0.0, f64::max);
        let positive: f64 = pairs.iter().map(|p| p.0.max(0.0)).sum();
        let negative: f64 = pairs.iter().map(|p| (-p.0).max(0.0)).sum();
        let mut eigenvalues = Vec::new();
        let mut vectors = Vec::new();
        for (lambda, mut e) in pairs {
            if !(largest > 0.0 && lambda > RANK_TOLERANCE * largest) {
                continue;
            }
            orient(&mut e);
            eigenvalues.push(lambda);
            vectors.extend_from_slice(&e);
        }
        PrincipalBasis {
            eigenvalues,
            vectors,
            n_bands,
            path,
            negative_mass: if positive > 0.0 {
                negative / positive
            } else {
                0.0
            },
        }
    }

    /// Retained eigenvalues λ₁ ≥ … ≥ λ_r.
    pub fn eigenvalues(&self) -> &[f64] {
        &self.eigenvalues
    }
    /// Effective rank r: the number of eigenvalues above [`RANK_TOLERANCE`] of the largest.
    pub fn rank(&self) -> usize {
        self.eigenvalues.len()
    }
    pub fn n_bands(&self) -> usize {
        self.n_bands
    }
    /// Unit eigenvector eⱼ (B values), j < rank.
    pub fn vector(&self, j: usize) -> &[f64] {
        &self.vectors[j * self.n_bands..(j + 1) * self.n_bands]
    }
    /// All retained vectors, row-major r×B.
    pub fn vectors(&self) -> &[f64] {
        &self.vectors
    }
    pub fn path(&self) -> DecompositionPath {
        self.path
    }
    /// Negative eigenvalue mass that was set to zero, relative to the positive mass.
    pub fn negative_mass(&self) -> f64 {
        self.negative_mass
    }

    /// The covariance the basis represents, E Λ Eᵀ (B×B), computed sequentially.
    pub fn covariance(&self) -> Mat<f64> {
        let (b, r) = (self.n_bands, self.rank());
        // L = E·√Λ (B×r), then L Lᵀ.
        let l = Mat::from_fn(b, r, |k, j| {
            self.eigenvalues[j].sqrt() * self.vectors[j * b + k]
        });
        let mut s = Mat::<f64>::zeros(b, b);
        faer::linalg::matmul::matmul(
            s.as_mut(),
            faer::Accum::Replace,
            l.as_ref(),
            l.transpose(),
            1.0,
            Par::Seq,
        );
        s
    }
}

/// Sign convention: the first entry whose magnitude exceeds half the largest is positive. (Not
/// "the largest entry": two nearly equal largest entries could swap places through round-off.)
fn orient(e: &mut [f64]) {
    let largest = e.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    if let Some(&first) = e.iter().find(|v| v.abs() > 0.5 * largest)
        && first < 0.0
    {
        e.iter_mut().for_each(|v| *v = -*v);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Σ = [[2, 1], [1, 2]] has eigenpairs 3 ↔ (1, 1)/√2 and 1 ↔ (1, −1)/√2 (sign convention:
    /// the first entry above half the largest magnitude is positive).
    #[test]
    fn hand_worked_eigenpairs() {
        let cov = Mat::from_fn(2, 2, |i, j| if i == j { 2.0 } else { 1.0 });
        let b = PrincipalBasis::from_covariance(cov.as_ref()).unwrap();
        assert_eq!(b.rank(), 2);
        assert!(
            (b.eigenvalues()[0] - 3.0).abs() < 1e-14 && (b.eigenvalues()[1] - 1.0).abs() < 1e-14
        );
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!((b.vector(0)[0] - h).abs() < 1e-14 && (b.vector(0)[1] - h).abs() < 1e-14);
        assert!((b.vector(1)[0] - h).abs() < 1e-14 && (b.vector(1)[1] + h).abs() < 1e-14);
    }

    /// Two curves (1, 0, 0) and (0, 1, 0): the centred rows are ±(0.5, −0.5, 0), so X_c has one
    /// singular value with s² = 4·0.25 = 1, i.e. λ = s²/(N−1) = 1 along (1, −1, 0)/√2: rank 1.
    #[test]
    fn thin_svd_of_two_curves_has_rank_one() {
        let xc = Mat::from_fn(2, 3, |k, b| {
            let s = if k == 0 { 0.5 } else { -0.5 };
            [s, -s, 0.0][b]
        });
        let b = PrincipalBasis::from_centred(xc.as_ref()).unwrap();
        assert_eq!(b.rank(), 1);
        assert_eq!(b.path(), DecompositionPath::ThinSvd);
        assert!((b.eigenvalues()[0] - 1.0).abs() < 1e-14);
        let h = std::f64::consts::FRAC_1_SQRT_2;
        assert!((b.vector(0)[0] - h).abs() < 1e-14 && (b.vector(0)[1] + h).abs() < 1e-14);
        assert!(b.vector(0)[2].abs() < 1e-14);
    }

    #[test]
    fn path_follows_spec() {
        assert_eq!(
            DecompositionPath::for_shape(20, 2151),
            DecompositionPath::ThinSvd
        );
        assert_eq!(
            DecompositionPath::for_shape(225, 224),
            DecompositionPath::Eigen
        );
        assert_eq!(
            DecompositionPath::for_shape(224, 224),
            DecompositionPath::ThinSvd
        );
    }
}
