//! `mask.hdr/.img`: uint8, 1 where at least one ray of the pixel hit a surface, 0 = nodata.

use super::envi_product::{EnviProduct, band_header};
use crate::io::envi::DataType;
use crate::render::product::{OutputFile, ProductKind};

pub const MASK: &str = "mask.img";

pub(super) const KIND: ProductKind = ProductKind {
    name: "mask",
    files: &[OutputFile::data(MASK), OutputFile::header("mask.hdr")],
    help: "ENVI uint8, 1 where a ray hit a surface, 0 = nodata",
    open: |spec| {
        let header = band_header(
            spec,
            DataType::U8,
            "mask",
            "1 where at least one ray of the pixel hit a surface, 0 = nodata",
        );
        EnviProduct::<u8>::create(spec, MASK, header, |p| {
            if p.labels.hits > 0 { &[1] } else { &[0] }
        })
        .map(Some)
    },
};
