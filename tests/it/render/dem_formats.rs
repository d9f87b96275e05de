//! A heightfield renders from a DEM in every format docs/scene-format.md lists — PNG (8- and
//! 16-bit), PGM, TIFF (16-bit and float32) and ENVI (float32) — and the same heights give the
//! same image in each: the sunlit cube of a sloped DEM, byte for byte, which differs from that
//! of a flat DEM (so the heights really were read).

use std::fs::File;
use std::io::BufWriter;

use crate::support::render::*;
use tiff::encoder::{TiffEncoder, colortype};

/// DEM samples (W × H): a ramp rising 3 m per cell to the east and 1 m per cell to the north, plus
/// a bump, so the faces have several slopes. Integer heights, 0 … 57.
const W: usize = 12;
const H: usize = 10;
fn height(col: usize, row: usize) -> u16 {
    let north = (H - 1 - row) as u16;
    let bump = if (4..7).contains(&col) && (3..6).contains(&row) {
        6
    } else {
        0
    };
    3 * col as u16 + north + bump
}

fn heights() -> Vec<u16> {
    (0..H)
        .flat_map(|r| (0..W).map(move |c| height(c, r)))
        .collect()
}

/// The scene: the DEM (1 m cells) seen from above by a 10 × 8 px camera, sun from the east at
/// 45°, so the shaded factor follows each face's slope.
fn scene(dem: &str, extra: &str) -> String {
    format!(
        r#"{SENSOR}
[camera]
kind = "orthographic"
centre = [5.5, 4.5]
gsd = 1.0
width = 10
height = 8
altitude = 200.0

[render]
rays_per_pixel = 4
seed = 1

[illumination]
sun_zenith = 45.0
sun_azimuth = 90.0
sky_fraction = 0.1

[[material]]
name = "ground"
curves = "ground.csv"

[[object]]
kind = "heightfield"
name = "terrain"
dem = "{dem}"
cell_size = 1.0
material = "ground"
{extra}
"#
    )
}

fn tiff_u16(path: &std::path::Path, v: &[u16]) {
    let mut enc = TiffEncoder::new(BufWriter::new(File::create(path).unwrap())).unwrap();
    enc.write_image::<colortype::Gray16>(W as u32, H as u32, v)
        .unwrap();
}

fn tiff_f32(path: &std::path::Path, v: &[f32]) {
    let mut enc = TiffEncoder::new(BufWriter::new(File::create(path).unwrap())).unwrap();
    enc.write_image::<colortype::Gray32Float>(W as u32, H as u32, v)
        .unwrap();
}

#[test]
fn every_documented_dem_format_renders_the_same_terrain() {
    let d = Dir::new();
    d.write("ground.csv", &family_csv(1, |_, _| 0.4));
    let h = heights();

    // PNG, 8-bit (heights ≤ 57).
    let h8: Vec<u8> = h.iter().map(|&v| v as u8).collect();
    d.write_png("dem8.png", W as u32, H as u32, &h8);
    // PNG, 16-bit: heights × 256, scaled back by height_scale = 1/256 (exact in binary).
    let h16: Vec<u16> = h.iter().map(|&v| v * 256).collect();
    mottle::io::raster::png_write::write_png_gray16(d.path("dem16.png"), W, H, &h16).unwrap();
    // PGM P5, 8-bit.
    let mut pgm = format!("P5\n{W} {H}\n255\n").into_bytes();
    pgm.extend_from_slice(&h8);
    std::fs::write(d.path("dem.pgm"), pgm).unwrap();
    // TIFF, 16-bit.
    tiff_u16(&d.path("dem16.tif"), &h);
    // TIFF, float32, with fractional values: height + 0.5, undone by height_offset = −0.5.
    let hf: Vec<f32> = h.iter().map(|&v| v as f32 + 0.5).collect();
    tiff_f32(&d.path("demf.tif"), &hf);
    // ENVI float32, little-endian BSQ, heights in metres.
    let raw: Vec<u8> = h.iter().flat_map(|&v| (v as f32).to_le_bytes()).collect();
    std::fs::write(d.path("dem.img"), raw).unwrap();
    d.write(
        "dem.hdr",
        &format!(
            "ENVI\nsamples = {W}\nlines = {H}\nbands = 1\nheader offset = 0\nfile type = ENVI \
             Standard\ndata type = 4\ninterleave = bsq\nbyte order = 0\n"
        ),
    );

    let cases = [
        ("dem8.png", ""),
        ("dem16.png", "height_scale = 0.00390625"),
        ("dem.pgm", ""),
        ("dem16.tif", ""),
        ("demf.tif", "height_offset = -0.5"),
        ("dem.hdr", ""),
        ("dem.img", ""),
    ];
    let mut shaded = Vec::new();
    for (i, (dem, extra)) in cases.iter().enumerate() {
        let out = format!("out{i}");
        let r = d
            .render(&scene(dem, extra), &out, 1)
            .unwrap_or_else(|e| panic!("{dem}: {e}"));
        assert_eq!(r.pixels.full, 80, "{dem}: every pixel sees the terrain");
        shaded.push(std::fs::read(d.path(&format!("{out}/shaded.bil"))).unwrap());
    }
    for (i, s) in shaded.iter().enumerate().skip(1) {
        assert!(
            s == &shaded[0],
            "{} renders differently from {}",
            cases[i].0,
            cases[0].0
        );
    }

    // A flat DEM of the same size gives another image: the heights matter.
    d.write_png("flat.png", W as u32, H as u32, &[10u8; W * H]);
    d.render(&scene("flat.png", ""), "flat", 1).unwrap();
    let flat = std::fs::read(d.path("flat/shaded.bil")).unwrap();
    assert!(
        flat != shaded[0],
        "a sloped DEM must shade differently from a flat one"
    );
}
