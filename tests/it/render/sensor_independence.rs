//! The curve a texture map chooses does not depend on the sensor: expansion and the bandpass
//! means run on the material's curves at their own measured resolution, and the sensor samples
//! only the chosen curve. For each sensor — the family's own grid, a coarse regular grid, a
//! sparse list, Gaussian bands with a FWHM, and bands none of which lies in the texture's
//! bandpass — the rendered `curve-index` equals `mottle select --index-map` on the family
//! `mottle expand` writes with the same seed, pixel for pixel, and every pixel's spectrum is the
//! chosen curve as the sensor sees it.

use std::path::Path;
use std::process::Command;

use crate::support::render::*;
use mottle::io::curves::{ReadOptions, read_curves};
use mottle::scene::Scene;

/// Camera size: the upper-left `W × H` texels of the 512 × 512 texture, one pixel per texel.
const W: u32 = 96;
const H: u32 = 64;
const SOIL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/data/spectra/earthlib/bare_soil_santa_barbara.csv"
);
const TEXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/textures/grass.png");
const COUNT: usize = 100;
const SEED: u64 = 7;

fn mottle(args: &[&str], dir: &Path) {
    let out = Command::new(env!("CARGO_BIN_EXE_mottle"))
        .current_dir(dir)
        .arg("-q")
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "mottle {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Render the soil class (17 measured curves expanded to 100) under a texture map with
/// bandpass 0.60–0.70 µm through the `[sensor]` section `sensor`, and compare with `mottle
/// select` on the family `mottle expand` draws with the same seed.
fn check(sensor: &str) {
    let d = Dir::new();
    std::fs::copy(SOIL, d.path("soil.csv")).unwrap();
    std::fs::copy(TEXTURE, d.path("grass.png")).unwrap();
    let scene = format!(
        r#"{sensor}
[camera]
kind = "orthographic"
centre = [{cx}, {cy}]
gsd = 1.0
width = {W}
height = {H}

[render]
rays_per_pixel = 2

[[material]]
name = "soil"
curves = "soil.csv"
expand = {COUNT}
expand_seed = {SEED}
maps = ["texture"]

[[map]]
name = "texture"
type = "texture"
projector = {{ type = "drape", insert = [0.0, 512.0], gsd = 1.0 }}
bands = [{{ image = "grass.png", bandpass = [0.60, 0.70] }}]

[[object]]
kind = "plane"
size = [512.0, 512.0]
translate = [256.0, 256.0, 0.0]
material = "soil"
"#,
        cx = W as f64 / 2.0,
        cy = 512.0 - H as f64 / 2.0,
    );
    d.render(&scene, "out", 2).unwrap();

    let seed = SEED.to_string();
    let count = COUNT.to_string();
    mottle(
        &[
            "expand",
            "soil.csv",
            "-o",
            "family.csv",
            "--count",
            &count,
            "--seed",
            &seed,
            "--full-precision",
        ],
        d.0.path(),
    );
    mottle(
        &[
            "select",
            "--family",
            "family.csv",
            "--texture",
            "grass.png",
            "--bandpass",
            "0.6:0.7",
            "-o",
            "sel.bil",
            "--index-map",
            "sel_idx.hdr",
        ],
        d.0.path(),
    );
    let selected = envi(&d.path("sel_idx.hdr"));
    let rendered = envi(&d.path("out/curve-index.hdr"));
    let reflectance = envi(&d.path("out/reflectance.hdr"));
    let sensor = Scene::load(d.path("scene.toml")).unwrap().sensor;
    let family = read_curves(d.path("family.csv"), &ReadOptions::default())
        .unwrap()
        .family;
    let seen = sensor.resample(&family).unwrap();
    let (w, h) = (W as usize, H as usize);
    let differ = (0..h * w)
        .filter(|&i| rendered.pixel(i / w, i % w)[0] != selected.pixel(i / w, i % w)[0])
        .count();
    assert_eq!(
        differ,
        0,
        "{differ} of {} pixels chose another curve than `mottle select`",
        w * h
    );
    let mut distinct = std::collections::BTreeSet::new();
    for r in 0..h {
        for c in 0..w {
            let k = rendered.pixel(r, c)[0] as usize;
            distinct.insert(k);
            let curve = seen.curve(k);
            for (b, &v) in reflectance.pixel(r, c).iter().enumerate() {
                assert!(
                    (v as f64 - curve[b]).abs() < 1e-5,
                    "pixel ({c}, {r}) band {b}: {v} vs curve {k} as the sensor sees it: {}",
                    curve[b]
                );
            }
        }
    }
    assert!(
        distinct.len() > 20,
        "the texture drives many curves: {distinct:?}"
    );
}

#[test]
fn the_familys_own_grid() {
    let text = std::fs::read_to_string(SOIL).unwrap();
    let grid: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    check(&format!("[sensor]\nwavelengths = [{}]\n", grid.join(", ")));
}

#[test]
fn a_coarse_regular_grid() {
    check("[sensor]\nstart = 0.40\nstop = 1.00\nstep = 0.05\n");
}

#[test]
fn two_sparse_bands() {
    check("[sensor]\nwavelengths = [0.65, 1.6]\n");
}

#[test]
fn four_gaussian_bands_of_40_nm() {
    check("[sensor]\nwavelengths = [0.48, 0.56, 0.66, 0.84]\nfwhm = 0.04\n");
}

#[test]
fn three_bands_outside_the_bandpass() {
    check("[sensor]\nwavelengths = [0.45, 0.55, 0.80]\n");
}
