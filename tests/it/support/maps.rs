//! Helpers shared by the projection and map tests (`tests/it/project/`, `tests/it/maps/`,
//! `tests/maps_no_alloc.rs`).
#![allow(dead_code)]

use std::path::PathBuf;
use std::sync::Arc;

use mottle::io::curves::{ReadOptions, read_curves};
use mottle::io::raster::{BandSelection, Raster, Samples, read_raster};
use mottle::spectral::CurveFamily;

/// A file of the repository's `data/` folder.
pub fn data(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join(rel)
}

/// The real Landsat-7 gray image the classification is derived from.
pub const LANDSAT_GRAY: &str = "textures/aerial_landsat7_bahamas_gray.png";
/// The committed classification (see `data/SOURCES.md`).
pub const CLASSES_PNG: &str = "maps/bahamas_classes.png";

/// The brightness classes of the classification: (name, DC written, gray levels).
pub const CLASSES: [(&str, u8, std::ops::Range<u16>); 4] = [
    ("water", 0, 0..40),
    ("vegetation", 85, 40..100),
    ("bare", 170, 100..180),
    ("cloud", 255, 180..256),
];

/// The class DC of one gray level.
pub fn classify(gray: u8) -> u8 {
    CLASSES
        .iter()
        .find(|(_, _, r)| r.contains(&(gray as u16)))
        .map(|c| c.1)
        .unwrap()
}

pub fn read_single(rel: &str) -> Raster {
    read_raster(data(rel), BandSelection::Single).unwrap()
}

/// An 8-bit single-band raster from row-major DCs.
pub fn gray8(width: usize, height: usize, dcs: Vec<u8>) -> Raster {
    Raster::new(width, height, 1, Samples::U8(dcs), "test.png").unwrap()
}

/// A float raster with `bands` bands, band-sequential.
pub fn float(width: usize, height: usize, bands: usize, v: Vec<f32>) -> Raster {
    Raster::new(width, height, bands, Samples::F32(v), "test.envi").unwrap()
}

/// A measured curve family from the repository data.
pub fn family(rel: &str) -> Arc<CurveFamily> {
    Arc::new(
        read_curves(data(rel), &ReadOptions::default())
            .unwrap()
            .family,
    )
}

/// Write an 8-bit gray PNG with the `png` crate.
pub fn write_gray_png(path: &std::path::Path, width: usize, height: usize, dcs: &[u8]) {
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, width as u32, height as u32);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().unwrap();
        w.write_image_data(dcs).unwrap();
    }
    std::fs::write(path, bytes).unwrap();
}

/// Write a PNG with `channels` 8-bit channels (1 gray, 2 gray+alpha, 3 RGB, 4 RGBA) from
/// pixel-interleaved samples.
pub fn write_png(path: &std::path::Path, width: usize, height: usize, channels: usize, px: &[u8]) {
    let color = match channels {
        1 => png::ColorType::Grayscale,
        2 => png::ColorType::GrayscaleAlpha,
        3 => png::ColorType::Rgb,
        _ => png::ColorType::Rgba,
    };
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, width as u32, height as u32);
        enc.set_color(color);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().unwrap();
        w.write_image_data(px).unwrap();
    }
    std::fs::write(path, bytes).unwrap();
}
