//! Building a [`MapSet`] from the scene file's map configurations: every kind's
//! [`MapKind::load`](super::MapKind::load) reads its images, resolves its material names and checks every value — all
//! at load time, so a bad map is reported before the first ray with the map's name and the
//! offending value. The helpers below are the checks several kinds share.

use std::path::Path;

use super::MapConfig;
use super::chain::{MapSet, MapSetBuilder};
use super::kind::LoadContext;
use super::registry::MaterialRegistry;
use crate::error::{Error, Result};
use crate::geometry::MaterialId;
use crate::io::raster::{BandSelection, Raster, read_raster};
use crate::project::Sampling;

/// Load every map of `configs` against `registry`; image paths are relative to `base_dir`.
pub fn load_maps(
    configs: &[MapConfig],
    registry: &MaterialRegistry,
    base_dir: &Path,
) -> Result<MapSet> {
    let mut builder = MapSetBuilder::new(registry);
    for (i, config) in configs.iter().enumerate() {
        let kind = config.kind();
        let name = kind
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("maps[{i}]"));
        let what = format!("{} '{name}'", kind.label());
        let cx = LoadContext {
            registry,
            base_dir,
            name: &name,
            what: &what,
        };
        kind.load(&cx, &mut builder)?;
    }
    builder.build()
}

/// Prefix an error with the map it belongs to (file errors become value errors: the map is
/// what the user has to fix).
pub(super) fn in_map(what: &str, e: Error) -> Error {
    Error::invalid(format!("{what}: {e}"))
}

/// The materials of an `attach_to` list: defined, not `null`, none twice, at least one.
pub(super) fn attach_to(names: &[String], cx: &LoadContext) -> Result<Vec<MaterialId>> {
    let what = cx.what;
    if names.is_empty() {
        return Err(Error::invalid(format!(
            "{what}: attach_to is empty: list the materials the map applies to"
        )));
    }
    let mut ids = Vec::with_capacity(names.len());
    for n in names {
        let id = cx.registry.require(n, &format!("{what}: attach_to"))?;
        if ids.contains(&id) {
            return Err(Error::invalid(format!(
                "{what}: attach_to lists material '{n}' twice"
            )));
        }
        ids.push(id);
    }
    Ok(ids)
}

/// Refuse bilinear sampling for a map whose values are labels or indices.
pub(super) fn categorical(s: Sampling, what: &str) -> Result<()> {
    match s {
        Sampling::Nearest => Ok(()),
        Sampling::Bilinear => Err(Error::invalid(format!(
            "{what}: sampling = \"bilinear\" is not allowed: its values are labels or indices, \
             which are read at the nearest texel (bilinear is for mixture maps)"
        ))),
    }
}

/// Read one band of a map image: `band` (1-based) or the only one.
pub(super) fn read_image(image: &Path, band: Option<usize>, cx: &LoadContext) -> Result<Raster> {
    let what = cx.what;
    let raster =
        read_raster(cx.base_dir.join(image), BandSelection::All).map_err(|e| in_map(what, e))?;
    match band {
        Some(k) => raster
            .select_bands(BandSelection::One(k))
            .map_err(|e| in_map(what, e)),
        None if raster.bands() == 1 => Ok(raster),
        None => Err(Error::invalid(format!(
            "{what}: {} has {} bands: this map reads one, so set band = k (1-based)",
            raster.source().display(),
            raster.bands()
        ))),
    }
}
