//! The selection cube: every pixel's spectrum is its chosen curve, written as an ENVI float32
//! cube (BIL unless asked otherwise) streamed block of lines by block of lines.
//!
//! Each block is gathered straight into the file's layout from an f32 copy of the family
//! (rows of a block in parallel), and handed to a writer thread while the next block is
//! gathered. At most [`BUFFERS`] blocks of about [`BLOCK_BYTES`] exist at any time, so memory
//! stays bounded whatever the cube's size.

use std::sync::mpsc::{TryRecvError, channel, sync_channel};

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::io::envi::{CubeWriter, DataType, EnviHeader, Interleave};
use crate::io::geotiff::GeoTiffWriter;
use crate::spectral::{CurveFamily, WavelengthUnit};

/// Target size of one block of lines (bytes); a block is at least one line.
pub const BLOCK_BYTES: usize = 4 << 20;
/// Blocks alive at once: one being gathered, one queued, one being written.
pub const BUFFERS: usize = 3;

/// The ENVI header of a `width × height` selection cube of `family`: float32, `interleave`,
/// wavelengths in µm and one band name per wavelength.
pub fn cube_header(
    family: &CurveFamily,
    width: usize,
    height: usize,
    interleave: Interleave,
) -> EnviHeader {
    let wl = family.wavelengths().as_slice();
    let mut h = EnviHeader::new(width, height, wl.len(), DataType::F32, interleave);
    h.wavelength_units = Some(WavelengthUnit::Micrometers);
    h.wavelength = Some(wl.to_vec());
    h.band_names = Some(wl.iter().map(|w| format!("{w} um")).collect());
    h
}

/// The family as f32 in the order the gather reads it: band-major (`t[k·N + i]`) for BIL and
/// BSQ, where one band of a row is gathered at a time; curve-major (`t[i·B + k]`) for BIP,
/// where a pixel's whole spectrum is one copy.
struct Gather {
    interleave: Interleave,
    width: usize,
    bands: usize,
    n_curves: usize,
    table: Vec<f32>,
    /// BIL and BSQ with at most 256 curves: each band's values padded to 256 entries, looked up
    /// by u8 indices, so the look-up needs no bounds check (about a third faster).
    small: Option<Vec<[f32; 256]>>,
}

impl Gather {
    fn new(family: &CurveFamily, width: usize, interleave: Interleave) -> Self {
        let (n, b) = (family.n_curves(), family.n_bands());
        let table: Vec<f32> = match interleave {
            Interleave::Bip => family.values().iter().map(|&v| v as f32).collect(),
            Interleave::Bil | Interleave::Bsq => (0..b)
                .flat_map(|k| (0..n).map(move |i| family.curve(i)[k] as f32))
                .collect(),
        };
        let small = (n <= 256 && interleave != Interleave::Bip).then(|| {
            table
                .chunks_exact(n)
                .map(|band| {
                    let mut t = [0f32; 256];
                    t[..n].copy_from_slice(band);
                    t
                })
                .collect()
        });
        Gather {
            interleave,
            width,
            bands: b,
            n_curves: n,
            table,
            small,
        }
    }

    /// Values of one line.
    fn line_len(&self) -> usize {
        self.width * self.bands
    }

    /// Fill `out` (whole lines, in the file's layout; BSQ as `[band][line][sample]` for the
    /// block) from the chosen curves of those lines, `index` (row-major).
    fn fill(&self, index: &[u32], out: &mut [f32]) {
        let (w, b, n) = (self.width, self.bands, self.n_curves);
        let t = &self.table;
        if let Some(small) = &self.small {
            // Indices are checked below the curve count (≤ 256) before any block is filled.
            let idx8: Vec<u8> = index.iter().map(|&i| i as u8).collect();
            match self.interleave {
                Interleave::Bil => {
                    out.par_chunks_mut(w * b)
                        .zip(idx8.par_chunks(w))
                        .for_each(|(line, idx)| {
                            for (dst, band) in line.chunks_exact_mut(w).zip(small) {
                                gather_band_u8(dst, idx, band);
                            }
                        })
                }
                _ => out
                    .par_chunks_mut(index.len())
                    .zip(small.par_iter())
                    .for_each(|(dst, band)| gather_band_u8(dst, &idx8, band)),
            }
            return;
        }
        match self.interleave {
            Interleave::Bil => {
                out.par_chunks_mut(w * b)
                    .zip(index.par_chunks(w))
                    .for_each(|(line, idx)| {
                        for (k, dst) in line.chunks_exact_mut(w).enumerate() {
                            gather_band(dst, idx, &t[k * n..(k + 1) * n]);
                        }
                    })
            }
            Interleave::Bsq => {
                let plane = index.len();
                out.par_chunks_mut(plane).enumerate().for_each(|(k, dst)| {
                    gather_band(dst, index, &t[k * n..(k + 1) * n]);
                })
            }
            Interleave::Bip => {
                out.par_chunks_mut(w * b)
                    .zip(index.par_chunks(w))
                    .for_each(|(line, idx)| {
                        for (px, &i) in line.chunks_exact_mut(b).zip(idx) {
                            let i = i as usize;
                            px.copy_from_slice(&t[i * b..(i + 1) * b]);
                        }
                    })
            }
        }
    }
}

/// `dst[x] = band[index[x]]`: one band of one or more rows.
#[inline]
fn gather_band(dst: &mut [f32], index: &[u32], band: &[f32]) {
    for (d, &i) in dst.iter_mut().zip(index) {
        *d = band[i as usize];
    }
}

/// `dst[x] = band[index[x]]` with u8 indices into a 256-entry band: no bounds check needed.
#[inline]
fn gather_band_u8(dst: &mut [f32], index: &[u8], band: &[f32; 256]) {
    for (d, &i) in dst.iter_mut().zip(index) {
        *d = band[i as usize];
    }
}

/// Write the cube of `index` (row-major, one chosen curve per pixel, the cube's
/// `samples × lines`) into `cube` and finish it (data, then header, renamed onto their names).
///
/// `progress` is called with the number of lines after each block is handed to the writer.
/// On any error the cube's temporary files are removed and nothing appears under its name.
pub fn write_selection_cube(
    cube: CubeWriter,
    family: &CurveFamily,
    index: &[u32],
    mut progress: impl FnMut(usize),
) -> Result<()> {
    let h = cube.header().clone();
    if h.data_type != DataType::F32
        || h.bands != family.n_bands()
        || index.len() != h.samples * h.lines
    {
        return Err(Error::invalid(format!(
            "selection cube: a header of {}×{}×{} ({:?}) cannot hold {} chosen curves of a {}-band \
             family: expected float32, {} bands and one index per pixel",
            h.samples,
            h.lines,
            h.bands,
            h.data_type,
            index.len(),
            family.n_bands(),
            family.n_bands()
        )));
    }
    check_choices(family, index, h.samples)?;
    let gather = Gather::new(family, h.samples, h.interleave);
    let line_len = gather.line_len();
    let lines_per_block = (BLOCK_BYTES / (line_len * 4)).clamp(1, h.lines);
    let block_len = lines_per_block * line_len;

    // Full blocks go to the writer thread; emptied buffers come back for reuse.
    let (full_tx, full_rx) = sync_channel::<(Vec<f32>, usize)>(1);
    let (empty_tx, empty_rx) = channel::<Vec<f32>>();
    let mut cube = cube;
    let written = std::thread::scope(|s| {
        let writer = s.spawn(move || -> Result<CubeWriter> {
            for (buf, n_lines) in full_rx {
                cube.write_encoded_lines(
                    bytemuck::cast_slice(&buf[..n_lines * line_len]),
                    n_lines,
                )?;
                let _ = empty_tx.send(buf);
            }
            Ok(cube)
        });
        let mut allocated = 0;
        for rows in index.chunks(lines_per_block * h.samples) {
            let n_lines = rows.len() / h.samples;
            let mut buf = match empty_rx.try_recv() {
                Ok(b) => b,
                Err(TryRecvError::Empty) if allocated < BUFFERS => {
                    allocated += 1;
                    vec![0f32; block_len]
                }
                Err(TryRecvError::Empty) => match empty_rx.recv() {
                    Ok(b) => b,
                    Err(_) => break, // the writer stopped: its error is reported below
                },
                Err(TryRecvError::Disconnected) => break,
            };
            let out = &mut buf[..n_lines * line_len];
            gather.fill(rows, out);
            to_little_endian(out);
            if full_tx.send((buf, n_lines)).is_err() {
                break;
            }
            progress(n_lines);
        }
        drop(full_tx);
        writer.join().expect("the cube writer thread panicked")
    })?;
    written.finish()
}

/// Every chosen curve must be one of the family's.
fn check_choices(family: &CurveFamily, index: &[u32], width: usize) -> Result<()> {
    match index
        .iter()
        .enumerate()
        .find(|&(_, &i)| i as usize >= family.n_curves())
    {
        Some((p, &i)) => Err(Error::invalid(format!(
            "pixel (col {}, row {}) chooses curve {i}, but the family has {} curves",
            p % width,
            p / width,
            family.n_curves()
        ))),
        None => Ok(()),
    }
}

/// Write the selection of `index` (row-major, the image's width × height) as the GeoTIFF
/// `tiff` and commit it: each pixel's spectrum is handed over straight from an f32 copy of the
/// family, a strip of tile rows at a time (the writer compresses each strip's tiles in
/// parallel). `progress` is called with the lines written after each strip. On any error
/// nothing appears under the file's name.
pub fn write_selection_tiff(
    mut tiff: GeoTiffWriter,
    family: &CurveFamily,
    index: &[u32],
    mut progress: impl FnMut(usize),
) -> Result<()> {
    let (width, b) = (tiff.width(), family.n_bands());
    if tiff.bands() != b || index.len() != width * tiff.height() {
        return Err(Error::invalid(format!(
            "selection GeoTIFF: an image of {width}×{}×{} cannot hold {} chosen curves of a \
             {b}-band family",
            tiff.height(),
            tiff.bands(),
            index.len()
        )));
    }
    check_choices(family, index, width)?;
    let table: Vec<f32> = family.values().iter().map(|&v| v as f32).collect();
    let mut scratch = Vec::new();
    for rows in index.chunks(tiff.tile_size() * width) {
        let pixels = rows
            .iter()
            .map(|&i| &table[i as usize * b..(i as usize + 1) * b]);
        tiff.write_pixels_with(pixels, &mut scratch)?;
        progress(rows.len() / width);
    }
    tiff.stage()?.commit()
}

/// ENVI data here is little endian; f32 values are already in that order on little-endian
/// machines, and byte-swapped in place on the others.
#[inline]
fn to_little_endian(values: &mut [f32]) {
    if cfg!(target_endian = "big") {
        for v in values {
            *v = f32::from_bits(v.to_bits().swap_bytes());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::geotiff::TiffLayout;
    use crate::spectral::Wavelengths;

    fn family() -> CurveFamily {
        let wl = Wavelengths::new(vec![0.4, 0.5, 0.6]).unwrap();
        let values = vec![0.1, 0.2, 0.3, 0.4, 0.5, 0.6];
        CurveFamily::new(wl, vec!["a".into(), "b".into()], values).unwrap()
    }

    fn cube(il: Interleave) -> Vec<f32> {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.img");
        let f = family();
        let w = CubeWriter::create(&p, cube_header(&f, 2, 2, il)).unwrap();
        write_selection_cube(w, &f, &[0, 1, 1, 0], |_| {}).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        bytes
            .chunks(4)
            .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
            .collect()
    }

    #[test]
    fn every_interleave_holds_the_chosen_curves() {
        let (a, b) = ([0.1f32, 0.2, 0.3], [0.4f32, 0.5, 0.6]);
        // BIP: pixel after pixel, whole spectra.
        let bip: Vec<f32> = [a, b, b, a].concat();
        assert_eq!(cube(Interleave::Bip), bip);
        // BIL: line 0 = band 0 of (a, b), band 1 …; line 1 = (b, a).
        let bil = vec![0.1, 0.4, 0.2, 0.5, 0.3, 0.6, 0.4, 0.1, 0.5, 0.2, 0.6, 0.3];
        assert_eq!(cube(Interleave::Bil), bil);
        // BSQ: band 0 plane (a b / b a), then band 1, band 2.
        let bsq = vec![0.1, 0.4, 0.4, 0.1, 0.2, 0.5, 0.5, 0.2, 0.3, 0.6, 0.6, 0.3];
        assert_eq!(cube(Interleave::Bsq), bsq);
    }

    #[test]
    fn families_beyond_256_curves_take_the_general_path() {
        // 300 curves (no u8 indices): value of curve i at band k is i + k/10.
        let wl = Wavelengths::new(vec![0.4, 0.5, 0.6]).unwrap();
        let values = (0..300)
            .flat_map(|i| (0..3).map(move |k| i as f64 + k as f64 / 10.0))
            .collect();
        let f = CurveFamily::new(wl, (0..300).map(|i| format!("c{i}")).collect(), values).unwrap();
        let (w, h) = (7, 5);
        let index: Vec<u32> = (0..w * h).map(|p| (p as u32 * 37) % 300).collect();
        for il in [Interleave::Bil, Interleave::Bsq, Interleave::Bip] {
            let dir = tempfile::tempdir().unwrap();
            let p = dir.path().join("c.img");
            let cw = CubeWriter::create(&p, cube_header(&f, w, h, il)).unwrap();
            write_selection_cube(cw, &f, &index, |_| {}).unwrap();
            let v: Vec<f32> = std::fs::read(&p)
                .unwrap()
                .chunks(4)
                .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
                .collect();
            for (px, &i) in index.iter().enumerate() {
                let (row, col) = (px / w, px % w);
                for k in 0..3 {
                    let at = match il {
                        Interleave::Bil => (row * 3 + k) * w + col,
                        Interleave::Bsq => (k * h + row) * w + col,
                        Interleave::Bip => px * 3 + k,
                    };
                    assert_eq!(
                        v[at],
                        (i as f64 + k as f64 / 10.0) as f32,
                        "{il:?} pixel {px} band {k}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_geotiff_selection_holds_the_chosen_curves() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.tif");
        let f = family();
        let (w, h) = (300, 260);
        let index: Vec<u32> = (0..w * h).map(|p| ((p * 7) % 11 % 2) as u32).collect();
        for layout in [TiffLayout::Streamed, TiffLayout::CloudOptimized] {
            let header = cube_header(&f, w, h, Interleave::Bil);
            let t = GeoTiffWriter::create(&p, &header, layout).unwrap();
            write_selection_tiff(t, &f, &index, |_| {}).unwrap();
            let r =
                crate::io::raster::read_raster(&p, crate::io::raster::BandSelection::All).unwrap();
            for (px, &i) in index.iter().enumerate() {
                for k in 0..3 {
                    let want = f.curve(i as usize)[k] as f32 as f64;
                    assert_eq!(
                        r.value(k, px % w, px / w),
                        want,
                        "{layout:?} pixel {px} band {k}"
                    );
                }
            }
        }
        let t = GeoTiffWriter::create(
            &p,
            &cube_header(&f, 2, 1, Interleave::Bil),
            TiffLayout::Streamed,
        )
        .unwrap();
        let e = write_selection_tiff(t, &f, &[0, 2], |_| {})
            .unwrap_err()
            .to_string();
        assert!(e.contains("(col 1, row 0) chooses curve 2"), "{e}");
    }

    #[test]
    fn an_index_outside_the_family_is_refused_and_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let f = family();
        let w = CubeWriter::create(
            dir.path().join("c.bil"),
            cube_header(&f, 2, 1, Interleave::Bil),
        )
        .unwrap();
        let e = write_selection_cube(w, &f, &[0, 2], |_| {})
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("(col 1, row 0) chooses curve 2") && e.contains("2 curves"),
            "{e}"
        );
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
