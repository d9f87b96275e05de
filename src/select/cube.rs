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
}

impl Gather {
    fn new(family: &CurveFamily, width: usize, interleave: Interleave) -> Self {
        let (n, b) = (family.n_curves(), family.n_bands());
        let table = match interleave {
            Interleave::Bip => family.values().iter().map(|&v| v as f32).collect(),
            Interleave::Bil | Interleave::Bsq => (0..b)
                .flat_map(|k| (0..n).map(move |i| family.curve(i)[k] as f32))
                .collect(),
        };
        Gather {
            interleave,
            width,
            bands: b,
            n_curves: n,
            table,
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
    if let Some((p, &i)) = index
        .iter()
        .enumerate()
        .find(|&(_, &i)| i as usize >= family.n_curves())
    {
        return Err(Error::invalid(format!(
            "pixel (col {}, row {}) chooses curve {i}, but the family has {} curves",
            p % h.samples,
            p / h.samples,
            family.n_curves()
        )));
    }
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
