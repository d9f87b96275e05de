//! `shadow.hdr/.img`, when the scene has a sun: the share of each pixel's hits that the sun
//! does not reach (the shadow ray is blocked, or the surface is turned away from the sun),
//! float32, `nodata` where no ray hit.

use super::envi_product::{EnviProduct, band_header};
use crate::io::envi::DataType;
use crate::render::product::{OutputFile, ProductKind};

pub const SHADOW: &str = "shadow.img";

pub(super) const KIND: ProductKind = ProductKind {
    name: "shadow",
    files: &[OutputFile::data(SHADOW), OutputFile::header("shadow.hdr")],
    help: "ENVI float32 truth, when the scene has an [illumination] sun: the share of the \
           pixel's hits in shadow, nodata where none hit; off with [truth] shadow = false",
    open: |spec| {
        if !spec.layout.shadow {
            return Ok(None);
        }
        let mut header = band_header(
            spec,
            DataType::F32,
            "shadow",
            "shadow truth, share of the pixel's hits the sun does not reach (shadow ray \
             blocked or surface turned away)",
        );
        header.data_ignore_value = Some(spec.nodata);
        EnviProduct::create(spec, SHADOW, header, |p| {
            p.shadow.expect("a layout with the shadow value")
        })
        .map(Some)
    },
};
