//! Streaming, atomic writer for ENVI image cubes (BSQ, BIL, BIP; data types 1, 2, 4, 5, 12).
//!
//! The writer never holds the cube: callers hand it whole image lines as they are produced, and
//! it converts them to the file's interleave and data type on the way out. Data and header are
//! written under temporary names and renamed by [`CubeWriter::finish`] (data first, then header),
//! so an interrupted run leaves no cube under the final name.

use std::io::{Seek, SeekFrom};
use std::os::unix::fs::FileExt;
use std::path::{Path, PathBuf};

use super::header::{EnviHeader, Interleave};
use super::interleave::{BlockLayout, Part, Sample, encode_parts_par, encode_pixels};
use super::part_writer::PartWriter;
use crate::error::{Error, Result};
use crate::io::atomic::{AtomicFile, Staged};

/// The header file that belongs to an ENVI data file: `name.hdr` beside `name.bil`.
pub fn header_path_for(data_path: &Path) -> PathBuf {
    data_path.with_extension("hdr")
}

/// Writes an ENVI cube line by line.
pub struct CubeWriter {
    /// The thread that writes the parts of [`CubeWriter::write_pixels_par`], from its first
    /// call on (first, so that a writer dropped unfinished ends it before its file goes).
    parts: Option<PartWriter>,
    header: EnviHeader,
    data: AtomicFile,
    header_path: PathBuf,
    lines_done: usize,
    /// Reused conversion buffer (one block of lines in file layout).
    scratch: Vec<u8>,
}

/// Encoded bytes of [`CubeWriter::write_pixels_par`] that may wait for the cube's writing
/// thread: a few strips of a render's cube, so that one strip's writing overlaps the shading
/// of the next (the memory does not depend on the image's size).
const PARTS_IN_FLIGHT: usize = 48 << 20;

impl CubeWriter {
    /// Start a cube at `data_path` (its header goes to [`header_path_for`]). The header's
    /// `samples`, `lines`, `bands`, `interleave` and `data type` fix the layout; `header offset`
    /// is forced to 0 and `byte order` to little endian.
    pub fn create(data_path: impl AsRef<Path>, mut header: EnviHeader) -> Result<Self> {
        let data_path = data_path.as_ref();
        if header.samples == 0 || header.lines == 0 || header.bands == 0 {
            return Err(Error::invalid(format!(
                "{}: a cube of {}×{}×{} has no samples",
                data_path.display(),
                header.samples,
                header.lines,
                header.bands
            )));
        }
        let header_path = header_path_for(data_path);
        if header_path == data_path {
            return Err(Error::usage(format!(
                "{}: the data file of a cube cannot end in .hdr; use .bil, .bsq, .bip or .img",
                data_path.display()
            )));
        }
        let bytes = header
            .data_bytes()
            .ok_or_else(|| Error::invalid("cube size overflows 64 bits"))?;
        header.header_offset = 0;
        header.byte_order = 0;
        let mut data = AtomicFile::create(data_path)?;
        if header.interleave == Interleave::Bsq {
            // BSQ is filled band plane by band plane at fixed offsets: size the file first.
            data.writer()
                .get_ref()
                .set_len(bytes)
                .map_err(|e| Error::io(data_path, e))?;
        }
        Ok(CubeWriter {
            header,
            data,
            header_path,
            lines_done: 0,
            scratch: Vec::new(),
            parts: None,
        })
    }

    pub fn header(&self) -> &EnviHeader {
        &self.header
    }

    /// Register the cube on the map (see [`EnviHeader::set_georef`]); the header is written
    /// when the cube is finished, so this may come at any time before.
    pub fn set_georef(&mut self, georef: &crate::io::georef::Georef) {
        self.header.set_georef(georef);
    }

    /// Lines written so far.
    pub fn lines_written(&self) -> usize {
        self.lines_done
    }

    /// Append whole lines given pixel by pixel: `pixels[(line·samples + sample)·bands + band]`
    /// (BIP order, whatever the file's interleave). The length must be a multiple of
    /// `samples × bands`.
    pub fn write_lines(&mut self, pixels: &[f32]) -> Result<()> {
        self.check_block(pixels.len())?;
        self.write_pixels(pixels.chunks_exact(self.header.bands))
    }

    /// Append whole lines given one pixel at a time (row-major; each item that pixel's `bands`
    /// values, in any [`Sample`] type), converted to the file's interleave and data type by
    /// the one strided writer, [`encode_pixels`]. A product whose values sit inside larger
    /// per-pixel records hands over its part of each record: no copy of its own.
    pub fn write_pixels<'a, T: Sample + 'a>(
        &mut self,
        pixels: impl ExactSizeIterator<Item = &'a [T]>,
    ) -> Result<()> {
        let mut scratch = std::mem::take(&mut self.scratch);
        let r = self.write_pixels_with(pixels, &mut scratch);
        self.scratch = scratch;
        r
    }

    /// The layout of a block of `lines` whole lines of this cube.
    fn block_layout(&self, lines: usize) -> BlockLayout {
        BlockLayout {
            samples: self.header.samples,
            bands: self.header.bands,
            lines,
            interleave: self.header.interleave,
            data_type: self.header.data_type,
        }
    }

    /// [`write_pixels`](Self::write_pixels) encoding into the caller's `scratch` buffer (one
    /// buffer for several cubes written strip by strip).
    pub fn write_pixels_with<'a, T: Sample + 'a>(
        &mut self,
        pixels: impl ExactSizeIterator<Item = &'a [T]>,
        scratch: &mut Vec<u8>,
    ) -> Result<()> {
        let count = pixels.len();
        let n = self.check_block(count * self.header.bands)?;
        let block = self.block_layout(n);
        let taken = encode_pixels(block, pixels, scratch);
        if taken != count {
            return Err(Error::invalid(format!(
                "{}: pixel {taken} of a block does not have the cube's {} bands",
                self.data.path().display(),
                self.header.bands
            )));
        }
        self.write_file_layout(scratch, n)
    }

    /// Append `count` pixels of whole lines (`pixel(i)` the values of pixel i, row-major),
    /// encoded in parts on the current rayon pool ([`encode_parts_par`]) and written at their
    /// offsets by the cube's writing thread ([`PartWriter`]): a worker hands each part over as
    /// soon as it is encoded and goes on, the block is never whole in memory, and the bytes are
    /// those of [`write_pixels`](Self::write_pixels). The parts may still be on their way to
    /// the file when this returns; [`stage`](Self::stage) waits for them (and reports a failed
    /// write, as does the next call).
    pub fn write_pixels_par<'a, T: Sample + Sync + 'a>(
        &mut self,
        count: usize,
        pixel: &(dyn Fn(usize) -> &'a [T] + Sync),
    ) -> Result<()> {
        let n = self.check_block(count * self.header.bands)?;
        let block = self.block_layout(n);
        let path = self.data.path().to_path_buf();
        let size = self.header.data_type.size() as u64;
        let (s, b, lines) = (
            self.header.samples as u64,
            block.bands as u64,
            self.header.lines,
        );
        // The file's cursor: after what was written by lines (a cube fed both ways).
        let start = self
            .data
            .writer()
            .stream_position()
            .map_err(|e| Error::io(&path, e))?;
        let done = self.lines_done as u64;
        if self.parts.is_none() {
            // (`stream_position` has flushed the buffered writer: the thread writes by offset
            // through a handle of its own.)
            let file = self.data.writer().get_ref().try_clone();
            let writer = file.and_then(|f| PartWriter::new(f, PARTS_IN_FLIGHT));
            self.parts = Some(writer.map_err(|e| Error::io(&path, e))?);
        }
        let parts = self.parts.as_ref().expect("the writer was just started");
        parts.check().map_err(|e| Error::io(&path, e))?;
        let put = |part: &Part, bytes: &mut Vec<u8>| {
            let pieces = match part {
                &Part::Line(l) => vec![(start + l as u64 * s * b * size, bytes.len())],
                Part::Bands(k) => {
                    let plane = n * s as usize * size as usize;
                    k.clone()
                        .map(|k| (((k as u64 * lines as u64 + done) * s) * size, plane))
                        .collect()
                }
            };
            parts.send(bytes, pieces).map_err(|e| Error::io(&path, e))
        };
        let bad = |i: usize| {
            Error::invalid(format!(
                "{}: pixel {i} of a block does not have the cube's {b} bands",
                path.display()
            ))
        };
        encode_parts_par(block, pixel, &put, &bad)?;
        if self.header.interleave != Interleave::Bsq {
            let end = start + n as u64 * s * b * size;
            self.data
                .writer()
                .seek(SeekFrom::Start(end))
                .map_err(|e| Error::io(&path, e))?;
        }
        self.lines_done += n;
        Ok(())
    }

    /// Append `n_lines` whole lines already encoded in the file's data type (little endian) and
    /// layout: BIL and BIP as they sit in the file; BSQ as `[band][line][sample]` for the block.
    /// This is the fast path for producers that can emit the file layout directly.
    pub fn write_encoded_lines(&mut self, bytes: &[u8], n_lines: usize) -> Result<()> {
        let per_line = self.header.samples * self.header.bands * self.header.data_type.size();
        if bytes.len() != per_line * n_lines {
            return Err(Error::invalid(format!(
                "{}: {n_lines} line(s) need {} bytes, got {}",
                self.data.path().display(),
                per_line * n_lines,
                bytes.len()
            )));
        }
        self.check_block(n_lines * self.header.samples * self.header.bands)?;
        self.write_file_layout(bytes, n_lines)
    }

    /// Check a block of `values` samples is whole lines that fit; returns the line count.
    fn check_block(&self, values: usize) -> Result<usize> {
        let per_line = self.header.samples * self.header.bands;
        if !values.is_multiple_of(per_line) {
            return Err(Error::invalid(format!(
                "{}: a block of {values} values is not a whole number of lines of {per_line}",
                self.data.path().display()
            )));
        }
        let n = values / per_line;
        if self.lines_done + n > self.header.lines {
            return Err(Error::invalid(format!(
                "{}: writing past the last of {} lines",
                self.data.path().display(),
                self.header.lines
            )));
        }
        Ok(n)
    }

    fn write_file_layout(&mut self, bytes: &[u8], n: usize) -> Result<()> {
        let path = self.data.path().to_path_buf();
        match self.header.interleave {
            Interleave::Bil | Interleave::Bip => self.data.write_all(bytes)?,
            Interleave::Bsq => {
                let size = self.header.data_type.size() as u64;
                let (s, lines) = (self.header.samples as u64, self.header.lines as u64);
                let plane = n * self.header.samples * self.header.data_type.size();
                let file = self.data.writer().get_ref();
                for k in 0..self.header.bands {
                    let off = ((k as u64 * lines + self.lines_done as u64) * s) * size;
                    file.write_all_at(&bytes[k * plane..(k + 1) * plane], off)
                        .map_err(|e| Error::io(&path, e))?;
                }
            }
        }
        self.lines_done += n;
        Ok(())
    }

    /// Check every line was written, then rename data and header onto their final names.
    pub fn finish(self) -> Result<()> {
        let [data, header] = self.stage()?;
        data.commit()?;
        header.commit()
    }

    /// Check every line was written and complete data and header under their temporary names;
    /// commit them in the order returned (data, then header) to finish.
    pub fn stage(mut self) -> Result<[Staged; 2]> {
        if let Some(parts) = self.parts.take() {
            parts.finish().map_err(|e| Error::io(self.data.path(), e))?;
        }
        if self.lines_done != self.header.lines {
            return Err(Error::invalid(format!(
                "{}: only {} of {} lines were written",
                self.data.path().display(),
                self.lines_done,
                self.header.lines
            )));
        }
        let mut hdr = AtomicFile::create(&self.header_path)?;
        hdr.write_all(self.header.to_text().as_bytes())?;
        Ok([self.data.stage()?, hdr.stage()?])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::envi::DataType;

    fn cube(il: Interleave) -> Vec<u8> {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.img");
        let h = EnviHeader::new(2, 3, 2, DataType::U8, il);
        let mut w = CubeWriter::create(&p, h).unwrap();
        // value = 100·line + 10·sample + band
        let px = |l: usize| -> Vec<f32> {
            (0..2)
                .flat_map(|x| (0..2).map(move |k| (100 * l + 10 * x + k) as f32))
                .collect()
        };
        w.write_lines(&px(0)).unwrap();
        let mut two = px(1);
        two.extend(px(2));
        w.write_lines(&two).unwrap();
        w.finish().unwrap();
        assert!(dir.path().join("c.hdr").exists());
        std::fs::read(&p).unwrap()
    }

    #[test]
    fn every_interleave_places_values_exactly() {
        // BIP: line, sample, band.
        assert_eq!(
            cube(Interleave::Bip),
            [0, 1, 10, 11, 100, 101, 110, 111, 200, 201, 210, 211]
        );
        // BIL: line, band, sample.
        assert_eq!(
            cube(Interleave::Bil),
            [0, 10, 1, 11, 100, 110, 101, 111, 200, 210, 201, 211]
        );
        // BSQ: band, line, sample.
        assert_eq!(
            cube(Interleave::Bsq),
            [0, 10, 100, 110, 200, 210, 1, 11, 101, 111, 201, 211]
        );
    }

    #[test]
    fn unfinished_cube_leaves_no_files() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("c.bil");
        let mut w =
            CubeWriter::create(&p, EnviHeader::new(1, 2, 1, DataType::F32, Interleave::Bil))
                .unwrap();
        w.write_lines(&[1.0]).unwrap();
        assert!(w.finish().is_err());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
