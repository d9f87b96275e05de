//! Bump and normal maps: the shaded reflectance of a known ramp equals the analytic tilted
//! normal's (drape and UV, on a rotated object); a flat normal map changes the shaded image by
//! no more than the 8-bit quantisation of its normal; bad maps are refused before anything is
//! written.

use glam::DVec3;
use mottle::scene::Illumination;

use crate::support::maps::write_png;
use crate::support::render::*;

const W: usize = 8;
const H: usize = 4;
const RHO: f32 = 0.3;
const SKY: f64 = 0.1;

/// An 8 × 4 m ground plane (x ∈ [0, 8], y ∈ [0, 4]) of one material carrying `maps`, seen by a
/// nadir orthographic camera of 1 m pixels, under a sun at (`zenith`, `azimuth`).
fn scene(maps: &str, zenith: f64, azimuth: f64, rotate: f64) -> String {
    format!(
        "{SENSOR}[camera]\nkind = \"orthographic\"\ncentre = [4.0, 2.0]\ngsd = 1.0\nwidth = {W}\n\
         height = {H}\n\n[render]\nrays_per_pixel = 1\n\n\
         [illumination]\nsun_zenith = {zenith}\nsun_azimuth = {azimuth}\nsky_fraction = {SKY}\n\n\
         [[material]]\nname = \"ground\"\ncurves = \"flat.csv\"\n\n\
         [[object]]\nkind = \"plane\"\nname = \"ground\"\nmaterial = \"ground\"\n\
         size = [{}, {}]\ntranslate = [4.0, 2.0, 0.0]\nrotate = [0.0, 0.0, {rotate}]\n\n{maps}",
        if rotate == 0.0 { 8.0 } else { 4.0 },
        if rotate == 0.0 { 4.0 } else { 8.0 },
    )
}

fn dir() -> Dir {
    let d = Dir::new();
    d.write("flat.csv", &family_csv(1, |_, _| RHO as f64));
    // A ramp rising 10 DC per texel along the image's columns.
    let ramp: Vec<u8> = (0..H).flat_map(|_| (0..W).map(|c| 10 * c as u8)).collect();
    d.write_png("ramp.png", W as u32, H as u32, &ramp);
    d
}

/// The shaded reflectance factor of a surface of reflectance ρ with unit normal `n`, as the
/// renderer computes it in f32: ρ·(max(0, n·s) + sky).
fn shaded(n: DVec3, zenith: f64, azimuth: f64) -> f32 {
    let s = Illumination::new(zenith, azimuth, SKY)
        .unwrap()
        .sun_direction();
    (n.dot(s).max(0.0) as f32 + SKY as f32) * RHO
}

/// Band 0 of the shaded product, per pixel (row-major).
fn shaded_image(d: &Dir, out: &str) -> Vec<f32> {
    let img = envi(&d.path(&format!("{out}/shaded.hdr")));
    (0..H)
        .flat_map(|r| (0..W).map(move |c| (r, c)))
        .map(|(r, c)| img.pixel(r, c)[0])
        .collect()
}

fn close(a: f32, b: f32) -> bool {
    (a - b).abs() <= 2.0 * f32::EPSILON * b.abs()
}

/// DC step 10 × scale 0.05 = 0.5 m rise per 1 m texel: the normal of the plane z = x/2,
/// (−0.5, 0, 1)/|…|; at the clamped edge columns the central difference sees half the rise.
#[test]
fn a_bump_ramp_shades_like_the_analytic_tilted_normal() {
    let d = dir();
    let bump = |projector: &str| {
        format!(
            "[[map]]\ntype = \"bump\"\nattach_to = [\"ground\"]\nimage = \"ramp.png\"\n\
             scale = 0.05\nprojector = {projector}\n"
        )
    };
    let drape = "{ type = \"drape\", insert = [0.0, 4.0], gsd = 1.0, extend = \"clamp\" }";
    for (k, (zenith, azimuth)) in [(30.0, 90.0), (40.0, 270.0), (60.0, 200.0)]
        .into_iter()
        .enumerate()
    {
        let (b, f) = (format!("bump{k}"), format!("flat{k}"));
        d.render(&scene(&bump(drape), zenith, azimuth, 0.0), &b, 1)
            .unwrap();
        d.render(&scene("", zenith, azimuth, 0.0), &f, 1).unwrap();
        let got = shaded_image(&d, &b);
        let flat = shaded_image(&d, &f);
        for (i, (&g, &f)) in got.iter().zip(&flat).enumerate() {
            let slope = if i % W == 0 || i % W == W - 1 {
                0.25
            } else {
                0.5
            };
            let expect = shaded(DVec3::new(-slope, 0.0, 1.0).normalize(), zenith, azimuth);
            assert!(close(g, expect), "pixel {i}: {g} vs {expect}");
            assert!(close(f, shaded(DVec3::Z, zenith, azimuth)));
            assert!((g - f).abs() > 0.01, "the bump changes pixel {i}");
        }
        // The unshaded reflectance is the material's: the geometry is not displaced.
        let refl = envi(&d.path(&format!("{b}/reflectance.hdr")));
        assert!(refl.data.chunks(11).all(|p| p.iter().all(|&v| v == RHO)));
    }

    // UV-projected on the plane turned by 90° about z: u (the image's columns) now runs
    // along +y, and the tilt follows the object through its UV tangents. A 4 × 4 ramp of 20 DC
    // per column over the plane's 4 m along y: a rise of 1 m per metre.
    let ramp4: Vec<u8> = (0..4).flat_map(|_| (0..4).map(|c| 20 * c as u8)).collect();
    d.write_png("ramp4.png", 4, 4, &ramp4);
    let uv = "[[map]]\ntype = \"bump\"\nattach_to = [\"ground\"]\nimage = \"ramp4.png\"\n\
              scale = 0.05\nprojector = { type = \"uv\", extend = \"clamp\" }\n";
    let (zenith, azimuth) = (35.0, 10.0);
    d.render(&scene(uv, zenith, azimuth, 90.0), "uv", 1)
        .unwrap();
    let got = shaded_image(&d, "uv");
    for (i, &g) in got.iter().enumerate() {
        // Pixel row r has its centre at y = 3.5 − r, image column u·4 = 3.5 − r: column 3 − r,
        // an edge column (half the rise under `clamp`) in rows 0 and 3.
        let r = i / W;
        let slope = if r == 0 || r == 3 { 0.5 } else { 1.0 };
        let expect = shaded(DVec3::new(0.0, -slope, 1.0).normalize(), zenith, azimuth);
        assert!((g - expect).abs() <= 1e-6, "pixel {i}: {g} vs {expect}");
    }
}

/// A flat normal map (128, 128, 255) decodes to a normal 0.32° off the surface's (8-bit
/// quantisation): the shaded image moves by no more than a 0.45° tilt can move it.
#[test]
fn a_flat_normal_map_changes_shading_only_by_quantisation() {
    let d = dir();
    let flat_rgb: Vec<u8> = (0..W * H).flat_map(|_| [128, 128, 255]).collect();
    write_png(&d.path("flat_n.png"), W, H, 3, &flat_rgb);
    let tilt = 0.45f64.to_radians();
    let mut k = 0;
    for space in ["tangent", "object"] {
        for (zenith, azimuth) in [(0.0, 0.0), (30.0, 90.0), (70.0, 225.0)] {
            k += 1;
            let (n, f) = (format!("n{k}"), format!("flat{k}"));
            let map = format!(
                "[[map]]\ntype = \"normal\"\nattach_to = [\"ground\"]\nimage = \"flat_n.png\"\n\
                 space = \"{space}\"\nprojector = {{ type = \"drape\", insert = [0.0, 4.0], gsd = 1.0 }}\n"
            );
            d.render(&scene(&map, zenith, azimuth, 0.0), &n, 1).unwrap();
            d.render(&scene("", zenith, azimuth, 0.0), &f, 1).unwrap();
            let theta = zenith.to_radians();
            let bound = RHO as f64
                * [theta - tilt, theta + tilt]
                    .iter()
                    .map(|t| (t.max(0.0).cos() - theta.cos()).abs())
                    .fold(0.0, f64::max)
                + 1e-7;
            for (g, f) in shaded_image(&d, &n).iter().zip(shaded_image(&d, &f)) {
                assert!(
                    ((g - f) as f64).abs() <= bound,
                    "{space}, zenith {zenith}: {g} vs {f} (bound {bound})"
                );
            }
        }
    }
}

/// One clear message naming the map and the value, and no output folder.
#[test]
fn bad_relief_maps_are_refused_before_anything_is_written() {
    let d = dir();
    let drape = "projector = { type = \"drape\", insert = [0.0, 4.0], gsd = 1.0 }";
    let rgb: Vec<u8> = (0..W * H).flat_map(|_| [128, 128, 255]).collect();
    write_png(&d.path("rgb.png"), W, H, 3, &rgb);
    let mut bad = rgb.clone();
    bad[3 * 9..3 * 10].copy_from_slice(&[128, 128, 128]);
    write_png(&d.path("zero.png"), W, H, 3, &bad);
    bad[3 * 9..3 * 10].copy_from_slice(&[255, 255, 255]);
    write_png(&d.path("long.png"), W, H, 3, &bad);
    let normal = |image: &str| {
        format!(
            "[[map]]\ntype = \"normal\"\nname = \"n\"\nattach_to = [\"ground\"]\nimage = \"{image}\"\n{drape}\n"
        )
    };
    let cases = [
        (
            format!(
                "[[map]]\ntype = \"bump\"\nname = \"b\"\nattach_to = [\"ground\"]\nimage = \"rgb.png\"\nscale = 0.1\n{drape}\n"
            ),
            "bump map 'b': ",
            "rgb.png has 3 bands: this map reads one, so set band = k (1-based)",
        ),
        (
            normal("zero.png"),
            "normal map 'n': ",
            "texel (col 1, row 1) RGB (128, 128, 128) decodes to (0.004, 0.004, 0.004), a zero-length normal",
        ),
        (
            normal("long.png"),
            "normal map 'n': ",
            "texel (col 1, row 1) RGB (255, 255, 255) decodes to (1.000, 1.000, 1.000), a normal of length 1.732",
        ),
        (
            normal("ramp.png"),
            "normal map 'n': ",
            "ramp.png has 1 band(s): a normal map is an RGB (or RGBA) image",
        ),
    ];
    for (i, (map, prefix, detail)) in cases.iter().enumerate() {
        let out = format!("out{i}");
        let e = d
            .render(&scene(map, 30.0, 90.0, 0.0), &out, 1)
            .unwrap_err()
            .to_string();
        assert!(e.contains(prefix) && e.contains(detail), "{e}");
        assert!(
            files_in(&d.path(&out)).is_empty(),
            "case {i} wrote {:?}",
            files_in(&d.path(&out))
        );
    }
    // Bump with band = 2 of the colour image is fine.
    let ok = format!(
        "[[map]]\ntype = \"bump\"\nattach_to = [\"ground\"]\nimage = \"rgb.png\"\nband = 2\nscale = 0.1\n{drape}\n"
    );
    d.render(&scene(&ok, 30.0, 90.0, 0.0), "ok", 1).unwrap();
}
