//! `reflectance.hdr/.bil`: the mean over each pixel's rays of the hit's (weighted) curve, on
//! the sensor's bands; through the sensor stage when `[sensor]` has one, with the ideal cube
//! as `reflectance-ideal.hdr/.bil`.

use super::envi_product::sensor_cube_header;
use super::sensed::sensor_cube;
use crate::render::product::{OutputFile, ProductKind};

pub const REFLECTANCE: &str = "reflectance.bil";
pub const REFLECTANCE_IDEAL: &str = "reflectance-ideal.bil";

pub(super) const KIND: ProductKind = ProductKind {
    name: "reflectance",
    files: &[
        OutputFile::data(REFLECTANCE),
        OutputFile::header("reflectance.hdr"),
        OutputFile::data(REFLECTANCE_IDEAL),
        OutputFile::header("reflectance-ideal.hdr"),
    ],
    help: "ENVI float32, the mean over each pixel's rays of the hit's reflectance curve, nodata \
           where no ray hits; with a [sensor] PSF, noise or quantisation as the sensor records \
           it, the ideal cube beside it (reflectance-ideal)",
    open: |spec| {
        let header = sensor_cube_header(spec, "reflectance (mean over each pixel's rays)");
        sensor_cube(spec, REFLECTANCE, REFLECTANCE_IDEAL, header, |p| {
            p.reflectance
        })
        .map(Some)
    },
};
