//! Photographs: JPEG (baseline and progressive; grey, RGB, CMYK) and WebP (lossy or lossless,
//! with or without alpha), through the `image` crate's maintained decoders (`zune-jpeg` and
//! `image-webp`).
//!
//! Every channel becomes one band, as in the PNG reader: a grey JPEG has one band, an RGB JPEG or
//! WebP three (R, G, B), a WebP with alpha four. A CMYK (or Adobe YCCK) JPEG is converted to RGB
//! by the decoder and gives three bands: ink separations are not a brightness a texture map could
//! use. An EXIF orientation tag is applied, so the raster is the picture as a viewer shows it.
//! Only the first frame of an animated WebP is read.

use std::io::BufReader;
use std::path::Path;

use image::{DynamicImage, ImageDecoder, ImageFormat, ImageReader, Limits};

use super::{Raster, Samples};
use crate::error::{Error, Result};

/// The same pixel limit as the PNG reader: larger headers are refused before decoding.
const MAX_PIXELS: u64 = 1 << 30;

/// Read a JPEG file.
pub fn read_jpeg(path: &Path) -> Result<Raster> {
    read_photo(path, ImageFormat::Jpeg, "JPEG")
}

/// Read a WebP file.
pub fn read_webp(path: &Path) -> Result<Raster> {
    read_photo(path, ImageFormat::WebP, "WebP")
}

fn read_photo(path: &Path, format: ImageFormat, kind: &str) -> Result<Raster> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let bad = |what: &str, e: image::ImageError| {
        Error::parse(
            path,
            None,
            format!("not a readable {kind} file ({what}): {e}"),
        )
    };
    let mut decoder = ImageReader::with_format(BufReader::new(file), format)
        .into_decoder()
        .map_err(|e| bad("header", e))?;
    let (w, h) = decoder.dimensions();
    if w as u64 * h as u64 > MAX_PIXELS {
        return Err(Error::parse(
            path,
            None,
            format!("{kind} declares {w}×{h} pixels: too large"),
        ));
    }
    // The frame buffer (at most 2³⁰ pixels × 4 channels × 2 bytes) is the decoder's only large
    // allocation; let it through, but no more.
    let mut limits = Limits::default();
    limits.max_alloc = Some(decoder.total_bytes().saturating_add(1 << 26));
    decoder.set_limits(limits).map_err(|e| bad("limits", e))?;
    let orientation = decoder.orientation().map_err(|e| bad("metadata", e))?;
    let mut image = DynamicImage::from_decoder(decoder).map_err(|e| bad("image data", e))?;
    image.apply_orientation(orientation);
    to_raster(image, path, kind)
}

/// The decoded image as band-sequential samples, one band per channel.
fn to_raster(image: DynamicImage, path: &Path, kind: &str) -> Result<Raster> {
    let (w, h) = (image.width() as usize, image.height() as usize);
    let channels = image.color().channel_count() as usize;
    let samples = match image {
        DynamicImage::ImageLuma8(b) => Samples::U8(band_sequential(b.as_raw(), channels)),
        DynamicImage::ImageLumaA8(b) => Samples::U8(band_sequential(b.as_raw(), channels)),
        DynamicImage::ImageRgb8(b) => Samples::U8(band_sequential(b.as_raw(), channels)),
        DynamicImage::ImageRgba8(b) => Samples::U8(band_sequential(b.as_raw(), channels)),
        DynamicImage::ImageLuma16(b) => Samples::U16(band_sequential(b.as_raw(), channels)),
        DynamicImage::ImageLumaA16(b) => Samples::U16(band_sequential(b.as_raw(), channels)),
        DynamicImage::ImageRgb16(b) => Samples::U16(band_sequential(b.as_raw(), channels)),
        DynamicImage::ImageRgba16(b) => Samples::U16(band_sequential(b.as_raw(), channels)),
        DynamicImage::ImageRgb32F(b) => Samples::F32(band_sequential(b.as_raw(), channels)),
        DynamicImage::ImageRgba32F(b) => Samples::F32(band_sequential(b.as_raw(), channels)),
        other => {
            return Err(Error::parse(
                path,
                None,
                format!(
                    "{kind} pixel type {:?} is not supported: expected grey, RGB or RGBA",
                    other.color()
                ),
            ));
        }
    };
    Raster::new(w, h, channels, samples, path)
}

/// Pixel-interleaved samples (c₀ c₁ … per pixel) rearranged band after band.
fn band_sequential<T: Copy + Default>(interleaved: &[T], channels: usize) -> Vec<T> {
    let n = interleaved.len() / channels;
    let mut out = vec![T::default(); interleaved.len()];
    for (p, pixel) in interleaved.chunks_exact(channels).enumerate() {
        for (k, &v) in pixel.iter().enumerate() {
            out[k * n + p] = v;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::band_sequential;

    #[test]
    fn interleaved_pixels_become_bands() {
        // Three RGB pixels: (1,2,3) (4,5,6) (7,8,9).
        let v = [1u8, 2, 3, 4, 5, 6, 7, 8, 9];
        assert_eq!(band_sequential(&v, 3), vec![1, 4, 7, 2, 5, 8, 3, 6, 9]);
        assert_eq!(band_sequential(&v, 1), v.to_vec());
    }
}
