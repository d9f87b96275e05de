//! `temperature.hdr/.img`, when the scene has `[radiometry]` and a material with a
//! `temperature`: the surface temperature the radiance's emission used, in kelvin — the mean over
//! the pixel's hits of their materials' temperatures (weighted like the abundance), float32,
//! `nodata` where no ray hit or a hit's material has no temperature.

use super::envi_product::{EnviProduct, band_header};
use crate::io::envi::DataType;
use crate::render::product::{OutputFile, ProductKind};

pub const TEMPERATURE: &str = "temperature.img";

pub(super) const KIND: ProductKind = ProductKind {
    name: "temperature",
    files: &[
        OutputFile::data(TEMPERATURE),
        OutputFile::header("temperature.hdr"),
    ],
    help: "ENVI float32 truth, with [radiometry] and material temperatures or temperature maps: the mean \
           temperature (K) of the pixel's hits, nodata where none hit or one has no temperature; \
           off with [truth] temperature = false",
    open: |spec| {
        if !spec.layout.temperature {
            return Ok(None);
        }
        let mut header = band_header(
            spec,
            DataType::F32,
            "temperature (K)",
            "temperature truth, mean surface temperature of the pixel's hits, kelvin",
        );
        header.data_ignore_value = Some(spec.nodata);
        header
            .extra
            .push(("data units".to_string(), "K".to_string()));
        EnviProduct::create(spec, TEMPERATURE, header, |p| {
            p.temperature.expect("a layout with the temperature value")
        })
        .map(Some)
    },
};
