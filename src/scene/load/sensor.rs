//! `[sensor]`: the output bands (a range, a list, or a band file) and their response.

use toml::Spanned;

use super::Loader;
use crate::error::Result;
use crate::io::raster::{BandSelection, read_raster};
use crate::scene::bands::read_bands;
use crate::scene::config::{OneOrMany, SensorConfig};
use crate::scene::sensor::Sensor;
use crate::scene::sensor_stage::{
    Noise, Psf, Quantisation, SensorStage, noise_at_bands, read_noise_table,
};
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

impl Loader<'_> {
    /// `[sensor]`'s `psf`, `noise`, `noise_seed` and `quantise`: each checked against the bands
    /// of `sensor` and the camera's `width × height` image; `render_seed` is the default
    /// noise seed.
    pub(super) fn sensor_stage(
        &self,
        cfg: &Spanned<SensorConfig>,
        sensor: &Sensor,
        render_seed: u64,
        (width, height): (u32, u32),
    ) -> Result<SensorStage> {
        let c = cfg.get_ref();
        let mut stage = SensorStage {
            noise_seed: c.noise_seed.unwrap_or(render_seed),
            ..SensorStage::default()
        };
        if let Some(p) = &c.psf {
            let bad = |msg: String| self.src.error_at(p.span(), format!("[sensor] psf: {msg}"));
            let psf = match (p.get_ref().fwhm, &p.get_ref().kernel) {
                (Some(fwhm), None) => Psf::gaussian(fwhm).map_err(|e| self.at(p.span(), e))?,
                (None, Some(k)) => {
                    let path = self.existing(k, "PSF kernel image")?;
                    let r = read_raster(&path, BandSelection::Single)?;
                    let (w, h) = (r.width(), r.height());
                    let v: Vec<f64> = (0..w * h).map(|i| r.value(0, i % w, i / w)).collect();
                    Psf::from_weights(w, h, &v, &path.display().to_string())?
                }
                _ => {
                    return Err(bad(
                        "give exactly one of `fwhm` (pixels, a Gaussian) or `kernel` (an image)"
                            .to_string(),
                    ));
                }
            };
            psf.check_fits(width as usize, height as usize, "[sensor] psf")
                .map_err(|e| self.at(p.span(), e))?;
            stage.psf = Some(psf);
        }
        if let Some(n) = &c.noise {
            let bad = |msg: String| {
                self.src
                    .error_at(n.span(), format!("[sensor] noise: {msg}"))
            };
            let nc = n.get_ref();
            stage.noise = Some(match (nc.nedl, nc.snr, &nc.table) {
                (Some(nedl), None, None) => {
                    if !(nedl.is_finite() && nedl >= 0.0) {
                        return Err(bad(format!(
                            "nedl = {nedl}: expected a finite noise-equivalent value ≥ 0, in the \
                             product's units"
                        )));
                    }
                    Noise::PerBand(vec![nedl as f32; sensor.n_bands()])
                }
                (None, Some(snr), None) => {
                    // Stored as f32 and used as 1/SNR: both must be finite and > 0.
                    if !(snr.is_finite() && snr > 0.0 && (snr as f32).recip().is_finite()) {
                        return Err(bad(format!(
                            "snr = {snr}: expected a finite signal-to-noise ratio > 0"
                        )));
                    }
                    Noise::Snr(snr as f32)
                }
                (None, None, Some(t)) => {
                    let path = self.existing(t, "noise table")?;
                    let table = read_noise_table(&path)?;
                    let centres = sensor.wavelengths().as_slice();
                    Noise::PerBand(noise_at_bands(
                        &table,
                        centres,
                        &path.display().to_string(),
                    )?)
                }
                _ => {
                    return Err(bad(
                        "give exactly one of `nedl` (one value), `snr` or `table` (a CSV of \
                         wavelength, nedl)"
                            .to_string(),
                    ));
                }
            });
        }
        if let Some(q) = &c.quantise {
            let qc = q.get_ref();
            if !(qc.gain.is_finite() && qc.gain > 0.0 && qc.offset.is_finite()) {
                return Err(self.src.error_at(
                    q.span(),
                    format!(
                        "[sensor] quantise: gain = {}, offset = {}: expected a finite gain > 0 \
                         and a finite offset (DN = round(gain·value + offset))",
                        qc.gain, qc.offset
                    ),
                ));
            }
            stage.quantisation = Some(Quantisation {
                gain: qc.gain,
                offset: qc.offset,
            });
        }
        Ok(stage)
    }
}
