//! PNG rasters: 8- or 16-bit, gray, gray+alpha, RGB or RGBA (each channel one band), through the
//! `png` crate so 16-bit samples keep their exact values.

use std::path::Path;

use super::{Raster, Samples};
use crate::error::{Error, Result};

/// Read every channel of a PNG as bands (palette images are expanded to RGB).
pub fn read_png(path: &Path) -> Result<Raster> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let mut decoder = ::png::Decoder::new(std::io::BufReader::new(file));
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
