//! `mottle mosaic`: the output folders of window renders (`mottle render --window`) put
//! together into the full image's cubes. Each tile's `report.json` says where its window sits;
//! the tiles must cover the image exactly once and come from one scene (same bands, same
//! seed). Since a window holds exactly the pixels of the same part of the full render, the
//! mosaic's cubes are byte for byte those of the full render.
//!
//! The cubes are assembled line by line (one output line in memory, read from each tile that
//! covers it), so memory does not grow with the image. The pictures (`material.png`,
//! `preview.png`, whose stretch depends on the whole image) stay per tile.

use std::os::unix::fs::FileExt;
use std::path::{Path, PathBuf};

use super::window::Window;
use crate::error::{Error, Result};
use crate::io::atomic::Staged;
use crate::io::envi::{CubeWriter, EnviHeader, Interleave};

/// One tile: its folder and its window of the full image.
#[derive(Debug, Clone)]
struct Tile {
    dir: PathBuf,
    window: Window,
}

/// What a mosaic made.
#[derive(Debug, Clone, serde::Serialize)]
pub struct MosaicReport {
    pub width: u32,
    pub height: u32,
    pub tiles: usize,
    pub cubes: Vec<String>,
}

/// The window a tile's `report.json` records (the whole image when it has none).
fn read_tile(dir: &Path) -> Result<(Tile, serde_json::Value)> {
    let path = dir.join(super::REPORT);
    let text = crate::io::text::read_text(&path)?;
    let report: serde_json::Value = serde_json::from_str(&text)
        .map_err(|e| Error::parse(&path, Some(e.line()), e.to_string()))?;
    let num = |v: &serde_json::Value, key: &str| -> Result<u32> {
        v.get(key)
            .and_then(serde_json::Value::as_u64)
            .and_then(|n| u32::try_from(n).ok())
            .ok_or_else(|| {
                Error::parse(
                    &path,
                    None,
                    format!("expected '{key}', a whole number, in a report.json of mottle render"),
                )
            })
    };
    let window = match report.get("window") {
        Some(w) => Window {
            col: num(w, "col")?,
            row: num(w, "row")?,
            width: num(w, "width")?,
            height: num(w, "height")?,
        },
        None => Window::full(num(&report, "width")?, num(&report, "height")?),
    };
    Ok((
        Tile {
            dir: dir.to_path_buf(),
            window,
        },
        report,
    ))
}

/// Check that `tiles` cover `width` × `height` exactly once (an area sum and no overlaps).
fn check_cover(tiles: &[Tile], width: u32, height: u32) -> Result<()> {
    for (i, a) in tiles.iter().enumerate() {
        for b in &tiles[i + 1..] {
            let (wa, wb) = (a.window, b.window);
            let apart = wa.col + wa.width <= wb.col
                || wb.col + wb.width <= wa.col
                || wa.row + wa.height <= wb.row
                || wb.row + wb.height <= wa.row;
            if !apart {
                return Err(Error::usage(format!(
                    "tiles {} and {} overlap (windows {},{},{},{} and {},{},{},{}): expected each pixel in one tile",
                    a.dir.display(),
                    b.dir.display(),
                    wa.col,
                    wa.row,
                    wa.width,
                    wa.height,
                    wb.col,
                    wb.row,
                    wb.width,
                    wb.height
                )));
            }
        }
    }
    let area: u64 = tiles.iter().map(|t| t.window.pixels() as u64).sum();
    if area != width as u64 * height as u64 {
        return Err(Error::usage(format!(
            "the {} tiles cover {area} of the {width}×{height} image's {} pixels: expected tiles covering it all (a window is missing)",
            tiles.len(),
            width as u64 * height as u64
        )));
    }
    Ok(())
}

/// Put the window renders in `dirs` together into `out` (created if missing; a folder that
/// holds the cubes already is refused unless `force`).
pub fn mosaic(dirs: &[PathBuf], out: &Path, force: bool) -> Result<MosaicReport> {
    if dirs.is_empty() {
        return Err(Error::usage("mosaic: no tile folders given"));
    }
    let mut tiles = Vec::new();
    let mut first: Option<(PathBuf, serde_json::Value)> = None;
    for d in dirs {
        let (tile, report) = read_tile(d)?;
        if let Some((dir0, r0)) = &first {
            for key in [
                "scene",
                "seed",
                "bands",
                "rays_per_pixel",
                "wavelength_range_um",
            ] {
                if report.get(key) != r0.get(key) {
                    return Err(Error::usage(format!(
                        "{}: its render has {key} {}, but {} has {}: expected tiles of one scene",
                        d.display(),
                        report.get(key).unwrap_or(&serde_json::Value::Null),
                        dir0.display(),
                        r0.get(key).unwrap_or(&serde_json::Value::Null)
                    )));
                }
            }
        } else {
            first = Some((d.clone(), report));
        }
        tiles.push(tile);
    }
    let width = tiles
        .iter()
        .map(|t| t.window.col + t.window.width)
        .max()
        .unwrap_or(0);
    let height = tiles
        .iter()
        .map(|t| t.window.row + t.window.height)
        .max()
        .unwrap_or(0);
    check_cover(&tiles, width, height)?;
    // Every ENVI product of the table (data before headers is kept per cube).
    let names: Vec<&str> = super::envi_data_files()
        .into_iter()
        .filter(|n| tiles[0].dir.join(n).is_file())
        .collect();
    // GeoTIFF tiles are not assembled: say so rather than make a mosaic without them.
    if let Some(tif) = super::all_outputs()
        .into_iter()
        .find(|n| n.ends_with(".tif") && tiles[0].dir.join(n).is_file())
    {
        return Err(Error::usage(format!(
            "{}: holds {tif}: mottle mosaic assembles ENVI outputs only; render the windows with \
             --format envi, mosaic them, and convert the mosaic (e.g. gdal_translate -of COG)",
            tiles[0].dir.display()
        )));
    }
    super::check_output_dir(out, true)?;
    if !force {
        super::refuse_existing(out, names.iter().flat_map(|n| [n.to_string(), hdr_name(n)]))?;
    }
    super::prepare_output_dir(out)?;
    let mut staged: Vec<Staged> = Vec::new();
    let mut headers: Vec<Staged> = Vec::new();
    for name in &names {
        let [d, h] = mosaic_cube(&tiles, name, width, height, &out.join(name))?;
        staged.push(d);
        headers.push(h);
    }
    for f in staged.into_iter().chain(headers) {
        f.commit()?;
    }
    Ok(MosaicReport {
        width,
        height,
        tiles: tiles.len(),
        cubes: names.iter().map(|n| n.to_string()).collect(),
    })
}

fn hdr_name(data: &str) -> String {
    crate::io::envi::header_path_for(Path::new(data))
        .display()
        .to_string()
}

/// One cube of the mosaic, staged: every output line gathered from the tiles that cover it.
fn mosaic_cube(
    tiles: &[Tile],
    name: &str,
    width: u32,
    height: u32,
    out: &Path,
) -> Result<[Staged; 2]> {
    struct Open {
        file: std::fs::File,
        path: PathBuf,
        window: Window,
    }
    let mut header: Option<EnviHeader> = None;
    let mut open = Vec::new();
    for t in tiles {
        let data = t.dir.join(name);
        let hdr_path = crate::io::envi::header_path_for(&data);
        let h = EnviHeader::read(&hdr_path)?;
        let w = t.window;
        let layout_ok = h.samples == w.width as usize
            && h.lines == w.height as usize
            && (h.interleave == Interleave::Bil || h.bands == 1)
            && h.header_offset == 0
            && h.byte_order == 0;
        if !layout_ok {
            return Err(Error::parse(
                &hdr_path,
                None,
                format!(
                    "expected a little-endian BIL cube of {}×{} pixels (the tile's window), as mottle render writes",
                    w.width, w.height
                ),
            ));
        }
        if let Some(h0) = &header
            && (h0.bands != h.bands || h0.data_type != h.data_type || h0.wavelength != h.wavelength)
        {
            return Err(Error::usage(format!(
                "{}: bands or data type differ from the first tile's: expected tiles of one scene",
                hdr_path.display()
            )));
        }
        header.get_or_insert(h);
        let file = std::fs::File::open(&data).map_err(|e| Error::io(&data, e))?;
        open.push(Open {
            file,
            path: data,
            window: w,
        });
    }
    let mut h = header.expect("at least one tile");
    h.samples = width as usize;
    h.lines = height as usize;
    // A map registration is the first tile's: move its origin back to the whole image's.
    if let Some(g) = h
        .map_info
        .as_deref()
        .and_then(|m| crate::io::georef::parse_map_info(m, name).ok())
    {
        let first = open[0].window;
        let t = g.transform;
        let whole = crate::io::georef::Georef {
            transform: crate::io::georef::GeoTransform {
                origin: [
                    t.origin[0] - first.col as f64 * t.pixel_size[0],
                    t.origin[1] + first.row as f64 * t.pixel_size[1],
                ],
                pixel_size: t.pixel_size,
            },
            crs: g.crs,
        };
        h.set_georef(&whole);
    }
    if h.bands == 1 {
        h.interleave = Interleave::Bsq;
    }
    let (bands, size) = (h.bands, h.data_type.size());
    let mut writer = CubeWriter::create(out, h)?;
    let mut line = vec![0u8; width as usize * bands * size];
    let mut tile_line = Vec::new();
    for row in 0..height {
        for t in open
            .iter()
            .filter(|t| (t.window.row..t.window.row + t.window.height).contains(&row))
        {
            let tw = t.window.width as usize;
            tile_line.resize(tw * bands * size, 0);
            let offset = (row - t.window.row) as u64 * tile_line.len() as u64;
            t.file
                .read_exact_at(&mut tile_line, offset)
                .map_err(|e| Error::io(&t.path, e))?;
            // BIL: a line is band after band of `samples` values.
            for k in 0..bands {
                let src = &tile_line[k * tw * size..(k + 1) * tw * size];
                let at = (k * width as usize + t.window.col as usize) * size;
                line[at..at + src.len()].copy_from_slice(src);
            }
        }
        writer.write_encoded_lines(&line, 1)?;
    }
    writer.stage()
}
