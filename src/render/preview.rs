//! `preview.png`: a true-colour picture of the cube — the bands nearest 0.65, 0.55 and 0.47 µm
//! as red, green and blue, with **one gain for all three** and the sRGB transfer curve, so that
//! colours keep their balance and a grey material looks grey:
//!
//! ```text
//! white = max(1, joint 98th percentile of the three bands over the pixels with data)
//! v     = clamp(ρ / white, 0, 1)                       (linear display value)
//! sRGB  = 12.92·v                   for v ≤ 0.0031308
//!         1.055·v^(1/2.4) − 0.055   otherwise           (IEC 61966-2-1)
//! pixel = round(255 · sRGB)
//! ```
//!
//! A reflectance of 1 is white and a scene of one flat material a flat grey of its own level
//! (ρ = 0.18 → 118); only a scene whose brightest 2 % exceed reflectance 1 (a shaded cube with
//! sky light, a bright specular material) is scaled down as a whole so that they do not all clip.
//! Nodata pixels are black. An image larger than [`MAX_SIDE`] pixels on a side is shown
//! decimated (every k-th pixel of every k-th row, k the smallest step that fits), so the
//! preview's memory stays bounded however large the render.

use std::path::Path;

use crate::error::Result;
use crate::io::atomic::{AtomicFile, Staged};
use crate::io::raster::png_write::{PngPixels, encode_png};
use crate::spectral::Wavelengths;

/// Wavelengths (µm) shown as red, green, blue.
pub const TRUE_COLOUR_UM: [f64; 3] = [0.65, 0.55, 0.47];
/// Percentile (over the three bands together) that may raise the display white above
/// reflectance 1.
pub const WHITE_PERCENTILE: f64 = 0.98;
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

    /// Write the PNG of a `width × height` render under a temporary name.
    pub fn stage(&self, path: &Path, width: usize, height: usize) -> Result<Staged> {
        let (w, h) = self.size(width, height);
        let mut file = AtomicFile::create(path)?;
        encode_png(
            file.writer(),
            path,
            w,
            h,
            PngPixels::Rgb8(&self.true_colour()),
        )?;
        file.stage()
    }

    /// The display white: reflectance 1, or the joint 98th percentile of the three bands over
    /// the pixels with data when that is higher.
    pub fn white(&self) -> f32 {
        let mut values: Vec<f32> = self
            .rgb
            .chunks_exact(3)
            .zip(&self.valid)
            .filter(|(_, ok)| **ok)
            .flat_map(|(px, _)| px.iter().copied())
            .collect();
        if values.is_empty() {
            return 1.0;
        }
        percentile(&mut values, WHITE_PERCENTILE).max(1.0)
    }

    /// 8-bit sRGB R, G, B per pixel (module documentation).
    pub fn true_colour(&self) -> Vec<u8> {
        let gain = 1.0 / self.white();
        let mut out = vec![0u8; self.rgb.len()];
        for ((px, ok), o) in self
            .rgb
            .chunks_exact(3)
            .zip(&self.valid)
            .zip(out.chunks_exact_mut(3))
        {
            if *ok {
                for (v, o) in px.iter().zip(o) {
                    *o = srgb8(v * gain);
                }
            }
        }
        out
    }
}

/// A linear display value (clamped to 0..1) as an 8-bit sRGB code (IEC 61966-2-1).
pub fn srgb8(linear: f32) -> u8 {
    let v = linear.clamp(0.0, 1.0) as f64;
    let e = if v <= 0.003_130_8 {
        12.92 * v
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    };
    (e * 255.0).round() as u8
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
    fn nearest_bands_and_one_gain_for_all_channels() {
        let wl = Wavelengths::new(vec![0.45, 0.5, 0.55, 0.6, 0.66]).unwrap();
        assert_eq!(true_colour_bands(&wl), [4, 2, 0]);
        // Red 0.4, green 0.2, blue 0.1 everywhere, plus a nodata pixel of huge values.
        let mut p = PreviewCollector::new(&wl, 11, 1);
        for _ in 0..10 {
            p.push(&[0.1, 0.0, 0.2, 0.0, 0.4], true);
        }
        p.push(&[1e9; 5], false);
        assert_eq!(p.white(), 1.0);
        let s = p.true_colour();
        assert_eq!(&s[..3], &[srgb8(0.4), srgb8(0.2), srgb8(0.1)]);
        assert_eq!(&s[30..], &[0, 0, 0]);
        // Brighter than reflectance 1: one gain (the joint 98th percentile, 2.0) for all three.
        let mut p = PreviewCollector::new(&wl, 50, 1);
        for i in 0..50 {
            let r = if i < 45 { 1.0 } else { 2.0 };
            p.push(&[0.5, 0.0, 1.0, 0.0, r], true);
        }
        assert_eq!(p.white(), 2.0);
        let s = p.true_colour();
        assert_eq!(&s[..3], &[srgb8(0.5), srgb8(0.5), srgb8(0.25)]);
        assert_eq!(&s[49 * 3..], &[255, srgb8(0.5), srgb8(0.25)]);
    }

    #[test]
    fn srgb_transfer_curve() {
        assert_eq!(srgb8(0.0), 0);
        assert_eq!(srgb8(1.0), 255);
        assert_eq!(srgb8(7.0), 255);
        assert_eq!(srgb8(-1.0), 0);
        // 18 % grey is sRGB 118 (0.4613 · 255 = 117.6); the linear segment below 0.0031308.
        assert_eq!(srgb8(0.18), 118);
        assert_eq!(srgb8(0.002), (0.002f64 * 12.92 * 255.0).round() as u8);
        assert_eq!(srgb8(0.5), 188);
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
