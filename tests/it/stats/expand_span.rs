//! Issue 3, "done when": a class with 5 curves and more than 1500 bands (conifer needles, 1856
//! bands) expands through the thin SVD, and every unclipped synthetic curve lies in the affine
//! span of the 5 measured curves (relative residual below 1e-9). How long it takes is measured in
//! `benches/expand.rs`, not here.

use crate::support::expand::spectra;
use mottle::stats::{Clip, DecompositionPath, Expansion};

/// An orthonormal basis of the span of the centred measured curves, by modified Gram–Schmidt
/// applied twice (the textbook reference, independent of faer's SVD). Directions left with less
/// than 1e-10 of their norm are dependent and dropped (the centred curves sum to zero).
fn span_basis(rows: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mut basis: Vec<Vec<f64>> = Vec::new();
    for r in rows {
        let norm0 = r.iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut v = r.clone();
        for _ in 0..2 {
            for q in &basis {
                let d: f64 = v.iter().zip(q).map(|(a, b)| a * b).sum();
                v.iter_mut().zip(q).for_each(|(a, b)| *a -= d * b);
            }
        }
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 1e-10 * norm0 {
            basis.push(v.into_iter().map(|x| x / norm).collect());
        }
    }
    basis
}

#[test]
fn five_conifer_curves_stay_in_their_affine_span() {
    let measured = spectra("usgs_splib07/vegetation_conifer_needles.csv");
    assert_eq!(measured.n_curves(), 5);
    assert!(measured.n_bands() > 1500);
    let e = Expansion::from_family(&measured).unwrap();
    assert_eq!(e.path(), DecompositionPath::ThinSvd);
    assert_eq!(e.rank(), 4);

    let mean = e.mean().to_vec();
    let centred: Vec<Vec<f64>> = (0..5)
        .map(|i| {
            measured
                .curve(i)
                .iter()
                .zip(&mean)
                .map(|(x, m)| x - m)
                .collect()
        })
        .collect();
    let q = span_basis(&centred);
    assert_eq!(q.len(), 4);

    let residual = |x: &[f64]| {
        let mut d: Vec<f64> = x.iter().zip(&mean).map(|(a, m)| a - m).collect();
        for qv in &q {
            let c: f64 = d.iter().zip(qv).map(|(a, b)| a * b).sum();
            d.iter_mut().zip(qv).for_each(|(a, b)| *a -= c * b);
        }
        let r = d.iter().map(|v| v * v).sum::<f64>().sqrt();
        r / x.iter().map(|v| v * v).sum::<f64>().sqrt()
    };

    // Raw draws: all of them; clipped draws: those the clipping left alone.
    let raw = e.draw(2000, 8, Clip::None).unwrap();
    let clipped = e.draw(2000, 8, Clip::Zero).unwrap();
    let mut unclipped = 0;
    let mut worst = 0.0f64;
    for i in 0..raw.n_curves() {
        let r = residual(raw.curve(i));
        assert!(r < 1e-9, "raw curve {i}: relative residual {r:e}");
        worst = worst.max(r);
        if clipped.curve(i) == raw.curve(i) {
            unclipped += 1;
            assert!(residual(clipped.curve(i)) < 1e-9);
        }
    }
    eprintln!("largest relative residual {worst:e}; {unclipped} of 2000 clipped curves untouched");
    // Conifer needles are dark in places: some curves get clipped, but not all.
    assert!(unclipped > 100 && unclipped < 2000, "{unclipped}");
    // And the clipped curves that were touched are no longer in the span (clipping is not linear).
    let touched = (0..2000)
        .find(|&i| clipped.curve(i) != raw.curve(i))
        .unwrap();
    assert!(residual(clipped.curve(touched)) > 1e-6);
}
