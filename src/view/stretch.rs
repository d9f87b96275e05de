//! One band as an 8-bit grey PNG, with the contrast stretch remote-sensing viewers use.
//!
//! A stretch maps the band's values linearly onto 0–255 between a low and a high limit, clipping
//! outside them: `grey = round(255 · clamp((v − lo) / (hi − lo), 0, 1))`. The limits come from
//! - `percent:P` — the P-th and (100−P)-th percentiles of the band's valid values (ENVI's and
//!   QGIS's "2 % clip" is `percent:2`, the default);
//! - `minmax` — the smallest and largest valid value (`percent:0`);
//! - `range:LO:HI` — fixed limits, to compare bands or scenes on one scale.
//!
//! Valid values are finite and not the header's `data ignore value`; invalid pixels are drawn
//! black and take no part in the percentiles.

use crate::error::{Error, Result};

/// How a band's values become grey levels (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stretch {
    /// Clip this percentage at each end (0 ≤ P < 50).
    Percent(f64),
    /// Fixed limits, `lo < hi`.
    Range(f64, f64),
}

impl Default for Stretch {
    fn default() -> Self {
        Stretch::Percent(2.0)
    }
}

impl Stretch {
    /// Parse `percent:P`, `minmax` or `range:LO:HI`; the message says what was expected.
    pub fn parse(s: &str) -> Result<Stretch> {
        let bad = |why: &str| {
            Error::invalid(format!(
                "stretch '{s}': {why} (expected percent:P with 0 ≤ P < 50, minmax, or \
                 range:LO:HI with LO < HI)"
            ))
        };
        let number = |t: &str| {
            t.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(&format!("'{t}' is not a finite number")))
        };
        if s == "minmax" {
            return Ok(Stretch::Percent(0.0));
        }
        if let Some(p) = s.strip_prefix("percent:") {
            let p = number(p)?;
            if !(0.0..50.0).contains(&p) {
                return Err(bad("the percentage is out of range"));
            }
            return Ok(Stretch::Percent(p));
        }
        if let Some(r) = s.strip_prefix("range:") {
            let Some((lo, hi)) = r.split_once(':') else {
                return Err(bad("a range needs two limits"));
            };
            let (lo, hi) = (number(lo)?, number(hi)?);
            if lo >= hi {
                return Err(bad("the low limit is not below the high one"));
            }
            return Ok(Stretch::Range(lo, hi));
        }
        Err(bad("unknown stretch"))
    }

    /// The `(lo, hi)` limits for `values` (invalid ones excluded by `valid`); `None` when no
    /// value is valid.
    pub fn limits(&self, values: &[f32], valid: impl Fn(f32) -> bool) -> Option<(f64, f64)> {
        match *self {
            Stretch::Range(lo, hi) => Some((lo, hi)),
            Stretch::Percent(p) => {
                // The percentiles of an even sample of at most 2²⁰ values (every k-th pixel),
                // as ENVI and QGIS estimate theirs: a 2048² band costs a quarter of the time.
                let step = values.len().div_ceil(1 << 20).max(1);
                let mut v: Vec<f32> = values
                    .iter()
                    .step_by(step)
                    .copied()
                    .filter(|&x| valid(x))
                    .collect();
                if v.is_empty() {
                    return None;
                }
                // Nearest-rank percentiles, found by selection in O(n) rather than a sort.
                let n = v.len();
                let rank = |q: f64| ((q / 100.0 * (n - 1) as f64).round() as usize).min(n - 1);
                let (lo_i, hi_i) = (rank(p), rank(100.0 - p));
                let lo = *v.select_nth_unstable_by(lo_i, f32::total_cmp).1 as f64;
                let hi = *v.select_nth_unstable_by(hi_i, f32::total_cmp).1 as f64;
                Some((lo, hi))
            }
        }
    }
}

/// A stretched band: its PNG bytes and the limits used.
pub struct BandPng {
    pub png: Vec<u8>,
    pub limits: Option<(f64, f64)>,
}

/// Stretch `values` (`width × height`, row-major) to grey and encode them as a PNG.
/// `ignore` is the header's `data ignore value`.
pub fn band_png(
    values: &[f32],
    width: usize,
    height: usize,
    stretch: Stretch,
    ignore: Option<f64>,
) -> Result<BandPng> {
    let valid = |x: f32| x.is_finite() && ignore != Some(x as f64);
    let limits = stretch.limits(values, valid);
    let grey: Vec<u8> = match limits {
        None => vec![0; values.len()],
        Some((lo, hi)) => {
            // A constant band (lo = hi) is drawn mid-grey rather than divided by zero.
            let scale = if hi > lo { 255.0 / (hi - lo) } else { 0.0 };
            values
                .iter()
                .map(|&x| {
                    if !valid(x) {
                        0
                    } else if scale == 0.0 {
                        128
                    } else {
                        ((x as f64 - lo) * scale).round().clamp(0.0, 255.0) as u8
                    }
                })
                .collect()
        }
    };
    Ok(BandPng {
        png: encode_fast(&grey, width, height)?,
        limits,
    })
}

/// An 8-bit grey PNG with `png`'s fast (fdeflate) compression and one fixed row filter: the
/// project's writer (`encode_png`) tries the five filters on every row for smaller files, which
/// costs time on an image served while the user drags a slider.
fn encode_fast(grey: &[u8], width: usize, height: usize) -> Result<Vec<u8>> {
    let err = |e: ::png::EncodingError| Error::invalid(format!("band PNG encoding failed: {e}"));
    let (w, h) = (
        u32::try_from(width).map_err(|_| Error::invalid("band too wide for a PNG"))?,
        u32::try_from(height).map_err(|_| Error::invalid("band too tall for a PNG"))?,
    );
    let mut png = Vec::with_capacity(grey.len() / 2);
    let mut enc = ::png::Encoder::new(&mut png, w, h);
    enc.set_color(::png::ColorType::Grayscale);
    enc.set_depth(::png::BitDepth::Eight);
    enc.set_compression(::png::Compression::Fast);
    // One fixed filter (Sub) instead of trying all five on every row.
    enc.set_filter(::png::Filter::Sub);
    let mut writer = enc.write_header().map_err(err)?;
    writer.write_image_data(grey).map_err(err)?;
    writer.finish().map_err(err)?;
    Ok(png)
}
