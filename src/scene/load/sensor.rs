//! `[sensor]`: the output bands (a range, a list, or a band file) and their response.

use toml::Spanned;

use super::Loader;
use crate::error::Result;
use crate::scene::bands::read_bands;
use crate::scene::config::{OneOrMany, SensorConfig};
use crate::scene::sensor::Sensor;
use crate::spectral::Wavelengths;

/// The most bands a `start`/`stop`/`step` range may produce.
const MAX_RANGE_BANDS: usize = 100_000;

impl Loader<'_> {
    pub(super) fn sensor(&self, cfg: &Spanned<SensorConfig>) -> Result<Sensor> {
        let span = cfg.span();
        let c = cfg.get_ref();
        let bad = |msg: String| self.src.error_at(span.clone(), format!("[sensor]: {msg}"));
        let is_range = c.start.is_some() || c.stop.is_some() || c.step.is_some();
        let forms = [is_range, c.wavelengths.is_some(), c.bands.is_some()];
        if forms.iter().filter(|&&f| f).count() != 1 {
            return Err(bad(
                "give exactly one of `start`/`stop`/`step`, `wavelengths` or `bands`".to_string(),
            ));
        }
        let (centres, file_fwhm) = if is_range {
            let (Some(a), Some(b), Some(s)) = (c.start, c.stop, c.step) else {
                return Err(bad(
                    "a range needs all of `start`, `stop` and `step`".to_string()
                ));
            };
            let (a, b, s) = (a.0, b.0, s.0);
            if b <= a {
                return Err(bad(format!("stop {b} µm is not above start {a} µm")));
            }
            let n = ((b - a) / s + 1e-9).floor() as usize + 1;
            if n > MAX_RANGE_BANDS {
                return Err(bad(format!(
                    "{a}–{b} µm in steps of {s} µm makes {n} bands: expected at most {MAX_RANGE_BANDS}"
                )));
            }
            // Rounded to 1e-12 µm so that 0.45 + 8·0.05 reads 0.85, not 0.8500000000000001.
            let wl = (0..n)
                .map(|k| ((a + s * k as f64) * 1e12).round() / 1e12)
                .collect();
            (
                Wavelengths::new(wl).map_err(|e| self.at(span.clone(), e))?,
                None,
            )
        } else if let Some(list) = &c.wavelengths {
            let wl = list.iter().map(|w| w.0).collect();
            (
                Wavelengths::new(wl)
                    .map_err(|e| self.at(span.clone(), e.context("[sensor] wavelengths")))?,
                None,
            )
        } else {
            let p = c.bands.as_ref().expect("one form is given");
            let t = read_bands(&self.existing(p, "band file")?)?;
            (t.centres, t.fwhm)
        };
        let fwhm = match &c.fwhm {
            None => file_fwhm,
            Some(OneOrMany(v)) if v.len() == 1 => Some(vec![v[0].0; centres.len()]),
            Some(OneOrMany(v)) if v.len() == centres.len() => Some(v.iter().map(|w| w.0).collect()),
            Some(OneOrMany(v)) => {
                return Err(bad(format!(
                    "`fwhm` has {} values for {} bands: expected one value, or one per band",
                    v.len(),
                    centres.len()
                )));
            }
        };
        match fwhm {
            None => Ok(Sensor::linear(centres)),
            Some(f) => Sensor::gaussian(centres, f)
                .map_err(|e| self.at(span.clone(), e.context("[sensor]"))),
        }
    }
}
