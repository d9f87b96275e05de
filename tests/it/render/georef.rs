//! Georeferenced scenes: a GeoTIFF DEM and a GeoTIFF material map in UTM place themselves
//! (`georeferenced = true`), the orthographic camera's outputs carry the matching `map info`
//! and WKT, and the draped labels reproduce the map where camera and map grids coincide. Bad
//! registrations are refused with messages that name the file.

use std::fs::File;
use std::path::Path;

use crate::support::render::*;
use mottle::io::georef::{Crs, parse_map_info};
use tiff::encoder::{TiffEncoder, colortype};
use tiff::tags::Tag;

/// Upper-left corner of both rasters, UTM 33N.
const X0: f64 = 500_000.0;
const Y0: f64 = 4_200_000.0;
const DEM_W: u32 = 40;
const DEM_H: u32 = 30;
/// DEM cell 2 m; the material map has 1 m texels over the same area.
const CELL: f64 = 2.0;

/// GeoKeyDirectory of a projected system `epsg`; `point` for PixelIsPoint.
fn keys(epsg: u16, point: bool) -> Vec<u16> {
    vec![
        1,
        1,
        0,
        3,
        1024,
        0,
        1,
        1,
        1025,
        0,
        1,
        if point { 2 } else { 1 },
        3072,
        0,
        1,
        epsg,
    ]
}

enum Place<'a> {
    /// Pixel scale and one tie point (i, j, 0, x, y, 0).
    Tie([f64; 3], [f64; 6], &'a [u16]),
    /// A full 4 × 4 model transformation.
    Matrix([f64; 16], &'a [u16]),
    None,
}

fn geo_tags<
    W: std::io::Write + std::io::Seek,
    C: colortype::ColorType,
    K: tiff::encoder::TiffKind,
>(
    img: &mut tiff::encoder::ImageEncoder<'_, W, C, K>,
    place: &Place,
) {
    let enc = img.encoder();
    match place {
        Place::Tie(scale, tie, keys) => {
            enc.write_tag(Tag::ModelPixelScaleTag, &scale[..]).unwrap();
            enc.write_tag(Tag::ModelTiepointTag, &tie[..]).unwrap();
            enc.write_tag(Tag::GeoKeyDirectoryTag, *keys).unwrap();
        }
        Place::Matrix(m, keys) => {
            enc.write_tag(Tag::ModelTransformationTag, &m[..]).unwrap();
            enc.write_tag(Tag::GeoKeyDirectoryTag, *keys).unwrap();
        }
        Place::None => {}
    }
}

fn write_f32(path: &Path, w: u32, h: u32, data: &[f32], place: &Place) {
    let mut enc = TiffEncoder::new(File::create(path).unwrap()).unwrap();
    let mut img = enc.new_image::<colortype::Gray32Float>(w, h).unwrap();
    geo_tags(&mut img, place);
    img.write_data(data).unwrap();
}

fn write_u8(path: &Path, w: u32, h: u32, data: &[u8], place: &Place) {
    let mut enc = TiffEncoder::new(File::create(path).unwrap()).unwrap();
    let mut img = enc.new_image::<colortype::Gray8>(w, h).unwrap();
    geo_tags(&mut img, place);
    img.write_data(data).unwrap();
}

fn label_dc(c: u32, r: u32) -> u8 {
    [10, 20, 30][((c / 7 + r / 5) % 3) as usize]
}

/// The DEM (2 m, PixelIsArea) and the label map (1 m) of the tests, both EPSG:32633.
fn write_inputs(d: &Dir, dem_point: bool) {
    let dem: Vec<f32> = (0..DEM_H)
        .flat_map(|r| (0..DEM_W).map(move |c| 100.0 + 0.5 * c as f32 + 0.25 * r as f32))
        .collect();
    let k = keys(32633, dem_point);
    // PixelIsPoint: the tie point is the centre of the first texel.
    let (tx, ty) = if dem_point {
        (X0 + CELL / 2.0, Y0 - CELL / 2.0)
    } else {
        (X0, Y0)
    };
    write_f32(
        &d.path("dem.tif"),
        DEM_W,
        DEM_H,
        &dem,
        &Place::Tie([CELL, CELL, 0.0], [0.0, 0.0, 0.0, tx, ty, 0.0], &k),
    );
    let (mw, mh) = (DEM_W * 2, DEM_H * 2);
    let labels: Vec<u8> = (0..mh)
        .flat_map(|r| (0..mw).map(move |c| label_dc(c, r)))
        .collect();
    let k = keys(32633, false);
    write_u8(
        &d.path("labels.tif"),
        mw,
        mh,
        &labels,
        &Place::Tie([1.0, 1.0, 0.0], [0.0, 0.0, 0.0, X0, Y0, 0.0], &k),
    );
    d.write(
        "grass.csv",
        &family_csv(3, |i, w| 0.05 + 0.05 * i as f64 * w),
    );
    d.write("soil.csv", &family_csv(2, |i, w| 0.2 + 0.1 * i as f64 * w));
    d.write("rock.csv", &family_csv(1, |_, _| 0.3));
}

/// A scene over the inputs: the camera covers map columns `c0..c0+w`, rows `r0..r0+h` of the
/// 1 m label grid (away from the DEM's outer half-cell, which the terrain does not cover).
fn scene(c0: u32, r0: u32, w: u32, h: u32, dem_extra: &str, map_extra: &str) -> String {
    let cx = X0 + c0 as f64 + w as f64 / 2.0;
    let cy = Y0 - r0 as f64 - h as f64 / 2.0;
    format!(
        r#"{SENSOR}
[camera]
kind = "orthographic"
centre = [{cx}, {cy}]
gsd = 1.0
width = {w}
height = {h}

[render]
rays_per_pixel = 1

[[material]]
name = "ground"
curves = "rock.csv"
maps = ["labels"]

[[material]]
name = "grass"
curves = "grass.csv"

[[material]]
name = "soil"
curves = "soil.csv"

[[material]]
name = "rock"
curves = "rock.csv"

[[map]]
name = "labels"
type = "material"
image = "labels.tif"
projector = {{ type = "drape", georeferenced = true{map_extra} }}
unlisted = "error"
lut = [
  {{ dc = 10, material = "grass" }},
  {{ dc = 20, material = "soil" }},
  {{ dc = 30, material = "rock" }},
]

[[object]]
kind = "heightfield"
dem = "dem.tif"
georeferenced = true
material = "ground"
{dem_extra}
"#
    )
}

#[test]
fn a_utm_dem_and_map_place_themselves_and_the_outputs_are_map_registered() {
    let d = Dir::new();
    write_inputs(&d, false);
    let (c0, r0, w, h) = (3, 4, 70, 50);
    d.render(&scene(c0, r0, w, h, "", ""), "out", 2).unwrap();

    // Every ENVI output carries the camera's grid in EPSG:32633.
    let names = ["reflectance", "shaded", "curve-index", "mask"];
    for name in names
        .into_iter()
        .chain(["abundance", "object-id", "shadow"])
    {
        let hdr = d.path(&format!("out/{name}.hdr"));
        if !hdr.exists() {
            assert!(["shaded", "shadow"].contains(&name), "{name} is written");
            continue;
        }
        let text = std::fs::read_to_string(&hdr).unwrap();
        let header = mottle::io::envi::EnviHeader::parse(&text, &hdr).unwrap();
        let g = parse_map_info(header.map_info.as_deref().unwrap(), "out").unwrap();
        assert_eq!(g.crs, Crs::from_epsg(32633, "t").unwrap(), "{name}");
        assert_eq!(
            g.transform.origin,
            [X0 + c0 as f64, Y0 - r0 as f64],
            "{name}"
        );
        assert_eq!(g.transform.pixel_size, [1.0, 1.0]);
        assert!(
            text.contains("coordinate system string = {PROJCS[\"WGS 84 / UTM zone 33N\""),
            "{text}"
        );
    }

    // The labels reproduce the map texel for texel (camera and map grids coincide).
    let (pw, ph, mat) = png_indices(&d.path("out/material.png"));
    assert_eq!((pw, ph), (w, h));
    for r in 0..h {
        for c in 0..w {
            let expect = match label_dc(c + c0, r + r0) {
                10 => 2,
                20 => 3,
                _ => 4,
            };
            assert_eq!(mat[(r * w + c) as usize], expect, "pixel ({c}, {r})");
        }
    }
}

#[test]
fn pixel_is_point_dems_land_where_pixel_is_area_ones_do() {
    let area = Dir::new();
    write_inputs(&area, false);
    let point = Dir::new();
    write_inputs(&point, true);
    let s = scene(3, 4, 70, 50, "", "");
    area.render(&s, "out", 1).unwrap();
    point.render(&s, "out", 1).unwrap();
    let a = std::fs::read(area.path("out/reflectance.bil")).unwrap();
    let p = std::fs::read(point.path("out/reflectance.bil")).unwrap();
    assert!(
        a == p,
        "a PixelIsPoint DEM tied at its first texel's centre must render the same"
    );
}

fn render_err(d: &Dir, scene: &str) -> String {
    let e = d.render(scene, "out", 1).unwrap_err().to_string();
    assert!(!d.path("out").exists(), "nothing may be written: {e}");
    e
}

#[test]
fn bad_registrations_are_refused_naming_the_file() {
    let d = Dir::new();
    write_inputs(&d, false);
    let good = scene(3, 4, 70, 50, "", "");

    // Keys the file already fixes.
    let e = render_err(&d, &scene(3, 4, 70, 50, "cell_size = 2.0", ""));
    assert!(e.contains("`cell_size`") && e.contains("dem.tif"), "{e}");
    let e = render_err(&d, &scene(3, 4, 70, 50, "translate = [1.0, 0.0, 0.0]", ""));
    assert!(e.contains("`translate`"), "{e}");
    let e = render_err(&d, &scene(3, 4, 70, 50, "", ", gsd = 1.0"));
    assert!(e.contains("`gsd`") && e.contains("labels.tif"), "{e}");

    // No geokeys.
    write_u8(&d.path("labels.tif"), 80, 60, &[10; 80 * 60], &Place::None);
    let e = render_err(&d, &good);
    assert!(
        e.contains("labels.tif") && e.contains("no map registration"),
        "{e}"
    );

    // Two coordinate systems: the map in UTM 34N.
    let k = keys(32634, false);
    write_u8(
        &d.path("labels.tif"),
        80,
        60,
        &[10; 80 * 60],
        &Place::Tie([1.0, 1.0, 0.0], [0.0, 0.0, 0.0, X0, Y0, 0.0], &k),
    );
    let e = render_err(&d, &good);
    assert!(
        e.contains("EPSG:32634") && e.contains("EPSG:32633") && e.contains("dem.tif"),
        "{e}"
    );

    // A rotated (sheared) transform.
    let k = keys(32633, false);
    #[rustfmt::skip]
    let m = [1.0, 0.1, 0.0, X0, 0.0, -1.0, 0.0, Y0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    write_u8(
        &d.path("labels.tif"),
        80,
        60,
        &[10; 80 * 60],
        &Place::Matrix(m, &k),
    );
    let e = render_err(&d, &good);
    assert!(
        e.contains("labels.tif") && e.contains("rotated or sheared"),
        "{e}"
    );

    // A system mottle cannot describe (Web Mercator).
    let k = keys(3857, false);
    write_u8(
        &d.path("labels.tif"),
        80,
        60,
        &[10; 80 * 60],
        &Place::Tie([1.0, 1.0, 0.0], [0.0, 0.0, 0.0, X0, Y0, 0.0], &k),
    );
    let e = render_err(&d, &good);
    assert!(e.contains("EPSG:3857") && e.contains("labels.tif"), "{e}");

    // A geokey directory that claims more keys than it holds.
    write_u8(
        &d.path("labels.tif"),
        80,
        60,
        &[10; 80 * 60],
        &Place::Tie(
            [1.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, X0, Y0, 0.0],
            &[1, 1, 0, 9, 1024, 0, 1, 1],
        ),
    );
    let e = render_err(&d, &good);
    assert!(e.contains("labels.tif") && e.contains("truncated"), "{e}");

    // A PNG cannot be georeferenced.
    d.write_png("labels.png", 8, 8, &[10; 64]);
    let e = render_err(&d, &good.replace("labels.tif", "labels.png"));
    assert!(
        e.contains("labels.png") && e.contains("no map registration"),
        "{e}"
    );
}

#[test]
fn a_rotated_camera_over_a_georeferenced_scene_warns_and_writes_no_registration() {
    let d = Dir::new();
    write_inputs(&d, false);
    let s = scene(3, 4, 70, 50, "", "").replace("gsd = 1.0\n", "gsd = 1.0\nrotation = 30.0\n");
    let scene_path = d.path("scene.toml");
    std::fs::write(&scene_path, &s).unwrap();
    let loaded = mottle::scene::Scene::load(&scene_path).unwrap();
    assert!(loaded.registration().is_none());
    assert!(
        loaded
            .warnings
            .iter()
            .any(|w| w.contains("no map registration")),
        "{:?}",
        loaded.warnings
    );
}

#[test]
fn an_envi_map_with_map_info_places_itself_like_the_geotiff() {
    let d = Dir::new();
    write_inputs(&d, false);
    let s = scene(3, 4, 70, 50, "", "");
    d.render(&s, "tif", 1).unwrap();
    // The same labels as an ENVI image with `map info` (reference pixel at the first texel's
    // centre, to exercise the corner shift).
    let (mw, mh) = (DEM_W * 2, DEM_H * 2);
    let labels: Vec<u8> = (0..mh)
        .flat_map(|r| (0..mw).map(move |c| label_dc(c, r)))
        .collect();
    std::fs::write(d.path("labels.img"), &labels).unwrap();
    d.write(
        "labels.hdr",
        &format!(
            "ENVI\nsamples = {mw}\nlines = {mh}\nbands = 1\nheader offset = 0\nfile type = ENVI \
             Standard\ndata type = 1\ninterleave = bsq\nbyte order = 0\nmap info = {{UTM, 1.5, \
             1.5, {}, {}, 1.0, 1.0, 33, North, WGS-84, units=Meters}}\n",
            X0 + 0.5,
            Y0 - 0.5
        ),
    );
    d.render(&s.replace("labels.tif", "labels.img"), "envi", 1)
        .unwrap();
    for f in ["material.png", "reflectance.bil", "reflectance.hdr"] {
        assert_eq!(
            std::fs::read(d.path(&format!("tif/{f}"))).unwrap(),
            std::fs::read(d.path(&format!("envi/{f}"))).unwrap(),
            "{f}"
        );
    }
}
