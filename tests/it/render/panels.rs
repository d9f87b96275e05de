//! The worked example of `docs/render.md` ("Truth"): twenty square panels of 0.5 m to 3 m on a
//! mapped background (`tests/fixtures/panels/panels.toml`). The `paint` abundance summed over a
//! panel's neighbourhood is its area in 1 m pixels within 1/√N (N rays a pixel). Only the K
//! pixels the panel's edges cross are estimated (each within 1/√N, see
//! `truth::abundance_of_sub_pixel_squares_is_within_the_sampling_bound`); the others are
//! exactly 0 or 1. Their errors have both signs, so the sum stays far inside the worst case
//! K/√N; the test holds it to the single 1/√N of one pixel.

use std::path::Path;

use mottle::render::{RenderOptions, render_scene};
use mottle::scene::Scene;

use crate::support::render::envi;

/// A panel as the scene places it: lower-left corner (x0, y0) and side, in metres.
struct Panel {
    name: String,
    x0: f64,
    y0: f64,
    side: f64,
}

fn panels(scene: &Path) -> Vec<Panel> {
    let text = std::fs::read_to_string(scene).unwrap();
    let table: toml::Table = toml::from_str(&text).unwrap();
    let num = |v: &toml::Value| v.as_float().or(v.as_integer().map(|i| i as f64)).unwrap();
    table["object"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|o| o["material"].as_str() == Some("paint"))
        .map(|o| {
            let side = num(&o["size"][0]);
            Panel {
                name: o["name"].as_str().unwrap().to_string(),
                x0: num(&o["translate"][0]) - side / 2.0,
                y0: num(&o["translate"][1]) - side / 2.0,
                side,
            }
        })
        .collect()
}

/// Number of 1 m grid cells a side of `[a, a + s]` only partly covers, along one axis, and the
/// cells it touches at all.
fn cells(a: f64, s: f64) -> (std::ops::Range<usize>, Vec<usize>) {
    let (lo, hi) = (a.floor() as usize, (a + s).ceil() as usize);
    let partial = (lo..hi)
        .filter(|&c| {
            let covered = (a + s).min(c as f64 + 1.0) - a.max(c as f64);
            covered < 1.0
        })
        .collect();
    (lo..hi, partial)
}

#[test]
fn the_abundance_of_each_panel_sums_to_its_area() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/panels/panels.toml");
    let scene = Scene::load(&path).unwrap();
    let out = tempfile::tempdir().unwrap();
    render_scene(
        &scene,
        &RenderOptions {
            out_dir: out.path().join("out"),
            threads: Some(2),
            ..Default::default()
        },
        &mut |_, _| {},
    )
    .unwrap();
    let ab = envi(&out.path().join("out/abundance.hdr"));
    let names = ab.header.band_names.clone().unwrap();
    let paint = names.iter().position(|n| n == "paint").unwrap();
    let (w, h) = (ab.header.samples, ab.header.lines);
    let rays = scene.camera.rays_per_pixel() as f64;
    let list = panels(&path);
    assert_eq!(list.len(), 20);
    let mut accounted = 0.0;
    let bound = 1.0 / rays.sqrt();
    eprintln!("| panel | side (m) | corner (m) | area (px) | Σ abundance | error | edge pixels |");
    for p in &list {
        let (cols, partial_x) = cells(p.x0, p.side);
        let (ys, partial_y) = cells(p.y0, p.side);
        // Pixels the panel's edges cross: partly covered along x or along y.
        let edge = cols
            .clone()
            .flat_map(|c| ys.clone().map(move |y| (c, y)))
            .filter(|(c, y)| partial_x.contains(c) || partial_y.contains(y))
            .count();
        // Sum over the panel's pixels and one pixel around them (panels are ≥ 9 m apart).
        let mut sum = 0.0;
        for c in cols.start - 1..cols.end + 1 {
            for y in ys.start - 1..ys.end + 1 {
                let row = h - 1 - y;
                sum += ab.pixel(row, c)[paint] as f64;
            }
        }
        accounted += sum;
        let area = p.side * p.side;
        eprintln!(
            "| {} | {} | ({}, {}) | {area:.4} | {sum:.4} | {:+.4} | {edge} |",
            p.name,
            p.side,
            p.x0,
            p.y0,
            sum - area
        );
        assert!(
            (sum - area).abs() <= bound,
            "{}: abundance sums to {sum}, area {area}, bound {bound} ({edge} edge pixels)",
            p.name
        );
        if edge == 0 {
            assert_eq!(sum, area, "{}: on whole pixels the truth is exact", p.name);
        }
    }
    // No paint anywhere else in the image.
    let total: f64 = (0..h)
        .flat_map(|r| (0..w).map(move |c| (r, c)))
        .map(|(r, c)| ab.pixel(r, c)[paint] as f64)
        .sum();
    assert!((total - accounted).abs() < 1e-3, "{total} vs {accounted}");
}
