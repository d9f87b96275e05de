//! `preview.png`: a true-colour picture of the cube — the bands nearest 0.65, 0.55 and 0.47 µm
//! as red, green and blue, each stretched linearly between its 2nd and 98th percentile over the
//! pixels that hold data (nodata pixels are black).

use std::path::Path;

use crate::error::Result;
use crate::io::raster::png_write::write_png_rgb8;
use crate::spectral::Wavelengths;

/// Wavelengths (µm) shown as red, green, blue.
pub const TRUE_COLOUR_UM: [f64; 3] = [0.65, 0.55, 0.47];
/// Percentiles of the linear stretch.
pub const STRETCH: (f64, f64) = (0.02, 0.98);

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

/// The three chosen bands of every pixel, collected while the cube streams past.
pub struct PreviewCollector {
    bands: [usize; 3],
    /// R, G, B per pixel, row-major.
    rgb: Vec<f32>,
    valid: Vec<bool>,
}

impl PreviewCollector {
    pub fn new(wl: &Wavelengths, pixels: usize) -> Self {
        PreviewCollector {
            bands: true_colour_bands(wl),
            rgb: Vec::with_capacity(pixels * 3),
            valid: Vec::with_capacity(pixels),
        }
    }

    /// The band indices used.
    pub fn bands(&self) -> [usize; 3] {
        self.bands
    }

    /// Add one pixel's spectrum (`valid` = it holds data).
    #[inline]
    pub fn push(&mut self, spectrum: &[f32], valid: bool) {
        self.rgb.extend(self.bands.map(|b| spectrum[b]));
        self.valid.push(valid);
    }

    /// Stretch and write the PNG atomically.
    pub fn write(&self, path: &Path, width: usize, height: usize) -> Result<()> {
        write_png_rgb8(path, width, height, &self.stretched())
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
        let mut p = PreviewCollector::new(&wl, 101);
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
}
