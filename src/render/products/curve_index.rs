//! `curve-index.hdr/.img`: the curve (0-based, in the material's family after expansion) of
//! each pixel's centre ray, uint16, [`NO_CURVE`] where it hit nothing.

use super::envi_product::{EnviProduct, band_header};
use crate::io::envi::DataType;
use crate::render::pixel::NO_CURVE;
use crate::render::product::{OutputFile, ProductKind};

pub const CURVE_INDEX: &str = "curve-index.img";

pub(super) const KIND: ProductKind = ProductKind {
    name: "curve-index",
    files: &[
        OutputFile::data(CURVE_INDEX),
        OutputFile::header("curve-index.hdr"),
    ],
    help: "ENVI uint16, the curve of the centre ray, 65535 = none",
    open: |spec| {
        let mut header = band_header(
            spec,
            DataType::U16,
            "curve index",
            "curve of the centre ray's material family (0-based), 65535 where none",
        );
        header.data_ignore_value = Some(NO_CURVE as f64);
        EnviProduct::<u32>::create(spec, CURVE_INDEX, header, |p| {
            std::slice::from_ref(&p.labels.curve)
        })
        .map(Some)
    },
};
