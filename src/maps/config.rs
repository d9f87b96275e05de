//! The serde form of the maps, as the scene file holds them (`[[maps]]` tables in TOML).
//!
//! ```toml
//! [[maps]]
//! type = "material"
//! name = "landcover"
//! attach_to = ["island"]
//! image = "maps/bahamas_classes.png"
//! projector = { type = "drape", insert = [0.0, 7680.0], gsd = 30.0 }
//! unlisted = "nearest"
//! lut = [
//!   { dc = 0, material = "water" },
//!   { dc = [80, 90], material = "vegetation" },
//!   { dc = 255, material = "null" },
//! ]
//! ```
//!
//! Every key is documented in `docs/maps.md`. Image paths are relative to the scene file's folder.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::lut::UnlistedRule;
use crate::project::{ProjectorConfig, Sampling};

/// One map of the scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum MapConfig {
    Material(MaterialMapConfig),
    Texture(TextureMapConfig),
    Mixture(MixtureMapConfig),
    Curve(CurveMapConfig),
}

/// Every map kind, as the scene file's `type` names it (the order of the messages that list
/// them).
pub const MAP_KINDS: [&str; 4] = ["material", "texture", "mixture", "curve"];

/// The kinds for a message: `"material", "texture", "mixture" or "curve"`.
pub fn map_kinds_message() -> String {
    let quoted: Vec<String> = MAP_KINDS.iter().map(|k| format!("\"{k}\"")).collect();
    match quoted.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => String::new(),
    }
}

impl MapConfig {
    /// The kind as written in messages ("material map", …).
    pub fn kind(&self) -> &'static str {
        match self {
            MapConfig::Material(_) => "material map",
            MapConfig::Texture(_) => "texture map",
            MapConfig::Mixture(_) => "mixture map",
            MapConfig::Curve(_) => "curve map",
        }
    }
    /// Whether the map is UV-projected (so the geometry it lands on needs texture coordinates).
    pub fn needs_uvs(&self) -> bool {
        match self {
            MapConfig::Material(c) => c.projector.needs_uvs(),
            MapConfig::Texture(c) => c.projector.needs_uvs(),
            MapConfig::Mixture(c) => c.projector.needs_uvs(),
            MapConfig::Curve(c) => c.projector.needs_uvs(),
        }
    }
    /// The image files the map reads, as written (relative to the scene file's folder): its
    /// `image`, or the images of its texture bands in band order.
    pub fn images(&self) -> Vec<&Path> {
        match self {
            MapConfig::Material(c) => vec![c.image.as_path()],
            MapConfig::Texture(c) => c.bands.iter().map(|b| b.image.as_path()).collect(),
            MapConfig::Mixture(c) => vec![c.image.as_path()],
            MapConfig::Curve(c) => vec![c.image.as_path()],
        }
    }
    /// The projector configuration.
    pub fn projector(&self) -> &ProjectorConfig {
        match self {
            MapConfig::Material(c) => &c.projector,
            MapConfig::Texture(c) => &c.projector,
            MapConfig::Mixture(c) => &c.projector,
            MapConfig::Curve(c) => &c.projector,
        }
    }
    /// The configured name, if any.
    pub fn name(&self) -> Option<&str> {
        match self {
            MapConfig::Material(c) => c.name.as_deref(),
            MapConfig::Texture(c) => c.name.as_deref(),
            MapConfig::Mixture(c) => c.name.as_deref(),
            MapConfig::Curve(c) => c.name.as_deref(),
        }
    }
}

/// `type = "material"`: DC → material through a look-up table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialMapConfig {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The materials whose surfaces the map applies to.
    pub attach_to: Vec<String>,
    /// An 8- or 16-bit classification image.
    pub image: PathBuf,
    /// 1-based band of a multi-band image (required when it has several).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band: Option<usize>,
    pub projector: ProjectorConfig,
    /// Only `nearest` is allowed (DCs are labels).
    #[serde(default)]
    pub sampling: Sampling,
    /// What an unlisted DC does: `nearest` (default), `mix`, `keep` or `error`.
    #[serde(default)]
    pub unlisted: UnlistedRule,
    pub lut: Vec<LutEntryConfig>,
}

/// One LUT entry: an exact DC or an inclusive range, and a material name (`"null"`: a hole).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LutEntryConfig {
    pub dc: DcSpec,
    pub material: String,
}

/// `dc = 12` or `dc = [10, 19]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(
    untagged,
    expecting = "a DC (an integer ≥ 0) or a DC range [low, high]"
)]
pub enum DcSpec {
    One(i64),
    Range([i64; 2]),
}

/// `type = "texture"`: the curve of each texel from texture bands (docs/theory.md §3), or random.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TextureMapConfig {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    pub attach_to: Vec<String>,
    pub projector: ProjectorConfig,
    /// Only `nearest` is allowed (the result is a curve index).
    #[serde(default)]
    pub sampling: Sampling,
    /// One or more co-registered texture images with their bandpasses.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bands: Vec<TextureBandConfig>,
    /// Without bands: a uniform random curve per texel of a virtual `width × height` image.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub random: Option<RandomConfig>,
}

/// One texture band: a single-band image and the bandpass it was taken in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TextureBandConfig {
    pub image: PathBuf,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band: Option<usize>,
    /// `[low, high]`, µm numbers or strings such as `"400nm"`.
    pub bandpass: [WavelengthSpec; 2],
}

/// A wavelength: `0.55` (µm) or `"550nm"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    untagged,
    expecting = "a wavelength: a number of µm, or a string such as \"550nm\""
)]
pub enum WavelengthSpec {
    Micrometres(f64),
    Text(String),
}

/// The random mode of a texture map.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RandomConfig {
    pub seed: u64,
    /// Size of the virtual image, in texels (the pattern repeats with period width × gsd under
    /// `extend = "repeat"`).
    pub width: usize,
    pub height: usize,
}

/// `type = "mixture"`: band k of the image is the abundance of material k.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MixtureMapConfig {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    pub attach_to: Vec<String>,
    pub image: PathBuf,
    pub projector: ProjectorConfig,
    /// `nearest` (default) or `bilinear`.
    #[serde(default)]
    pub sampling: Sampling,
    /// One material per image band, in band order.
    pub materials: Vec<String>,
}

/// `type = "curve"`: the DC is the index of a curve of the material's family.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurveMapConfig {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    pub attach_to: Vec<String>,
    pub image: PathBuf,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band: Option<usize>,
    pub projector: ProjectorConfig,
    /// Only `nearest` is allowed (DCs are indices).
    #[serde(default)]
    pub sampling: Sampling,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kinds_message_lists_every_kind() {
        assert_eq!(
            map_kinds_message(),
            "\"material\", \"texture\", \"mixture\" or \"curve\""
        );
    }

    /// The fuzzers' scene dictionary and the map documentation know every kind of
    /// [`MAP_KINDS`], so a new kind cannot be left out of them.
    #[test]
    fn the_fuzz_dictionary_and_the_docs_hold_every_kind() {
        let root = env!("CARGO_MANIFEST_DIR");
        let dict = std::fs::read_to_string(format!("{root}/fuzz/scene_toml.dict")).unwrap();
        let docs = std::fs::read_to_string(format!("{root}/docs/maps.md")).unwrap();
        for kind in MAP_KINDS {
            let entry = format!("\"\\\"{kind}\\\"\"");
            assert!(
                dict.lines().any(|l| l == entry),
                "{entry} not in the dictionary"
            );
            let heading = format!("(`type = \"{kind}\"`)");
            assert!(
                docs.contains(&heading),
                "docs/maps.md has no {heading} section"
            );
        }
    }
}
