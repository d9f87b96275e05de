//! PNG writers: 8-bit and 16-bit gray and 8-bit RGB, through the `png` crate (16-bit samples are
//! written big-endian as PNG requires, so every value survives exactly) and always through
//! [`AtomicFile`], so a reader never sees half an image.

use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};
use crate::io::atomic::AtomicFile;

/// Pixels of one PNG image, row-major, top row first.
#[derive(Debug, Clone, Copy)]
pub enum PngPixels<'a> {
    /// One 8-bit gray sample per pixel.
    Gray8(&'a [u8]),
    /// One 16-bit gray sample per pixel (index maps, 16-bit textures).
    Gray16(&'a [u16]),
    /// Three 8-bit samples (R, G, B) per pixel (previews).
    Rgb8(&'a [u8]),
}

impl PngPixels<'_> {
    fn samples_per_pixel(&self) -> usize {
        match self {
            PngPixels::Gray8(_) | PngPixels::Gray16(_) => 1,
            PngPixels::Rgb8(_) => 3,
        }
    }
    fn len(&self) -> usize {
        match self {
            PngPixels::Gray8(v) | PngPixels::Rgb8(v) => v.len(),
            PngPixels::Gray16(v) => v.len(),
        }
    }
}

/// Encode `pixels` (`width × height`) as a PNG into `out`; `path` names the file in messages.
pub fn encode_png(
    out: impl Write,
    path: &Path,
    width: usize,
    height: usize,
    pixels: PngPixels<'_>,
) -> Result<()> {
    let expect = width
        .checked_mul(height)
        .and_then(|n| n.checked_mul(pixels.samples_per_pixel()));
    if width == 0 || height == 0 || expect != Some(pixels.len()) {
        return Err(Error::invalid(format!(
            "{}: a {width}×{height} PNG needs {} samples, got {}",
            path.display(),
            expect.map_or("too many".to_string(), |n| n.to_string()),
            pixels.len()
        )));
    }
    let (w, h) = match (u32::try_from(width), u32::try_from(height)) {
        (Ok(w), Ok(h)) => (w, h),
        _ => {
            return Err(Error::invalid(format!(
                "{}: {width}×{height} is too large for a PNG",
                path.display()
            )));
        }
    };
    let mut enc = ::png::Encoder::new(out, w, h);
    let (color, depth) = match pixels {
        PngPixels::Gray8(_) => (::png::ColorType::Grayscale, ::png::BitDepth::Eight),
        PngPixels::Gray16(_) => (::png::ColorType::Grayscale, ::png::BitDepth::Sixteen),
        PngPixels::Rgb8(_) => (::png::ColorType::Rgb, ::png::BitDepth::Eight),
    };
    enc.set_color(color);
    enc.set_depth(depth);
    // `png`'s fast level (fdeflate) with the adaptive row filters: files about the default
    // level's size (a 2048² demo preview 1 % smaller), written about twice as fast — a render
    // encodes `preview.png` and `material.png` after its last strip, each on one thread.
    enc.set_compression(::png::Compression::Fast);
    let err = |e: ::png::EncodingError| {
        Error::invalid(format!("{}: PNG encoding failed: {e}", path.display()))
    };
    let mut writer = enc.write_header().map_err(err)?;
    match pixels {
        PngPixels::Gray8(v) | PngPixels::Rgb8(v) => writer.write_image_data(v).map_err(err)?,
        PngPixels::Gray16(v) => {
            let bytes: Vec<u8> = v.iter().flat_map(|s| s.to_be_bytes()).collect();
            writer.write_image_data(&bytes).map_err(err)?
        }
    }
    writer.finish().map_err(err)
}

/// Write a PNG atomically (temporary name, renamed when complete).
pub fn write_png(
    path: impl AsRef<Path>,
    width: usize,
    height: usize,
    pixels: PngPixels<'_>,
) -> Result<()> {
    let path = path.as_ref();
    let mut file = AtomicFile::create(path)?;
    encode_png(file.writer(), path, width, height, pixels)?;
    file.commit()
}

/// Write an 8-bit gray PNG atomically.
pub fn write_png_gray8(
    path: impl AsRef<Path>,
    width: usize,
    height: usize,
    pixels: &[u8],
) -> Result<()> {
    write_png(path, width, height, PngPixels::Gray8(pixels))
}

/// Write a 16-bit gray PNG atomically.
pub fn write_png_gray16(
    path: impl AsRef<Path>,
    width: usize,
    height: usize,
    pixels: &[u16],
) -> Result<()> {
    write_png(path, width, height, PngPixels::Gray16(pixels))
}

/// Write an 8-bit RGB PNG atomically (`pixels` holds R, G, B for each pixel).
pub fn write_png_rgb8(
    path: impl AsRef<Path>,
    width: usize,
    height: usize,
    pixels: &[u8],
) -> Result<()> {
    write_png(path, width, height, PngPixels::Rgb8(pixels))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::raster::{Samples, png::read_png};

    #[test]
    fn gray16_round_trips_every_value() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("i.png");
        // Both bytes of each sample matter: low and high byte extremes, and their order.
        let v: Vec<u16> = vec![
            0, 1, 255, 256, 65535, 40000, 2, 258, 65534, 4660, 22136, 512,
        ];
        write_png_gray16(&p, 4, 3, &v).unwrap();
        let r = read_png(&p).unwrap();
        assert_eq!((r.width(), r.height(), r.bands()), (4, 3, 1));
        assert_eq!(r.samples(), &Samples::U16(v));
    }

    #[test]
    fn gray8_and_rgb8_round_trip() {
        let dir = tempfile::tempdir().unwrap();
        let g: Vec<u8> = (0..6).map(|i| i * 40).collect();
        write_png_gray8(dir.path().join("g.png"), 3, 2, &g).unwrap();
        assert_eq!(
            read_png(&dir.path().join("g.png")).unwrap().samples(),
            &Samples::U8(g)
        );
        // RGB pixels come back band-sequential: all R, then all G, then all B.
        let rgb = [1u8, 2, 3, 4, 5, 6];
        write_png_rgb8(dir.path().join("c.png"), 2, 1, &rgb).unwrap();
        let r = read_png(&dir.path().join("c.png")).unwrap();
        assert_eq!(r.bands(), 3);
        assert_eq!(r.samples(), &Samples::U8(vec![1, 4, 2, 5, 3, 6]));
    }

    #[test]
    fn wrong_sample_count_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.png");
        let e = write_png_gray8(&p, 3, 3, &[0; 8]).unwrap_err().to_string();
        assert!(
            e.contains("bad.png") && e.contains("needs 9 samples, got 8"),
            "{e}"
        );
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}
