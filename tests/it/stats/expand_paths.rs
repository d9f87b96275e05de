//! The rank-deficient fast path (thin SVD of the centred curves) and the eigendecomposition of
//! the covariance describe the same distribution (docs/theory.md §2): same eigenvalues, the same
//! covariance E Λ Eᵀ (equal to the sample covariance, eq. 2), and families drawn through either
//! path agree in mean and covariance within computed sampling bounds.

use crate::support::expand::{band_mean_std, spectra};
use mottle::spectral::CurveFamily;
use mottle::stats::{
    Clip, DecompositionPath, Expansion, ExpansionOptions, PathChoice, QualityReport,
};

/// The sample covariance (eq. 2) written out as the textbook double loop.
fn naive_covariance(f: &CurveFamily) -> Vec<Vec<f64>> {
    let (n, b) = (f.n_curves(), f.n_bands());
    let (mean, _) = band_mean_std(f);
    let mut c = vec![vec![0.0; b]; b];
    for i in 0..n {
        let x = f.curve(i);
        for p in 0..b {
            for q in 0..b {
                c[p][q] += (x[p] - mean[p]) * (x[q] - mean[q]) / (n - 1) as f64;
            }
        }
    }
    c
}

fn relative_difference(a: &faer::Mat<f64>, reference: &[Vec<f64>]) -> f64 {
    let (mut d, mut n) = (0.0, 0.0);
    for (p, row) in reference.iter().enumerate() {
        for (q, &r) in row.iter().enumerate() {
            d += (a[(p, q)] - r).powi(2);
            n += r * r;
        }
    }
    (d / n).sqrt()
}

fn build(f: &CurveFamily, path: DecompositionPath) -> Expansion {
    let opts = ExpansionOptions {
        path: PathChoice::Force(path),
        ..Default::default()
    };
    let e = Expansion::with_options(f, &opts).unwrap();
    assert_eq!(e.path(), path);
    e
}

fn paths_agree(measured: &CurveFamily, auto: DecompositionPath, expected_rank: usize) {
    assert_eq!(Expansion::from_family(measured).unwrap().path(), auto);
    let svd = build(measured, DecompositionPath::ThinSvd);
    let eig = build(measured, DecompositionPath::Eigen);

    // Same spectrum.
    assert_eq!(svd.rank(), expected_rank);
    assert_eq!(eig.rank(), expected_rank);
    let top = svd.eigenvalues()[0];
    for (a, b) in svd.eigenvalues().iter().zip(eig.eigenvalues()) {
        assert!((a - b).abs() < 1e-10 * top, "eigenvalues {a} vs {b}");
    }
    // Same covariance, and it is the sample covariance.
    let naive = naive_covariance(measured);
    for e in [&svd, &eig] {
        let d = relative_difference(&e.model_moments().1, &naive);
        assert!(
            d < 1e-10,
            "{:?}: E Λ Eᵀ differs from the sample covariance by {d:e}",
            e.path()
        );
    }

    // Families drawn through each path (independent seeds) agree within sampling bounds: the
    // difference of two independent means of M draws has standard error σ·√(2/M).
    const M: usize = 20_000;
    let a = svd.draw(M, 21, Clip::None).unwrap();
    let b = eig.draw(M, 22, Clip::None).unwrap();
    let (_, sd) = band_mean_std(measured);
    let (ma, _) = band_mean_std(&a);
    let (mb, _) = band_mean_std(&b);
    for k in 0..measured.n_bands() {
        let bound = 5.0 * sd[k] * (2.0 / M as f64).sqrt();
        assert!(
            (ma[k] - mb[k]).abs() < bound,
            "band {k}: means differ by {}",
            (ma[k] - mb[k]).abs()
        );
    }
    for fam in [&a, &b] {
        let q = QualityReport::of(fam, Some(measured))
            .unwrap()
            .against
            .unwrap();
        assert!(
            q.covariance_relative_frobenius < 0.05,
            "{}",
            q.covariance_relative_frobenius
        );
    }
    let between = QualityReport::of(&a, Some(&b)).unwrap().against.unwrap();
    assert!(between.covariance_relative_frobenius < 0.05);
}

/// 18 asphalt curves on 180 bands: N − 1 < B, rank 17, the thin SVD is the automatic choice.
#[test]
fn rank_deficient_class_same_distribution_on_both_paths() {
    paths_agree(
        &spectra("earthlib/built_asphalt.csv"),
        DecompositionPath::ThinSvd,
        17,
    );
}

/// 60 sidewalk curves on their first 40 bands: N − 1 ≥ B, full rank, the eigen path is automatic.
#[test]
fn full_rank_class_same_distribution_on_both_paths() {
    let f = spectra("earthlib/built_sidewalk.csv");
    let wl = f.wavelengths().as_slice();
    let f = f.restrict(wl[0], wl[39]).unwrap();
    assert_eq!(f.n_bands(), 40);
    paths_agree(&f, DecompositionPath::Eigen, 40);
}
