//! What every image product (cube or label image) shares: a header, and a writer streaming one
//! slice of each pixel (a spectrum, a label) strip by strip with no copy of the pixel records —
//! the strided ENVI writer ([`CubeWriter`]) or, with `--format geotiff|cog`, the tiled
//! [`GeoTiffWriter`], both fed by the one strided encoder. The product's header says what the
//! image holds; `[output]` decides its format, the interleave of an ENVI image of several bands,
//! and the data type of the cubes on the sensor's bands ([`sensor_cube_header`]).

use rayon::prelude::*;

use crate::error::Result;
use crate::io::atomic::Staged;
use crate::io::envi::{CubeWriter, DataType, EnviHeader, Interleave, Sample};
use crate::io::georef::Georef;
use crate::io::geotiff::{GeoTiffWriter, SCALE_FACTOR_KEY};
use crate::render::outputs::Tally;
use crate::render::pixel::Pixel;
use crate::render::product::{Commit, OutputSpec, Product, Strip};
use crate::scene::REFLECTANCE_SCALE_FACTOR;
use crate::spectral::WavelengthUnit;

/// The values of a pixel that a product holds (its `bands` values, in the header's order).
pub(super) type Values<T> = for<'r> fn(&Pixel<'r>) -> &'r [T];

/// Where an image product's values go.
enum Sink {
    Envi(CubeWriter),
    Tiff(GeoTiffWriter),
}

/// A cube stored as scaled integers: stored = value × factor, `nodata` → `stored_nodata`.
#[derive(Clone, Copy)]
struct Scaling {
    factor: f32,
    nodata: f32,
    stored_nodata: f32,
}

/// An image written from one slice of every pixel.
pub(super) struct EnviProduct<T: 'static> {
    sink: Sink,
    /// Values a pixel.
    bands: usize,
    values: Values<T>,
    scaling: Option<Scaling>,
    /// The scaled values of one strip (scaled cubes only).
    scaled: Vec<f32>,
}

impl<T: Sample + Sync + 'static> EnviProduct<T> {
    /// Open the product whose ENVI data file is `file` in `spec.dir`, described by `header`,
    /// holding `values` of every pixel: as `file` itself, or under the name of the `[output]`
    /// interleave (`reflectance.bsq`) for an image of several bands, or as `name.tif`
    /// ([`super::data_file_name`]). A header with a `reflectance scale factor` and a `data
    /// ignore value` stores value × factor, nodata as the ignore value.
    pub(super) fn create(
        spec: &OutputSpec<'_>,
        file: &'static str,
        header: EnviHeader,
        values: Values<T>,
    ) -> Result<Box<dyn Product>> {
        Ok(Box::new(Self::open(spec, file, header, values)?))
    }

    /// [`create`](Self::create), as the concrete product (for a product that wraps it).
    pub(super) fn open(
        spec: &OutputSpec<'_>,
        file: &'static str,
        mut header: EnviHeader,
        values: Values<T>,
    ) -> Result<EnviProduct<T>> {
        let o = spec.output;
        let scaling = header
            .extra
            .iter()
            .find(|(k, _)| k == SCALE_FACTOR_KEY)
            .and_then(|(_, v)| v.parse::<f32>().ok())
            .map(|factor| Scaling {
                factor,
                nodata: spec.nodata as f32,
                stored_nodata: header.data_ignore_value.unwrap_or(0.0) as f32,
            });
        if header.bands > 1 {
            header.interleave = o.interleave;
        }
        let header_bands = header.bands;
        let name = super::data_file_name(file, o.format, header.interleave);
        let path = spec.dir.join(name);
        let sink = match o.format.tiff_layout() {
            Some(layout) => Sink::Tiff(GeoTiffWriter::create(path, &header, layout)?),
            None => Sink::Envi(CubeWriter::create(path, header)?),
        };
        Ok(EnviProduct {
            bands: header_bands,
            sink,
            values,
            scaling,
            scaled: Vec::new(),
        })
    }
}

impl EnviProduct<f32> {
    /// Write whole rows of BIP values (`bands` a pixel, row-major), as [`Product::write_strip`]
    /// writes the values it takes from the pixel records.
    pub(super) fn write_values(&mut self, values: &[f32], scratch: &mut Vec<u8>) -> Result<()> {
        let b = self.bands;
        self.write_pixels(values.len() / b, &|i| &values[i * b..(i + 1) * b], scratch)
    }
}

impl<T: Sample + Sync + 'static> EnviProduct<T> {
    /// Write `count` pixels (whole rows), `pixel(i)` the values of pixel i: scaled (in
    /// parallel) when the cube stores scaled integers, then encoded and handed to the writer.
    fn write_pixels<'a>(
        &mut self,
        count: usize,
        pixel: &(dyn Fn(usize) -> &'a [T] + Sync),
        scratch: &mut Vec<u8>,
    ) -> Result<()> {
        let Some(s) = self.scaling else {
            return self.sink.write(count, pixel, scratch);
        };
        // Scaled integers: value × factor below the nodata code, nodata as the code.
        let b = self.bands;
        let mut scaled = std::mem::take(&mut self.scaled);
        scaled.resize(count * b, 0.0);
        scaled.par_chunks_mut(b).enumerate().for_each(|(i, out)| {
            for (o, &x) in out.iter_mut().zip(pixel(i)) {
                *o = s.store(x.to_f32());
            }
        });
        let r = self
            .sink
            .write(count, &|i| &scaled[i * b..(i + 1) * b], scratch);
        self.scaled = scaled;
        r
    }
}

impl Sink {
    /// `count` pixels of whole rows, `pixel(i)` the values of pixel i: ENVI encoded in parts
    /// by the render's workers and written by the cube's writing thread
    /// ([`CubeWriter::write_pixels_par`]); GeoTIFF through its tiled writer.
    fn write<'a, U: Sample + Sync + 'a>(
        &mut self,
        count: usize,
        pixel: &(dyn Fn(usize) -> &'a [U] + Sync),
        scratch: &mut Vec<u8>,
    ) -> Result<()> {
        match self {
            Sink::Envi(w) => w.write_pixels_par(count, pixel),
            Sink::Tiff(w) => w.write_pixels_with((0..count).map(pixel), scratch),
        }
    }
}

impl Scaling {
    /// The stored value of `x`: x × factor below the nodata code, nodata as the code.
    #[inline]
    fn store(&self, x: f32) -> f32 {
        if x == self.nodata {
            self.stored_nodata
        } else {
            (x * self.factor).clamp(0.0, self.stored_nodata - 1.0)
        }
    }
}

impl<T: Sample + Sync + 'static> Product for EnviProduct<T> {
    fn write_strip(&mut self, strip: &Strip<'_>, scratch: &mut Vec<u8>) -> Result<()> {
        let values = self.values;
        let (layout, records) = (strip.layout, strip.records);
        let vpp = layout.values_per_pixel();
        let pixel = |i: usize| values(&layout.pixel(&records[i * vpp..(i + 1) * vpp]));
        self.write_pixels(records.len() / vpp, &pixel, scratch)
    }

    fn set_georef(&mut self, georef: &Georef) {
        match &mut self.sink {
            Sink::Envi(w) => w.set_georef(georef),
            Sink::Tiff(w) => w.set_georef(georef),
        }
    }

    fn finish(self: Box<Self>, _tally: &Tally) -> Result<Vec<(Commit, Staged)>> {
        match self.sink {
            Sink::Envi(w) => {
                let [data, header] = w.stage()?;
                Ok(vec![(Commit::Data, data), (Commit::Header, header)])
            }
            Sink::Tiff(w) => Ok(vec![(Commit::Data, w.stage()?)]),
        }
    }
}

/// The header of a cube on the sensor's bands (`wavelength`, `fwhm`, `band names`, `data
/// ignore value` = nodata), described as `what`: float32, or with `[output] data_type =
/// "uint16"` reflectance × [`REFLECTANCE_SCALE_FACTOR`] with `reflectance scale factor` and
/// nodata 65535.
pub(super) fn sensor_cube_header(spec: &OutputSpec<'_>, what: &str) -> EnviHeader {
    let wl = spec.sensor.wavelengths().as_slice();
    let mut h = EnviHeader::new(
        spec.width,
        spec.height,
        wl.len(),
        spec.output.data_type,
        Interleave::Bil,
    );
    h.wavelength_units = Some(WavelengthUnit::Micrometers);
    h.wavelength = Some(wl.to_vec());
    h.fwhm = spec.sensor.fwhm().map(<[f64]>::to_vec);
    h.band_names = Some(wl.iter().map(|w| format!("{w} um")).collect());
    h.data_ignore_value = Some(spec.nodata);
    h.description = Some(format!("mottle render: {what}"));
    if spec.output.data_type == DataType::U16 {
        h.data_ignore_value = Some(u16::MAX as f64);
        h.extra.push((
            SCALE_FACTOR_KEY.to_string(),
            REFLECTANCE_SCALE_FACTOR.to_string(),
        ));
    }
    h
}

/// The header of a one-band image of `dt` (BSQ) whose band is named `band`, described as
/// `what`.
pub(super) fn band_header(
    spec: &OutputSpec<'_>,
    dt: DataType,
    band: &str,
    what: &str,
) -> EnviHeader {
    let mut h = EnviHeader::new(spec.width, spec.height, 1, dt, Interleave::Bsq);
    h.band_names = Some(vec![band.to_string()]);
    h.description = Some(format!("mottle render: {what}"));
    h
}
