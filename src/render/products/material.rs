//! `material.png` + `materials.json`: the material of each pixel's centre ray as an
//! indexed-colour PNG, and its legend (see [`material_png`](crate::render::material_png)).
//! Kept as one `u16` per pixel while the strips pass and written at the end.

use crate::error::Result;
use crate::io::atomic::{Staged, stage_atomic};
use crate::render::material_png::{legend, stage_material_png};
use crate::render::outputs::Tally;
use crate::render::product::{Commit, OutputFile, OutputSpec, Product, ProductKind, Strip};

pub const MATERIAL_PNG: &str = "material.png";
pub const LEGEND: &str = "materials.json";

pub(super) const KIND: ProductKind = ProductKind {
    name: "material",
    files: &[
        OutputFile::picture(MATERIAL_PNG),
        OutputFile::picture(LEGEND),
    ],
    help: "the material of each pixel's centre ray (indexed PNG: 1, 2, … in the scene's order, \
           0 = none) and its legend",
    open: |spec| Ok(Some(Box::new(MaterialImage::new(spec)))),
};

struct MaterialImage {
    dir: std::path::PathBuf,
    width: usize,
    height: usize,
    names: Vec<String>,
    codes: Vec<u16>,
}

impl MaterialImage {
    fn new(spec: &OutputSpec<'_>) -> MaterialImage {
        MaterialImage {
            dir: spec.dir.to_path_buf(),
            width: spec.width,
            height: spec.height,
            names: spec.material_names.to_vec(),
            codes: Vec::with_capacity(spec.width * spec.height),
        }
    }
}

impl Product for MaterialImage {
    fn write_strip(&mut self, strip: &Strip<'_>, _scratch: &mut Vec<u8>) -> Result<()> {
        self.codes
            .extend(strip.pixels().map(|p| p.labels.material as u16));
        Ok(())
    }

    fn finish(self: Box<Self>, tally: &Tally) -> Result<Vec<(Commit, Staged)>> {
        let png = stage_material_png(
            &self.dir.join(MATERIAL_PNG),
            self.width,
            self.height,
            &self.codes,
            self.names.len(),
        )?;
        let json = serde_json::to_string_pretty(&serde_json::json!({
            "description": "material.png: the value of each pixel is the material its centre ray hit",
            "materials": legend(&self.names, &tally.material_pixels),
        }))
        .expect("a legend serialises");
        let legend_file = stage_atomic(self.dir.join(LEGEND), format!("{json}\n").as_bytes())?;
        Ok(vec![(Commit::Picture, png), (Commit::Picture, legend_file)])
    }
}
