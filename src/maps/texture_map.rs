//! `type = "texture"`: the curve of a material's family at each texel, chosen from one or more
//! texture images (docs/theory.md §3) or, without an image, uniformly at random per texel
//! (docs/theory.md eq. 17) — its configuration, its loading and its evaluation.
//!
//! ```toml
//! [[map]]
//! type = "texture"
//! projector = { type = "drape", insert = [0.0, 0.0], gsd = 0.5 }
//! bands = [{ image = "textures/grass.png", bandpass = ["600nm", "700nm"] }]
//! # or, without bands: random = { seed = 7, width = 256, height = 256 }
//! ```

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::chain::MapSetBuilder;
use super::kind::{CurveLevel, LoadContext, MapKind, map_kind_common};
use super::load::{attach_to, categorical, in_map, read_image};
use crate::error::{Error, Result};
use crate::project::{Projector, ProjectorConfig, Sampling, Texel};
use crate::select::{TextureBand, TextureSelector, material_key};
use crate::select::{material_stream, texel_hash_in, uniform_index};
use crate::spectral::parse_wavelength;
use crate::trace::Hit;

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

impl MapKind for TextureMapConfig {
    map_kind_common!("texture map");
    fn images(&self) -> Vec<&Path> {
        self.bands.iter().map(|b| b.image.as_path()).collect()
    }

    /// One map per attached material: the choice depends on that material's family.
    fn load(&self, cx: &LoadContext<'_>, builder: &mut MapSetBuilder) -> Result<()> {
        let what = cx.what;
        let registry = cx.registry;
        let attach = attach_to(&self.attach_to, cx)?;
        categorical(self.sampling, what)?;
        match (self.bands.is_empty(), &self.random) {
            (false, Some(_)) => Err(Error::invalid(format!(
                "{what}: has both bands and random: choose texture bands, or random mode \
                 without bands"
            ))),
            (true, None) => Err(Error::invalid(format!(
                "{what}: has no bands: give one or more {{ image, bandpass }} bands, or \
                 random = {{ seed, width, height }}"
            ))),
            (true, Some(r)) => {
                let limit = u32::MAX as usize;
                if r.width == 0 || r.height == 0 || r.width > limit || r.height > limit {
                    return Err(Error::invalid(format!(
                        "{what}: random virtual image is {}×{} texels: expected both from 1 \
                         to {limit}",
                        r.width, r.height
                    )));
                }
                let projector = self
                    .projector
                    .build(r.width, r.height)
                    .map_err(|e| in_map(what, e))?;
                for m in attach {
                    let key = material_key(registry.name(m));
                    let map =
                        TextureMap::random(cx.name, projector, r.seed, key, registry.n_curves(m));
                    builder.add_curve_level(map, m)?;
                }
                Ok(())
            }
            (false, None) => {
                let bands = self
                    .bands
                    .iter()
                    .map(|b| texture_band(b, cx))
                    .collect::<Result<Vec<_>>>()?;
                let projector = self
                    .projector
                    .build_on(&bands[0].raster)
                    .map_err(|e| in_map(what, e))?;
                for m in attach {
                    let family = registry.family(m).ok_or_else(|| {
                        Error::invalid(format!(
                            "{what}: material '{}' was registered without its curve family, \
                             which an image-driven texture map needs",
                            registry.name(m)
                        ))
                    })?;
                    let selector = TextureSelector::new(family, &bands).map_err(|e| {
                        in_map(&format!("{what} on material '{}'", registry.name(m)), e)
                    })?;
                    let map =
                        TextureMap::from_selector(cx.name, projector, selector, family.n_curves())?;
                    builder.add_curve_level(map, m)?;
                }
                Ok(())
            }
        }
    }
}

/// One texture band's image and bandpass, read and checked.
fn texture_band(b: &TextureBandConfig, cx: &LoadContext) -> Result<TextureBand> {
    let what = cx.what;
    let raster = read_image(&b.image, b.band, cx)?;
    let wl = |w: &WavelengthSpec| match w {
        WavelengthSpec::Micrometres(v) if v.is_finite() && *v > 0.0 => Ok(*v),
        WavelengthSpec::Micrometres(v) => Err(Error::invalid(format!(
            "{what}: bandpass edge {v}: expected a positive wavelength in µm"
        ))),
        WavelengthSpec::Text(t) => parse_wavelength(t).map_err(|e| in_map(what, e)),
    };
    Ok(TextureBand {
        bandpass: (wl(&b.bandpass[0])?, wl(&b.bandpass[1])?),
        raster,
    })
}

/// How a texture map picks the curve of a texel.
#[derive(Debug, Clone)]
pub enum TextureMode {
    /// The z-score match of the texture bands against the family's bandpass means, resolved for
    /// every texel by [`TextureSelector`] when the map is built: the curve of every texel.
    Image(TexelCurves),
    /// Uniform choice by [`random_curve`](crate::select::random_curve)`(seed, material key,
    /// col, row)` over a virtual image of the projector's size.
    Random {
        seed: u64,
        material_key: u64,
        /// [`material_stream`]`(seed, material_key)`: the half of the texel hash that is the
        /// same for every texel, folded once when the map is built.
        stream: u64,
    },
}

/// A texture map attached to one material (its selection depends on that material's family).
#[derive(Debug, Clone)]
pub struct TextureMap {
    name: String,
    projector: Projector,
    mode: TextureMode,
    n_curves: u32,
}

/// The curve of every texel of an image texture map (row-major), in the narrowest integer type
/// that holds the family's indices — a quarter of the memory of the selector's `u32` map for
/// families of up to 256 curves, so scattered hits miss the caches less often.
#[derive(Debug, Clone)]
pub enum TexelCurves {
    U8(Vec<u8>),
    U16(Vec<u16>),
    U32(Vec<u32>),
}

impl TexelCurves {
    /// `index` (curves of a family of `n_curves`) in the narrowest type.
    pub fn narrowest(index: &[u32], n_curves: usize) -> Self {
        if n_curves <= 1 << 8 {
            TexelCurves::U8(index.iter().map(|&i| i as u8).collect())
        } else if n_curves <= 1 << 16 {
            TexelCurves::U16(index.iter().map(|&i| i as u16).collect())
        } else {
            TexelCurves::U32(index.to_vec())
        }
    }

    /// The curve of texel `i` (row-major).
    #[inline]
    pub fn get(&self, i: usize) -> u32 {
        match self {
            TexelCurves::U8(v) => v[i] as u32,
            TexelCurves::U16(v) => v[i] as u32,
            TexelCurves::U32(v) => v[i],
        }
    }
}

impl TextureMap {
    /// An image-driven texture map; the selector was built on the material's family of
    /// `n_curves` curves, and `projector` must be bound to the texture's size.
    pub fn from_selector(
        name: &str,
        projector: Projector,
        selector: TextureSelector,
        n_curves: usize,
    ) -> Result<Self> {
        let f = projector.frame();
        if (f.width(), f.height()) != (selector.width(), selector.height()) {
            return Err(Error::invalid(format!(
                "texture map '{name}': projector is bound to {}×{} texels but the texture is \
                 {}×{}",
                f.width(),
                f.height(),
                selector.width(),
                selector.height()
            )));
        }
        Ok(TextureMap {
            name: name.to_string(),
            projector,
            mode: TextureMode::Image(TexelCurves::narrowest(selector.index_map(), n_curves)),
            n_curves: n_curves as u32,
        })
    }

    /// A random-mode texture map over the texels of `projector`'s frame.
    pub fn random(
        name: &str,
        projector: Projector,
        seed: u64,
        material_key: u64,
        n_curves: usize,
    ) -> Self {
        TextureMap {
            name: name.to_string(),
            projector,
            mode: TextureMode::Random {
                seed,
                material_key,
                stream: material_stream(seed, material_key),
            },
            n_curves: n_curves as u32,
        }
    }

    pub fn mode(&self) -> &TextureMode {
        &self.mode
    }
    /// Size of the family the indices point into.
    pub fn n_curves(&self) -> usize {
        self.n_curves as usize
    }

    /// The curve index at a hit; `None` off the image where extend is `none`.
    #[inline]
    pub fn curve_at(&self, hit: &Hit) -> Option<u32> {
        Some(self.curve_at_texel(self.projector.nearest(hit)?))
    }

    /// The curve index of one texel.
    #[inline]
    pub fn curve_at_texel(&self, t: Texel) -> u32 {
        match &self.mode {
            // = the selector's index_at(t.col, t.row), from the narrow copy.
            TextureMode::Image(curves) => curves.get(self.projector.frame().index(t)),
            // random_curve(seed, material_key, col, row, n) with its per-map half precomputed.
            TextureMode::Random { stream, .. } => uniform_index(
                texel_hash_in(*stream, t.col as u64, t.row as u64),
                self.n_curves,
            ),
        }
    }
}

impl CurveLevel for TextureMap {
    fn name(&self) -> &str {
        &self.name
    }
    fn label(&self) -> &'static str {
        "texture map"
    }
    fn projector(&self) -> &Projector {
        &self.projector
    }
    /// The map was built on a family of its own size: it must be the material's.
    fn check_family(&self, material: &str, n_curves: usize) -> Result<()> {
        if self.n_curves() != n_curves {
            return Err(Error::invalid(format!(
                "texture map '{}' was built for {} curves but material '{material}' has \
                 {n_curves}",
                self.name,
                self.n_curves()
            )));
        }
        Ok(())
    }
    #[inline]
    fn curve_at(&self, hit: &Hit) -> Option<u32> {
        TextureMap::curve_at(self, hit)
    }
}
