//! The materials as the scene shades them: every family expanded (docs/theory.md §2), the
//! property maps loaded against them, and then — last — every family on the sensor bands.
//!
//! Order matters: an image-driven texture map chooses among the curves of the family it is
//! attached to, by the curves' bandpass means at their own measured resolution, so the families
//! are expanded at that resolution first (as `mottle expand` does), the maps loaded on the
//! result, and only then is every family resampled to the sensor, once. Neither the expansion
//! nor the selection depends on the sensor: the curve of a texel is the curve `mottle select`
//! chooses for the same family, texture, bandpass and seed. The full-resolution families live
//! only while the maps are built.
//!
//! The loader runs this once the objects are read and before the BVH is built, so a bad map is
//! reported before any ray work.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::material::MAX_CURVES;
use super::material::{MapEntry, Material};
use super::radiometry::{BandTerms, EmissionTable, RadianceTerms, Radiometry};
use super::sensor::Sensor;
use crate::error::{Error, Result};
use crate::geometry::Geometry;
use crate::geometry::MaterialId;
use crate::maps::{MapConfig, MapSet, MaterialRegistry, load_maps};
use crate::spectral::CurveFamily;
use crate::stats::{Clip, Expansion};

/// Every material's curves ready to shade, and the maps that choose among them.
#[derive(Debug, Clone)]
pub struct SceneShading {
    /// Per material slot: the curves the maps choose among (the measured ones, or their
    /// expansion), on the sensor bands. A material without curves has one all-zero placeholder
    /// curve (it is never shaded: its maps assign other materials everywhere).
    pub families: Vec<Arc<CurveFamily>>,
    /// The loaded maps (shared by every render of the scene).
    pub maps: Arc<MapSet>,
    /// Whether some material map can cut a hole (a `null` LUT entry): only then do rays need
    /// the hole-aware queries.
    pub has_holes: bool,
    /// The image files of the maps, resolved against the scene's folder.
    pub map_images: Vec<PathBuf>,
    /// Notes for the user (maps that no material uses).
    pub warnings: Vec<String>,
    /// With `[radiometry]`: per material slot, every curve's band-integrated radiance terms
    /// (docs/theory.md eq. 43), computed from the family at its own resolution.
    pub radiance: Option<Vec<RadianceTerms>>,
    /// With `[radiometry]`: the path radiance in every band (P_b of eq. 43).
    pub path_radiance: Option<Vec<f64>>,
    /// With `[radiometry]` and temperature maps: the emission E_b(T) over the maps'
    /// temperatures (eq. 45).
    pub emission: Option<EmissionTable>,
}

impl SceneShading {
    /// Expand every family that asks for it (at the curves' own resolution), register the
    /// materials (slot i = id i), load the maps of `entries` (typed already), resample every
    /// family to the sensor (and, with `radiometry`, make its radiance terms) and check that
    /// every object whose material reaches a UV-projected map has UVs. Errors name
    /// `scene_path`; map paths resolve against `base_dir`.
    // The loader's pieces, each used once here; a struct of them would only rename them.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn load(
        scene_path: &Path,
        base_dir: &Path,
        sensor: &Sensor,
        materials: &[Material],
        entries: &[MapEntry],
        geometry: &Geometry,
        radiometry: Option<&Radiometry>,
        warnings: Vec<String>,
    ) -> Result<SceneShading> {
        let n_bands = sensor.n_bands();
        let mut registry = MaterialRegistry::new();
        for m in materials {
            let family = match (&m.curves, m.expand) {
                // Never shaded (checked below): its maps assign other materials everywhere.
                (None, _) => CurveFamily::new(
                    sensor.wavelengths().clone(),
                    vec![format!("{} (no curves)", m.name)],
                    vec![0.0; n_bands],
                )?,
                (Some(c), None) => c.clone(),
                (Some(c), Some(e)) => Expansion::from_family(c)
                    .and_then(|x| x.draw(e.count, e.seed, Clip::Zero))
                    .map_err(|err| {
                        Error::parse(
                            scene_path,
                            Some(m.line),
                            format!("material '{}': expand = {}: {err}", m.name, e.count),
                        )
                    })?,
            };
            if family.n_curves() > MAX_CURVES {
                return Err(Error::parse(
                    scene_path,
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
        let configs: Vec<MapConfig> = entries.iter().filter_map(|e| e.config.clone()).collect();
        if radiometry.is_none() {
            refuse_radiometric_maps_without_radiometry(scene_path, entries)?;
        }
        check_curveless(scene_path, materials, geometry, &configs)?;
        let has_holes = configs.iter().any(|c| c.kind().can_cut_holes());
        let map_images = configs
            .iter()
            .flat_map(MapConfig::images)
            .map(|image| base_dir.join(image))
            .collect();
        let mut maps = load_maps(&configs, &registry, base_dir)
            .map_err(|e| e.context(scene_path.display()))?;
        // Spectra held by maps (reflectance images) meet the sensor now too.
        maps.resample_spectra(sensor.wavelengths(), &|grid| sensor.band_weights(grid))
            .map_err(|e| e.context(scene_path.display()))?;
        // The maps hold their choices (curve indices), not the curves: the sensor response is
        // applied now, once per family, and the full-resolution family is dropped.
        let mut families = Vec::with_capacity(materials.len());
        let mut radiance = radiometry.map(|_| Vec::with_capacity(materials.len()));
        for (m, id) in materials.iter().zip(registry.ids()) {
            let native = registry.family(id).expect("registered with its family");
            if let (Some(r), Some(terms)) = (radiometry, radiance.as_mut()) {
                // The radiance terms come from the family at its own resolution, like the
                // curves' band values below (a curveless material is never shaded).
                terms.push(if m.curves.is_none() {
                    RadianceTerms {
                        n_bands,
                        direct: vec![0.0; n_bands],
                        base: vec![0.0; n_bands],
                        bands: BandTerms {
                            direct: vec![0.0; n_bands],
                            reflected: vec![0.0; n_bands],
                            emission: vec![0.0; n_bands],
                        },
                    }
                } else {
                    r.curve_terms(sensor, native, m.temperature)
                        .map_err(|err| {
                            Error::parse(
                                scene_path,
                                Some(m.line),
                                format!("material '{}': radiance: {err}", m.name),
                            )
                        })?
                });
            }
            let family = if m.curves.is_none() {
                // The placeholder is already on the sensor bands (and never shaded).
                native.as_ref().clone()
            } else {
                sensor.resample(native).map_err(|err| {
                    Error::parse(
                        scene_path,
                        Some(m.line),
                        format!("material '{}': {err}", m.name),
                    )
                })?
            };
            families.push(Arc::new(family));
        }
        drop(registry);
        for object in geometry.objects() {
            let range = object.first_triangle..object.first_triangle + object.n_triangles;
            let has_uvs = range.clone().all(|t| geometry.vertex_uvs(t).is_some());
            let mut seen = vec![false; materials.len()];
            for t in range {
                let slot = geometry.triangles()[t as usize].material as usize;
                if !std::mem::replace(&mut seen[slot], true) {
                    maps.check_geometry(MaterialId(slot as u16), &object.name, has_uvs)
                        .map_err(|e| e.context(scene_path.display()))?;
                }
            }
        }
        let path_radiance = radiometry
            .map(|r| r.path_radiance(sensor))
            .transpose()
            .map_err(|e| e.context(scene_path.display()))?;
        let emission = match (radiometry, maps.temperature_range()) {
            (Some(r), Some((lo, hi))) => Some(
                r.emission_table(sensor, lo, hi)
                    .map_err(|e| e.context(scene_path.display()))?,
            ),
            _ => None,
        };
        Ok(SceneShading {
            emission,
            families,
            maps: Arc::new(maps),
            has_holes,
            map_images,
            warnings,
            radiance,
            path_radiance,
        })
    }
}

/// A material without curves (`docs/scene-format.md`) is never shaded itself: it must carry a
/// material map that assigns another material (or a hole) at every point — no LUT entry naming
/// it, `unlisted` other than `keep`, `extend` other than `none` — unless nothing uses it (no
/// object, no map assigning it). Curve-level maps (texture, curve) cannot apply to it.
fn check_curveless(
    scene_path: &Path,
    materials: &[Material],
    geometry: &Geometry,
    configs: &[MapConfig],
) -> Result<()> {
    for (slot, m) in materials.iter().enumerate() {
        if m.curves.is_some() {
            continue;
        }
        let err = |msg: String| {
            Error::parse(
                scene_path,
                Some(m.line),
                format!("material '{}' has no `curves`: {msg}", m.name),
            )
        };
        let mut complete = false;
        for c in configs.iter().map(MapConfig::kind) {
            if c.attach_to().contains(&m.name) {
                c.replaces_everywhere(&m.name).map_err(err)?;
                complete = true;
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
        let assigned_by = configs
            .iter()
            .map(MapConfig::kind)
            .find_map(|c| c.assigns(&m.name).then(|| c.name()).flatten());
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

/// Temperature and radiance image maps act on the radiance product only (a temperature map
/// feeds its thermal emission and the temperature truth, a radiance image replaces it), which is
/// made with `[radiometry]` only: without it such a map would do nothing useful, so the scene is
/// refused, naming the map's line.
fn refuse_radiometric_maps_without_radiometry(
    scene_path: &Path,
    entries: &[MapEntry],
) -> Result<()> {
    for e in entries {
        let what = match e.config {
            Some(MapConfig::Temperature(_)) => {
                "a temperature map (type = \"temperature\") needs [radiometry]: its temperatures \
                 feed the radiance's thermal emission and the temperature truth, which are made \
                 only with radiance"
            }
            Some(MapConfig::Radiance(_)) => {
                "a radiance image map (type = \"radiance\") needs [radiometry]: its texels are \
                 the radiance product there, which is made only with radiance (the reflectance \
                 products have no value where it covers)"
            }
            _ => continue,
        };
        return Err(Error::parse(
            scene_path,
            Some(e.line),
            format!("{what}; add a [radiometry] section or remove the map"),
        ));
    }
    Ok(())
}
