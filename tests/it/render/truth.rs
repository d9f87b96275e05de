//! The ground truth beside the cube: `abundance` (each material's share of a pixel's rays),
//! `object-id` with `objects.json`, and `shadow` — exact on hand-worked scenes, within the
//! sampling bound on sub-pixel targets, switched off by `[truth]`.

use crate::support::render::*;

/// `[[object]]` text of a horizontal plane of `size` centred at (x, y, z).
pub(super) fn plane(name: &str, material: &str, size: [f64; 2], at: [f64; 3]) -> String {
    format!(
        "[[object]]\nkind = \"plane\"\nname = \"{name}\"\nmaterial = \"{material}\"\n\
         size = [{}, {}]\ntranslate = [{}, {}, {}]\n\n",
        size[0], size[1], at[0], at[1], at[2]
    )
}

/// A nadir orthographic camera of 1 m pixels whose image covers x ∈ [0, w], y ∈ [0, h]: pixel
/// (c, r) is x ∈ [c, c + 1], y ∈ [h − r − 1, h − r].
fn camera(w: u32, h: u32, rays: u32) -> String {
    format!(
        "[camera]\nkind = \"orthographic\"\ncentre = [{}, {}]\ngsd = 1.0\nwidth = {w}\nheight = {h}\n\n\
         [render]\nrays_per_pixel = {rays}\n\n",
        w as f64 / 2.0,
        h as f64 / 2.0
    )
}

pub(super) fn materials(names: &[&str]) -> String {
    names
        .iter()
        .map(|n| format!("[[material]]\nname = \"{n}\"\ncurves = \"flat.csv\"\n\n"))
        .collect()
}

pub(super) fn dir() -> Dir {
    let d = Dir::new();
    d.write("flat.csv", &family_csv(1, |_, _| 0.3));
    d
}

/// The length of [a0, a1] ∩ [b0, b1].
fn overlap(a0: f64, a1: f64, b0: f64, b1: f64) -> f64 {
    (a1.min(b1) - a0.max(b0)).max(0.0)
}

/// Three materials as a pixel-aligned material map on one plane, with a `mix` LUT entry and a
/// hole over a second plane, and a strip no surface covers: every pixel's abundance is exact.
#[test]
fn abundance_is_exact_for_pixel_aligned_materials() {
    const W: u32 = 12;
    const H: u32 = 6;
    let d = dir();
    // Columns 0–2 → a, 3–5 → b, 6–7 → mix of a and b (DC 15: half each), 8–9 → hole (the
    // lower plane's c shows through); columns 10–11 are outside every surface.
    let dc = |c: u32| [10, 10, 10, 20, 20, 20, 15, 15, 99, 99, 0, 0][c as usize];
    let image: Vec<u8> = (0..H).flat_map(|_| (0..W).map(dc)).collect();
    d.write_png("labels.png", W, H, &image);
    for rays in [1, 16] {
        let scene = format!(
            "{SENSOR}{}{}[[material]]\nname = \"top\"\ncurves = \"flat.csv\"\nmaps = [\"labels\"]\n\n\
             [[map]]\nname = \"labels\"\ntype = \"material\"\nimage = \"labels.png\"\n\
             projector = {{ type = \"drape\", insert = [0.0, {H}.0], gsd = 1.0 }}\n\
             unlisted = \"mix\"\n\
             lut = [{{ dc = 10, material = \"a\" }}, {{ dc = 20, material = \"b\" }}, \
             {{ dc = 99, material = \"null\" }}]\n\n{}{}",
            camera(W, H, rays),
            materials(&["a", "b", "c"]),
            plane("top", "top", [10.0, H as f64], [5.0, H as f64 / 2.0, 1.0]),
            plane("under", "c", [10.0, H as f64], [5.0, H as f64 / 2.0, 0.0]),
        );
        let out = format!("out{rays}");
        d.render(&scene, &out, 2).unwrap();
        let ab = envi(&d.path(&format!("{out}/abundance.hdr")));
        assert_eq!(
            ab.header.band_names.as_deref().unwrap(),
            ["a", "b", "c", "top", "none"]
        );
        for r in 0..H as usize {
            for c in 0..W as usize {
                let expect: [f32; 5] = match dc(c as u32) {
                    10 => [1.0, 0.0, 0.0, 0.0, 0.0],
                    20 => [0.0, 1.0, 0.0, 0.0, 0.0],
                    15 => [0.5, 0.5, 0.0, 0.0, 0.0],
                    99 => [0.0, 0.0, 1.0, 0.0, 0.0],
                    _ => [0.0, 0.0, 0.0, 0.0, 1.0],
                };
                assert_eq!(ab.pixel(r, c), expect, "pixel ({c}, {r}), {rays} rays");
            }
        }
        // The centre ray's object: `top` (1) over its own surface, `under` (2) through the
        // hole, none (0) outside.
        let ids = envi(&d.path(&format!("{out}/object-id.hdr")));
        for c in 0..W as usize {
            let expect = match dc(c as u32) {
                99 => 2.0,
                0 => 0.0,
                _ => 1.0,
            };
            assert_eq!(ids.pixel(2, c), [expect], "object id at column {c}");
        }
        let legend: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(d.path(&format!("{out}/objects.json"))).unwrap(),
        )
        .unwrap();
        let objects = legend["objects"].as_array().unwrap();
        assert_eq!(objects[1]["name"], "top");
        assert_eq!(objects[2]["name"], "under");
        assert_eq!(objects[2]["materials"], serde_json::json!(["c"]));
        assert_eq!(objects[0]["pixels"], 2 * H as u64);
        assert_eq!(objects[2]["pixels"], 2 * H as u64);
    }
}

/// Object ids against the material of distinct objects: each object its own material, so
/// `object-id.img` and `material.png` name the same surfaces pixel for pixel.
#[test]
fn object_ids_match_the_materials_of_distinct_objects() {
    let d = dir();
    let mut scene = format!(
        "{SENSOR}{}{}",
        camera(16, 8, 4),
        materials(&["m0", "m1", "m2", "m3"])
    );
    // Four 3 × 8 m strips with 1 m gaps, object k of material k.
    for k in 0..4 {
        let x = 4.0 * k as f64 + 1.5;
        scene.push_str(&plane(
            &format!("o{k}"),
            &format!("m{k}"),
            [3.0, 8.0],
            [x, 4.0, 0.0],
        ));
    }
    d.render(&scene, "out", 1).unwrap();
    let ids = envi(&d.path("out/object-id.hdr"));
    let (_, _, material) = png_indices(&d.path("out/material.png"));
    let mut seen = [0; 5];
    for r in 0..8 {
        for c in 0..16 {
            let id = ids.pixel(r, c)[0];
            assert_eq!(id, material[r * 16 + c] as f32, "pixel ({c}, {r})");
            let expect = if c % 4 == 3 { 0 } else { c / 4 + 1 };
            assert_eq!(id, expect as f32, "pixel ({c}, {r})");
            seen[id as usize] += 1;
        }
    }
    assert_eq!(seen, [32, 24, 24, 24, 24]);
}

/// 100 squares of 0.6 m (0.36 of a pixel) at offsets spread evenly over the pixel grid, each
/// on one to four pixels. The abundance of `panel` in a pixel is the mean of N ray indicators
/// estimating the square's exact overlap f with that pixel. The bound checked is the issue's
/// 1/√N per pixel: with N = m² jittered strata, only the strata an edge of the square crosses
/// can be misjudged, at most 1/N each, and one edge crosses m of them — 1/√N per edge (the
/// measured worst pixel is 0.17 at 16 rays, 0.023 at 256). The mean over the 100 squares is
/// checked against 1/√(100·N). One ray (the pixel centre) gives 0 or 1 per pixel, so only the
/// mean is checked there (it is 36 centres in 100 squares of 0.36: exact).
#[test]
fn abundance_of_sub_pixel_squares_is_within_the_sampling_bound() {
    const SIDE: f64 = 0.6;
    const W: u32 = 30;
    let d = dir();
    let mut squares = Vec::new();
    for i in 0..10 {
        for j in 0..10 {
            // Lower-left corner at 3i + 1 + (i + 0.5)/10 … so every tenth of the pixel is used.
            let x0 = 3.0 * i as f64 + 1.0 + (j as f64 + 0.5) / 10.0;
            let y0 = 3.0 * j as f64 + 1.0 + (i as f64 + 0.5) / 10.0;
            squares.push((x0, y0));
        }
    }
    for rays in [1u32, 16, 256] {
        let mut scene = format!(
            "{SENSOR}{}{}{}",
            camera(W, W, rays),
            materials(&["ground", "panel"]),
            plane("ground", "ground", [W as f64, W as f64], [15.0, 15.0, 0.0])
        );
        for (k, (x0, y0)) in squares.iter().enumerate() {
            let at = [x0 + SIDE / 2.0, y0 + SIDE / 2.0, 0.1];
            scene.push_str(&plane(&format!("p{k}"), "panel", [SIDE, SIDE], at));
        }
        let out = format!("out{rays}");
        d.render(&scene, &out, 2).unwrap();
        let ab = envi(&d.path(&format!("{out}/abundance.hdr")));
        let bound = 1.0 / (rays as f64).sqrt();
        let mut total = 0.0;
        let mut worst: f64 = 0.0;
        for r in 0..W as usize {
            for c in 0..W as usize {
                let px = ab.pixel(r, c);
                let sum: f32 = px.iter().sum();
                assert!((sum - 1.0).abs() < 1e-6, "bands sum to {sum}");
                let (x, y) = (c as f64, (W as usize - 1 - r) as f64);
                let truth: f64 = squares
                    .iter()
                    .map(|&(x0, y0)| {
                        overlap(x, x + 1.0, x0, x0 + SIDE) * overlap(y, y + 1.0, y0, y0 + SIDE)
                    })
                    .sum();
                let got = px[1] as f64;
                total += got;
                worst = worst.max((got - truth).abs());
                if rays > 1 {
                    assert!(
                        (got - truth).abs() <= bound,
                        "pixel ({c}, {r}), {rays} rays: {got} vs {truth}"
                    );
                }
            }
        }
        let mean = total / squares.len() as f64;
        let area = SIDE * SIDE;
        let mean_bound = bound / (squares.len() as f64).sqrt();
        assert!(
            (mean - area).abs() <= mean_bound,
            "{rays} rays: mean abundance per square {mean} vs {area} (bound {mean_bound})"
        );
        eprintln!("{rays} rays: mean {mean:.4} (true {area}), worst pixel error {worst:.4}");
    }
}

/// A roof 2 m above the ground under a sun 45° from the zenith in the east: the ground from
/// 2 m west of the roof's west edge up to that edge is in its cast shadow (1), the rest of the
/// ground and the roof are sunlit (0), and no hit is `nodata`.
#[test]
fn shadow_is_the_share_of_hits_the_sun_does_not_reach() {
    let d = dir();
    let scene = |roof_x: f64| {
        format!(
            "{SENSOR}{}{}[illumination]\nsun_zenith = 45.0\nsun_azimuth = 90.0\n\n{}{}",
            camera(20, 4, 16),
            materials(&["ground", "roof"]),
            plane("ground", "ground", [18.0, 4.0], [9.0, 2.0, 0.0]),
            plane("roof", "roof", [4.0, 4.0], [roof_x, 2.0, 2.0]),
        )
    };
    d.render(&scene(12.0), "out", 2).unwrap();
    let shadow = envi(&d.path("out/shadow.hdr"));
    assert_eq!(shadow.header.data_ignore_value, Some(-9999.0));
    for c in 0..20 {
        let expect = match c {
            8 | 9 => 1.0,
            18 | 19 => -9999.0, // no surface
            _ => 0.0,
        };
        for r in 0..4 {
            assert_eq!(shadow.pixel(r, c), [expect], "pixel ({c}, {r})");
        }
    }
    // Half a pixel of shadow: the roof's west edge moved by half a metre.
    d.render(&scene(12.5), "half", 2).unwrap();
    let shadow = envi(&d.path("half/shadow.hdr"));
    assert_eq!(
        shadow.pixel(0, 8),
        [0.5],
        "rays in 4 × 4 strata: 8 of 16 shaded"
    );
    assert_eq!(shadow.pixel(0, 9), [1.0]);
    // Its west half is ground in the roof's shadow, its east half the sunlit roof.
    assert_eq!(shadow.pixel(0, 10), [0.5]);
}

/// `[truth]` turns each product off (and a scene without a sun has no shadow product); the
/// other outputs do not change; a misspelt key names its line.
#[test]
fn the_truth_section_switches_each_product() {
    let d = dir();
    let base = format!(
        "{SENSOR}{}{}[illumination]\nsun_zenith = 30.0\nsun_azimuth = 90.0\n\n{}",
        camera(8, 8, 4),
        materials(&["ground"]),
        plane("ground", "ground", [6.0, 8.0], [3.0, 4.0, 0.0]),
    );
    let report = d.render(&base, "all", 1).unwrap();
    for f in [
        "abundance.bil",
        "abundance.hdr",
        "object-id.img",
        "object-id.hdr",
        "objects.json",
        "shadow.img",
        "shadow.hdr",
    ] {
        assert!(d.path("all").join(f).exists(), "{f}");
        assert!(report.outputs.iter().any(|o| o == f), "report lists {f}");
    }
    let off = format!("{base}[truth]\nabundance = false\nobject_id = false\nshadow = false\n");
    let report = d.render(&off, "none", 1).unwrap();
    for f in [
        "abundance.bil",
        "object-id.img",
        "objects.json",
        "shadow.img",
    ] {
        assert!(!d.path("none").join(f).exists(), "{f} is off");
        assert!(!report.outputs.iter().any(|o| o == f));
    }
    for f in [
        "reflectance.bil",
        "shaded.bil",
        "mask.img",
        "curve-index.img",
    ] {
        let a = std::fs::read(d.path("all").join(f)).unwrap();
        let b = std::fs::read(d.path("none").join(f)).unwrap();
        assert!(a == b, "{f} does not depend on the truth");
    }
    // One at a time.
    let only_shadow = format!("{base}[truth]\nabundance = false\nobject_id = false\n");
    d.render(&only_shadow, "shadow", 1).unwrap();
    assert!(d.path("shadow/shadow.img").exists());
    assert!(!d.path("shadow/abundance.bil").exists());
    assert!(!d.path("shadow/object-id.img").exists());
    // Without a sun there is no shadow truth.
    let no_sun = base.replace(
        "[illumination]\nsun_zenith = 30.0\nsun_azimuth = 90.0\n",
        "",
    );
    d.render(&no_sun, "nosun", 1).unwrap();
    assert!(!d.path("nosun/shadow.img").exists());
    assert!(d.path("nosun/abundance.bil").exists());
    // `--set` adds the section to a file without one.
    d.write("cli.toml", &base);
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mottle"))
        .arg("render")
        .arg(d.path("cli.toml"))
        .arg("-o")
        .arg(d.path("cli"))
        .args([
            "--quiet",
            "--set",
            "truth.abundance=false",
            "--set",
            "truth.shadow=false",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!d.path("cli/abundance.bil").exists() && !d.path("cli/shadow.img").exists());
    assert!(d.path("cli/object-id.img").exists());
    // A misspelt key.
    let bad = format!("{base}[truth]\nabundnce = false\n");
    let line = bad[..bad.find("abundnce").unwrap()].matches('\n').count() + 1;
    let e = d.render(&bad, "bad", 1).unwrap_err().to_string();
    assert!(
        e.contains(&format!("scene.toml:{line}:")) && e.contains("unknown field `abundnce`"),
        "{e}"
    );
    assert!(!d.path("bad").exists());
}

/// A pinhole camera's truth has the same meaning, the share of the pixel's rays (which sample
/// its solid angle): a view half over the ground and half over the sky sums to 1 everywhere.
#[test]
fn a_pinhole_camera_gives_the_share_of_its_rays() {
    let d = dir();
    let scene = format!(
        "{SENSOR}[camera]\nkind = \"pinhole\"\nposition = [0.0, -20.0, 5.0]\n\
         look_at = [0.0, 0.0, 5.0]\nup = [0.0, 0.0, 1.0]\nfov = 60.0\nwidth = 16\nheight = 16\n\n\
         [render]\nrays_per_pixel = 16\n\n{}{}",
        materials(&["ground"]),
        plane("ground", "ground", [200.0, 200.0], [0.0, 0.0, 0.0]),
    );
    d.render(&scene, "out", 2).unwrap();
    let ab = envi(&d.path("out/abundance.hdr"));
    let (mut ground, mut none) = (0.0, 0.0);
    for r in 0..16 {
        for c in 0..16 {
            let px = ab.pixel(r, c);
            assert!((px[0] + px[1] - 1.0).abs() < 1e-6);
            ground += px[0];
            none += px[1];
        }
    }
    assert!(ground > 10.0 && none > 10.0, "ground {ground}, sky {none}");
}

/// A pixel's reflectance is the abundance-weighted mean of its materials' curves (the linear
/// mixing its truth stands for): each pixel of the first two columns is 24 stripes of 24
/// materials (more distinct curves than the renderer sums at once, so its table of curve
/// weights fills and starts again), each later column one material whole, whose reflectance
/// is that material's curve; every mixed pixel equals Σₘ aₘ·ρₘ to the f32 rounding of its sum.
#[test]
fn mixed_pixels_are_the_abundance_weighted_mean_of_their_curves() {
    const M: usize = 24;
    let d = Dir::new();
    let mut scene = format!("{SENSOR}{}", camera(2 + M as u32, 2, 256));
    for m in 0..M {
        d.write(
            &format!("m{m}.csv"),
            &family_csv(1, |_, w| 0.1 + 0.03 * m as f64 + 0.2 * (w - 0.4)),
        );
        scene += &format!("[[material]]\nname = \"m{m}\"\ncurves = \"m{m}.csv\"\n\n");
        let width = 1.0 / M as f64;
        for c in 0..2 {
            let x = c as f64 + (m as f64 + 0.5) * width;
            scene += &plane(
                &format!("s{c}_{m}"),
                &format!("m{m}"),
                [width, 2.0],
                [x, 1.0, 0.0],
            );
        }
        let x = 2.0 + m as f64 + 0.5;
        scene += &plane(
            &format!("p{m}"),
            &format!("m{m}"),
            [1.0, 2.0],
            [x, 1.0, 0.0],
        );
    }
    d.render(&scene, "out", 2).unwrap();
    let refl = envi(&d.path("out/reflectance.hdr"));
    let ab = envi(&d.path("out/abundance.hdr"));
    let bands = refl.header.bands;
    for r in 0..2 {
        let a = ab.pixel(r, 0);
        assert!(
            a[..M].iter().filter(|&&x| x > 0.0).count() > 16,
            "row {r}: the pixel sees more curves than the table holds: {a:?}"
        );
        assert_eq!(a[M..].iter().sum::<f32>(), 0.0, "every ray hits a stripe");
        for c in 0..2 {
            let a = ab.pixel(r, c);
            for b in 0..bands {
                let expect: f64 = (0..M)
                    .map(|m| a[m] as f64 * refl.pixel(r, 2 + m)[b] as f64)
                    .sum();
                let got = refl.pixel(r, c)[b] as f64;
                // 24 products summed in f32 and scaled: a few dozen units of 2⁻²⁴ of the sum.
                let bound = 48.0 * f32::EPSILON as f64 / 2.0 * expect;
                assert!(
                    (got - expect).abs() <= bound,
                    "pixel ({c}, {r}) band {b}: {got} vs Σ aₘ·ρₘ = {expect} (bound {bound:.2e})"
                );
            }
        }
    }
}
