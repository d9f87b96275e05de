//! PNG rasters: 8- or 16-bit, gray, gray+alpha, RGB or RGBA (each channel one band), through the
//! `png` crate so 16-bit samples keep their exact values.

use std::path::Path;

use super::{Raster, Samples};
use crate::error::{Error, Result};

/// Read every channel of a PNG as bands (palette images are expanded to RGB).
pub fn read_png(path: &Path) -> Result<Raster> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let file_len = file.metadata().map_err(|e| Error::io(path, e))?.len();
    decode_png(std::io::BufReader::new(file), file_len, path)
}

/// Decode the bytes of a PNG file; `path` names it in messages.
pub fn parse_png(bytes: &[u8], path: &Path) -> Result<Raster> {
    decode_png(std::io::Cursor::new(bytes), bytes.len() as u64, path)
}

/// Largest expansion DEFLATE allows: one compressed byte never decodes to more than 1032 bytes
/// (a 258-byte match coded in 2 bits; the zlib technical details give 1032:1 as the limit).
const MAX_DEFLATE_RATIO: u128 = 1032;

/// Decode a PNG of `file_len` bytes from any buffered, seekable source.
fn decode_png<R: std::io::BufRead + std::io::Seek>(
    source: R,
    file_len: u64,
    path: &Path,
) -> Result<Raster> {
    let mut decoder = ::png::Decoder::new(source);
    decoder.set_transformations(::png::Transformations::EXPAND);
    let mut reader = decoder
        .read_info()
        .map_err(|e| Error::parse(path, None, format!("not a readable PNG: {e}")))?;
    let info = reader.info();
    let (w, h) = (info.width as usize, info.height as usize);
    // Refuse absurd headers before allocating the frame buffer.
    if w.saturating_mul(h) > 1 << 30 {
        return Err(Error::parse(
            path,
            None,
            format!("PNG declares {w}×{h} pixels: too large"),
        ));
    }
    // The image data (before palette/bit-depth expansion) is inflated from IDAT chunks inside the
    // file, so it cannot exceed the file's size times DEFLATE's ratio: a header claiming more is
    // refused before the frame buffer is allocated.
    let raw = info.height as u128 * info.raw_row_length() as u128;
    if raw > file_len as u128 * MAX_DEFLATE_RATIO {
        return Err(Error::parse(
            path,
            None,
            format!(
                "PNG declares {w}×{h} pixels ({raw} bytes of image data), more than the \
                 {file_len}-byte file can hold even compressed: truncated or corrupt"
            ),
        ));
    }
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| Error::parse(path, None, "PNG frame size overflows"))?;
    let mut buf = vec![0u8; size];
    let frame = reader
        .next_frame(&mut buf)
        .map_err(|e| Error::parse(path, None, format!("PNG data is corrupt: {e}")))?;
    let channels = frame.color_type.samples();
    let (w, h) = (frame.width as usize, frame.height as usize);
    let n = w * h;
    let stride = frame.line_size;
    let samples = match frame.bit_depth {
        ::png::BitDepth::Sixteen => {
            let mut out = vec![0u16; n * channels];
            for r in 0..h {
                let row = &buf[r * stride..r * stride + w * channels * 2];
                for c in 0..w {
                    for k in 0..channels {
                        let o = (c * channels + k) * 2;
                        out[k * n + r * w + c] = u16::from_be_bytes([row[o], row[o + 1]]);
                    }
                }
            }
            Samples::U16(out)
        }
        ::png::BitDepth::Eight => {
            let mut out = vec![0u8; n * channels];
            for r in 0..h {
                let row = &buf[r * stride..r * stride + w * channels];
                for c in 0..w {
                    for k in 0..channels {
                        out[k * n + r * w + c] = row[c * channels + k];
                    }
                }
            }
            Samples::U8(out)
        }
        d => {
            return Err(Error::parse(
                path,
                None,
                format!("PNG bit depth {d:?} is not supported: expected 8 or 16 bits per sample"),
            ));
        }
    };
    Raster::new(w, h, channels, samples, path)
}
