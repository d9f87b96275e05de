//! `[output]` and `--format`/`--products`: a render's cubes and label images as GeoTIFF and COG
//! hold the ENVI files' values; the product list filters what is written and refuses unknown or
//! absent products; uint16 cubes are reflectance × 10000 with nodata 65535; the interleaves'
//! bytes are a transpose of the BIL cube; mosaic refuses GeoTIFF windows.

use std::collections::BTreeSet;
use std::path::Path;

use crate::support::render::*;
use mottle::io::raster::{BandSelection, read_raster};
use mottle::render::{RenderOptions, Window, mosaic, render_scene};
use mottle::scene::Scene;

/// A 20 × 20 m plane of r(λ) = λ under a 30 × 20 px camera of 1 m that sees past its east edge
/// (columns 15… are nodata); a sun unless `sun` is false; `extra` appended (an `[output]`).
fn scene(extra: &str, sun: bool) -> String {
    let sun = if sun {
        "[illumination]\nsun_zenith = 30.0\nsun_azimuth = 90.0\n"
    } else {
        ""
    };
    format!(
        r#"{SENSOR}
[camera]
kind = "orthographic"
centre = [10.0, 0.0]
gsd = 1.0
width = 30
height = 20
altitude = 100.0

[render]
rays_per_pixel = 4
seed = 3

{sun}
[[material]]
name = "ground"
curves = "ground.csv"

[[object]]
kind = "plane"
name = "ground"
size = [20.0, 20.0]
material = "ground"
{extra}
"#
    )
}

fn setup() -> Dir {
    let d = Dir::new();
    d.write("ground.csv", &family_csv(1, |_, w| w));
    d
}

fn files(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}

fn set(names: &[&str]) -> BTreeSet<String> {
    names.iter().map(|s| s.to_string()).collect()
}

#[test]
fn geotiff_and_cog_hold_the_envi_values_of_every_image_product() {
    let d = setup();
    d.render(&scene("", true), "envi", 1).unwrap();
    for format in ["geotiff", "cog"] {
        let out = format!("{format}-out");
        d.render(
            &scene(&format!("[output]\nformat = \"{format}\"\n"), true),
            &out,
            2,
        )
        .unwrap();
        assert_eq!(
            files(&d.path(&out)),
            set(&[
                "reflectance.tif",
                "shaded.tif",
                "curve-index.tif",
                "mask.tif",
                "abundance.tif",
                "object-id.tif",
                "shadow.tif",
                "material.png",
                "materials.json",
                "objects.json",
                "preview.png",
                "report.json"
            ]),
            "{format}"
        );
        for (product, hdr) in [
            ("reflectance", "reflectance.hdr"),
            ("shaded", "shaded.hdr"),
            ("curve-index", "curve-index.hdr"),
            ("mask", "mask.hdr"),
            ("abundance", "abundance.hdr"),
            ("object-id", "object-id.hdr"),
            ("shadow", "shadow.hdr"),
        ] {
            let e = envi(&d.path(&format!("envi/{hdr}")));
            let t =
                read_raster(d.path(&format!("{out}/{product}.tif")), BandSelection::All).unwrap();
            assert_eq!((t.width(), t.height(), t.bands()), (30, 20, e.header.bands));
            for l in 0..20 {
                for x in 0..30 {
                    for (k, &v) in e.pixel(l, x).iter().enumerate() {
                        assert_eq!(
                            t.value(k, x, l),
                            v as f64,
                            "{format} {product} ({x}, {l}) {k}"
                        );
                    }
                }
            }
        }
        // The nodata of the east columns is kept.
        let t = read_raster(
            d.path(&format!("{out}/reflectance.tif")),
            BandSelection::All,
        )
        .unwrap();
        assert_eq!(t.value(0, 29, 0), -9999.0);
    }
}

#[test]
fn the_product_list_filters_the_outputs_and_the_command_line_replaces_it() {
    let d = setup();
    let r = d
        .render(
            &scene("[output]\nproducts = [\"mask\", \"preview\"]\n", true),
            "a",
            1,
        )
        .unwrap();
    let want = set(&["mask.img", "mask.hdr", "preview.png", "report.json"]);
    assert_eq!(files(&d.path("a")), want);
    assert_eq!(r.outputs.iter().cloned().collect::<BTreeSet<_>>(), want);
    // `--products` (RenderOptions::products) replaces the scene's list.
    let scene = Scene::load(d.path("scene.toml")).unwrap();
    render_scene(
        &scene,
        &RenderOptions {
            out_dir: d.path("b"),
            products: Some(vec!["reflectance".into()]),
            format: Some(mottle::io::cube_format::CubeFormat::GeoTiff),
            ..Default::default()
        },
        &mut |_, _| {},
    )
    .unwrap();
    assert_eq!(
        files(&d.path("b")),
        set(&["reflectance.tif", "report.json"])
    );
}

#[test]
fn unknown_or_absent_products_are_refused_before_anything_is_written() {
    let d = setup();
    let e = d
        .render(
            &scene("[output]\nproducts = [\"mask\", \"albedo\"]\n", true),
            "a",
            1,
        )
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("scene.toml: [output] products (line ")
            && e.contains(
                "unknown product 'albedo': expected some of reflectance, shaded, radiance, curve-index, mask"
            ),
        "{e}"
    );
    assert!(!d.path("a").exists());
    let e = d
        .render(&scene("[output]\nproducts = [\"shaded\"]\n", false), "b", 1)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("'shaded' is asked for, but this scene has no such output"),
        "{e}"
    );
    assert!(
        !d.path("b").exists(),
        "the folder this render created is removed"
    );
    let e = d
        .render(&scene("[output]\nproducts = []\n", true), "c", 1)
        .unwrap_err()
        .to_string();
    assert!(e.contains("the list is empty"), "{e}");
    for (bad, says) in [
        (
            "format = \"hdf5\"",
            "[output] format = \"hdf5\": expected \"envi\", \"geotiff\" or \"cog\"",
        ),
        (
            "data_type = \"int8\"",
            "[output] data_type = \"int8\": expected \"float32\" or \"uint16\"",
        ),
        (
            "interleave = \"bxx\"",
            "[output] interleave = \"bxx\": expected \"bil\", \"bsq\" or \"bip\"",
        ),
    ] {
        let e = d
            .render(&scene(&format!("[output]\n{bad}\n"), true), "d", 1)
            .unwrap_err()
            .to_string();
        assert!(e.contains(says) && e.contains("scene.toml:"), "{e}");
    }
}

#[test]
fn uint16_cubes_are_reflectance_times_10000_with_nodata_65535() {
    let d = setup();
    d.render(&scene("", true), "f32", 1).unwrap();
    d.render(&scene("[output]\ndata_type = \"uint16\"\n", true), "u16", 1)
        .unwrap();
    for cube in ["reflectance", "shaded"] {
        let hdr = std::fs::read_to_string(d.path(&format!("u16/{cube}.hdr"))).unwrap();
        assert!(hdr.contains("data type = 12"), "{hdr}");
        assert!(hdr.contains("reflectance scale factor = 10000"), "{hdr}");
        assert!(hdr.contains("data ignore value = 65535"), "{hdr}");
        let f = envi(&d.path(&format!("f32/{cube}.hdr")));
        let q = envi(&d.path(&format!("u16/{cube}.hdr")));
        for (&v, &s) in f.data.iter().zip(&q.data) {
            if v == -9999.0 {
                assert_eq!(s, 65535.0);
            } else {
                assert_eq!(s, (v * 10000.0).round(), "{v}");
            }
        }
    }
    // The label images keep their types.
    let hdr = std::fs::read_to_string(d.path("u16/mask.hdr")).unwrap();
    assert!(hdr.contains("data type = 1"), "{hdr}");
}

#[test]
fn bsq_and_bip_cubes_are_a_transpose_of_the_bil_cube() {
    let d = setup();
    d.render(&scene("", true), "bil", 1).unwrap();
    let bil = std::fs::read(d.path("bil/reflectance.bil")).unwrap();
    let (w, h, b) = (30, 20, 11);
    let at = |l: usize, x: usize, k: usize| &bil[((l * b + k) * w + x) * 4..][..4];
    for il in ["bsq", "bip"] {
        d.render(
            &scene(&format!("[output]\ninterleave = \"{il}\"\n"), true),
            il,
            1,
        )
        .unwrap();
        let mut naive = Vec::new();
        match il {
            "bsq" => {
                for k in 0..b {
                    for l in 0..h {
                        for x in 0..w {
                            naive.extend_from_slice(at(l, x, k));
                        }
                    }
                }
            }
            _ => {
                for l in 0..h {
                    for x in 0..w {
                        for k in 0..b {
                            naive.extend_from_slice(at(l, x, k));
                        }
                    }
                }
            }
        }
        assert_eq!(
            std::fs::read(d.path(&format!("{il}/reflectance.{il}"))).unwrap(),
            naive
        );
        let hdr = std::fs::read_to_string(d.path(&format!("{il}/reflectance.hdr"))).unwrap();
        assert!(hdr.contains(&format!("interleave = {il}")), "{hdr}");
        assert!(!d.path(&format!("{il}/reflectance.bil")).exists());
        // One-band label images are unchanged.
        assert_eq!(
            std::fs::read(d.path(&format!("{il}/mask.img"))).unwrap(),
            std::fs::read(d.path("bil/mask.img")).unwrap()
        );
    }
    // A render in another format replaces the earlier one's files (--force).
    let scene_geo = Scene::from_text(
        &scene("[output]\nformat = \"geotiff\"\n", true),
        &d.path("scene.toml"),
    )
    .unwrap();
    render_scene(
        &scene_geo,
        &RenderOptions {
            out_dir: d.path("bsq"),
            force: true,
            ..Default::default()
        },
        &mut |_, _| {},
    )
    .unwrap();
    let left = files(&d.path("bsq"));
    assert!(
        left.contains("reflectance.tif")
            && !left.contains("reflectance.bsq")
            && !left.contains("reflectance.hdr"),
        "{left:?}"
    );
}

#[test]
fn mosaic_refuses_geotiff_windows() {
    let d = setup();
    d.write("scene.toml", &scene("[output]\nformat = \"cog\"\n", true));
    let s = Scene::load(d.path("scene.toml")).unwrap();
    render_scene(
        &s,
        &RenderOptions {
            out_dir: d.path("w0"),
            window: Some(Window {
                col: 0,
                row: 0,
                width: 30,
                height: 10,
            }),
            ..Default::default()
        },
        &mut |_, _| {},
    )
    .unwrap();
    let e = mosaic(&[d.path("w0")], &d.path("m"), false)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("mosaic assembles ENVI outputs only") && e.contains(".tif"),
        "{e}"
    );
}

#[test]
fn the_command_line_refuses_an_unknown_product_or_format_with_exit_code_2() {
    let d = setup();
    d.write("scene.toml", &scene("", true));
    for (args, says) in [
        (
            ["--products", "mask,albedo"],
            "unknown product 'albedo': expected some of reflectance",
        ),
        (
            ["--format", "png"],
            "format 'png': expected envi, geotiff or cog",
        ),
    ] {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_mottle"))
            .arg("render")
            .arg(d.path("scene.toml"))
            .arg("-o")
            .arg(d.path("o"))
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(says), "{err}");
        assert!(!d.path("o").exists());
    }
}

#[test]
fn fewer_products_compute_less_and_write_the_same_bytes() {
    let d = setup();
    let full = d.render(&scene("", true), "full", 2).unwrap();
    let only = |list: &str, out: &str| {
        d.render(
            &scene(&format!("[output]\nproducts = [{list}]\n"), true),
            out,
            2,
        )
        .unwrap()
    };
    // No part needs the sun: no shadow ray is traced, the reflectance is the same bytes.
    let few = only("\"reflectance\", \"mask\"", "few");
    assert!(full.rays.shadow > 0);
    assert_eq!(few.rays.shadow, 0);
    let read = |out: &str, name: &str| std::fs::read(d.path(out).join(name)).unwrap();
    for name in ["reflectance.bil", "mask.img"] {
        assert_eq!(read("few", name), read("full", name), "{name}");
    }
    // The shaded cube alone: its sun and shadows, the same bytes.
    let shaded = only("\"shaded\"", "shaded");
    assert_eq!(shaded.rays.shadow, full.rays.shadow);
    assert_eq!(read("shaded", "shaded.bil"), read("full", "shaded.bil"));
}
