//! Property maps (docs/theory.md §5): material, texture, mixture and curve maps, and their
//! evaluation at a hit.
//!
//! Read in this order:
//!
//! 1. [`MaterialRegistry`] — materials by name and [`MaterialId`], with their family sizes;
//! 2. [`Evaluation`] — what a hit turns into: a hole, or up to [`MAX_CONTRIBUTIONS`] weighted
//!    (material, curve) pairs;
//! 3. [`DcLut`] and [`MaterialMap`] — classification DCs → materials (exact DCs, ranges, the
//!    unlisted-DC rule, `null` holes);
//! 4. [`TextureMap`] (with [`random_curve`](crate::select::random_curve)), [`MixtureMap`], [`CurveMap`];
//! 5. [`MapSet`] — the maps attached to materials, the chaining rule and its load-time checks;
//! 6. [`MapConfig`] and [`load_maps`] — the scene file's form and how it is loaded.
//!
//! The user documentation of every key is `docs/maps.md`.

mod chain;
mod config;
mod curve_map;
mod evaluation;
mod load;
mod lut;
mod material_map;
mod mixture_map;
mod registry;
mod texture_map;

pub use chain::{CurveLevelMap, MAX_CHAIN_DEPTH, MapSet, MapSetBuilder, MaterialLevelMap};
pub use config::{
    CurveMapConfig, DcSpec, LutEntryConfig, MAP_KINDS, MapConfig, MaterialMapConfig,
    MixtureMapConfig, RandomConfig, TextureBandConfig, TextureMapConfig, WavelengthSpec,
    map_kinds_message,
};
pub use curve_map::CurveMap;
pub use evaluation::{Contribution, Evaluation, MAX_CONTRIBUTIONS};
pub use load::load_maps;
pub use lut::{Assignment, DcLut, LutEntry, Target, UnlistedRule};
pub use material_map::MaterialMap;
pub use mixture_map::{Blend, MixtureMap};
pub use registry::{MaterialRegistry, NULL_MATERIAL};
pub use texture_map::{TexelCurves, TextureMap, TextureMode};
