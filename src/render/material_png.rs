//! `material.png` and its legend `materials.json`: the material of every pixel's centre ray as
//! an indexed-colour PNG. The pixel value (palette index) is the material's slot + 1 in the scene
//! file's order, 0 where the centre ray hit nothing; viewers show the palette colours, and
//! programs read the indices (PIL `Image.open(...)` in mode "P", `png` with no transformation).

use std::path::Path;

use serde::Serialize;

use crate::error::{Error, Result};
use crate::io::atomic::{AtomicFile, Staged};
use crate::io::raster::png_write::{PngPixels, encode_png};

/// Colour of "nothing" (index 0).
const NONE_COLOUR: [u8; 3] = [0, 0, 0];

/// Distinct colours for materials 1, 2, … (cycled beyond the list).
const PALETTE: [[u8; 3]; 12] = [
    [31, 119, 180],
    [44, 160, 44],
    [214, 162, 39],
    [200, 200, 200],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
    [255, 127, 14],
];

/// One legend entry of `materials.json`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct LegendEntry {
    /// The value in `material.png`.
    pub value: u16,
    pub name: String,
    pub colour: [u8; 3],
    /// Pixels whose centre ray hit this material.
    pub pixels: u64,
}

/// The colour of palette index `value` (0 = nothing).
pub fn colour(value: usize) -> [u8; 3] {
    if value == 0 {
        NONE_COLOUR
    } else {
        PALETTE[(value - 1) % PALETTE.len()]
    }
}

/// The legend: index 0 ("none") then one entry per material, with `counts[value]` pixels
/// each (0 beyond the slice).
pub fn legend(names: &[String], counts: &[u64]) -> Vec<LegendEntry> {
    std::iter::once("none".to_string())
        .chain(names.iter().cloned())
        .enumerate()
        .map(|(i, name)| LegendEntry {
            value: i as u16,
            name,
            colour: colour(i),
            pixels: counts.get(i).copied().unwrap_or(0),
        })
        .collect()
}

/// Write `codes` (`width × height`, row-major) as an indexed PNG (up to 255 materials) or a
/// 16-bit gray PNG (more) under a temporary name; commit the result to put it in place.
pub fn stage_material_png(
    path: &Path,
    width: usize,
    height: usize,
    codes: &[u16],
    n_materials: usize,
) -> Result<Staged> {
    let mut file = AtomicFile::create(path)?;
    if n_materials >= 256 {
        encode_png(file.writer(), path, width, height, PngPixels::Gray16(codes))?;
        return file.stage();
    }
    {
        let err = |e: png::EncodingError| {
            Error::invalid(format!("{}: cannot encode PNG: {e}", path.display()))
        };
        let mut enc = png::Encoder::new(file.writer(), width as u32, height as u32);
        enc.set_color(png::ColorType::Indexed);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_palette((0..=n_materials).flat_map(colour).collect::<Vec<u8>>());
        let mut w = enc.write_header().map_err(err)?;
        let bytes: Vec<u8> = codes.iter().map(|&c| c as u8).collect();
        w.write_image_data(&bytes).map_err(err)?;
        w.finish().map_err(err)?;
    }
    file.stage()
}
