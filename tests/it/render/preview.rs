//! `preview.png` is true colour: one gain for the three channels and the sRGB transfer curve, so a
//! scene of one flat material is a flat grey of its own level (not black) and a coloured material
//! keeps its channel ratios.

use crate::support::render::*;
use mottle::io::raster::{BandSelection, Samples, read_raster};

/// A 20 × 20 m plane of material `ground.csv` seen by an 8 × 8 px orthographic camera, no sun.
const SCENE: &str = r#"
[camera]
kind = "orthographic"
centre = [0.0, 0.0]
gsd = 1.0
width = 8
height = 8
altitude = 100.0

[render]
rays_per_pixel = 1

[[material]]
name = "ground"
curves = "ground.csv"

[[object]]
kind = "plane"
name = "ground"
size = [20.0, 20.0]
material = "ground"
"#;

/// The sRGB code of linear value `v` (IEC 61966-2-1), written out independently of the library.
fn srgb_code(v: f64) -> u8 {
    let e = if v <= 0.0031308 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (255.0 * e).round() as u8
}

/// The linear value of sRGB code `c`.
fn linear(c: u8) -> f64 {
    let e = c as f64 / 255.0;
    if e <= 0.04045 {
        e / 12.92
    } else {
        ((e + 0.055) / 1.055).powf(2.4)
    }
}

/// Render a plane of curve `f(λ)` and return the preview's R, G, B planes.
fn preview_of(f: impl Fn(f64) -> f64) -> [Vec<u8>; 3] {
    let d = Dir::new();
    d.write("ground.csv", &family_csv(1, |_, w| f(w)));
    d.render(&format!("{SENSOR}{SCENE}"), "out", 1).unwrap();
    let r = read_raster(d.path("out/preview.png"), BandSelection::All).unwrap();
    assert_eq!((r.width(), r.height(), r.bands()), (8, 8, 3));
    let Samples::U8(v) = r.samples() else {
        panic!("8-bit preview expected")
    };
    let n = 64;
    [0, 1, 2].map(|k| v[k * n..(k + 1) * n].to_vec())
}

#[test]
fn a_flat_grey_scene_is_a_flat_grey_of_its_level() {
    for rho in [0.05, 0.18, 0.3, 0.8] {
        let [r, g, b] = preview_of(|_| rho);
        let want = srgb_code(rho);
        assert!(want > 0);
        for plane in [&r, &g, &b] {
            assert!(
                plane.iter().all(|&c| c == want),
                "ρ {rho}: {plane:?}, want {want}"
            );
        }
    }
    // 18 % grey is the familiar sRGB 118.
    assert_eq!(preview_of(|_| 0.18)[0][0], 118);
}

#[test]
fn a_coloured_material_keeps_its_channel_ratios() {
    // The preview shows the bands nearest 0.65, 0.55 and 0.47 µm: on this grid 0.65, 0.55 and
    // 0.45. Reflectance 0.6 / 0.3 / 0.15 there: linear ratios R:G:B = 4:2:1.
    let curve = |w: f64| {
        if w > 0.6 {
            0.6
        } else if w > 0.5 {
            0.3
        } else {
            0.15
        }
    };
    let [r, g, b] = preview_of(curve);
    let (lr, lg, lb) = (linear(r[0]), linear(g[0]), linear(b[0]));
    assert!((lr / lg - 2.0).abs() < 0.03, "R/G = {}", lr / lg);
    assert!((lg / lb - 2.0).abs() < 0.03, "G/B = {}", lg / lb);
    assert_eq!(
        [r[0], g[0], b[0]],
        [srgb_code(0.6), srgb_code(0.3), srgb_code(0.15)]
    );
    assert!(r.iter().all(|&c| c == r[0]) && b.iter().all(|&c| c == b[0]));
}
