//! `object-id.hdr/.img` + `objects.json`: the object of each pixel's centre ray (uint16, its
//! 1-based index in the scene's `[[object]]` order, 0 = none) and the legend that names every
//! id with its object's name, materials and pixel count.

use crate::error::{Error, Result};
use crate::io::atomic::{Staged, stage_atomic};
use crate::io::envi::DataType;
use crate::io::georef::Georef;
use crate::render::outputs::Tally;
use crate::render::product::{Commit, OutputFile, OutputSpec, Product, ProductKind, Strip};
use crate::scene::Scene;

use super::envi_product::{EnviProduct, band_header};

pub const OBJECT_ID: &str = "object-id.img";
pub const OBJECTS: &str = "objects.json";

/// The most objects a uint16 id image can name (0 is `none`).
const MAX_OBJECTS: usize = u16::MAX as usize;

pub(super) const KIND: ProductKind = ProductKind {
    name: "object-id",
    files: &[
        OutputFile::data(OBJECT_ID),
        OutputFile::header("object-id.hdr"),
        OutputFile::picture(OBJECTS),
    ],
    help: "ENVI uint16 truth, the object of the centre ray (1, 2, … in the scene's [[object]] \
           order, 0 = none), and its legend objects.json; off with [truth] object_id = false",
    open: |spec| {
        if !spec.truth.object_id {
            return Ok(None);
        }
        ObjectIdImage::create(spec).map(|p| Some(Box::new(p) as Box<dyn Product>))
    },
};

/// One object of the scene as the legend names it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ObjectEntry {
    pub name: String,
    /// The materials of its triangles (before any map changes them), in the scene's order.
    pub materials: Vec<String>,
}

impl ObjectEntry {
    /// Every object of `scene`, in its order (id = index + 1).
    pub fn for_scene(scene: &Scene) -> Vec<ObjectEntry> {
        let geometry = scene.tracer.geometry();
        let triangles = geometry.triangles();
        geometry
            .objects()
            .iter()
            .map(|o| {
                let first = o.first_triangle as usize;
                let mut used = vec![false; scene.materials.len()];
                for t in &triangles[first..first + o.n_triangles as usize] {
                    if let Some(u) = used.get_mut(t.material as usize) {
                        *u = true;
                    }
                }
                ObjectEntry {
                    name: o.name.clone(),
                    materials: scene
                        .materials
                        .iter()
                        .zip(used)
                        .filter(|(_, u)| *u)
                        .map(|(m, _)| m.name.clone())
                        .collect(),
                }
            })
            .collect()
    }
}

struct ObjectIdImage {
    image: Box<dyn Product>,
    dir: std::path::PathBuf,
    objects: Vec<ObjectEntry>,
    /// Pixels per id (index 0 = none).
    pixels: Vec<u64>,
}

impl ObjectIdImage {
    fn create(spec: &OutputSpec<'_>) -> Result<ObjectIdImage> {
        if spec.objects.len() >= MAX_OBJECTS {
            return Err(Error::invalid(format!(
                "the scene has {} objects, but {OBJECT_ID} (uint16, 0 = none) can name at most \
                 {}: expected fewer objects, or [truth] object_id = false",
                spec.objects.len(),
                MAX_OBJECTS - 1
            )));
        }
        let mut header = band_header(
            spec,
            DataType::U16,
            "object id",
            "object of the centre ray (1-based, names in objects.json), 0 where none",
        );
        header.data_ignore_value = Some(0.0);
        let image = EnviProduct::<u32>::create(spec, OBJECT_ID, header, |p| {
            std::slice::from_ref(&p.labels.object)
        })?;
        Ok(ObjectIdImage {
            image,
            dir: spec.dir.to_path_buf(),
            objects: spec.objects.to_vec(),
            pixels: vec![0; spec.objects.len() + 1],
        })
    }
}

impl Product for ObjectIdImage {
    fn write_strip(&mut self, strip: &Strip<'_>, scratch: &mut Vec<u8>) -> Result<()> {
        for p in strip.pixels() {
            self.pixels[p.labels.object as usize] += 1;
        }
        self.image.write_strip(strip, scratch)
    }

    fn set_georef(&mut self, georef: &Georef) {
        self.image.set_georef(georef);
    }

    fn finish(self: Box<Self>, tally: &Tally) -> Result<Vec<(Commit, Staged)>> {
        let mut entries = vec![serde_json::json!({
            "id": 0, "name": "none", "materials": [], "pixels": self.pixels[0],
        })];
        for (i, o) in self.objects.iter().enumerate() {
            entries.push(serde_json::json!({
                "id": i + 1,
                "name": o.name,
                "materials": o.materials,
                "pixels": self.pixels[i + 1],
            }));
        }
        let json = serde_json::to_string_pretty(&serde_json::json!({
            "description": "object-id.img: the value of each pixel is the id of the object its centre ray hit",
            "objects": entries,
        }))
        .expect("a legend serialises");
        let mut staged = self.image.finish(tally)?;
        let legend = stage_atomic(self.dir.join(OBJECTS), format!("{json}\n").as_bytes())?;
        staged.push((Commit::Picture, legend));
        Ok(staged)
    }
}
