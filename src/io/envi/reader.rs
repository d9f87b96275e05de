//! ENVI image reader: BSQ, BIL or BIP; data types 1, 2, 4, 5, 12; either byte order; any
//! `header offset`.
//!
//! The declared size (`header offset` + samples × lines × bands × sample size) is compared with
//! the data file's length *before* anything is allocated, so a corrupt or hostile header fails at
//! once with both sizes in the message. Reading then goes block of lines by block of lines
//! ([`EnviLineReader`]); the whole-image readers ([`read_envi_image`], [`read_envi_raster`]) are
//! loops over it, and huge cubes can be streamed with it directly.
//!
//! Hand-written (with the header parser) because no maintained crate reads ENVI with its spectral
//! metadata.

use std::fs::File;
use std::os::unix::fs::FileExt;
use std::path::{Path, PathBuf};

use super::header::{DataType, EnviHeader, Interleave};
use crate::error::{Error, Result};
use crate::io::raster::{Raster, Samples};

/// A whole ENVI image read into memory as f32, pixel-interleaved (BIP):
/// `data[(line·samples + sample)·bands + band]`.
#[derive(Debug, Clone)]
pub struct EnviImage {
    pub header: EnviHeader,
    pub data: Vec<f32>,
}

impl EnviImage {
    /// The spectrum of one pixel (all bands).
    pub fn pixel(&self, line: usize, sample: usize) -> &[f32] {
        let b = self.header.bands;
        let i = (line * self.header.samples + sample) * b;
        &self.data[i..i + b]
    }
}

/// Extensions tried, in this order, for the data file of a header `name.hdr`
/// (after `name` itself, which also covers `name.bil.hdr` → `name.bil`).
const DATA_EXTENSIONS: &[&str] = &["bil", "bsq", "bip", "img", "dat", "raw", "sli", "envi"];

/// Find the header and data file of an ENVI image from either of them.
///
/// - Given `x.hdr`: the data file is `x` if it exists (so `x.bil.hdr` → `x.bil`), else the first of
///   `x.bil`, `x.bsq`, `x.bip`, `x.img`, `x.dat`, `x.raw`, `x.sli`, `x.envi` that exists.
/// - Given a data file `x.ext`: the header is `x.hdr`, else `x.ext.hdr`.
///
/// The error lists every name that was tried.
pub fn locate_envi_files(path: &Path) -> Result<(PathBuf, PathBuf)> {
    let is_hdr = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("hdr"));
    if is_hdr {
        if !path.is_file() {
            return Err(Error::io(
                path,
                std::io::Error::new(std::io::ErrorKind::NotFound, "header file not found"),
            ));
        }
        let bare = path.with_extension("");
        let mut tried = vec![bare.clone()];
        if bare.is_file() && bare.extension().is_some() {
            return Ok((path.to_path_buf(), bare));
        }
        for ext in DATA_EXTENSIONS {
            let candidate = path.with_extension(ext);
            if candidate.is_file() {
                return Ok((path.to_path_buf(), candidate));
            }
            tried.push(candidate);
        }
        if bare.is_file() {
            return Ok((path.to_path_buf(), bare));
        }
        Err(Error::invalid(format!(
            "{}: no data file found beside the header (tried {})",
            path.display(),
            list_paths(&tried)
        )))
    } else {
        if !path.is_file() {
            return Err(Error::io(
                path,
                std::io::Error::new(std::io::ErrorKind::NotFound, "data file not found"),
            ));
        }
        let plain = super::header_path_for(path);
        let appended = PathBuf::from(format!("{}.hdr", path.display()));
        for candidate in [&plain, &appended] {
            if candidate.is_file() {
                return Ok((candidate.clone(), path.to_path_buf()));
            }
        }
        Err(Error::invalid(format!(
            "{}: no ENVI header found beside the data file (tried {})",
            path.display(),
            list_paths(&[plain, appended])
        )))
    }
}

fn list_paths(paths: &[PathBuf]) -> String {
    paths
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Check that the data file holds exactly what the header declares, before any allocation.
/// Returns the data bytes (without the header offset).
pub(crate) fn check_data_size(
    header: &EnviHeader,
    header_path: &Path,
    data_path: &Path,
) -> Result<u64> {
    let (s, l, b) = (header.samples, header.lines, header.bands);
    if s == 0 || l == 0 || b == 0 {
        return Err(Error::parse(
            header_path,
            None,
            format!("declares {s} samples × {l} lines × {b} bands: expected at least 1 of each"),
        ));
    }
    let declared = header
        .data_bytes()
        .and_then(|d| d.checked_add(header.header_offset as u64))
        .ok_or_else(|| {
            Error::parse(
                header_path,
                None,
                format!("declares {s} × {l} × {b} samples, which overflows 64 bits"),
            )
        })?;
    let actual = std::fs::metadata(data_path)
        .map_err(|e| Error::io(data_path, e))?
        .len();
    if declared != actual {
        return Err(Error::invalid(format!(
            "{} declares {s} samples × {l} lines × {b} bands of {}, {} byte(s) each, after a \
             {}-byte header offset = {declared} bytes, but the data file {} has {actual} bytes",
            header_path.display(),
            type_name(header.data_type),
            header.data_type.size(),
            header.header_offset,
            data_path.display(),
        )));
    }
    Ok(declared - header.header_offset as u64)
}

fn type_name(dt: DataType) -> &'static str {
    match dt {
        DataType::U8 => "u8 (data type 1)",
        DataType::I16 => "i16 (data type 2)",
        DataType::F32 => "f32 (data type 4)",
        DataType::F64 => "f64 (data type 5)",
        DataType::U16 => "u16 (data type 12)",
    }
}

/// Reads an ENVI image a block of whole lines at a time, so a cube far larger than memory can be
/// processed line by line. Opening checks the declared size against the data file.
pub struct EnviLineReader {
    header: EnviHeader,
    header_path: PathBuf,
    data_path: PathBuf,
    file: File,
    next_line: usize,
    /// Reused buffer holding one block of lines as raw file bytes.
    raw: Vec<u8>,
    /// Reused buffer holding that block decoded to f32, still in block layout.
    decoded: Vec<f32>,
}

impl EnviLineReader {
    /// Open an image from its header or its data file (see [`locate_envi_files`]).
    pub fn open(path: &Path) -> Result<Self> {
        let (header_path, data_path) = locate_envi_files(path)?;
        let header = EnviHeader::read(&header_path)?;
        Self::open_parts(header, header_path, data_path)
    }

    /// Open with an already parsed header and a known data file.
    pub(crate) fn open_parts(
        header: EnviHeader,
        header_path: PathBuf,
        data_path: PathBuf,
    ) -> Result<Self> {
        check_data_size(&header, &header_path, &data_path)?;
        let file = File::open(&data_path).map_err(|e| Error::io(&data_path, e))?;
        Ok(EnviLineReader {
            header,
            header_path,
            data_path,
            file,
            next_line: 0,
            raw: Vec::new(),
            decoded: Vec::new(),
        })
    }

    pub fn header(&self) -> &EnviHeader {
        &self.header
    }
    pub fn header_path(&self) -> &Path {
        &self.header_path
    }
    pub fn data_path(&self) -> &Path {
        &self.data_path
    }
    /// Lines read so far (the next block starts at this line).
    pub fn lines_read(&self) -> usize {
        self.next_line
    }

    /// Values (samples × bands) in one line.
    pub fn values_per_line(&self) -> usize {
        self.header.samples * self.header.bands
    }

    /// A block size in lines that keeps one raw block near 4 MiB (at least one line).
    pub fn suggested_block_lines(&self) -> usize {
        let line_bytes = self.values_per_line() * self.header.data_type.size();
        ((4 << 20) / line_bytes.max(1)).clamp(1, self.header.lines)
    }

    /// Read the next whole lines into `out` (BIP order: `[line][sample][band]`), as many as fit in
    /// `out.len() / (samples × bands)` or remain. Returns the number of lines read (0 at the end).
    /// f64 values are rounded to f32; integers are converted exactly.
    pub fn read_lines(&mut self, out: &mut [f32]) -> Result<usize> {
        let per_line = self.values_per_line();
        let n = (out.len() / per_line).min(self.header.lines - self.next_line);
        if n == 0 {
            return Ok(0);
        }
        self.read_raw_block(n)?;
        let (s, b) = (self.header.samples, self.header.bands);
        let (dt, order) = (self.header.data_type, self.header.byte_order);
        let out = &mut out[..n * per_line];
        if self.header.interleave == Interleave::Bip {
            // Already in BIP order: decode straight into the caller's buffer.
            decode_to_f32(dt, order, &self.raw, out);
        } else {
            self.decoded.resize(n * per_line, 0.0);
            decode_to_f32(dt, order, &self.raw, &mut self.decoded);
            block_to_bip(&self.decoded, self.header.interleave, n, s, b, out);
        }
        Ok(n)
    }

    /// Read the next `n` lines as raw bytes in the file's data type and byte order, in *block
    /// layout*: BIL and BIP exactly as in the file, BSQ as `[band][line][sample]` for the block
    /// (the same convention as `CubeWriter::write_encoded_lines`).
    fn read_raw_block(&mut self, n: usize) -> Result<()> {
        let h = &self.header;
        let size = h.data_type.size();
        let (s, l) = (h.samples as u64, h.lines as u64);
        let offset = h.header_offset as u64;
        let line_bytes = h.samples * h.bands * size;
        self.raw.resize(n * line_bytes, 0);
        let first = self.next_line as u64;
        let io = |e| Error::io(&self.data_path, e);
        match h.interleave {
            Interleave::Bil | Interleave::Bip => {
                let at = offset + first * line_bytes as u64;
                self.file.read_exact_at(&mut self.raw, at).map_err(io)?;
            }
            Interleave::Bsq => {
                let plane = n * h.samples * size;
                for k in 0..h.bands {
                    let at = offset + ((k as u64 * l + first) * s) * size as u64;
                    self.file
                        .read_exact_at(&mut self.raw[k * plane..(k + 1) * plane], at)
                        .map_err(io)?;
                }
            }
        }
        self.next_line += n;
        Ok(())
    }
}

/// Decode raw samples of `dt` in `byte_order` (0 little, 1 big endian) to f32, in place order.
fn decode_to_f32(dt: DataType, byte_order: u8, raw: &[u8], out: &mut [f32]) {
    let big = byte_order == 1;
    macro_rules! each {
        ($n:literal, $conv:expr) => {
            for (o, c) in out.iter_mut().zip(raw.chunks_exact($n)) {
                let bytes: [u8; $n] = c.try_into().expect("chunk size");
                *o = $conv(bytes);
            }
        };
    }
    match dt {
        DataType::U8 => out.iter_mut().zip(raw).for_each(|(o, &v)| *o = v as f32),
        DataType::I16 => each!(2, |b| if big {
            i16::from_be_bytes(b)
        } else {
            i16::from_le_bytes(b)
        } as f32),
        DataType::U16 => each!(2, |b| if big {
            u16::from_be_bytes(b)
        } else {
            u16::from_le_bytes(b)
        } as f32),
        DataType::F32 => each!(4, |b| if big {
            f32::from_be_bytes(b)
        } else {
            f32::from_le_bytes(b)
        }),
        DataType::F64 => each!(8, |b| if big {
            f64::from_be_bytes(b)
        } else {
            f64::from_le_bytes(b)
        } as f32),
    }
}

/// Decode raw u16 samples (ENVI data type 12).
fn decode_u16(byte_order: u8, raw: &[u8]) -> Vec<u16> {
    raw.chunks_exact(2)
        .map(|c| {
            let b = [c[0], c[1]];
            if byte_order == 1 {
                u16::from_be_bytes(b)
            } else {
                u16::from_le_bytes(b)
            }
        })
        .collect()
}

/// Index (in samples) of value (line `l`, sample `x`, band `k`) inside a block of `n` lines of
/// `s` samples and `b` bands in block layout (see [`EnviLineReader::read_raw_block`]).
#[inline]
fn block_index(
    il: Interleave,
    n: usize,
    s: usize,
    b: usize,
    l: usize,
    x: usize,
    k: usize,
) -> usize {
    match il {
        Interleave::Bip => (l * s + x) * b + k,
        Interleave::Bil => (l * b + k) * s + x,
        Interleave::Bsq => (k * n + l) * s + x,
    }
}

/// Reorder a decoded block into BIP (`[line][sample][band]`).
fn block_to_bip<T: Copy>(src: &[T], il: Interleave, n: usize, s: usize, b: usize, dst: &mut [T]) {
    if il == Interleave::Bip {
        dst.copy_from_slice(src);
        return;
    }
    for l in 0..n {
        for x in 0..s {
            let o = (l * s + x) * b;
            for k in 0..b {
                dst[o + k] = src[block_index(il, n, s, b, l, x, k)];
            }
        }
    }
}

/// Scatter a decoded block of lines `first..first + n` into a band-sequential image of `lines`
/// lines (`dst[(k·lines + line)·s + x]`).
#[allow(clippy::too_many_arguments)]
fn block_to_bsq<T: Copy>(
    src: &[T],
    il: Interleave,
    n: usize,
    s: usize,
    b: usize,
    first: usize,
    lines: usize,
    dst: &mut [T],
) {
    if il == Interleave::Bip {
        // Read each pixel's spectrum once and spread it over the band planes: `b` sequential
        // write streams are far kinder to the cache than `b` strided passes over the block.
        let plane = lines * s;
        for l in 0..n {
            let row = (first + l) * s;
            for x in 0..s {
                let px = &src[(l * s + x) * b..][..b];
                for (k, &v) in px.iter().enumerate() {
                    dst[k * plane + row + x] = v;
                }
            }
        }
        return;
    }
    for k in 0..b {
        for l in 0..n {
            let row = &mut dst[((k * lines) + first + l) * s..][..s];
            let start = block_index(il, n, s, b, l, 0, k);
            row.copy_from_slice(&src[start..start + s]);
        }
    }
}

/// Read an ENVI image given its header or its data file, as f32 in BIP order.
pub fn read_envi_image(path: &Path) -> Result<EnviImage> {
    let mut reader = EnviLineReader::open(path)?;
    let per_line = reader.values_per_line();
    let lines = reader.header().lines;
    // Bounded by the data file's size (checked on open): at most 4 f32 per byte of file.
    let mut data = vec![0f32; per_line * lines];
    let block = reader.suggested_block_lines();
    for chunk in data.chunks_mut(block * per_line) {
        reader.read_lines(chunk)?;
    }
    Ok(EnviImage {
        header: reader.header,
        data,
    })
}

/// Read an ENVI image (header or data path) as a map raster with all its bands, keeping the
/// native sample type where [`Samples`] has it:
///
/// | ENVI data type | raster samples |
/// |---|---|
/// | 1 (u8) | `U8` |
/// | 12 (u16) | `U16` |
/// | 2 (i16) | `F32` (exact: negative counts do not fit `U16`) |
/// | 4 (f32) | `F32` |
/// | 5 (f64) | `F32` (rounded) |
pub fn read_envi_raster(path: &Path) -> Result<Raster> {
    let mut reader = EnviLineReader::open(path)?;
    let h = reader.header().clone();
    let (s, lines, b) = (h.samples, h.lines, h.bands);
    let total = s * lines * b;
    let block = reader.suggested_block_lines();
    let samples = match h.data_type {
        DataType::U8 => {
            let mut out = vec![0u8; total];
            let mut first = 0;
            while first < lines {
                let n = block.min(lines - first);
                reader.read_raw_block(n)?;
                block_to_bsq(&reader.raw, h.interleave, n, s, b, first, lines, &mut out);
                first += n;
            }
            Samples::U8(out)
        }
        DataType::U16 => {
            let mut out = vec![0u16; total];
            let mut first = 0;
            while first < lines {
                let n = block.min(lines - first);
                reader.read_raw_block(n)?;
                let vals = decode_u16(h.byte_order, &reader.raw);
                block_to_bsq(&vals, h.interleave, n, s, b, first, lines, &mut out);
                first += n;
            }
            Samples::U16(out)
        }
        DataType::I16 | DataType::F32 | DataType::F64 => {
            let mut out = vec![0f32; total];
            let mut vals = Vec::new();
            let mut first = 0;
            while first < lines {
                let n = block.min(lines - first);
                reader.read_raw_block(n)?;
                vals.resize(n * s * b, 0f32);
                decode_to_f32(h.data_type, h.byte_order, &reader.raw, &mut vals);
                block_to_bsq(&vals, h.interleave, n, s, b, first, lines, &mut out);
                first += n;
            }
            Samples::F32(out)
        }
    };
    let placement = h.map_info.as_deref().map(|m| {
        crate::io::georef::parse_map_info(m, &reader.header_path().display().to_string())
            .map_err(|e| e.to_string())
    });
    Ok(Raster::new(s, lines, b, samples, reader.data_path())?.with_placement(placement))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand-made 2×2×2 BIL i16 big-endian image after a 3-byte header offset.
    #[test]
    fn big_endian_i16_bil_with_offset_reads_exactly() {
        let dir = tempfile::tempdir().unwrap();
        let data = dir.path().join("x.bil");
        let hdr = dir.path().join("x.hdr");
        std::fs::write(
            &hdr,
            "ENVI\nsamples = 2\nlines = 2\nbands = 2\nheader offset = 3\ndata type = 2\n\
             interleave = bil\nbyte order = 1\n",
        )
        .unwrap();
        // Values by (line, band, sample) in file order: -1, 2 | 300, -400 | 5, 6 | 7, -32768
        let vals: [i16; 8] = [-1, 2, 300, -400, 5, 6, 7, -32768];
        let mut bytes = vec![9u8, 9, 9];
        vals.iter().for_each(|v| bytes.extend(v.to_be_bytes()));
        std::fs::write(&data, bytes).unwrap();
        let img = read_envi_image(&hdr).unwrap();
        // BIP: line 0 → pixel 0 (-1, 300), pixel 1 (2, -400); line 1 → (5, 7), (6, -32768).
        assert_eq!(
            img.data,
            [-1.0, 300.0, 2.0, -400.0, 5.0, 7.0, 6.0, -32768.0]
        );
        let r = read_envi_raster(&data).unwrap();
        assert_eq!(r.value(1, 1, 1), -32768.0);
        assert_eq!(r.value(1, 0, 0), 300.0);
    }
}
