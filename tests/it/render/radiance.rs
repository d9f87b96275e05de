//! `radiance.hdr/.bil` (docs/theory.md eq. 40–43): Planck's radiance of a blackbody, the
//! direct sun and the shadows on hand-worked scenes, and bad radiometric input refused before
//! anything is written. The comparison with an independent numpy evaluation of eq. 40 is
//! `tests/interop/check_radiance.py`.

use crate::support::render::*;
use mottle::scene::SolarSource;
use mottle::spectral::planck_radiance;

/// A one-curve CSV of constant `rho` on `lo..=hi` µm in 11 steps.
fn flat_curve(lo: f64, hi: f64, rho: f64) -> String {
    let mut s = String::from("wavelength_um,c0\n");
    for k in 0..=10 {
        s.push_str(&format!("{},{rho}\n", lo + (hi - lo) * k as f64 / 10.0));
    }
    s
}

const NADIR: &str = "[camera]\nkind = \"orthographic\"\ncentre = [3.0, 2.0]\ngsd = 1.0\n\
                     width = 6\nheight = 4\n\n[render]\nrays_per_pixel = 1\n\n";

const GROUND: &str = "[[object]]\nkind = \"plane\"\nmaterial = \"m\"\nsize = [40.0, 40.0]\n\n";

#[test]
fn a_blackbody_at_300_k_gives_plancks_radiance_at_10_um() {
    let d = Dir::new();
    d.write("black.csv", &flat_curve(9.0, 11.0, 0.0));
    let scene = format!(
        "[sensor]\nwavelengths = [10.0]\nfwhm = 0.001\n\n{NADIR}[radiometry]\n\n\
         [[material]]\nname = \"m\"\ncurves = \"black.csv\"\ntemperature = \"26.85C\"\n\n{GROUND}"
    );
    d.render(&scene, "out", 2).unwrap();
    let cube = envi(&d.path("out/radiance.hdr"));
    let units = cube.header.extra.iter().find(|(k, _)| k == "data units");
    assert_eq!(units.unwrap().1, "W m-2 sr-1 um-1");
    for v in &cube.data {
        assert!((*v as f64 / 9.9248 - 1.0).abs() < 1e-3, "{v}");
    }
}

#[test]
fn the_direct_sun_lights_what_the_shadow_rays_reach() {
    // A ground of ρ = 0.4 and, 2 m above it, a roof over x ∈ [3, 5]; the sun 45° from the zenith
    // in the east throws the roof's shadow on x ∈ [1, 3] of the ground. Bands without FWHM, no
    // atmosphere: lit ground = ρ·E_sun/d²·cos 45°/π + (1 − ρ)·B; shadow = (1 − ρ)·B.
    let d = Dir::new();
    d.write("g.csv", &flat_curve(0.4, 0.9, 0.4));
    let scene = format!(
        "[sensor]\nwavelengths = [0.45, 0.55, 0.8]\n\n{NADIR}\
         [illumination]\nsun_zenith = 45.0\nsun_azimuth = 90.0\n\n\
         [radiometry]\nearth_sun_distance = 0.99\n\n\
         [[material]]\nname = \"m\"\ncurves = \"g.csv\"\ntemperature = 1500.0\n\n{GROUND}\
         [[object]]\nkind = \"plane\"\nmaterial = \"m\"\nsize = [2.0, 40.0]\ntranslate = [4.0, 0.0, 2.0]\n"
    );
    d.render(&scene, "out", 2).unwrap();
    let cube = envi(&d.path("out/radiance.hdr"));
    let sun = SolarSource::E490.read().unwrap();
    for (b, w) in [0.45, 0.55, 0.8].into_iter().enumerate() {
        let emission = 0.6 * planck_radiance(w, 1500.0);
        let direct =
            0.4 * sun.at(w) / (0.99f64 * 0.99) * 45f64.to_radians().cos() / std::f64::consts::PI;
        for col in 0..6 {
            // Pixel col covers x ∈ [col, col + 1]: 0 lit, 1–2 shadow, 3–4 roof (lit), 5 lit.
            let want = if (1..=2).contains(&col) {
                emission
            } else {
                direct + emission
            };
            let got = cube.pixel(1, col)[b] as f64;
            assert!(
                (got / want - 1.0).abs() < 1e-6,
                "band {b} col {col}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn bad_radiometric_input_is_refused_before_anything_is_written() {
    let d = Dir::new();
    d.write("g.csv", &flat_curve(0.4, 0.9, 0.4));
    d.write(
        "atm.csv",
        "w,ts,tv,lp,es\n0.3,0.9,0.9,1,10\n0.6,0.9,0.9,1,10\n",
    );
    d.write(
        "neg.csv",
        "w,ts,tv,lp,es\n0.3,0.9,0.9,1,10\n1.0,0.9,0.9,-1,10\n",
    );
    d.write("sun.csv", "0.2 1000\n0.5 1500\n");
    let cases = [
        (
            "temperature = -5.0",
            "",
            "-5 K: expected a finite temperature above 0 K",
        ),
        (
            "temperature = nan",
            "",
            "NaN K: expected a finite temperature above 0 K",
        ),
        (
            "temperature = \"hot\"",
            "",
            "temperature \"hot\": expected kelvin",
        ),
        (
            "",
            "atmosphere = \"atm.csv\"",
            "atm.csv covers 0.3–0.6 µm, but the sensor bands need 0.4–0.9 µm",
        ),
        (
            "",
            "atmosphere = \"neg.csv\"",
            "neg.csv:3: path radiance (column 4) is -1: expected a finite path radiance ≥ 0",
        ),
        (
            "",
            "solar = \"sun.csv\"",
            "sun.csv covers 0.2–0.5 µm, but the sensor bands need 0.4–0.9 µm",
        ),
        (
            "",
            "date = \"1899-12-31\"",
            "the year 1899 is outside 1900–2100",
        ),
        (
            "",
            "date = \"2026-02-30\"",
            "expected a calendar date YYYY-MM-DD",
        ),
        (
            "",
            "date = \"2026-01-01\"\nearth_sun_distance = 1.0",
            "both `earth_sun_distance` and `date`",
        ),
    ];
    for (i, (material_key, radiometry_keys, message)) in cases.into_iter().enumerate() {
        let scene = format!(
            "{SENSOR}{NADIR}[radiometry]\n{radiometry_keys}\n\n\
             [[material]]\nname = \"m\"\ncurves = \"g.csv\"\n{material_key}\n\n{GROUND}"
        );
        let out = format!("out{i}");
        let e = d.render(&scene, &out, 1).unwrap_err().to_string();
        assert!(e.contains(message), "case {i}: {e}");
        assert!(!d.path(&out).exists(), "case {i}: {out} was created");
    }
}

#[test]
fn the_temperature_truth_is_each_pixels_material_temperature() {
    // a (300 K) over x ∈ [0, 3], b ("50C") over x ∈ [3, 6], and above x ∈ [5, 6] a material c
    // without temperature: its pixel is nodata.
    let d = Dir::new();
    d.write("g.csv", &flat_curve(0.4, 0.9, 0.4));
    let plane = |m: &str, x: f64, w: f64, z: f64| {
        format!(
            "[[object]]\nkind = \"plane\"\nmaterial = \"{m}\"\nsize = [{w}, 40.0]\n\
             translate = [{x}, 0.0, {z}]\n\n"
        )
    };
    let material =
        |m: &str, t: &str| format!("[[material]]\nname = \"{m}\"\ncurves = \"g.csv\"\n{t}\n\n");
    let scene = format!(
        "{SENSOR}{NADIR}[radiometry]\n\n{}{}{}{}{}{}",
        material("a", "temperature = 300.0"),
        material("b", "temperature = \"50C\""),
        material("c", ""),
        plane("a", 1.5, 3.0, 0.0),
        plane("b", 4.5, 3.0, 0.0),
        plane("c", 5.5, 1.0, 1.0),
    );
    d.render(&scene, "out", 2).unwrap();
    let t = envi(&d.path("out/temperature.hdr"));
    assert_eq!(t.header.band_names.as_deref().unwrap(), ["temperature (K)"]);
    for row in 0..4 {
        let got: Vec<f32> = (0..6).map(|c| t.pixel(row, c)[0]).collect();
        assert_eq!(
            got,
            [300.0, 300.0, 300.0, 323.15, 323.15, -9999.0],
            "row {row}"
        );
    }
    // Off with [truth] temperature = false; absent without any temperature.
    d.render(
        &format!("{scene}\n[truth]\ntemperature = false\n"),
        "off",
        1,
    )
    .unwrap();
    assert!(!d.path("off/temperature.img").exists());
}

/// With `[sensor] noise`, `radiance` is the sensor's cube and `radiance-ideal` the noise-free
/// one: the ideal cube equals the render without noise, and the difference has the asked NEdL.
#[test]
fn the_sensor_noise_applies_to_radiance_with_the_ideal_cube_beside_it() {
    let d = Dir::new();
    d.write("g.csv", &flat_curve(0.4, 0.9, 0.4));
    let body = "[camera]\nkind = \"orthographic\"\ncentre = [0.0, 0.0]\ngsd = 0.1\n\
                width = 200\nheight = 200\n\n[render]\nrays_per_pixel = 1\n\n\
                [illumination]\nsun_zenith = 30.0\nsun_azimuth = 90.0\n\n[radiometry]\n\n\
                [[material]]\nname = \"m\"\ncurves = \"g.csv\"\ntemperature = 300.0\n\n";
    let plain = format!("[sensor]\nwavelengths = [0.45, 0.55, 0.8]\n\n{body}{GROUND}");
    let noisy = format!(
        "[sensor]\nwavelengths = [0.45, 0.55, 0.8]\nnoise = {{ nedl = 0.5 }}\nnoise_seed = 4\n\n\
         {body}{GROUND}"
    );
    d.render(&plain, "plain", 2).unwrap();
    d.render(&noisy, "noisy", 2).unwrap();
    let reference = envi(&d.path("plain/radiance.hdr"));
    let ideal = envi(&d.path("noisy/radiance-ideal.hdr"));
    let sensed = envi(&d.path("noisy/radiance.hdr"));
    assert_eq!(ideal.data, reference.data);
    assert!(!d.path("plain/radiance-ideal.hdr").exists());
    let bands = 3;
    for q in 0..bands {
        let diff: Vec<f64> = sensed
            .data
            .iter()
            .zip(&ideal.data)
            .skip(q)
            .step_by(bands)
            .map(|(a, b)| *a as f64 - *b as f64)
            .collect();
        let n = diff.len() as f64;
        let mean = diff.iter().sum::<f64>() / n;
        let sd = (diff.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
        // 40 000 draws: the sample σ is within 2 % of the NEdL with overwhelming probability
        // (its relative standard error is 1/√(2n) = 0.35 %).
        assert!((sd / 0.5 - 1.0).abs() < 0.02, "band {q}: σ {sd}");
    }
}
