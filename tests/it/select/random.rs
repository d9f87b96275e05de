//! The uniform random choice of docs/theory.md eq. 17 (no texture): deterministic per (seed,
//! material, texel), uniform over the curves, independent between neighbours, seeds and materials;
//! and `mottle select --random` writes exactly that choice.

use crate::support::select::*;
use mottle::select::{random_curve, random_index_map};

/// Upper `1 − p` quantile of χ² with `df` degrees of freedom (Wilson–Hilferty), for z = 4.75
/// (p ≈ 1e-6).
fn chi2_bound(df: f64) -> f64 {
    let z = 4.75;
    let a = 2.0 / (9.0 * df);
    df * (1.0 - a + z * a.sqrt()).powi(3)
}

fn chi2(counts: &[u64], expected: f64) -> f64 {
    counts
        .iter()
        .map(|&c| (c as f64 - expected).powi(2) / expected)
        .sum()
}

#[test]
fn same_inputs_same_curve_and_the_map_is_the_per_texel_function() {
    let m = random_index_map(42, 3, 97, 31, 10);
    for row in 0..31 {
        for col in 0..97 {
            assert_eq!(
                m[row * 97 + col],
                random_curve(42, 3, col as u64, row as u64, 10)
            );
        }
    }
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    assert_eq!(one.install(|| random_index_map(42, 3, 97, 31, 10)), m);
    assert_eq!(random_curve(1, 2, 3, 4, 1), 0);
}

#[test]
fn choices_are_uniform_over_the_curves() {
    for n in [2u32, 7, 100] {
        let m = random_index_map(7, 0, 512, 512, n);
        let mut counts = vec![0u64; n as usize];
        m.iter().for_each(|&i| counts[i as usize] += 1);
        let x = chi2(&counts, m.len() as f64 / n as f64);
        assert!(
            x < chi2_bound(n as f64 - 1.0),
            "n = {n}: χ² = {x}, bound {}",
            chi2_bound(n as f64 - 1.0)
        );
    }
}

#[test]
fn neighbours_seeds_and_materials_are_independent() {
    let n = 10u32;
    let (w, h) = (512usize, 512usize);
    let m = random_index_map(11, 5, w, h, n);
    // Joint distribution of horizontal and vertical neighbour pairs: uniform over n² cells.
    for (dx, dy) in [(1usize, 0usize), (0, 1)] {
        let mut pairs = vec![0u64; (n * n) as usize];
        for y in 0..h - dy {
            for x in 0..w - dx {
                pairs[(m[y * w + x] * n + m[(y + dy) * w + x + dx]) as usize] += 1;
            }
        }
        let total = ((w - dx) * (h - dy)) as f64;
        let x = chi2(&pairs, total / (n * n) as f64);
        assert!(
            x < chi2_bound((n * n - 1) as f64),
            "neighbours ({dx},{dy}): χ² = {x}"
        );
    }
    // Another seed or another material agrees with this map on about 1/n of the texels:
    // binomial mean 26214, σ = 152; allow 6σ.
    for other in [
        random_index_map(12, 5, w, h, n),
        random_index_map(11, 6, w, h, n),
    ] {
        let same = m.iter().zip(&other).filter(|(a, b)| a == b).count() as f64;
        let (mean, sd) = (
            (w * h) as f64 / n as f64,
            ((w * h) as f64 * 0.1 * 0.9).sqrt(),
        );
        assert!(
            (same - mean).abs() < 6.0 * sd,
            "{same} texels agree, expected {mean} ± {sd}"
        );
    }
}

#[test]
fn cli_random_mode_writes_that_choice() {
    let dir = scratch();
    let fam_path = data("spectra/earthlib/bare_soil_santa_barbara.csv");
    let family = measured("spectra/earthlib/bare_soil_santa_barbara.csv");
    let cube = dir.path().join("r.bil");
    let idx = dir.path().join("r_idx.img");
    let o = mottle(
        &[
            "select",
            "--family",
            fam_path.to_str().unwrap(),
            "--random",
            "--size",
            "40x30",
            "--seed",
            "9",
            "--material-id",
            "4",
            "-o",
            cube.to_str().unwrap(),
            "--index-map",
            idx.to_str().unwrap(),
            "--json",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (
            j["mode"].as_str(),
            j["seed"].as_u64(),
            j["material_id"].as_u64()
        ),
        (Some("random"), Some(9), Some(4))
    );
    let expected = random_index_map(9, 4, 40, 30, 17);
    let got: Vec<u32> = read_u16(&idx).iter().map(|&v| v as u32).collect();
    assert_eq!(got, expected);
    let b = family.n_bands();
    let values = read_f32(&cube);
    for row in 0..30 {
        for col in 0..40 {
            let c = family.curve(expected[row * 40 + col] as usize);
            for k in 0..b {
                assert_eq!(values[(row * b + k) * 40 + col], c[k] as f32);
            }
        }
    }
    let counts: Vec<u64> = j["pixels_per_curve"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    for (i, &c) in counts.iter().enumerate() {
        assert_eq!(
            c as usize,
            expected.iter().filter(|&&e| e as usize == i).count()
        );
    }
}
