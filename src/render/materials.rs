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
    /// With radiance: D and K of docs/theory.md eq. 43 as `f32`, curve after curve.
    direct_f32: Vec<f32>,
    base_f32: Vec<f32>,
}

impl ShadingMaterial {
    /// Curve `i` on the sensor bands.
    #[inline]
    pub fn curve(&self, i: u32, n_bands: usize) -> &[f32] {
        let start = i as usize * n_bands;
        &self.curves_f32[start..start + n_bands]
    }

    /// The radiance terms (D, K) of curve `i` (empty without radiance).
    #[inline]
    fn radiance_terms(&self, i: u32, n_bands: usize) -> (&[f32], &[f32]) {
        let start = i as usize * n_bands;
        (
            &self.direct_f32[start..start + n_bands],
            &self.base_f32[start..start + n_bands],
        )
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
    /// With radiance: the path radiance of every band (P of docs/theory.md eq. 43).
    pub path_radiance: Option<Vec<f32>>,
    /// Each material's temperature, K (NaN: none), for the temperature truth.
    pub temperatures: Vec<f32>,
}

impl ShadingMaterials {
    /// The scene's materials as `f32` curves on the sensor bands, with its maps. Nothing can
    /// fail here: `Scene::load` expanded the families and loaded the maps.
    pub fn prepare(scene: &Scene) -> ShadingMaterials {
        let shading = &scene.shading;
        let f32s = |v: &[f64]| v.iter().map(|&x| x as f32).collect::<Vec<f32>>();
        let materials = scene
            .materials
            .iter()
            .zip(&shading.families)
            .enumerate()
            .map(|(slot, (m, family))| {
                let terms = shading.radiance.as_ref().map(|r| &r[slot]);
                ShadingMaterial {
                    name: m.name.clone(),
                    measured_curves: m.curves.as_ref().map_or(0, CurveFamily::n_curves),
                    curves_f32: f32s(family.values()),
                    direct_f32: terms.map_or_else(Vec::new, |t| f32s(&t.direct)),
                    base_f32: terms.map_or_else(Vec::new, |t| f32s(&t.base)),
                    family: family.clone(),
                }
            })
            .collect();
        ShadingMaterials {
            materials,
            maps: shading.maps.clone(),
            has_holes: shading.has_holes,
            n_bands: scene.sensor.n_bands(),
            warnings: shading.warnings.clone(),
            map_images: shading.map_images.clone(),
            path_radiance: shading.path_radiance.as_deref().map(f32s),
            temperatures: scene
                .materials
                .iter()
                .map(|m| m.temperature.map_or(f32::NAN, |t| t as f32))
                .collect(),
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

    /// [`accumulate`](Self::accumulate) into `reflectance` (weight 1) and `shaded` (weight
    /// `factor`), and the radiance of the curves lit by `direct` = cos θ·visible, without the
    /// path radiance, into `radiance`: Σ wₖ·(direct·Dₖ + Kₖ) per band (docs/theory.md eq. 43).
    /// One pass over each contribution's curve and terms; every sum takes the same operations
    /// in the same order as the separate calls would.
    #[inline]
    pub fn accumulate_with_radiance(
        &self,
        evaluation: &Evaluation,
        factor: f32,
        direct: f32,
        reflectance: &mut [f32],
        shaded: Option<&mut [f32]>,
        radiance: &mut [f32],
    ) {
        let n = self.n_bands;
        let (reflectance, radiance) = (&mut reflectance[..n], &mut radiance[..n]);
        let mut shaded = shaded.map(|s| &mut s[..n]);
        for c in evaluation.contributions() {
            let material = &self.materials[c.material.index()];
            let curve = &material.curve(c.curve, n)[..n];
            let (d, k) = material.radiance_terms(c.curve, n);
            let (d, k) = (&d[..n], &k[..n]);
            let (w, wd) = (1.0 * c.weight, c.weight * direct);
            match shaded.as_deref_mut() {
                Some(s) => {
                    let wf = factor * c.weight;
                    for i in 0..n {
                        reflectance[i] += w * curve[i];
                        s[i] += wf * curve[i];
                        radiance[i] += wd * d[i] + w * k[i];
                    }
                }
                None => {
                    for i in 0..n {
                        reflectance[i] += w * curve[i];
                        radiance[i] += wd * d[i] + w * k[i];
                    }
                }
            }
        }
    }
}
