//! The sensor stage in renders (`[sensor] psf`, `noise`, `quantise`; docs/render.md "The
//! sensor"): the noise has the asked standard deviation per band, the render's PSF equals a
//! naive convolution of the ideal cube, bytes do not depend on threads or windows, DN are the
//! rounded ideal values, and bad settings fail with one message and no output.

use std::process::Command;

use mottle::io::envi::DataType;
use mottle::render::{RenderOptions, Window, render_scene};
use mottle::scene::Scene;

use crate::support::render::*;

/// A flat material (0.2 + 0.3·λ) on a `size`-metre plane seen by a `w × h` orthographic
/// camera of 1 m pixels, one ray a pixel, with `sensor` appended to `[sensor]`.
fn scene(w: u32, h: u32, size: f64, sensor: &str) -> String {
    format!(
        "{SENSOR}{sensor}\n[camera]\nkind = \"orthographic\"\ncentre = [0.0, 0.0]\ngsd = 1.0\n\
         width = {w}\nheight = {h}\n\n[render]\nrays_per_pixel = 1\nseed = 3\n\n\
         [[material]]\nname = \"ground\"\ncurves = \"ground.csv\"\n\n\
         [[object]]\nkind = \"plane\"\nsize = [{size}, {size}]\nmaterial = \"ground\"\n"
    )
}

fn setup() -> Dir {
    let d = Dir::new();
    d.write("ground.csv", &family_csv(1, |_, w| 0.2 + 0.3 * w));
    d
}

/// Per band: the standard deviation of `a − b` over the pixels with data.
fn std_of_difference(a: &[f32], b: &[f32], bands: usize) -> Vec<f64> {
    (0..bands)
        .map(|q| {
            let d: Vec<f64> = a
                .iter()
                .zip(b)
                .skip(q)
                .step_by(bands)
                .map(|(x, y)| *x as f64 - *y as f64)
                .collect();
            let n = d.len() as f64;
            let mean = d.iter().sum::<f64>() / n;
            (d.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
        })
        .collect()
}

#[test]
fn the_noise_has_the_asked_nedl_in_every_band() {
    let d = setup();
    // A table that varies across the bands (interpolated at the centres), and one value.
    d.write(
        "noise.csv",
        "wavelength_nm,nedl\n390,0.01\n650,0.035\n910,0.061\n",
    );
    for (noise, want) in [
        ("noise = { nedl = 0.05 }", None),
        ("noise = { table = \"noise.csv\" }", Some(())),
    ] {
        let text = scene(512, 512, 600.0, &format!("{noise}\nnoise_seed = 11\n"));
        d.render(&text, "out", 2).unwrap();
        let noisy = envi(&d.path("out/reflectance.bil"));
        let ideal = envi(&d.path("out/reflectance-ideal.bil"));
        let bands = ideal.header.bands;
        let wl = ideal.header.wavelength.clone().unwrap();
        assert_eq!(noisy.data.len(), 512 * 512 * bands);
        let stds = std_of_difference(&noisy.data, &ideal.data, bands);
        for (q, s) in stds.iter().enumerate() {
            let nedl = match want {
                None => 0.05,
                // Linear between the table's rows (µm).
                Some(()) if wl[q] <= 0.65 => 0.01 + (wl[q] - 0.39) / 0.26 * 0.025,
                Some(()) => 0.035 + (wl[q] - 0.65) / 0.26 * 0.026,
            };
            assert!(
                (s / nedl - 1.0).abs() < 0.02,
                "{noise}: band {q}: σ {s} vs NEdL {nedl}"
            );
        }
        std::fs::remove_dir_all(d.path("out")).unwrap();
    }
}

#[test]
fn snr_noise_scales_with_the_signal() {
    let d = setup();
    let text = scene(256, 256, 600.0, "noise = { snr = 50 }\n");
    d.render(&text, "out", 2).unwrap();
    let noisy = envi(&d.path("out/reflectance.bil"));
    let ideal = envi(&d.path("out/reflectance-ideal.bil"));
    let b = ideal.header.bands;
    let rel: Vec<f32> = noisy
        .data
        .iter()
        .zip(&ideal.data)
        .map(|(n, i)| n / i)
        .collect();
    let ones = vec![1.0f32; rel.len()];
    for (q, s) in std_of_difference(&rel, &ones, b).iter().enumerate() {
        assert!((s * 50.0 - 1.0).abs() < 0.03, "band {q}: σ/signal {s}");
    }
}

/// The files of a render folder, sorted, without `report.json`.
fn files(dir: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut names = files_in(dir);
    names.retain(|n| n != "report.json");
    names.sort();
    names
        .into_iter()
        .map(|n| {
            let bytes = std::fs::read(dir.join(&n)).unwrap();
            (n, bytes)
        })
        .collect()
}

#[test]
fn the_sensed_cubes_are_the_same_bytes_on_one_and_two_threads() {
    let d = setup();
    // A plane smaller than the image (a nodata border), a sun (the shaded cube too), taller
    // than one strip of rows.
    let text = scene(
        70,
        300,
        50.0,
        "psf = { fwhm = 2.0 }\nnoise = { nedl = 0.01 }\n",
    ) + "[illumination]\nsun_zenith = 30.0\nsun_azimuth = 120.0\n";
    d.render(&text, "one", 1).unwrap();
    d.render(&text, "two", 2).unwrap();
    let (a, b) = (files(&d.path("one")), files(&d.path("two")));
    let names: Vec<&str> = a.iter().map(|(n, _)| n.as_str()).collect();
    for f in [
        "reflectance.bil",
        "reflectance-ideal.bil",
        "shaded.bil",
        "shaded-ideal.hdr",
    ] {
        assert!(names.contains(&f), "{f} not in {names:?}");
    }
    assert_eq!(a, b);
}

#[test]
fn a_windows_noise_is_that_of_the_full_image() {
    let d = setup();
    let text = scene(40, 40, 30.0, "noise = { nedl = 0.02 }\n");
    d.write("scene.toml", &text);
    let scene = Scene::load(d.path("scene.toml")).unwrap();
    let render = |out: &str, window: Option<Window>| {
        render_scene(
            &scene,
            &RenderOptions {
                out_dir: d.path(out),
                threads: Some(2),
                window,
                ..Default::default()
            },
            &mut |_, _| {},
        )
        .unwrap();
        envi(&d.path(&format!("{out}/reflectance.bil")))
    };
    let full = render("full", None);
    let win = Window {
        col: 7,
        row: 11,
        width: 20,
        height: 17,
    };
    let part = render("part", Some(win));
    for r in 0..17 {
        for c in 0..20 {
            assert_eq!(part.pixel(r, c), full.pixel(r + 11, c + 7), "({c}, {r})");
        }
    }
}

#[test]
fn the_rendered_psf_is_the_naive_convolution_of_the_ideal_cube() {
    let d = setup();
    // A material map would make edges inside; the plane's own edge (nodata beyond) will do,
    // with a kernel image that is not symmetric.
    d.write_png("psf.png", 3, 3, &[0, 10, 0, 20, 80, 40, 0, 30, 0]);
    let text = scene(60, 290, 40.0, "psf = { kernel = \"psf.png\" }\n");
    d.render(&text, "out", 2).unwrap();
    let sensed = envi(&d.path("out/reflectance.bil"));
    let ideal = envi(&d.path("out/reflectance-ideal.bil"));
    let (w, h, b) = (60usize, 290usize, ideal.header.bands);
    let nodata = -9999.0f32;
    let k = [0.0, 10.0, 0.0, 20.0, 80.0, 40.0, 0.0, 30.0, 0.0];
    let mut seen_edge = false;
    for r in 0..h {
        for c in 0..w {
            let own = ideal.pixel(r, c);
            if own[0] == nodata {
                assert_eq!(sensed.pixel(r, c), own, "nodata stays nodata");
                continue;
            }
            let mut acc = vec![0.0f64; b];
            let mut sum = 0.0;
            for j in 0..3i64 {
                for i in 0..3i64 {
                    let (sr, sc) = (r as i64 - (j - 1), c as i64 - (i - 1));
                    if sr < 0 || sc < 0 || sr >= h as i64 || sc >= w as i64 {
                        continue;
                    }
                    let v = ideal.pixel(sr as usize, sc as usize);
                    if v[0] == nodata {
                        seen_edge = true;
                        continue;
                    }
                    let wt = k[(j * 3 + i) as usize] / 180.0;
                    sum += wt;
                    for (a, v) in acc.iter_mut().zip(v) {
                        *a += wt * *v as f64;
                    }
                }
            }
            for (q, (a, got)) in acc.iter().zip(sensed.pixel(r, c)).enumerate() {
                let (want, got) = (a / sum, *got as f64);
                assert!(
                    (got - want).abs() < 1e-6,
                    "({c}, {r}) band {q}: {got} vs {want}"
                );
            }
        }
    }
    assert!(seen_edge, "the scene has a nodata edge");
}

#[test]
fn quantised_dn_are_the_rounded_ideal_values() {
    let d = setup();
    let text = scene(
        20,
        20,
        12.0,
        "quantise = { gain = 4000.0, offset = 100.0 }\n",
    );
    d.render(&text, "out", 2).unwrap();
    let dn = envi(&d.path("out/reflectance.bil"));
    let ideal = envi(&d.path("out/reflectance-ideal.bil"));
    assert_eq!(dn.header.data_type, DataType::U16);
    assert_eq!(dn.header.data_ignore_value, Some(65535.0));
    let hdr = std::fs::read_to_string(d.path("out/reflectance.hdr")).unwrap();
    assert!(hdr.contains("data gain values = {0.00025, "), "{hdr}");
    assert!(hdr.contains("data offset values = {-0.025, "), "{hdr}");
    let mut nodata = 0;
    for (q, i) in dn.data.iter().zip(&ideal.data) {
        if *i == -9999.0 {
            assert_eq!(*q, 65535.0);
            nodata += 1;
        } else {
            assert_eq!(*q as f64, (4000.0 * *i as f64 + 100.0).round());
        }
    }
    assert!(nodata > 0 && nodata < dn.data.len());
}

#[test]
fn without_a_sensor_stage_no_ideal_cube_is_written() {
    let d = setup();
    d.render(&scene(8, 8, 20.0, ""), "out", 1).unwrap();
    let names = files_in(&d.path("out"));
    assert!(names.contains(&"reflectance.bil".to_string()));
    assert!(!names.iter().any(|n| n.contains("ideal")), "{names:?}");
}

#[test]
fn bad_sensor_settings_fail_with_one_message_and_write_nothing() {
    let d = setup();
    d.write("noise.csv", "wavelength_um,nedl\n0.45,0.01\n0.95,0.02\n");
    d.write("bad.csv", "wavelength_um,nedl\n0.35,0.01\n0.95,-0.02\n");
    d.write_png("empty.png", 3, 3, &[0; 9]);
    d.write_png("even.png", 2, 3, &[1; 6]);
    let cases: &[(&str, &[&str])] = &[
        ("noise = { snr = 0 }", &["[sensor] noise", "snr = 0", "> 0"]),
        ("noise = { snr = -5 }", &["snr = -5"]),
        // Positive, but 1/SNR overflows the f32 the noise uses.
        ("noise = { snr = 1e-40 }", &["snr = 0.0000", "> 0"]),
        ("noise = { nedl = -0.1 }", &["nedl = -0.1", "≥ 0"]),
        ("noise = { nedl = nan }", &["nedl = NaN", "finite"]),
        (
            "noise = { nedl = 0.1, snr = 5 }",
            &["exactly one of `nedl`"],
        ),
        (
            "noise = { table = \"noise.csv\" }",
            &["noise.csv", "covers 0.45–0.95 µm", "bands span 0.4–0.9 µm"],
        ),
        (
            "noise = { table = \"bad.csv\" }",
            &["bad.csv", "NEdL -0.02"],
        ),
        ("psf = { fwhm = 0 }", &["psf fwhm = 0", "> 0"]),
        (
            "psf = { fwhm = 9 }",
            &["PSF", "spans 33×33 pixels", "wider than the 12×8 image"],
        ),
        ("psf = { kernel = \"empty.png\" }", &["empty.png", "empty"]),
        (
            "psf = { kernel = \"even.png\" }",
            &["even.png", "odd width and height"],
        ),
        ("psf = { kernel = \"none.png\" }", &["none.png"]),
        ("quantise = { gain = 0 }", &["quantise", "gain > 0"]),
    ];
    for (setting, needles) in cases {
        d.write("scene.toml", &scene(12, 8, 20.0, setting));
        let out = Command::new(env!("CARGO_BIN_EXE_mottle"))
            .arg("render")
            .arg(d.path("scene.toml"))
            .arg("-o")
            .arg(d.path("out"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{setting}: {err}");
        assert_eq!(err.matches("error:").count(), 1, "{setting}: {err}");
        for n in *needles {
            assert!(err.contains(n), "{setting}: '{n}' not in {err}");
        }
        assert!(
            !d.path("out").exists(),
            "{setting}: an output folder was made"
        );
    }
}
