//! `reflectance.hdr/.bil`: the mean over each pixel's rays of the hit's (weighted) curve, on
//! the sensor's bands.

use super::envi_product::{EnviProduct, sensor_cube_header};
use crate::render::product::{OutputFile, ProductKind};

pub const REFLECTANCE: &str = "reflectance.bil";

pub(super) const KIND: ProductKind = ProductKind {
    name: "reflectance",
    files: &[
        OutputFile::data(REFLECTANCE),
        OutputFile::header("reflectance.hdr"),
    ],
    help: "ENVI float32, the mean over each pixel's rays of the hit's reflectance curve, nodata \
           where no ray hits",
    open: |spec| {
        let header = sensor_cube_header(spec, "reflectance (mean over each pixel's rays)");
        EnviProduct::create(spec, REFLECTANCE, header, |p| p.reflectance).map(Some)
    },
};
