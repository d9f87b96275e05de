//! The materials as the renderer shades them: every family expanded (docs/theory.md §2), the property maps
//! loaded against them, and then — last — an `f32` copy of every curve on the sensor bands to
//! sum.
//!
//! Order matters: an image-driven texture map chooses among the curves of the family it is
//! attached to, by the curves' bandpass means at their own measured resolution, so the families
//! are expanded at that resolution first (as `mottle expand` does), the maps loaded on the
//! result, and only then is every family resampled to the sensor, once. Neither the expansion
//! nor the selection depends on the sensor: the curve of a texel is the curve `mottle select`
//! chooses for the same family, texture, bandpass and seed. The full-resolution families live
//! only while the maps are built.

use std::sync::Arc;

use crate::error::{Error, Result};
use crate::maps::{Evaluation, MapConfig, MapSet, MaterialRegistry, NULL_MATERIAL, load_maps};
use crate::scene::{Scene, map_configs};
use crate::spectral::CurveFamily;
use crate::stats::{Clip, Expansion};

/// The largest family a material may have: `curve-index` is a uint16 image whose value 65535
/// means "no curve".
pub const MAX_CURVES: usize = 65535;

/// One material ready to shade.
#[derive(Debug, Clone)]
pub struct ShadingMaterial {
    pub name: String,
    /// The curves the maps choose among (the measured ones, or the expansion of them), on the
    /// sensor bands.
    pub family: Arc<CurveFamily>,
    /// Measured curves before the expansion (equal to the family's size without one).
    pub measured_curves: usize,
    /// `family` as `f32`, curve after curve (`n_curves × n_bands`), what the pixels sum.
    curves_f32: Vec<f32>,
}

impl ShadingMaterial {
    /// Curve `i` on the sensor bands.
    #[inline]
    pub fn curve(&self, i: u32, n_bands: usize) -> &[f32] {
        let start = i as usize * n_bands;
        &self.curves_f32[start..start + n_bands]
    }
}

/// Every material of a scene and its maps.
pub struct ShadingMaterials {
    pub materials: Vec<ShadingMaterial>,
    pub maps: MapSet,
    /// Whether some material map can cut a hole (a `null` LUT entry): only then do rays need
    /// the hole-aware queries.
    pub has_holes: bool,
    pub n_bands: usize,
    /// Notes for the user (maps that no material uses).
    pub warnings: Vec<String>,
    /// The image files of the maps, resolved against the scene's folder.
    pub map_images: Vec<std::path::PathBuf>,
}

impl ShadingMaterials {
    /// Expand every family that asks for it (at the curves' own resolution), register the
    /// materials (slot i = id i), load the maps, resample every family to the sensor and check
    /// that every object whose material reaches a UV-projected map has UVs.
    pub fn prepare(scene: &Scene) -> Result<ShadingMaterials> {
        let n_bands = scene.sensor.n_bands();
        let mut registry = MaterialRegistry::new();
        for m in &scene.materials {
            let family = match m.expand {
                None => m.curves.clone(),
                Some(e) => Expansion::from_family(&m.curves)
                    .and_then(|x| x.draw(e.count, e.seed, Clip::Zero))
                    .map_err(|err| {
                        Error::parse(
                            &scene.path,
                            Some(m.line),
                            format!("material '{}': expand = {}: {err}", m.name, e.count),
                        )
                    })?,
            };
            if family.n_curves() > MAX_CURVES {
                return Err(Error::parse(
                    &scene.path,
                    Some(m.line),
                    format!(
                        "material '{}' has {} curves: at most {MAX_CURVES} (the curve-index output is 16-bit)",
                        m.name,
                        family.n_curves()
                    ),
                ));
            }
            registry.add_family(&m.name, Arc::new(family))?;
        }
        let (configs, warnings) = map_configs(scene)?;
        let has_holes = configs.iter().any(|c| match c {
            MapConfig::Material(m) => m.lut.iter().any(|e| e.material == NULL_MATERIAL),
            _ => false,
        });
        let map_images = configs
            .iter()
            .flat_map(|c| match c {
                MapConfig::Material(m) => vec![&m.image],
                MapConfig::Texture(t) => t.bands.iter().map(|b| &b.image).collect(),
                MapConfig::Mixture(m) => vec![&m.image],
                MapConfig::Curve(m) => vec![&m.image],
            })
            .map(|image| scene.base_dir.join(image))
            .collect();
        let maps = load_maps(&configs, &registry, &scene.base_dir)
            .map_err(|e| e.context(scene.path.display()))?;
        // The maps hold their choices (curve indices), not the curves: the sensor response is
        // applied now, once per family, and the full-resolution family is dropped.
        let mut materials = Vec::with_capacity(scene.materials.len());
        for (m, id) in scene.materials.iter().zip(registry.ids()) {
            let native = registry.family(id).expect("registered with its family");
            let family = scene.sensor.resample(native).map_err(|err| {
                Error::parse(
                    &scene.path,
                    Some(m.line),
                    format!("material '{}': {err}", m.name),
                )
            })?;
            materials.push(ShadingMaterial {
                name: m.name.clone(),
                measured_curves: m.curves.n_curves(),
                curves_f32: family.values().iter().map(|&v| v as f32).collect(),
                family: Arc::new(family),
            });
        }
        drop(registry);
        let geometry = scene.geometry();
        for object in geometry.objects() {
            let range = object.first_triangle..object.first_triangle + object.n_triangles;
            let has_uvs = range.clone().all(|t| geometry.vertex_uvs(t).is_some());
            let mut seen = vec![false; materials.len()];
            for t in range {
                let slot = geometry.triangles()[t as usize].material as usize;
                if !std::mem::replace(&mut seen[slot], true) {
                    maps.check_geometry(
                        crate::maps::MaterialId(slot as u16),
                        &object.name,
                        has_uvs,
                    )
                    .map_err(|e| e.context(scene.path.display()))?;
                }
            }
        }
        Ok(ShadingMaterials {
            materials,
            maps,
            has_holes,
            n_bands,
            warnings,
            map_images,
        })
    }

    /// Add `weight × Σ contributions` of `evaluation` to `acc` (one value per band).
    #[inline]
    pub fn accumulate(&self, evaluation: &Evaluation, weight: f32, acc: &mut [f32]) {
        for c in evaluation.contributions() {
            let w = weight * c.weight;
            let curve = self.materials[c.material.index()].curve(c.curve, self.n_bands);
            for (a, &r) in acc.iter_mut().zip(curve) {
                *a += w * r;
            }
        }
    }
}
