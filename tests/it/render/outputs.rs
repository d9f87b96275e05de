//! Hand-worked renders: a flat plane of one curve, a roof that shades part of it, a net whose
//! holes let rays and sunlight through, and the files' headers.

use crate::support::render::*;

/// Ground: a 20 × 20 m plane at z = 0 with curve r(λ) = λ; camera 10 × 10 px of 1 m over
/// x, y ∈ [-5, 5] except where stated; sun overhead with sky fraction 0.25.
fn ground_scene(extra: &str, camera_centre: [f64; 2]) -> String {
    format!(
        r#"{SENSOR}
[camera]
kind = "orthographic"
centre = [{}, {}]
gsd = 1.0
width = 10
height = 10
altitude = 100.0

[render]
rays_per_pixel = 4
seed = 3

[illumination]
sun_zenith = 0.0
sun_azimuth = 0.0
sky_fraction = 0.25

[[material]]
name = "ground"
curves = "ground.csv"

[[object]]
kind = "plane"
name = "ground"
size = [20.0, 20.0]
material = "ground"
{extra}
"#,
        camera_centre[0], camera_centre[1]
    )
}

fn setup() -> Dir {
    let d = Dir::new();
    d.write("ground.csv", &family_csv(1, |_, w| w));
    d.write("roof.csv", &family_csv(1, |_, _| 0.5));
    d
}

#[test]
fn a_flat_plane_reproduces_its_curve_and_the_sunlit_factor() {
    let d = setup();
    let r = d.render(&ground_scene("", [0.0, 0.0]), "out", 1).unwrap();
    let refl = envi(&d.path("out/reflectance.hdr"));
    let shaded = envi(&d.path("out/shaded.hdr"));
    for line in 0..10 {
        for s in 0..10 {
            for (k, (&v, &sh)) in refl
                .pixel(line, s)
                .iter()
                .zip(shaded.pixel(line, s))
                .enumerate()
            {
                let w = (0.40 + 0.05 * k as f64) as f32;
                assert_eq!(v, w, "pixel ({s}, {line}) band {k}");
                // ρ·(cos θᵢ·visible + sky) = λ·(1 + 0.25) with the sun overhead.
                assert!((sh - 1.25 * w).abs() <= 1e-6 * w, "{sh} vs {}", 1.25 * w);
            }
        }
    }
    assert_eq!(r.pixels.full, 100);
    assert_eq!(r.rays.camera, 400);
    assert_eq!(r.rays.centre, 100);
    assert_eq!(r.rays.shadow, 400);
    // The header carries what readers need.
    let h = std::fs::read_to_string(d.path("out/reflectance.hdr")).unwrap();
    for key in [
        "wavelength units = Micrometers",
        "band names",
        "data type = 4",
        "interleave = bil",
    ] {
        assert!(h.contains(key), "{key} missing from\n{h}");
    }
    assert!(h.contains("0.45"), "{h}");
}

#[test]
fn misses_are_nodata_with_a_zero_mask() {
    let d = setup();
    // The camera sees x ∈ [5, 15]: the plane ends at x = 10, so columns 5–9 miss.
    let r = d.render(&ground_scene("", [10.0, 0.0]), "out", 1).unwrap();
    let refl = envi(&d.path("out/reflectance.hdr"));
    let mask = envi(&d.path("out/mask.hdr"));
    let ci = envi(&d.path("out/curve-index.hdr"));
    let (_, _, mat) = png_indices(&d.path("out/material.png"));
    for line in 0..10 {
        for s in 0..10 {
            let inside = s < 5;
            assert_eq!(mask.pixel(line, s)[0], if inside { 1.0 } else { 0.0 });
            assert_eq!(mat[line * 10 + s], if inside { 1 } else { 0 });
            assert_eq!(ci.pixel(line, s)[0], if inside { 0.0 } else { 65535.0 });
            if !inside {
                assert!(refl.pixel(line, s).iter().all(|&v| v == -9999.0));
            }
        }
    }
    assert_eq!(r.pixels.nodata, 50);
}

#[test]
fn a_roof_casts_a_shadow_and_a_net_lets_light_through_its_holes() {
    let d = setup();
    // Net image 2 × 1: left texel strand (DC 255 → the roof material), right texel hole.
    d.write_png("net.png", 2, 1, &[255, 0]);
    let extra = r#"
[[material]]
name = "roof"
curves = "roof.csv"
maps = ["holes"]

[[map]]
name = "holes"
type = "material"
image = "net.png"
projector = { type = "drape", insert = [-5.0, 10.0], gsd_x = 5.0, gsd_y = 20.0, extend = "none" }
lut = [{ dc = 0, material = "null" }, { dc = 255, material = "roof" }]

[[object]]
kind = "plane"
name = "roof"
size = [10.0, 20.0]
translate = [0.0, 0.0, 10.0]
material = "roof"
"#;
    // Camera over x ∈ [-5, 5]; the roof spans x ∈ [-5, 5] at z = 10, strand for x < 0, hole
    // for x ≥ 0. Looking down: left half sees the roof (0.5), right half the ground through the
    // hole. The sun is overhead: the ground under the hole is lit (factor 1.25).
    d.render(&ground_scene(extra, [0.0, 0.0]), "out", 2)
        .unwrap();
    let refl = envi(&d.path("out/reflectance.hdr"));
    let shaded = envi(&d.path("out/shaded.hdr"));
    let (_, _, mat) = png_indices(&d.path("out/material.png"));
    for line in 0..10 {
        for s in 0..10 {
            let px = refl.pixel(line, s);
            if s < 5 {
                assert!(
                    px.iter().all(|&v| v == 0.5),
                    "roof at ({s}, {line}): {px:?}"
                );
                assert_eq!(mat[line * 10 + s], 2);
            } else {
                assert_eq!(px[0], 0.40);
                assert_eq!(mat[line * 10 + s], 1);
                assert!((shaded.pixel(line, s)[0] - 0.5).abs() < 1e-6); // 0.40 · 1.25
            }
        }
    }
    // Now a sun from the west (azimuth 270°) at zenith atan(1/4): a ground point at x looks
    // towards the sun through the roof plane (z = 10) at x − 2.5. Ground x ∈ [0, 2) is shaded by
    // the strand (x < 0) — sky light only; ground x ∈ [3, 5) sees the sun through the hole.
    let zenith = 0.25f64.atan().to_degrees();
    let low = ground_scene(extra, [0.0, 0.0]).replace(
        "sun_zenith = 0.0\nsun_azimuth = 0.0",
        &format!("sun_zenith = {zenith}\nsun_azimuth = 270.0"),
    );
    d.render(&low, "low", 1).unwrap();
    let shaded = envi(&d.path("low/shaded.hdr"));
    let lit = 0.40 * (zenith.to_radians().cos() + 0.25);
    for line in 0..10 {
        for (s, expect) in [(5, 0.1), (6, 0.1), (8, lit), (9, lit)] {
            let v = shaded.pixel(line, s)[0] as f64;
            assert!((v - expect).abs() < 1e-6, "({s}, {line}): {v} vs {expect}");
        }
        let mixed = shaded.pixel(line, 7)[0] as f64;
        assert!(
            mixed > 0.1 && mixed < lit,
            "column 7 is half shaded: {mixed}"
        );
    }
}
