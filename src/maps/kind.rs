//! What a map kind is. Each kind (`material`, `texture`, `mixture`, `curve`) lives in one file,
//! `maps/<kind>_map.rs`, that holds the three parts of it:
//!
//! 1. its **configuration**, the serde form of its `[[map]]` table, which implements
//!    [`MapKind`]: what the scene loader asks of every map (its name, materials, projector and
//!    images) and [`MapKind::load`], which reads the images, resolves the material names and
//!    hands the built maps to the [`MapSetBuilder`];
//! 2. the **built map**, which implements one of the two levels of the chaining rule
//!    (`maps/chain.rs`): [`MaterialLevel`] (it decides *which materials* are at a point) or
//!    [`CurveLevel`] (it decides *which curve* of a material's family is used);
//! 3. its tests.
//!
//! The list of kinds is the `map_kinds!` invocation in `maps/mod.rs`; adding a kind is one new
//! file and its line there (docs/maps.md, "Adding a map kind").

use std::fmt::Debug;
use std::path::Path;

use super::chain::MapSetBuilder;
use super::lut::{Assignment, Target};
use super::mixture_map::Blend;
use super::registry::MaterialRegistry;
use crate::error::Result;
use crate::project::{Projector, ProjectorConfig};
use crate::trace::Hit;

/// What the scene loader needs of a map's configuration, whatever its kind.
pub trait MapKind: Debug {
    /// How messages name the kind: `"material map"`.
    fn label(&self) -> &'static str;
    /// The configured name, if any.
    fn name(&self) -> Option<&str>;
    /// The materials whose surfaces the map applies to.
    fn attach_to(&self) -> &[String];
    fn projector(&self) -> &ProjectorConfig;
    /// The image files the map reads, as written (relative to the scene file's folder), in
    /// the order the map reads them.
    fn images(&self) -> Vec<&Path>;
    /// Build the map: read its images, resolve its material names against `cx.registry`,
    /// check every value, and add what it builds to `builder`.
    fn load(&self, cx: &LoadContext<'_>, builder: &mut MapSetBuilder) -> Result<()>;

    /// Whether the map can cut a hole in a surface (assign the `null` material).
    fn can_cut_holes(&self) -> bool {
        false
    }
    /// Whether the map can assign the material named `material` to a point.
    fn assigns(&self, _material: &str) -> bool {
        false
    }
    /// Attached to `material`, which has no curves and so is never shaded itself: `Ok` when the
    /// map replaces that material everywhere (so it is never seen), else why it cannot.
    fn replaces_everywhere(&self, _material: &str) -> std::result::Result<(), String> {
        Err(format!(
            "{} '{}' has no curves to choose among",
            self.label(),
            self.name().unwrap_or("?")
        ))
    }
}

/// The [`MapKind`] accessors every kind's configuration has the same way — `label` (the
/// literal given), `name`, `attach_to` and `projector` read the fields of those names — and,
/// with `image`, `images` (the one image of field `image`). Written once here; each kind's
/// `impl MapKind` starts with `map_kind_common!("bump map", image);`.
macro_rules! map_kind_common {
    ($label:literal) => {
        fn label(&self) -> &'static str {
            $label
        }
        fn name(&self) -> Option<&str> {
            self.name.as_deref()
        }
        fn attach_to(&self) -> &[String] {
            &self.attach_to
        }
        fn projector(&self) -> &$crate::project::ProjectorConfig {
            &self.projector
        }
    };
    ($label:literal, image) => {
        $crate::maps::kind::map_kind_common!($label);
        fn images(&self) -> Vec<&std::path::Path> {
            vec![self.image.as_path()]
        }
    };
}
pub(crate) use map_kind_common;

/// What [`MapKind::load`] works with.
#[derive(Debug, Clone, Copy)]
pub struct LoadContext<'a> {
    /// The scene's materials.
    pub registry: &'a MaterialRegistry,
    /// The folder image paths are relative to.
    pub base_dir: &'a Path,
    /// The map's name: its configured name, or `maps[i]`.
    pub name: &'a str,
    /// How messages name the map: `material map 'landcover'`.
    pub what: &'a str,
}

/// A map that decides which materials are at a point (step 1 of the chaining rule).
pub trait MaterialLevel: Debug + Send + Sync {
    fn name(&self) -> &str;
    /// How messages name the kind: `"material map"`.
    fn label(&self) -> &'static str;
    fn projector(&self) -> &Projector;
    /// What the map gives at a hit: an assignment, or [`Choice::Blend`] for fractions of
    /// several materials, which [`MaterialLevel::blend`] then gives. (Two calls rather than one
    /// value holding the fractions: the common assignment stays a small value in registers.)
    fn choose(&self, hit: &Hit) -> Choice;
    /// The fractions at a hit where [`MaterialLevel::choose`] gives [`Choice::Blend`]; a map
    /// that never blends keeps the whole surface.
    fn blend(&self, _hit: &Hit) -> Blend {
        Blend::kept()
    }
    /// Every outcome some point of the map can give (for the chain checks at load time:
    /// cycles, depth, and how many contributions one hit can produce).
    fn outcomes(&self) -> Vec<Outcome>;
}

/// A material-level map's verdict at a hit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Choice {
    /// One material, a hole, a two-way `mix`, or "keep" (a material map's LUT).
    Assign(Assignment),
    /// Fractions of several materials, and of the surface's own (a mixture map): see
    /// [`MaterialLevel::blend`].
    Blend,
}

/// One possible verdict of a material-level map, as the chain checks see it: the targets it
/// reaches together (their contributions add up), and whether the surface's own material keeps
/// a share beside them.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub targets: Vec<Target>,
    pub keeps: bool,
}

/// A map that decides which curve of a material's family is used at a point (step 2).
pub trait CurveLevel: Debug + Send + Sync {
    fn name(&self) -> &str;
    /// How messages name the kind: `"texture map"`.
    fn label(&self) -> &'static str;
    fn projector(&self) -> &Projector;
    /// Check that every index the map gives is a curve of `material`'s family of `n_curves`.
    fn check_family(&self, material: &str, n_curves: usize) -> Result<()>;
    /// The curve index at a hit; `None` where the map does not apply (off its image where its
    /// extend is `none`): the material's curve 0 is used there.
    fn curve_at(&self, hit: &Hit) -> Option<u32>;
}

/// A map that tilts the shading normal at a point (bump and normal maps): a level beside the
/// chain. It does not choose materials or curves; the renderer asks
/// [`MapSet::shading_normal`](super::MapSet::shading_normal) for the normal the sun term uses.
pub trait NormalLevel: Debug + Send + Sync {
    fn name(&self) -> &str;
    /// How messages name the kind: `"bump map"`.
    fn label(&self) -> &'static str;
    fn projector(&self) -> &Projector;
    /// The unit shading normal at a hit, on the side of `hit.shading_normal`; `None` where the
    /// map does not apply (off its image where its extend is `none`, or a drape on a vertical
    /// face): the hit's own shading normal is used there.
    fn normal_at(&self, hit: &Hit) -> Option<glam::DVec3>;
}

/// A map whose texels are spectra (a reflectance image): at step 2 of the chaining rule it
/// gives the material's spectrum at the point instead of a curve of its family. The texel
/// spectra are resampled to the sensor once, when the scene is loaded
/// ([`MapSet::resample_spectra`](super::MapSet::resample_spectra)), and read in place.
pub trait SpectrumLevel: Debug + Send + Sync {
    fn name(&self) -> &str;
    /// How messages name the kind: `"reflectance map"`.
    fn label(&self) -> &'static str;
    fn projector(&self) -> &Projector;
    /// What the texel values are (the renderer treats them accordingly).
    fn quantity(&self) -> SpectrumQuantity;
    /// The texels at a hit and their weights (one for `nearest`, up to four for `bilinear`);
    /// `None` where the map does not apply (off its image where its extend is `none`): the
    /// material's curve is used there.
    fn texels_at(&self, hit: &Hit) -> Option<TexelWeights>;
    /// The most texels one hit blends (for the load-time capacity check).
    fn max_texels(&self) -> usize;
    /// The wavelengths of the spectra as the map holds them now.
    fn wavelengths(&self) -> &crate::spectral::Wavelengths;
    /// Resample every texel spectrum onto `bands` (for band b, the grid indices and weights
    /// of its value: `Σ w·s[j]`), the sensor's bands at `centres`.
    fn resample(&mut self, centres: &crate::spectral::Wavelengths, bands: &[Vec<(usize, f64)>]);
    /// The spectrum of texel `texel` (row-major index): one row of a band-interleaved array.
    fn spectrum(&self, texel: u32) -> &[f32];
}

/// A map that gives the surface temperature at a point (a temperature map): a level beside the
/// chain, read for each contribution of its material ([`MapSet::temperature`]); where it does
/// not apply, the material's own `temperature` holds.
///
/// [`MapSet::temperature`]: super::MapSet::temperature
pub trait TemperatureLevel: Debug + Send + Sync {
    fn name(&self) -> &str;
    /// How messages name the kind: `"temperature map"`.
    fn label(&self) -> &'static str;
    fn projector(&self) -> &Projector;
    /// The lowest and highest temperature the map can give, K.
    fn range(&self) -> (f64, f64);
    /// The temperature at a hit, K; `None` where the map does not apply (off its image where
    /// its extend is `none`).
    fn temperature_at(&self, hit: &Hit) -> Option<f32>;
}

/// How a sensor's bands are made from a spectrum on some grid: for band b, the (grid index,
/// weight) pairs whose `Σ w·s[j]` is its value.
pub type BandWeights = Vec<Vec<(usize, f64)>>;

/// What the texels of a [`SpectrumLevel`] map hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpectrumQuantity {
    /// Reflectance factors, shaded like any curve.
    Reflectance,
    /// At-sensor radiance, W m⁻² sr⁻¹ µm⁻¹: the radiance product takes it as it is (no sun,
    /// atmosphere or emission), and the reflectance products have no value there.
    Radiance,
}

/// Up to four texels (row-major indices) and their weights, summing to 1.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TexelWeights {
    pub texels: [u32; 4],
    pub weights: [f64; 4],
    pub len: usize,
}

impl TexelWeights {
    /// One texel, with weight 1.
    #[inline]
    pub fn one(texel: u32) -> Self {
        TexelWeights {
            texels: [texel, 0, 0, 0],
            weights: [1.0, 0.0, 0.0, 0.0],
            len: 1,
        }
    }
    /// The (texel, weight) pairs.
    #[inline]
    pub fn iter(&self) -> impl Iterator<Item = (u32, f64)> + '_ {
        self.texels[..self.len]
            .iter()
            .copied()
            .zip(self.weights[..self.len].iter().copied())
    }
}
