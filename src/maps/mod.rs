//! Property maps (docs/theory.md §5): material, texture, mixture and curve maps, and their
//! evaluation at a hit.
//!
//! Read in this order:
//!
//! 1. [`MaterialRegistry`] — materials by name and [`MaterialId`](crate::geometry::MaterialId),
//!    with their family sizes;
//! 2. [`Evaluation`] — what a hit turns into: a hole, or up to [`MAX_CONTRIBUTIONS`] weighted
//!    (material, curve) pairs;
//! 3. [`MapKind`], [`MaterialLevel`] and [`CurveLevel`] — what every map kind provides: a
//!    configuration the scene loader reads and loads, and a built map at one of the two levels
//!    of the chaining rule;
//! 4. the kinds, one file each, with their configuration, loading and evaluation:
//!    [`MaterialMap`] (with [`DcLut`]: classification DCs → materials), [`TextureMap`] (with
//!    [`random_curve`](crate::select::random_curve)), [`MixtureMap`], [`CurveMap`]; beside the
//!    chain, [`BumpMap`] and [`NormalMap`] ([`NormalLevel`]: they tilt the shading normal) and
//!    [`ReflectanceMap`] ([`SpectrumLevel`]: its texels are spectra) and [`TemperatureMap`]
//!    ([`TemperatureLevel`]: the surface temperature);
//! 5. [`MapSet`] — the maps attached to materials, the chaining rule and its load-time checks;
//! 6. [`MapConfig`] and [`load_maps`] — the scene file's form and how it is loaded.
//!
//! The user documentation of every key is `docs/maps.md`.

mod chain;
mod config;
mod evaluation;
mod kind;
mod load;
mod lut;
mod registry;
mod relief;

// The map kinds: one file each (docs/maps.md, "Adding a map kind").
mod bump_map;
mod curve_map;
mod material_map;
mod mixture_map;
mod normal_map;
mod radiance_map;
mod reflectance_map;
mod temperature_map;
mod texture_map;

config::map_kinds! {
    "material" => Material(material_map::MaterialMapConfig) builds MaterialLevel(material_map::MaterialMap),
    "texture" => Texture(texture_map::TextureMapConfig) builds CurveLevel(texture_map::TextureMap),
    "mixture" => Mixture(mixture_map::MixtureMapConfig) builds MaterialLevel(mixture_map::MixtureMap),
    "curve" => Curve(curve_map::CurveMapConfig) builds CurveLevel(curve_map::CurveMap),
    "bump" => Bump(bump_map::BumpMapConfig) builds NormalLevel(bump_map::BumpMap),
    "normal" => Normal(normal_map::NormalMapConfig) builds NormalLevel(normal_map::NormalMap),
    "reflectance" => Reflectance(reflectance_map::ReflectanceMapConfig) builds SpectrumLevel(reflectance_map::ReflectanceMap),
    "radiance" => Radiance(radiance_map::RadianceMapConfig) builds SpectrumLevel(radiance_map::RadianceMap),
    "temperature" => Temperature(temperature_map::TemperatureMapConfig) builds TemperatureLevel(temperature_map::TemperatureMap),
}

pub use bump_map::{BumpMap, BumpMapConfig};
pub use chain::{MAX_CHAIN_DEPTH, MapSet, MapSetBuilder};
pub use config::map_kinds_message;
pub use curve_map::{CurveMap, CurveMapConfig};
pub use evaluation::{Contribution, Evaluation, MAX_CONTRIBUTIONS};
pub use kind::{
    BandWeights, Choice, CurveLevel, LoadContext, MapKind, MaterialLevel, NormalLevel, Outcome,
    SpectrumLevel, SpectrumQuantity, TemperatureLevel, TexelWeights,
};
pub use load::load_maps;
pub use lut::{Assignment, DcLut, LutEntry, Target, UnlistedRule};
pub use material_map::{DcSpec, LutEntryConfig, MaterialMap, MaterialMapConfig};
pub use mixture_map::{Blend, MixtureMap, MixtureMapConfig};
pub use normal_map::{NORMAL_LENGTH_TOLERANCE, NormalMap, NormalMapConfig, NormalSpace};
pub use radiance_map::{RadianceMap, RadianceMapConfig};
pub use reflectance_map::{ReflectanceMap, ReflectanceMapConfig, SpectralImage};
pub use registry::{MaterialRegistry, NULL_MATERIAL};
pub use temperature_map::{TemperatureMap, TemperatureMapConfig, TemperatureUnits};
pub use texture_map::{
    RandomConfig, TexelCurves, TextureBandConfig, TextureMap, TextureMapConfig, TextureMode,
    WavelengthSpec,
};
