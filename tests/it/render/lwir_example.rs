//! The thermal-infrared example of docs/radiometry.md renders as the page says: its scene and its
//! temperature-map variant are taken from the page's TOML blocks, rendered, and checked against
//! Planck's law with the `.ems` files' emissivities (docs/theory.md eq. 40 at night: L = ε·B(λ, T))
//! and against the figures the page prints.

use std::path::Path;

use crate::support::render::*;
use mottle::io::curves::{ReadOptions, read_curves};

/// The TOML blocks of the page's section "A thermal-infrared example".
fn example_blocks() -> Vec<String> {
    let doc = std::fs::read_to_string("docs/radiometry.md").unwrap();
    let start = doc
        .find("## A thermal-infrared example")
        .expect("the section");
    let section = &doc[start..];
    let section = &section[..section[3..].find("\n## ").map_or(section.len(), |e| e + 3)];
    section
        .split("```toml\n")
        .skip(1)
        .map(|b| b[..b.find("```").unwrap()].to_string())
        .collect()
}

/// Planck's law in W m⁻² sr⁻¹ µm⁻¹ at `um` µm and `t` K, written out here (CODATA constants).
fn planck(um: f64, t: f64) -> f64 {
    let (h, c, k) = (6.626_070_15e-34, 299_792_458.0, 1.380_649e-23);
    let l = um * 1e-6;
    2.0 * h * c * c / l.powi(5) / ((h * c / (l * k * t)).exp() - 1.0) * 1e-6
}

/// The emissivity of the first curve of a DIRSIG `.ems` file at `um`, linearly interpolated
/// (mottle reads the file as reflectance 1 − ε).
fn emissivity(file: &str, um: f64) -> f64 {
    let f = read_curves(file, &ReadOptions::default()).unwrap().family;
    let w = f.wavelengths().as_slice();
    let r = f.curve(0);
    let k = w.partition_point(|&x| x <= um);
    let a = (um - w[k - 1]) / (w[k] - w[k - 1]);
    1.0 - (r[k - 1] + a * (r[k] - r[k - 1]))
}

/// A value the page prints with two decimals, after `marker` (e.g. "water pixels read ").
fn printed(marker: &str) -> f64 {
    let doc = std::fs::read_to_string("docs/radiometry.md").unwrap();
    let at = doc
        .find(marker)
        .unwrap_or_else(|| panic!("{marker:?} in the page"))
        + marker.len();
    let num: String = doc[at..]
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == '.')
        .collect();
    num.parse().unwrap()
}

#[test]
fn the_thermal_infrared_example_renders_as_documented() {
    let blocks = example_blocks();
    assert_eq!(blocks.len(), 2, "the scene and its temperature map");
    let root = std::env::current_dir().unwrap();
    let d = Dir::new();
    // The page's paths are relative to the repository's root folder; the scene is written
    // elsewhere, so they are made absolute.
    let data = format!("\"{}/data/", root.display());
    let scene = blocks[0].replace("\"data/", &data);
    d.render(&scene, "night", 2).unwrap();
    let cube = envi(&d.path("night/radiance.hdr"));
    let truth = envi(&d.path("night/temperature.hdr"));
    let band = 40; // 8.0 + 40 × 0.05 = 10.0 µm
    let w = &cube.header.wavelength.as_ref().unwrap()[band];
    assert!((w - 10.0).abs() < 1e-9, "{w}");
    let (width, height) = (64, 32);
    let mut sums = [0.0f64; 2];
    for row in 0..height {
        for col in 0..width {
            let field = col >= width / 2;
            let t = if field { 295.15 } else { 288.15 };
            assert_eq!(truth.pixel(row, col), &[t as f32], "({col}, {row})");
            sums[field as usize] += cube.pixel(row, col)[band] as f64;
        }
    }
    let n = (width * height / 2) as f64;
    let (water, field) = (sums[0] / n, sums[1] / n);
    for (what, got, file, t, marker) in [
        (
            "water",
            water,
            "data/dirsig/muddy_water.ems",
            288.15,
            "water pixels read ",
        ),
        (
            "field",
            field,
            "data/dirsig/grass_dirt.ems",
            295.15,
            "and the field ",
        ),
    ] {
        let want = emissivity(file, 10.0) * planck(10.0, t);
        assert!(
            (got / want - 1.0).abs() < 0.01,
            "{what}: {got} W m⁻² sr⁻¹ µm⁻¹ at 10 µm, ε·B = {want}"
        );
        let page = printed(marker);
        assert!(
            (got - page).abs() <= 0.005,
            "{what}: renders {got:.4}, the page says {page}"
        );
    }

    // The variant: the page's temperature map over the field, a float32 image of 32 × 32 texels
    // at 1 m, 22 °C on its left half and 30 °C on its right.
    let values: Vec<f32> = (0..32 * 32)
        .map(|i| if i % 32 < 16 { 22.0 } else { 30.0 })
        .collect();
    let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
    std::fs::write(d.path("field_temperature.img"), bytes).unwrap();
    d.write(
        "field_temperature.hdr",
        "ENVI\nsamples = 32\nlines = 32\nbands = 1\nheader offset = 0\n\
         file type = ENVI Standard\ndata type = 4\ninterleave = bsq\nbyte order = 0\n",
    );
    assert!(Path::new(&d.path("field_temperature.hdr")).exists());
    d.render(&format!("{scene}\n{}", blocks[1]), "mapped", 2)
        .unwrap();
    let cube = envi(&d.path("mapped/radiance.hdr"));
    let truth = envi(&d.path("mapped/temperature.hdr"));
    let eps = emissivity("data/dirsig/grass_dirt.ems", 10.0);
    for row in 0..height {
        for col in 0..width {
            let t = match col {
                c if c < width / 2 => 288.15,
                c if c < 3 * width / 4 => 295.15,
                _ => 303.15,
            };
            assert_eq!(truth.pixel(row, col), &[t as f32], "({col}, {row})");
            if col >= 3 * width / 4 {
                let got = cube.pixel(row, col)[band] as f64;
                let want = eps * planck(10.0, t);
                assert!(
                    (got / want - 1.0).abs() < 0.01,
                    "({col}, {row}): {got} vs {want}"
                );
            }
        }
    }
}
