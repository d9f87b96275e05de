//! `abundance.hdr/.bil`: the ground-truth fractions of each pixel — one float32 band per
//! material of the scene (in its order, band names = material names) and a last band `none`,
//! the share of the pixel's rays that hit nothing. A ray adds its map evaluation's weights, so
//! `mix` LUTs and mixture maps give fractional truth; every pixel's bands sum to 1 (see
//! [`PixelShader::shade`](crate::render::pixel::PixelShader::shade)).

use super::envi_product::EnviProduct;
use crate::io::envi::{DataType, EnviHeader, Interleave};
use crate::render::product::{OutputFile, OutputSpec, ProductKind};

pub const ABUNDANCE: &str = "abundance.bil";

/// The name of the last band: the rays that hit nothing.
pub const NONE_BAND: &str = "none";

pub(super) const KIND: ProductKind = ProductKind {
    name: "abundance",
    files: &[
        OutputFile::data(ABUNDANCE),
        OutputFile::header("abundance.hdr"),
    ],
    help: "ENVI float32 truth, one band per material and a last band `none`: each one's share \
           of the pixel's rays (bands sum to 1); off with [truth] abundance = false",
    open: |spec| {
        if spec.layout.abundance == 0 {
            return Ok(None);
        }
        EnviProduct::create(spec, ABUNDANCE, header(spec), |p| {
            p.abundance.expect("a layout with abundance values")
        })
        .map(Some)
    },
};

fn header(spec: &OutputSpec<'_>) -> EnviHeader {
    let names: Vec<String> = spec
        .material_names
        .iter()
        .cloned()
        .chain([NONE_BAND.to_string()])
        .collect();
    debug_assert_eq!(names.len(), spec.layout.abundance);
    let mut h = EnviHeader::new(
        spec.width,
        spec.height,
        names.len(),
        DataType::F32,
        Interleave::Bil,
    );
    h.band_names = Some(names);
    h.description = Some(
        "mottle render: abundance truth, each material's share of the pixel's rays (last \
         band: rays that hit nothing); bands sum to 1"
            .to_string(),
    );
    h
}
