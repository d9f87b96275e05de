//! Sensor bands: Gaussian spectral-response resampling against a brute-force integral, its
//! limits (narrow bands → linear interpolation, flat curves stay flat), and its range checks.

use mottle::scene::{GAUSSIAN_HALF_WIDTH_FWHM, Sensor, gaussian_weights};
use mottle::spectral::{CurveFamily, Wavelengths};

/// The Gaussian-weighted mean of the piecewise-linear curve over centre ± 1.5 FWHM, by the
/// midpoint rule on 300 000 sub-intervals: the definition the weights implement.
fn reference(grid: &[f64], curve: &[f64], centre: f64, fwhm: f64) -> f64 {
    let sigma = fwhm / (2.0 * (2.0 * std::f64::consts::LN_2).sqrt());
    let (lo, hi) = (
        centre - GAUSSIAN_HALF_WIDTH_FWHM * fwhm,
        centre + GAUSSIAN_HALF_WIDTH_FWHM * fwhm,
    );
    let n = 300_000;
    let (mut num, mut den) = (0.0, 0.0);
    for k in 0..n {
        let x = lo + (hi - lo) * (k as f64 + 0.5) / n as f64;
        let j = grid.partition_point(|&g| g <= x).clamp(1, grid.len() - 1);
        let t = (x - grid[j - 1]) / (grid[j] - grid[j - 1]);
        let r = curve[j - 1] * (1.0 - t) + curve[j] * t;
        let g = (-0.5 * ((x - centre) / sigma).powi(2)).exp();
        num += g * r;
        den += g;
    }
    num / den
}

/// A wiggly curve on an uneven grid (spacing from 1 to 7 nm).
fn uneven_family() -> CurveFamily {
    let mut grid = vec![0.4];
    let mut k = 0;
    while *grid.last().unwrap() < 1.0 {
        k += 1;
        grid.push(grid.last().unwrap() + 0.001 * (1 + k % 7) as f64);
    }
    let a: Vec<f64> = grid
        .iter()
        .map(|w| 0.3 + 0.2 * (w * 37.0).sin() + 0.1 * (w * 91.0).cos())
        .collect();
    let b: Vec<f64> = grid
        .iter()
        .map(|w| if *w < 0.7 { 0.05 } else { 0.5 })
        .collect();
    let values = a.iter().chain(&b).copied().collect();
    CurveFamily::new(
        Wavelengths::new(grid).unwrap(),
        vec!["wiggle".into(), "edge".into()],
        values,
    )
    .unwrap()
}

#[test]
fn gaussian_resampling_equals_the_integral() {
    let fam = uneven_family();
    let grid = fam.wavelengths().as_slice().to_vec();
    let centres = vec![0.45, 0.5, 0.62, 0.7, 0.71, 0.9];
    let fwhm = vec![0.01, 0.003, 0.02, 0.01, 0.0015, 0.05];
    let sensor =
        Sensor::gaussian(Wavelengths::new(centres.clone()).unwrap(), fwhm.clone()).unwrap();
    let out = sensor.resample(&fam).unwrap();
    for i in 0..2 {
        for b in 0..centres.len() {
            let want = reference(&grid, fam.curve(i), centres[b], fwhm[b]);
            let got = out.curve(i)[b];
            assert!(
                (got - want).abs() < 1e-7,
                "curve {i} band {b}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn weights_are_normalised_and_local() {
    let fam = uneven_family();
    let w = gaussian_weights(fam.wavelengths(), 0.6, 0.01).unwrap();
    let total: f64 = w.iter().map(|p| p.1).sum();
    assert!((total - 1.0).abs() < 1e-12);
    let g = fam.wavelengths().as_slice();
    for &(j, wj) in &w {
        assert!(wj > 0.0);
        // Only grid points within one interval of the window contribute.
        assert!(
            g[j] > 0.6 - 0.015 - 0.008 && g[j] < 0.6 + 0.015 + 0.008,
            "{}",
            g[j]
        );
    }
}

#[test]
fn a_narrow_band_is_linear_interpolation() {
    let fam = uneven_family();
    let centres = Wavelengths::new(vec![0.5003, 0.7777]).unwrap();
    let gauss = Sensor::gaussian(centres.clone(), vec![1e-6, 1e-6])
        .unwrap()
        .resample(&fam)
        .unwrap();
    let linear = Sensor::linear(centres).resample(&fam).unwrap();
    for i in 0..2 {
        for b in 0..2 {
            assert!(
                (gauss.curve(i)[b] - linear.curve(i)[b]).abs() < 1e-6,
                "{} vs {}",
                gauss.curve(i)[b],
                linear.curve(i)[b]
            );
        }
    }
}

#[test]
fn a_flat_curve_stays_flat_on_a_coarse_grid() {
    // A 50 nm grid and a 10 nm band: nodes are subdivided, the value is exact.
    let grid = Wavelengths::new(vec![0.4, 0.45, 0.5, 0.55, 0.6]).unwrap();
    let fam = CurveFamily::new(grid, vec!["flat".into()], vec![0.42; 5]).unwrap();
    let out = Sensor::gaussian(Wavelengths::new(vec![0.47]).unwrap(), vec![0.01])
        .unwrap()
        .resample(&fam)
        .unwrap();
    assert!((out.curve(0)[0] - 0.42).abs() < 1e-12);
}

#[test]
fn out_of_range_bands_name_the_band_and_both_ranges() {
    let fam = uneven_family();
    let sensor =
        Sensor::gaussian(Wavelengths::new(vec![0.41, 0.5]).unwrap(), vec![0.01, 0.01]).unwrap();
    let e = sensor.resample(&fam).unwrap_err().to_string();
    assert!(
        e.contains("sensor band 1") && e.contains("needs 0.395–0.425 µm") && e.contains("0.4–1"),
        "{e}"
    );
    assert!(Sensor::gaussian(Wavelengths::new(vec![0.5]).unwrap(), vec![0.0]).is_err());
    assert!(Sensor::gaussian(Wavelengths::new(vec![0.5]).unwrap(), vec![0.01, 0.01]).is_err());
    assert_eq!(sensor.required_range(), (0.41 - 0.015, 0.5 + 0.015));
}

#[test]
fn real_spectra_through_an_aviris_like_sensor() {
    // USGS brick spectra (0.35–2.5 µm) onto 10 nm bands with 10 nm FWHM: every value is a
    // weighted mean, so it lies within the curve's own min/max over the band's window.
    let file =
        mottle::io::curves::read_curves("data/spectra/usgs_splib07/brick.csv", &Default::default())
            .unwrap();
    let fam = file.family;
    let centres: Vec<f64> = (0..200).map(|k| 0.40 + 0.01 * k as f64).collect();
    let sensor =
        Sensor::gaussian(Wavelengths::new(centres.clone()).unwrap(), vec![0.01; 200]).unwrap();
    let out = sensor.resample(&fam).unwrap();
    let g = fam.wavelengths();
    for i in 0..fam.n_curves() {
        for (b, &c) in centres.iter().enumerate() {
            let r = g.indices_within(c - 0.016, c + 0.016);
            let window = &fam.curve(i)[r.start.saturating_sub(1)..(r.end + 1).min(g.len())];
            let lo = window.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = window.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let v = out.curve(i)[b];
            assert!(
                v >= lo - 1e-12 && v <= hi + 1e-12,
                "curve {i} band {b}: {v} not in [{lo}, {hi}]"
            );
        }
    }
}
