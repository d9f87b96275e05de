//! TIFF and GeoTIFF rasters through the `tiff` crate: 8- or 16-bit unsigned integer and 32-bit
//! float samples (plus 16-bit signed and 64-bit float, read as f32), one or several samples per
//! pixel, chunky or planar, stripped or tiled, with any compression the crate decodes.
//!
//! Every sample of a pixel becomes one band. Geo tags are not interpreted: a map's placement
//! comes from the scene (docs/theory.md §4). A palette image is read as its indices (one band),
//! which is what a material map needs. Only the first image of a multi-page file is read.
//!
//! Before the frame is allocated, its declared size is checked against the file: every strip or
//! tile must lie inside the file, an uncompressed image cannot be larger than the file, and a
//! compressed one not more than 4096 times larger (beyond any real codec's ratio).

use std::fs::File;
use std::io::BufReader;
use std::path::Path;

use ::tiff::TiffError;
use ::tiff::decoder::{ChunkType, Decoder, DecodingResult, Limits};
use ::tiff::tags::{SampleFormat, Tag};

use super::tiff_ifd::check_first_ifd;
use super::{Raster, Samples};
use crate::error::{Error, Result};
use crate::io::georef::Georef;

/// Largest ratio of decoded to file size accepted for a compressed TIFF.
const MAX_COMPRESSION_RATIO: u64 = 4096;

/// Read every sample of the first image of a TIFF as bands.
pub fn read_tiff(path: &Path) -> Result<Raster> {
    let file = File::open(path).map_err(|e| Error::io(path, e))?;
    let file_len = file.metadata().map_err(|e| Error::io(path, e))?.len();
    decode_tiff(BufReader::new(file), file_len, path)
}

/// The map registration of a TIFF's first image (its geokeys), read without decoding pixels.
pub fn read_tiff_georef(path: &Path) -> Result<Georef> {
    let file = File::open(path).map_err(|e| Error::io(path, e))?;
    let file_len = file.metadata().map_err(|e| Error::io(path, e))?.len();
    let mut source = BufReader::new(file);
    check_first_ifd(&mut source, file_len, path)?;
    let mut dec = Decoder::new(source).map_err(|e| tiff_error(path, e))?;
    let (w, h) = dec.dimensions().map_err(|e| tiff_error(path, e))?;
    let placement = crate::io::georef::read_geokeys(&mut dec, w as usize, h as usize);
    // The same message as a decoded raster would give.
    let probe = Raster::new(1, 1, 1, Samples::U8(vec![0]), path)?.with_placement(placement);
    probe.georef()
}

/// Decode the bytes of a TIFF file; `path` names it in messages.
pub fn parse_tiff(bytes: &[u8], path: &Path) -> Result<Raster> {
    decode_tiff(std::io::Cursor::new(bytes), bytes.len() as u64, path)
}

/// Decode a TIFF of `file_len` bytes from any seekable source.
fn decode_tiff<R: std::io::Read + std::io::Seek>(
    mut source: R,
    file_len: u64,
    path: &Path,
) -> Result<Raster> {
    // Tag values are bounded by the file before the crate reads any (it sizes them by the
    // tags' own counts); our size checks below bound the frame, so the crate's buffer limit is
    // lifted (tiff 0.11 does not consult `ifd_value_size`).
    check_first_ifd(&mut source, file_len, path)?;
    let mut limits = Limits::default();
    limits.decoding_buffer_size = usize::MAX;
    let mut dec = Decoder::new(source)
        .map_err(|e| tiff_error(path, e))?
        .with_limits(limits);
    let (w, h) = dec.dimensions().map_err(|e| tiff_error(path, e))?;
    let (w, h) = (w as usize, h as usize);
    let color = dec.colortype().map_err(|e| tiff_error(path, e))?;
    let bands = color.num_samples() as usize;
    let bits = color.bit_depth();
    let layout = dec.image_buffer_layout().map_err(|e| tiff_error(path, e))?;
    let kind = SampleKind::of(layout.sample_format, bits).ok_or_else(|| {
        Error::parse(
            path,
            None,
            format!(
                "{} samples of {bits} bits ({color:?}) are not supported: expected 8- or 16-bit \
                 unsigned integer or 32-bit float (16-bit signed and 64-bit float are read as \
                 float too)",
                sample_format_name(layout.sample_format)
            ),
        )
    })?;

    let n_chunks = check_chunks_inside_file(&mut dec, path, file_len)?;
    let decoded = (w as u64)
        .checked_mul(h as u64)
        .and_then(|n| n.checked_mul(bands as u64))
        .and_then(|n| n.checked_mul(kind.bytes() as u64))
        .ok_or_else(|| Error::parse(path, None, format!("{w}×{h}×{bands} samples overflow")))?;
    let compression = dec
        .find_tag_unsigned::<u16>(Tag::Compression)
        .map_err(|e| tiff_error(path, e))?
        .unwrap_or(1);
    let limit = if compression == 1 {
        file_len
    } else {
        file_len.saturating_mul(MAX_COMPRESSION_RATIO)
    };
    if decoded > limit {
        return Err(Error::parse(
            path,
            None,
            format!(
                "declares {w}×{h} pixels × {bands} sample(s) of {bits} bits = {decoded} bytes, but \
                 the file has only {file_len} bytes{}: truncated or corrupt",
                if compression == 1 {
                    ""
                } else {
                    " (compressed, allowing a ratio of 4096)"
                }
            ),
        ));
    }
    if layout.complete_len as u64 != decoded {
        return Err(Error::parse(
            path,
            None,
            format!(
                "the decoder lays out {} bytes for {w}×{h}×{bands} samples of {bits} bits \
                 (expected {decoded}): unsupported sample packing",
                layout.complete_len
            ),
        ));
    }
    let planar = layout.planes > 1;
    let geometry = Geometry {
        w,
        h,
        bands,
        planar,
        n_chunks,
        max_bytes: limit,
    };
    // The crate's assertions are a last line of defence against malformed files; a panic there
    // must not take the program down, so it becomes an error naming the file.
    let decoded = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        read_all_chunks(&mut dec, path, kind, geometry)
    }))
    .unwrap_or_else(|_| {
        Err(Error::parse(
            path,
            None,
            "the TIFF decoder failed on this file: corrupt or unsupported layout",
        ))
    })?;
    let samples = match decoded {
        DecodingResult::U8(v) => Samples::U8(v),
        DecodingResult::U16(v) => Samples::U16(v),
        DecodingResult::F32(v) => Samples::F32(v),
        DecodingResult::I16(v) => Samples::F32(v.into_iter().map(f32::from).collect()),
        DecodingResult::F64(v) => Samples::F32(v.into_iter().map(|x| x as f32).collect()),
        _ => unreachable!("SampleKind::buffer makes only the kinds above"),
    };
    let placement = crate::io::georef::read_geokeys(&mut dec, w, h);
    Ok(Raster::new(w, h, bands, samples, path)?.with_placement(placement))
}

/// The sample types mottle reads from TIFF.
#[derive(Clone, Copy)]
enum SampleKind {
    U8,
    U16,
    I16,
    F32,
    F64,
}

impl SampleKind {
    fn of(format: SampleFormat, bits: u8) -> Option<Self> {
        Some(match (format, bits) {
            (SampleFormat::Uint, 8) => SampleKind::U8,
            (SampleFormat::Uint, 16) => SampleKind::U16,
            (SampleFormat::Int, 16) => SampleKind::I16,
            (SampleFormat::IEEEFP, 32) => SampleKind::F32,
            (SampleFormat::IEEEFP, 64) => SampleKind::F64,
            _ => return None,
        })
    }
    fn bytes(self) -> usize {
        match self {
            SampleKind::U8 => 1,
            SampleKind::U16 | SampleKind::I16 => 2,
            SampleKind::F32 => 4,
            SampleKind::F64 => 8,
        }
    }
    /// A zeroed, correctly aligned buffer of `len` samples.
    fn buffer(self, len: usize) -> DecodingResult {
        match self {
            SampleKind::U8 => DecodingResult::U8(vec![0; len]),
            SampleKind::U16 => DecodingResult::U16(vec![0; len]),
            SampleKind::I16 => DecodingResult::I16(vec![0; len]),
            SampleKind::F32 => DecodingResult::F32(vec![0.0; len]),
            SampleKind::F64 => DecodingResult::F64(vec![0.0; len]),
        }
    }
}

fn sample_format_name(f: SampleFormat) -> &'static str {
    match f {
        SampleFormat::Uint => "unsigned integer",
        SampleFormat::Int => "signed integer",
        SampleFormat::IEEEFP => "floating-point",
        _ => "untyped",
    }
}

/// Image size and sample organisation.
#[derive(Clone, Copy)]
struct Geometry {
    w: usize,
    h: usize,
    bands: usize,
    planar: bool,
    /// Strips or tiles listed in the directory.
    n_chunks: usize,
    /// Largest decoded size any one chunk may have (the whole-image bound).
    max_bytes: u64,
}

/// Decode every strip or tile into a band-sequential buffer of `kind`.
///
/// Chunk by chunk rather than through `Decoder::read_image_bytes`, because tiff 0.11.3 gets the
/// padding of the bottom row of tiles wrong in the second and later planes of a planar tiled image
/// and then panics on its own buffer-size assertion. Each chunk is decoded with the dimensions the
/// crate reports for it (`chunk_data_dimensions`, padded or not), and only its part inside the
/// image is copied.
fn read_all_chunks<R: std::io::Read + std::io::Seek>(
    dec: &mut Decoder<R>,
    path: &Path,
    kind: SampleKind,
    g: Geometry,
) -> Result<DecodingResult> {
    let (cw, ch) = dec.chunk_dimensions();
    let (cw, ch) = ((cw as usize).min(g.w).max(1), (ch as usize).min(g.h).max(1));
    let (across, down) = (g.w.div_ceil(cw), g.h.div_ceil(ch));
    let per_plane = across * down;
    let planes = if g.planar { g.bands } else { 1 };
    let samples_per_texel = if g.planar { 1 } else { g.bands };
    if per_plane * planes != g.n_chunks {
        return Err(Error::parse(
            path,
            None,
            format!(
                "{}×{} pixels in chunks of {cw}×{ch} need {} strips or tiles, the directory lists {}",
                g.w,
                g.h,
                per_plane * planes,
                g.n_chunks
            ),
        ));
    }
    let n = g.w * g.h;
    let mut out = kind.buffer(n * g.bands);
    let mut chunk = kind.buffer(0);
    for plane in 0..planes {
        for c in 0..per_plane {
            let index = (plane * per_plane + c) as u32;
            let (dw, dh) = dec.chunk_data_dimensions(index);
            let (dw, dh) = (dw as usize, dh as usize);
            let bytes = (dw as u64) * (dh as u64) * (samples_per_texel * kind.bytes()) as u64;
            if bytes > g.max_bytes {
                return Err(Error::parse(
                    path,
                    None,
                    format!(
                        "chunk {index} declares {dw}×{dh} pixels ({bytes} bytes): more than the file can hold"
                    ),
                ));
            }
            chunk = kind.buffer(dw * dh * samples_per_texel);
            dec.read_chunk_bytes(index, chunk.as_buffer(0).as_bytes_mut())
                .map_err(|e| tiff_error(path, e))?;
            let (x0, y0) = ((c % across) * cw, (c / across) * ch);
            let place = Placement {
                x0,
                y0,
                dw,
                dh,
                plane,
                samples_per_texel,
                g,
            };
            match (&mut out, &chunk) {
                (DecodingResult::U8(o), DecodingResult::U8(v)) => place.copy(v, o),
                (DecodingResult::U16(o), DecodingResult::U16(v)) => place.copy(v, o),
                (DecodingResult::I16(o), DecodingResult::I16(v)) => place.copy(v, o),
                (DecodingResult::F32(o), DecodingResult::F32(v)) => place.copy(v, o),
                (DecodingResult::F64(o), DecodingResult::F64(v)) => place.copy(v, o),
                _ => unreachable!("out and chunk share one kind"),
            }
        }
    }
    drop(chunk);
    Ok(out)
}

/// Where one decoded chunk goes in the band-sequential image.
struct Placement {
    x0: usize,
    y0: usize,
    /// Decoded chunk width and height (may include padding beyond the image).
    dw: usize,
    dh: usize,
    /// Band of a planar chunk (0 for chunky chunks, which hold every band).
    plane: usize,
    samples_per_texel: usize,
    g: Geometry,
}

impl Placement {
    fn copy<T: Copy>(&self, chunk: &[T], out: &mut [T]) {
        let g = self.g;
        let n = g.w * g.h;
        let rows = self.dh.min(g.h - self.y0);
        let cols = self.dw.min(g.w - self.x0);
        for r in 0..rows {
            let src = &chunk[r * self.dw * self.samples_per_texel..];
            let dst_px = (self.y0 + r) * g.w + self.x0;
            if g.planar || g.bands == 1 {
                let o = self.plane * n + dst_px;
                out[o..o + cols].copy_from_slice(&src[..cols]);
            } else {
                for x in 0..cols {
                    for k in 0..g.bands {
                        out[k * n + dst_px + x] = src[x * g.bands + k];
                    }
                }
            }
        }
    }
}

/// Every strip or tile the directory declares must end inside the file. Returns their number.
fn check_chunks_inside_file<R: std::io::Read + std::io::Seek>(
    dec: &mut Decoder<R>,
    path: &Path,
    file_len: u64,
) -> Result<usize> {
    let (offsets_tag, counts_tag, what) = match dec.get_chunk_type() {
        ChunkType::Strip => (Tag::StripOffsets, Tag::StripByteCounts, "strip"),
        ChunkType::Tile => (Tag::TileOffsets, Tag::TileByteCounts, "tile"),
    };
    let offsets = dec
        .get_tag_u64_vec(offsets_tag)
        .map_err(|e| tiff_error(path, e))?;
    let counts = dec
        .get_tag_u64_vec(counts_tag)
        .map_err(|e| tiff_error(path, e))?;
    for (i, (&o, &c)) in offsets.iter().zip(&counts).enumerate() {
        if o.saturating_add(c) > file_len {
            return Err(Error::parse(
                path,
                None,
                format!(
                    "{what} {i} of {} spans bytes {o}..{} but the file has {file_len} bytes: \
                     truncated",
                    offsets.len(),
                    o.saturating_add(c)
                ),
            ));
        }
    }
    if offsets.len() != counts.len() {
        return Err(Error::parse(
            path,
            None,
            format!(
                "{} {what} offsets but {} byte counts",
                offsets.len(),
                counts.len()
            ),
        ));
    }
    Ok(offsets.len())
}

/// A tiff-crate error as a message naming the file.
fn tiff_error(path: &Path, e: TiffError) -> Error {
    let msg = match &e {
        TiffError::IoError(io) if io.kind() == std::io::ErrorKind::UnexpectedEof => {
            format!("TIFF is truncated: {io}")
        }
        TiffError::IoError(_) => format!("cannot read TIFF: {e}"),
        TiffError::UnsupportedError(_) => {
            format!("{e}: expected 8/16-bit unsigned integer or 32-bit float samples")
        }
        _ => format!("not a readable TIFF: {e}"),
    };
    Error::parse(path, None, msg)
}
