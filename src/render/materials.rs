//! The materials as the renderer shades them: the scene's families on the sensor bands (expanded
//! and with their maps loaded when the scene was, `scene/shading.rs`) as `f32` copies to sum.

use std::sync::Arc;

use crate::maps::{Evaluation, MapSet};
use crate::scene::Scene;
use crate::spectral::CurveFamily;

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
    pub maps: Arc<MapSet>,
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
    /// The scene's materials as `f32` curves on the sensor bands, with its maps. Nothing can
    /// fail here: `Scene::load` expanded the families and loaded the maps.
    pub fn prepare(scene: &Scene) -> ShadingMaterials {
        let shading = &scene.shading;
        let materials = scene
            .materials
            .iter()
            .zip(&shading.families)
            .map(|(m, family)| ShadingMaterial {
                name: m.name.clone(),
                measured_curves: m.curves.as_ref().map_or(0, CurveFamily::n_curves),
                curves_f32: family.values().iter().map(|&v| v as f32).collect(),
                family: family.clone(),
            })
            .collect();
        ShadingMaterials {
            materials,
            maps: shading.maps.clone(),
            has_holes: shading.has_holes,
            n_bands: scene.sensor.n_bands(),
            warnings: shading.warnings.clone(),
            map_images: shading.map_images.clone(),
        }
    }

    /// Add `weight × Σ contributions` of `evaluation` to `acc` (one value per band): each
    /// contribution's curve of its material's family, or the texel spectrum of its map image,
    /// read in place.
    #[inline]
    pub fn accumulate(&self, evaluation: &Evaluation, weight: f32, acc: &mut [f32]) {
        for c in evaluation.contributions() {
            let w = weight * c.weight;
            let curve = match c.image_map() {
                None => self.materials[c.material.index()].curve(c.curve, self.n_bands),
                Some(image) => self.maps.spectrum(image, c.curve),
            };
            for (a, &r) in acc.iter_mut().zip(curve) {
                *a += w * r;
            }
        }
    }
}
