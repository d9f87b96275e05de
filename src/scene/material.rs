//! A scene material: its measured curves at their own resolution, and what the renderer still has
//! to do with them (expansion, maps, then the sensor response).

use std::path::PathBuf;

use crate::maps::MapConfig;
use crate::spectral::CurveFamily;

/// The largest family a material may have: `curve-index` is a uint16 image whose value 65535
/// means "no curve". The scene loader checks `expand` against it; the renderer checks the
/// families it builds.
pub const MAX_CURVES: usize = 65535;

/// A material's `expand` key: how many curves to draw from its measured ones, and the seed
/// (docs/theory.md §2; `stats::Expansion` draws them).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ExpandRequest {
    /// Number of curves of the expanded family.
    pub count: usize,
    /// Seed of its curve streams.
    pub seed: u64,
}

/// A `[[material]]` after loading.
#[derive(Debug, Clone, PartialEq)]
pub struct Material {
    pub name: String,
    /// Every curve of every file at the files' own resolution (files on different grids joined
    /// on the first file's grid); `None` for a material without `curves`, which only material
    /// maps fill (`docs/scene-format.md`). The sensor is applied only after expansion and the
    /// maps' selection, so that neither depends on it (docs/render.md, "Spectral resolution").
    pub curves: Option<CurveFamily>,
    /// The curve files, resolved.
    pub sources: Vec<PathBuf>,
    /// Expansion the renderer applies to `curves` (at their own resolution, as `mottle expand`
    /// does) before the maps choose among the result, if asked.
    pub expand: Option<ExpandRequest>,
    /// Indices into the scene's `maps` applied to this material: first those its `maps` key
    /// names, in that order, then the `[[map]]` entries whose `attach_to` names it, in file order.
    pub maps: Vec<usize>,
    /// Surface temperature, K, for thermal emission in the radiance (`None`: no emission).
    pub temperature: Option<f64>,
    /// 1-based line of the `[[material]]` entry in the scene file.
    pub line: usize,
}

/// A `[[map]]` entry: its TOML table as written and, when a material uses it, the typed
/// configuration the property maps were loaded from.
#[derive(Debug, Clone, PartialEq)]
pub struct MapEntry {
    /// Its `name`, if it has one (a material's `maps` key refers to maps by name).
    pub name: Option<String>,
    /// Its `attach_to` list: the materials it applies to (checked to exist).
    pub attach_to: Vec<String>,
    /// The whole table, `name` included. Paths in it are relative to the scene file
    /// (resolve them with `Scene::resolve_path`).
    pub table: toml::Table,
    /// 1-based line of the `[[map]]` entry in the scene file.
    pub line: usize,
    /// The table as a map configuration, `attach_to` set to the materials that carry it;
    /// `None` for a map that no material uses (the loader warns about it).
    pub config: Option<MapConfig>,
}
