//! `shaded.hdr/.bil`, when the scene has a sun: the shaded reflectance factor
//! ρ·(cos θᵢ·visible + sky_fraction) per ray, averaged like the reflectance.

use super::envi_product::{EnviProduct, sensor_cube_header};
use crate::render::product::{OutputFile, ProductKind};

pub const SHADED: &str = "shaded.bil";

pub(super) const KIND: ProductKind = ProductKind {
    name: "shaded",
    files: &[OutputFile::data(SHADED), OutputFile::header("shaded.hdr")],
    help: "ENVI float32, when the scene has an [illumination] sun: ρ·(cos θᵢ·visible + \
           sky_fraction), shadows by shadow rays",
    open: |spec| {
        if !spec.layout.shaded {
            return Ok(None);
        }
        let header = sensor_cube_header(
            spec,
            "shaded reflectance factor rho*(cos(i)*visible + sky_fraction)",
        );
        EnviProduct::create(spec, SHADED, header, |p| {
            p.shaded.expect("a layout with shaded bands")
        })
        .map(Some)
    },
};
