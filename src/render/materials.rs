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
use crate::scene::{MAX_CURVES, Scene, map_configs};
use crate::spectral::CurveFamily;
use crate::stats::{Clip, Expansion};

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
            let family = match (&m.curves, m.expand) {
                // Never shaded (checked below): its maps assign other materials everywhere.
                (None, _) => CurveFamily::new(
                    scene.sensor.wavelengths().clone(),
                    vec![format!("{} (no curves)", m.name)],
                    vec![0.0; n_bands],
                )?,
                (Some(c), None) => c.clone(),
                (Some(c), Some(e)) => Expansion::from_family(c)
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
        check_curveless(scene, &configs)?;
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
            let family = if m.curves.is_none() {
                // The placeholder is already on the sensor bands (and never shaded).
                native.as_ref().clone()
            } else {
                scene.sensor.resample(native).map_err(|err| {
                    Error::parse(
                        &scene.path,
                        Some(m.line),
                        format!("material '{}': {err}", m.name),
                    )
                })?
            };
            materials.push(ShadingMaterial {
                name: m.name.clone(),
                measured_curves: m.curves.as_ref().map_or(0, CurveFamily::n_curves),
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

/// A material without curves (`docs/scene-format.md`) is never shaded itself: it must carry a
/// material map that assigns another material (or a hole) at every point — no LUT entry naming
/// it, `unlisted` other than `keep`, `extend` other than `none` — unless nothing uses it (no
/// object, no map assigning it). Curve-level maps (texture, curve) cannot apply to it.
fn check_curveless(scene: &Scene, configs: &[MapConfig]) -> Result<()> {
    use crate::maps::UnlistedRule;
    use crate::project::{Extend, ProjectorConfig};
    let geometry = scene.geometry();
    for (slot, m) in scene.materials.iter().enumerate() {
        if m.curves.is_some() {
            continue;
        }
        let err = |msg: String| {
            Error::parse(
                &scene.path,
                Some(m.line),
                format!("material '{}' has no `curves`: {msg}", m.name),
            )
        };
        let mut complete = false;
        for c in configs {
            match c {
                MapConfig::Material(mm) if mm.attach_to.contains(&m.name) => {
                    let (x, y) = match &mm.projector {
                        ProjectorConfig::Drape(d) => {
                            (d.extend_x.or(d.extend), d.extend_y.or(d.extend))
                        }
                        ProjectorConfig::Uv(u) => {
                            (u.extend_x.or(u.extend), u.extend_y.or(u.extend))
                        }
                    };
                    let names_itself = mm.lut.iter().any(|e| e.material == m.name);
                    if names_itself
                        || mm.unlisted == UnlistedRule::Keep
                        || x == Some(Extend::None)
                        || y == Some(Extend::None)
                    {
                        return Err(err(format!(
                            "its material map '{}' can leave it in place (a LUT entry naming it, unlisted = \"keep\" or extend = \"none\"), and it has no curves to show there",
                            mm.name.as_deref().unwrap_or("?")
                        )));
                    }
                    complete = true;
                }
                MapConfig::Mixture(mm) if mm.attach_to.contains(&m.name) => {
                    return Err(err(format!(
                        "a mixture map ('{}') keeps a material's own curves where its abundances are 0; give it a material map instead",
                        mm.name.as_deref().unwrap_or("?")
                    )));
                }
                MapConfig::Texture(t) if t.attach_to.contains(&m.name) => {
                    return Err(err(format!(
                        "texture map '{}' has no curves to choose among",
                        t.name.as_deref().unwrap_or("?")
                    )));
                }
                MapConfig::Curve(t) if t.attach_to.contains(&m.name) => {
                    return Err(err(format!(
                        "curve map '{}' has no curves to choose among",
                        t.name.as_deref().unwrap_or("?")
                    )));
                }
                _ => {}
            }
        }
        if complete {
            continue;
        }
        let on_object = geometry
            .triangles()
            .iter()
            .find(|t| t.material as usize == slot)
            .map(|t| geometry.objects()[t.object as usize].name.clone());
        let assigned_by = configs.iter().find_map(|c| match c {
            MapConfig::Material(mm) if mm.lut.iter().any(|e| e.material == m.name) => {
                mm.name.clone()
            }
            MapConfig::Mixture(mm) if mm.materials.contains(&m.name) => mm.name.clone(),
            _ => None,
        });
        if let Some(o) = on_object {
            return Err(err(format!(
                "object '{o}' uses it, and no material map attached to it assigns other materials"
            )));
        }
        if let Some(map) = assigned_by {
            return Err(err(format!(
                "map '{map}' assigns it, and no material map attached to it assigns other materials"
            )));
        }
    }
    Ok(())
}
