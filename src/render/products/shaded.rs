//! `shaded.hdr/.bil`, when the scene has a sun: the shaded reflectance factor
//! ρ·(cos θᵢ·visible + sky_fraction) per ray, averaged like the reflectance; through the
//! sensor stage when `[sensor]` has one, with the ideal cube as `shaded-ideal.hdr/.bil`.

use super::envi_product::sensor_cube_header;
use super::sensed::sensor_cube;
use crate::render::product::{OutputFile, ProductKind};

pub const SHADED: &str = "shaded.bil";
pub const SHADED_IDEAL: &str = "shaded-ideal.bil";

pub(super) const KIND: ProductKind = ProductKind {
    name: "shaded",
    files: &[
        OutputFile::data(SHADED),
        OutputFile::header("shaded.hdr"),
        OutputFile::data(SHADED_IDEAL),
        OutputFile::header("shaded-ideal.hdr"),
    ],
    help: "ENVI float32, when the scene has an [illumination] sun: ρ·(cos θᵢ·visible + \
           sky_fraction), shadows by shadow rays; with a [sensor] PSF, noise or quantisation as \
           the sensor records it, the ideal cube beside it (shaded-ideal)",
    open: |spec| {
        if !spec.layout.shaded {
            return Ok(None);
        }
        let header = sensor_cube_header(
            spec,
            "shaded reflectance factor rho*(cos(i)*visible + sky_fraction)",
        );
        sensor_cube(spec, SHADED, SHADED_IDEAL, header, |p| {
            p.shaded.expect("a layout with shaded bands")
        })
        .map(Some)
    },
};
