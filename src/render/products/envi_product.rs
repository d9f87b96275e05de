//! What every ENVI product shares: a header, and a [`CubeWriter`] streaming one slice of each
//! pixel (a spectrum, a label) strip by strip through the one strided writer
//! ([`CubeWriter::write_pixels`]), with no copy of the pixel records.

use crate::error::Result;
use crate::io::atomic::Staged;
use crate::io::envi::{CubeWriter, DataType, EnviHeader, Interleave, Sample};
use crate::io::georef::Georef;
use crate::render::outputs::Tally;
use crate::render::pixel::Pixel;
use crate::render::product::{Commit, OutputSpec, Product, Strip};
use crate::spectral::WavelengthUnit;

/// The values of a pixel that a product holds (its `bands` values, in the header's order).
pub(super) type Values<T> = for<'r> fn(&Pixel<'r>) -> &'r [T];

/// An ENVI image written from one slice of every pixel.
pub(super) struct EnviProduct<T: 'static> {
    writer: CubeWriter,
    values: Values<T>,
}

impl<T: Sample + 'static> EnviProduct<T> {
    /// Open `file` in `spec.dir` with `header`, holding `values` of every pixel.
    pub(super) fn create(
        spec: &OutputSpec<'_>,
        file: &str,
        header: EnviHeader,
        values: Values<T>,
    ) -> Result<Box<dyn Product>> {
        Ok(Box::new(EnviProduct {
            writer: CubeWriter::create(spec.dir.join(file), header)?,
            values,
        }))
    }
}

impl<T: Sample + 'static> Product for EnviProduct<T> {
    fn write_strip(&mut self, strip: &Strip<'_>, scratch: &mut Vec<u8>) -> Result<()> {
        let values = self.values;
        self.writer
            .write_pixels_with(strip.pixels().map(|p| values(&p)), scratch)
    }

    fn set_georef(&mut self, georef: &Georef) {
        self.writer.set_georef(georef);
    }

    fn finish(self: Box<Self>, _tally: &Tally) -> Result<Vec<(Commit, Staged)>> {
        let [data, header] = self.writer.stage()?;
        Ok(vec![(Commit::Data, data), (Commit::Header, header)])
    }
}

/// The header of a float32 BIL cube on the sensor's bands (`wavelength`, `fwhm`, `band
/// names`, `data ignore value` = nodata), described as `what`.
pub(super) fn sensor_cube_header(spec: &OutputSpec<'_>, what: &str) -> EnviHeader {
    let wl = spec.sensor.wavelengths().as_slice();
    let mut h = EnviHeader::new(
        spec.width,
        spec.height,
        wl.len(),
        DataType::F32,
        Interleave::Bil,
    );
    h.wavelength_units = Some(WavelengthUnit::Micrometers);
    h.wavelength = Some(wl.to_vec());
    h.fwhm = spec.sensor.fwhm().map(<[f64]>::to_vec);
    h.band_names = Some(wl.iter().map(|w| format!("{w} um")).collect());
    h.data_ignore_value = Some(spec.nodata);
    h.description = Some(format!("mottle render: {what}"));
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
