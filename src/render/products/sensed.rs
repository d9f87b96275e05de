//! A cube as the sensor records it: the ideal cube of a product through the sensor stage of
//! `[sensor]` — PSF (docs/theory.md eq. 50–51), then noise (eq. 52), then quantisation to DN
//! (eq. 53) — with the ideal cube written beside it under its `-ideal` name, so the truth is
//! always there. A product takes the sensor by opening its cube with [`sensor_cube`] instead
//! of [`EnviProduct::create`] and declaring the ideal files in its table entry.
//!
//! Streaming: each strip's rows go through the PSF's ring of kernel-height rows
//! ([`PsfStream`]); the rows it completes get their noise and DN — on the render's workers, row
//! by row in parallel (the draws are keyed by pixel and band, so the bytes do not depend on
//! the threads) — and are written at once, so memory holds one strip and the ring whatever the
//! image size.

use rayon::prelude::*;

use super::envi_product::{EnviProduct, Values};
use crate::error::Result;
use crate::io::atomic::Staged;
use crate::io::envi::{DataType, EnviHeader};
use crate::io::geotiff::SCALE_FACTOR_KEY;
use crate::render::noise::SensorNoise;
use crate::render::outputs::Tally;
use crate::render::product::{Commit, OutputSpec, Product, Strip};
use crate::render::psf::PsfStream;
use crate::scene::{Noise, Quantisation};
use crate::trace::thread_cpu_seconds;

/// The DN of a pixel without data in a quantised cube (its `data ignore value`).
pub const DN_NODATA: f32 = u16::MAX as f32;

/// Open a product's cube `file` (header `header`, values `values` of each pixel) through the
/// scene's sensor stage: when `[sensor]` has a PSF, noise or quantisation, the sensed cube as
/// `file` and the ideal one as `ideal_file`; otherwise the ideal cube as `file` alone.
pub(super) fn sensor_cube(
    spec: &OutputSpec<'_>,
    file: &'static str,
    ideal_file: &'static str,
    header: EnviHeader,
    values: Values<f32>,
) -> Result<Box<dyn Product>> {
    let stage = spec.sensor_stage;
    if !stage.is_on() {
        return EnviProduct::create(spec, file, header, values);
    }
    let psf = match &stage.psf {
        Some(p) => {
            p.check_fits(spec.width, spec.height, "[sensor] psf")?;
            Some(PsfStream::new(p, spec.width, spec.height, header.bands))
        }
        None => None,
    };
    let what = header.description.clone().unwrap_or_default();
    let bands = header.bands;
    let mut ideal_header = header.clone();
    ideal_header.description = Some(format!(
        "{what} (ideal: without the sensor's PSF, noise and quantisation)"
    ));
    let ideal = EnviProduct::open(spec, ideal_file, ideal_header, values)?;
    let mut sensed_header = header;
    let mut effects = Vec::new();
    if let Some(p) = &stage.psf {
        effects.push(format!("psf {}", p.description));
    }
    match &stage.noise {
        Some(Noise::PerBand(_)) => {
            effects.push(format!("noise per band, seed {}", stage.noise_seed))
        }
        Some(Noise::Snr(s)) => effects.push(format!("noise snr = {s}, seed {}", stage.noise_seed)),
        None => {}
    }
    if let Some(q) = stage.quantisation {
        effects.push(format!("DN = round({} * value + {})", q.gain, q.offset));
        quantised_header(&mut sensed_header, q);
    }
    sensed_header.description = Some(format!("{what}; sensor: {}", effects.join(", ")));
    let sensed = EnviProduct::open(spec, file, sensed_header, values)?;
    Ok(Box::new(SensedCube {
        ideal,
        values,
        psf,
        tail: SensedRows {
            sensed,
            noise: stage
                .noise
                .as_ref()
                .map(|n| SensorNoise::new(n, stage.noise_seed)),
            quantisation: stage.quantisation,
            nodata: spec.nodata as f32,
            origin: spec.origin,
            bands,
            width: spec.width,
            pending: Vec::new(),
            pending_valid: Vec::new(),
            first_row: 0,
            cpu_seconds: 0.0,
        },
        row: Vec::new(),
        valid: Vec::new(),
        width: spec.width,
        rows_in: 0,
    }))
}

/// A quantised cube's header: uint16 DN, 65535 where there is no data, and the ENVI
/// calibration value = DN · `data gain values` + `data offset values` that undoes eq. 53.
fn quantised_header(h: &mut EnviHeader, q: Quantisation) {
    h.data_type = DataType::U16;
    h.data_ignore_value = Some(DN_NODATA as f64);
    h.extra.retain(|(k, _)| k != SCALE_FACTOR_KEY);
    let list = |v: f64| format!("{{{}}}", vec![v.to_string(); h.bands].join(", "));
    let (gain, offset) = (list(1.0 / q.gain), list(-q.offset / q.gain));
    h.extra.push(("data gain values".to_string(), gain));
    h.extra.push(("data offset values".to_string(), offset));
}

/// The open pair of cubes.
struct SensedCube {
    ideal: EnviProduct<f32>,
    values: Values<f32>,
    psf: Option<PsfStream>,
    tail: SensedRows,
    /// The strip's current row and which of its pixels have data (reused).
    row: Vec<f32>,
    valid: Vec<bool>,
    width: usize,
    /// Rows taken so far.
    rows_in: usize,
}

/// What follows the PSF: noise, DN, and the sensed cube's writer.
struct SensedRows {
    sensed: EnviProduct<f32>,
    noise: Option<SensorNoise>,
    quantisation: Option<Quantisation>,
    nodata: f32,
    origin: (u32, u32),
    bands: usize,
    width: usize,
    /// The finished rows not yet written (those of one strip, and the PSF's last rows), BIP,
    /// which of their pixels have data, and the image row of the first.
    pending: Vec<f32>,
    pending_valid: Vec<bool>,
    first_row: usize,
    /// Worker CPU seconds spent on the noise and DN so far.
    cpu_seconds: f64,
}

impl SensedRows {
    /// Row `row` of the image (after the PSF), queued for its noise, DN and writing.
    fn take(&mut self, row: usize, values: &[f32], valid: &[bool]) {
        if self.pending_valid.is_empty() {
            self.first_row = row;
        }
        self.pending.extend_from_slice(values);
        self.pending_valid.extend_from_slice(valid);
    }

    /// The queued rows' noise and DN, on the render's workers (a value depends on its seed,
    /// pixel and band only, so the rows go in parallel), then written. Each row's work is
    /// timed by its worker's CPU clock, for `timings_s.sensor_cpu` of the report.
    fn flush(&mut self, scratch: &mut Vec<u8>) -> Result<()> {
        if self.pending_valid.is_empty() {
            return Ok(());
        }
        let (b, w) = (self.bands, self.width);
        let (first, origin) = (self.first_row, self.origin);
        let (noise, quantisation) = (self.noise.as_ref(), self.quantisation);
        let nodata = match quantisation {
            Some(_) => DN_NODATA,
            None => self.nodata,
        };
        self.cpu_seconds += self
            .pending
            .par_chunks_mut(w * b)
            .zip(self.pending_valid.par_chunks(w))
            .enumerate()
            .map(|(j, (row, valid))| {
                let start = thread_cpu_seconds();
                let y = origin.1 + (first + j) as u32;
                for (x, (px, &ok)) in row.chunks_exact_mut(b).zip(valid).enumerate() {
                    if !ok {
                        px.fill(nodata);
                        continue;
                    }
                    if let Some(n) = noise {
                        n.apply(origin.0 + x as u32, y, px);
                    }
                    if let Some(q) = quantisation {
                        for v in px.iter_mut() {
                            // eq. 53, saturated below the nodata code.
                            let dn = (q.gain * *v as f64 + q.offset).round();
                            *v = dn.clamp(0.0, DN_NODATA as f64 - 1.0) as f32;
                        }
                    }
                }
                thread_cpu_seconds() - start
            })
            .sum::<f64>();
        let r = self.sensed.write_values(&self.pending, scratch);
        self.pending.clear();
        self.pending_valid.clear();
        r
    }
}

impl Product for SensedCube {
    fn write_strip(&mut self, strip: &Strip<'_>, scratch: &mut Vec<u8>) -> Result<()> {
        self.ideal.write_strip(strip, scratch)?;
        let values = self.values;
        let tail = &mut self.tail;
        match &mut self.psf {
            Some(psf) => {
                let mut pixels = strip.pixels();
                for _ in 0..strip.rows {
                    self.row.clear();
                    self.valid.clear();
                    for p in pixels.by_ref().take(self.width) {
                        self.row.extend_from_slice(values(&p));
                        self.valid.push(p.labels.hits > 0);
                    }
                    psf.push_row(&self.row, &self.valid, &mut |r, v, ok| {
                        tail.take(r, v, ok);
                        Ok(())
                    })?;
                }
            }
            None => {
                // The strip's values, copied out of the records on the workers.
                let (layout, records) = (strip.layout, strip.records);
                let (vpp, b) = (layout.values_per_pixel(), tail.bands);
                let n = records.len() / vpp;
                tail.first_row = self.rows_in;
                tail.pending.resize(n * b, 0.0);
                tail.pending_valid.resize(n, false);
                tail.pending
                    .par_chunks_mut(b)
                    .zip(tail.pending_valid.par_iter_mut())
                    .enumerate()
                    .for_each(|(i, (out, ok))| {
                        let p = layout.pixel(&records[i * vpp..(i + 1) * vpp]);
                        out.copy_from_slice(values(&p));
                        *ok = p.labels.hits > 0;
                    });
            }
        }
        self.rows_in += strip.rows;
        self.tail.flush(scratch)
    }

    fn set_georef(&mut self, georef: &crate::io::georef::Georef) {
        self.ideal.set_georef(georef);
        self.tail.sensed.set_georef(georef);
    }

    fn end_strips(&mut self, scratch: &mut Vec<u8>) -> Result<()> {
        if let Some(psf) = &mut self.psf {
            let tail = &mut self.tail;
            psf.finish(&mut |r, v, ok| {
                tail.take(r, v, ok);
                Ok(())
            })?;
        }
        self.tail.flush(scratch)
    }

    fn sensor_cpu_seconds(&self) -> f64 {
        self.tail.cpu_seconds
    }

    fn finish(self: Box<Self>, tally: &Tally) -> Result<Vec<(Commit, Staged)>> {
        let this = *self;
        let mut staged = Box::new(this.tail.sensed).finish(tally)?;
        staged.extend(Box::new(this.ideal).finish(tally)?);
        Ok(staged)
    }
}
