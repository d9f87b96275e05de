//! `preview.png`: a true-colour picture of the cube — the bands nearest 0.65, 0.55 and 0.47 µm
//! as red, green and blue, each stretched linearly between its 2nd and 98th percentile over the
//! pixels that hold data (nodata pixels are black). An image larger than [`MAX_SIDE`] pixels
//! on a side is shown decimated (every k-th pixel of every k-th row, k the smallest step that
//! fits), so the preview's memory stays bounded however large the render.

use std::path::Path;

use crate::error::Result;
use crate::io::atomic::{AtomicFile, Staged};
use crate::io::raster::png_write::{PngPixels, encode_png};
use crate::spectral::Wavelengths;

/// Wavelengths (µm) shown as red, green, blue.
pub const TRUE_COLOUR_UM: [f64; 3] = [0.65, 0.55, 0.47];
/// Percentiles of the linear stretch.
pub const STRETCH: (f64, f64) = (0.02, 0.98);
/// The longest side of the preview, in pixels (4 M pixels, about 64 MB while collecting).
pub const MAX_SIDE: usize = 2048;

/// The band indices nearest [`TRUE_COLOUR_UM`] (the first of two equally near).
pub fn true_colour_bands(wl: &Wavelengths) -> [usize; 3] {
    TRUE_COLOUR_UM.map(|target| {
        let mut best = 0;
        for (i, &w) in wl.as_slice().iter().enumerate() {
            if (w - target).abs() < (wl.as_slice()[best] - target).abs() {
                best = i;
            }
        }
        best
    })
}

/// The three chosen bands of every kept pixel, collected while the cube streams past.
pub struct PreviewCollector {
    bands: [usize; 3],
    /// Image width, and the decimation step (1 = every pixel).
    width: usize,
    step: usize,
    /// Pixels pushed so far (kept or not).
    seen: usize,
    /// R, G, B per kept pixel, row-major.
    rgb: Vec<f32>,
    valid: Vec<bool>,
}

impl PreviewCollector {
    /// A collector for a `width × height` image.
    pub fn new(wl: &Wavelengths, width: usize, height: usize) -> Self {
        let step = width.max(height).div_ceil(MAX_SIDE).max(1);
        let kept = width.div_ceil(step) * height.div_ceil(step);
        PreviewCollector {
            bands: true_colour_bands(wl),
            width: width.max(1),
            step,
            seen: 0,
            rgb: Vec::with_capacity(kept * 3),
            valid: Vec::with_capacity(kept),
        }
    }

    /// The band indices used.
    pub fn bands(&self) -> [usize; 3] {
        self.bands
    }

    /// The size of the preview image for a `width × height` render.
    pub fn size(&self, width: usize, height: usize) -> (usize, usize) {
        (width.div_ceil(self.step), height.div_ceil(self.step))
    }

    /// Add the next pixel's spectrum, in row-major order (`valid` = it holds data).
    #[inline]
    pub fn push(&mut self, spectrum: &[f32], valid: bool) {
        let (x, y) = (self.seen % self.width, self.seen / self.width);
        self.seen += 1;
        if x % self.step == 0 && y % self.step == 0 {
            self.rgb.extend(self.bands.map(|b| spectrum[b]));
            self.valid.push(valid);
        }
    }

    /// Stretch and write the PNG of a `width × height` render under a temporary name.
    pub fn stage(&self, path: &Path, width: usize, height: usize) -> Result<Staged> {
        let (w, h) = self.size(width, height);
        let mut file = AtomicFile::create(path)?;
        encode_png(
            file.writer(),
            path,
            w,
            h,
            PngPixels::Rgb8(&self.stretched()),
        )?;
        file.stage()
    }

    /// 8-bit R, G, B per pixel.
    pub fn stretched(&self) -> Vec<u8> {
        let mut out = vec![0u8; self.rgb.len()];
        for ch in 0..3 {
            let mut values: Vec<f32> = self
                .rgb
                .iter()
                .skip(ch)
                .step_by(3)
                .zip(&self.valid)
                .filter(|(_, ok)| **ok)
                .map(|(v, _)| *v)
                .collect();
            if values.is_empty() {
                continue;
            }
            let lo = percentile(&mut values, STRETCH.0);
            let hi = percentile(&mut values, STRETCH.1);
            let span = if hi > lo { hi - lo } else { 1.0 };
            for (p, ok) in self.valid.iter().enumerate() {
                if *ok {
                    let v = (self.rgb[p * 3 + ch] - lo) / span;
                    out[p * 3 + ch] = (v.clamp(0.0, 1.0) * 255.0).round() as u8;
                }
            }
        }
        out
    }
}

/// The value at fraction `q` of the sorted values (nearest rank), reordering `values`.
fn percentile(values: &mut [f32], q: f64) -> f32 {
    let k = ((values.len() - 1) as f64 * q).round() as usize;
    *values.select_nth_unstable_by(k, f32::total_cmp).1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_bands_and_stretch() {
        let wl = Wavelengths::new(vec![0.45, 0.5, 0.55, 0.6, 0.66]).unwrap();
        assert_eq!(true_colour_bands(&wl), [4, 2, 0]);
        let mut p = PreviewCollector::new(&wl, 102, 1);
        for i in 0..101 {
            let v = i as f32;
            p.push(&[v, 0.0, v, 0.0, v], true);
        }
        p.push(&[1e9; 5], false);
        let s = p.stretched();
        // 2nd percentile = 2, 98th = 98: value 2 → 0, 50 → 128, 98 → 255, nodata black.
        assert_eq!(&s[2 * 3..2 * 3 + 3], &[0, 0, 0]);
        assert_eq!(s[50 * 3], 128);
        assert_eq!(s[98 * 3 + 1], 255);
        assert_eq!(&s[101 * 3..], &[0, 0, 0]);
    }

    #[test]
    fn a_large_image_is_decimated_to_the_maximum_side() {
        let wl = Wavelengths::new(vec![0.47, 0.55, 0.65]).unwrap();
        let (w, h) = (2 * MAX_SIDE + 1, 3);
        let mut p = PreviewCollector::new(&wl, w, h);
        for k in 0..w * h {
            let (x, y) = ((k % w) as f32, (k / w) as f32);
            p.push(&[x, y, 0.0], true);
        }
        // Step 3: columns 0, 3, 6, … and row 0 only.
        assert_eq!(p.size(w, h), (w.div_ceil(3), 1));
        assert_eq!(p.valid.len(), w.div_ceil(3));
        assert_eq!(&p.rgb[..6], &[0.0, 0.0, 0.0, 0.0, 0.0, 3.0]);
    }
}
