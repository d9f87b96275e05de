//! The sensor noise's standard normals (docs/theory.md eq. 52, `mottle::render::normals`):
//! their moments, their distribution against Φ and their independence across bands, pixels and
//! seeds, on 10⁶ draws and more, every bound computed from the sample size; the AVX2 and the
//! portable builds bit for bit; a band's draw independent of how many bands are asked for.
//!
//! Each statistic is checked at 5 of its standard errors (a false alarm for a true normal
//! about once in 1.7·10⁶), the Kolmogorov–Smirnov distance at its α = 0.001 critical value.

use mottle::render::normals::{CounterNormals, Lanes};

const BANDS: usize = 199;
/// Pixels (col, row) of a 74 × 74 corner: 5476 · 199 = 1.09·10⁶ draws.
const SIDE: u32 = 74;

/// The draws of every pixel of the corner with `seed`, pixel after pixel (BANDS each).
fn draws(seed: u64) -> Vec<f32> {
    let n = CounterNormals::new(seed);
    let mut all = vec![0f32; (SIDE * SIDE) as usize * BANDS];
    for (i, px) in all.chunks_exact_mut(BANDS).enumerate() {
        n.fill(i as u32 % SIDE, i as u32 / SIDE, px);
    }
    all
}

#[test]
fn mean_variance_skewness_and_kurtosis_are_a_normals() {
    let z = draws(1);
    let n = z.len() as f64;
    assert!(n >= 1e6);
    let mean = z.iter().map(|&v| v as f64).sum::<f64>() / n;
    let moment = |k: i32| z.iter().map(|&v| (v as f64 - mean).powi(k)).sum::<f64>() / n;
    let (m2, m3, m4) = (moment(2), moment(3), moment(4));
    let skew = m3 / m2.powf(1.5);
    let kurt = m4 / (m2 * m2) - 3.0;
    // Standard errors of a normal sample's statistics: 1/√n, √(2/n), √(6/n), √(24/n).
    assert!(mean.abs() < 5.0 / n.sqrt(), "mean {mean}");
    assert!((m2 - 1.0).abs() < 5.0 * (2.0 / n).sqrt(), "variance {m2}");
    assert!(skew.abs() < 5.0 * (6.0 / n).sqrt(), "skewness {skew}");
    assert!(
        kurt.abs() < 5.0 * (24.0 / n).sqrt(),
        "excess kurtosis {kurt}"
    );
    // The tail ends at √(64 ln 2) σ (the smallest uniform, 2⁻³²).
    let max = z.iter().fold(0f32, |m, v| m.max(v.abs()));
    assert!(max <= 6.661, "|z| up to {max}");
}

/// Φ at the sorted `x`, by Simpson's rule from −12 (where Φ < 10⁻³²) along them.
fn normal_cdf_sorted(x: &[f64]) -> Vec<f64> {
    let pdf = |t: f64| (-0.5 * t * t).exp() / (2.0 * std::f64::consts::PI).sqrt();
    let simpson = |a: f64, b: f64, steps: usize| {
        let h = (b - a) / steps as f64;
        (0..steps)
            .map(|i| {
                let (l, r) = (a + i as f64 * h, a + (i + 1) as f64 * h);
                h / 6.0 * (pdf(l) + 4.0 * pdf(0.5 * (l + r)) + pdf(r))
            })
            .sum::<f64>()
    };
    let mut cdf = Vec::with_capacity(x.len());
    let mut f = simpson(-12.0, x[0], 100_000);
    cdf.push(f);
    for w in x.windows(2) {
        f += simpson(w[0], w[1], ((w[1] - w[0]) * 1e4).ceil().max(1.0) as usize);
        cdf.push(f);
    }
    cdf
}

#[test]
fn the_draws_pass_kolmogorov_smirnov_against_phi() {
    let mut z: Vec<f64> = draws(2).iter().map(|&v| v as f64).collect();
    z.sort_by(f64::total_cmp);
    let n = z.len() as f64;
    let cdf = normal_cdf_sorted(&z);
    // The reference Φ itself, read at the sorted draws nearest 0 and 1.96: ½ and 0.975 to 10⁻⁴.
    let near = |t: f64| z.partition_point(|&v| v < t);
    let (i0, i1) = (near(0.0), near(1.96));
    assert!((cdf[i0] - 0.5).abs() < 1e-4 && (cdf[i1] - 0.975).abs() < 1e-4);
    let d = cdf
        .iter()
        .enumerate()
        .map(|(i, &f)| (f - i as f64 / n).abs().max(((i + 1) as f64 / n - f).abs()))
        .fold(0.0, f64::max);
    // Critical value at α = 0.001: √(−½ ln(α/2)) / √n = 1.949 / √n.
    let critical = (-0.5 * (0.001f64 / 2.0).ln()).sqrt() / n.sqrt();
    assert!(d < critical, "KS distance {d} ≥ {critical}");
}

/// Pearson's correlation of the pairs.
fn correlation(pairs: impl Iterator<Item = (f32, f32)>) -> (f64, usize) {
    let (mut n, mut sx, mut sy, mut sxx, mut syy, mut sxy) = (0usize, 0.0, 0.0, 0.0, 0.0, 0.0);
    for (x, y) in pairs {
        let (x, y) = (x as f64, y as f64);
        n += 1;
        sx += x;
        sy += y;
        sxx += x * x;
        syy += y * y;
        sxy += x * y;
    }
    let nf = n as f64;
    let cov = sxy / nf - sx / nf * (sy / nf);
    let r = cov / ((sxx / nf - (sx / nf).powi(2)) * (syy / nf - (sy / nf).powi(2))).sqrt();
    (r, n)
}

/// |r| within 5 standard errors (1/√n) of zero.
fn uncorrelated(what: &str, (r, n): (f64, usize)) {
    assert!(n >= 500_000, "{what}: only {n} pairs");
    assert!(
        r.abs() < 5.0 / (n as f64).sqrt(),
        "{what}: r = {r} over {n} pairs"
    );
}

#[test]
fn adjacent_bands_pixels_and_seeds_are_uncorrelated() {
    let z = draws(3);
    let px = |i: usize| &z[i * BANDS..(i + 1) * BANDS];
    let pixels = (SIDE * SIDE) as usize;
    // Bands b and b + 1; and b and b + 8, the two normals of one Box–Muller pair, also in
    // their squares (a shared radius would correlate those).
    let bands =
        |lag: usize| (0..pixels).flat_map(move |i| (0..BANDS - lag).map(move |b| (i, b, b + lag)));
    uncorrelated(
        "bands b, b+1",
        correlation(bands(1).map(|(i, a, b)| (px(i)[a], px(i)[b]))),
    );
    let pairs = || {
        (0..pixels).flat_map(move |i| {
            (0..BANDS)
                .filter(|b| b % 16 < 8 && b + 8 < BANDS)
                .map(move |b| (i, b, b + 8))
        })
    };
    uncorrelated(
        "the pair's z1, z2",
        correlation(pairs().map(|(i, a, b)| (px(i)[a], px(i)[b]))),
    );
    uncorrelated(
        "the pair's z1², z2²",
        correlation(pairs().map(|(i, a, b)| (px(i)[a].powi(2), px(i)[b].powi(2)))),
    );
    // Pixels side by side and one above the other, band by band.
    let s = SIDE as usize;
    let right = (0..pixels).filter(|i| i % s + 1 < s).map(|i| (i, i + 1));
    let below = (0..pixels - s).map(|i| (i, i + s));
    for (what, neighbours) in [
        ("pixels (c, r), (c+1, r)", right.collect::<Vec<_>>()),
        ("pixels (c, r), (c, r+1)", below.collect::<Vec<_>>()),
    ] {
        let pairs = neighbours
            .iter()
            .flat_map(|&(i, j)| (0..BANDS).map(move |b| (px(i)[b], px(j)[b])));
        uncorrelated(what, correlation(pairs));
    }
    // Seeds 3 and 4, the same pixel and band.
    let next = draws(4);
    uncorrelated(
        "seeds 3, 4",
        correlation(z.iter().copied().zip(next.iter().copied())),
    );
}

#[test]
fn both_builds_give_the_same_bits_for_every_band_count() {
    let n = CounterNormals::new(5);
    let portable = n
        .with_lanes(Lanes::Portable)
        .expect("the portable build runs anywhere");
    let Some(avx2) = n.with_lanes(Lanes::Avx2) else {
        eprintln!("no AVX2 on this CPU: only the portable build runs");
        return;
    };
    assert_eq!(Lanes::detect(), Lanes::Avx2);
    for bands in [1, 7, 8, 15, 16, 17, 31, 33, 199, 224, 425] {
        let (mut a, mut b) = (vec![0f32; bands], vec![0f32; bands]);
        for (col, row) in [(0, 0), (1, 0), (0, 1), (511, 511), (4_000_000, 3)] {
            portable.fill(col, row, &mut a);
            avx2.fill(col, row, &mut b);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&b), "{bands} bands, pixel ({col}, {row})");
        }
    }
}

#[test]
fn a_bands_draw_does_not_depend_on_how_many_bands_follow() {
    let n = CounterNormals::new(6);
    let mut full = vec![0f32; BANDS];
    n.fill(17, 23, &mut full);
    for bands in 1..BANDS {
        let mut part = vec![0f32; bands];
        n.fill(17, 23, &mut part);
        assert_eq!(part, full[..bands], "{bands} bands");
    }
}
