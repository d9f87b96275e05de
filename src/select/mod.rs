//! Texture-driven curve selection (docs/theory.md §3): bandpass means, z-scores and the per-pixel
//! choice of a curve of a family from the brightness of one or more texture images; the uniform
//! random choice of docs/theory.md eq. 17 for a material without texture; and the outputs of
//! `mottle select` (the cube, the index map and the docs/theory.md §7 report).
//!
//! Reading order: [`bandpass`](bandpass_mean) and [`moments`](BandMoments) hold the statistics,
//! `rule` the nearest-z choice, [`TextureSelector`] applies it to every pixel, [`random_curve`]
//! is the texture-less choice, `cube`, `index_map`, `report` write the results, and
//! [`SelectPlan`] decides where they go and the order they are committed in.

mod bandpass;
mod cube;
mod index_map;
mod moments;
mod plan;
mod random;
mod report;
mod rule;
mod selector;

pub use bandpass::{bandpass_indices, bandpass_mean};
pub use cube::{BLOCK_BYTES, BUFFERS, cube_header, write_selection_cube, write_selection_tiff};
pub use index_map::{IndexMapPath, MAX_INDEXED_CURVES, PendingIndexMap};
pub use moments::{BandMoments, mean_std, texture_mean_std, z};
pub use plan::SelectPlan;
pub use random::{
    material_key, material_stream, random_curve, random_index_map, splitmix64, texel_hash,
    texel_hash_in, uniform_index,
};
pub use report::{BandReport, SelectionReport};
pub use rule::ZRule;
pub use selector::{TextureBand, TextureSelector};
