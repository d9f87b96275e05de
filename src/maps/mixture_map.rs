//! `type = "mixture"`: a multi-band abundance image; band k is the fraction of material k
//! (docs/theory.md eq. 24, DIRSIG's mixture or "fraction" map) — its configuration, its loading
//! and its evaluation.
//!
//! ```toml
//! [[map]]
//! type = "mixture"
//! image = "maps/fractions.hdr"
//! projector = { type = "drape", insert = [0.0, 0.0], gsd = 2.0 }
//! sampling = "bilinear"
//! materials = ["grass", "soil", "water"]
//! ```

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::chain::MapSetBuilder;
use super::evaluation::MAX_CONTRIBUTIONS;
use super::kind::{Choice, LoadContext, MapKind, MaterialLevel, Outcome, map_kind_common};
use super::load::{attach_to, in_map};
use super::lut::Target;
use crate::error::{Error, Result};
use crate::geometry::MaterialId;
use crate::io::raster::{BandSelection, Raster, read_raster};
use crate::project::{Extend, Projector, ProjectorConfig, Sampling, Texel};
use crate::trace::Hit;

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

impl MapKind for MixtureMapConfig {
    map_kind_common!("mixture map", image);

    fn load(&self, cx: &LoadContext<'_>, builder: &mut MapSetBuilder) -> Result<()> {
        let what = cx.what;
        let attach = attach_to(&self.attach_to, cx)?;
        let raster = read_raster(cx.base_dir.join(&self.image), BandSelection::All)
            .map_err(|e| in_map(what, e))?;
        let projector = self
            .projector
            .build_on(&raster)
            .map_err(|e| in_map(what, e))?;
        let materials = self
            .materials
            .iter()
            .map(|m| cx.registry.require(m, &format!("{what}: materials")))
            .collect::<Result<Vec<_>>>()?;
        let map = MixtureMap::new(cx.name, &raster, projector, self.sampling, materials)?;
        builder.add_material_level(map, &attach)
    }

    fn assigns(&self, material: &str) -> bool {
        self.materials.iter().any(|m| m == material)
    }
    fn replaces_everywhere(&self, _material: &str) -> std::result::Result<(), String> {
        Err(format!(
            "a mixture map ('{}') keeps a material's own curves where its abundances are 0; \
             give it a material map instead",
            self.name.as_deref().unwrap_or("?")
        ))
    }
}

/// The materials of one hit of a mixture map and their weights, plus the weight that stays with
/// the surface's own material (texels whose abundances are all 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blend {
    items: [(MaterialId, f64); MAX_CONTRIBUTIONS],
    len: usize,
    /// Weight of the surface's own material.
    pub keep: f64,
}

impl Blend {
    /// The whole weight stays with the surface's own material.
    pub fn kept() -> Blend {
        Blend {
            items: [(MaterialId(0), 0.0); MAX_CONTRIBUTIONS],
            len: 0,
            keep: 1.0,
        }
    }

    /// (material, weight) pairs with non-zero weight; with [`Blend::keep`] they sum to 1.
    pub fn materials(&self) -> &[(MaterialId, f64)] {
        &self.items[..self.len]
    }
}

/// A mixture map: per texel, abundances a₁…a_K of K materials, normalised to sum 1.
///
/// A texel whose abundances are all 0 keeps the surface's own material. With bilinear sampling
/// the normalised blends of the four texels around the hit are interpolated (a zero texel then
/// contributes the surface's own material with its bilinear weight).
#[derive(Debug, Clone)]
pub struct MixtureMap {
    name: String,
    projector: Projector,
    sampling: Sampling,
    materials: Vec<MaterialId>,
    /// Per texel (row-major), the K abundances already divided by their sum (all 0 for a zero
    /// texel): `normalised[texel · K + k]`.
    normalised: Vec<f32>,
    has_zero_texel: bool,
}

impl MixtureMap {
    /// Build from an image with one band per entry of `materials` (at most
    /// [`MAX_CONTRIBUTIONS`]); abundances must be ≥ 0 (any scale: they are normalised).
    pub fn new(
        name: &str,
        raster: &Raster,
        projector: Projector,
        sampling: Sampling,
        materials: Vec<MaterialId>,
    ) -> Result<Self> {
        let k = materials.len();
        if k == 0 || k > MAX_CONTRIBUTIONS {
            return Err(Error::invalid(format!(
                "mixture map '{name}': {k} materials listed: expected 1 to {MAX_CONTRIBUTIONS}"
            )));
        }
        if raster.bands() != k {
            return Err(Error::invalid(format!(
                "mixture map '{name}': {} has {} band(s) but {k} materials are listed: band k \
                 is the abundance of material k, so the counts must match",
                raster.source().display(),
                raster.bands()
            )));
        }
        let f = projector.frame();
        let (w, h) = (raster.width(), raster.height());
        if (f.width(), f.height()) != (w, h) {
            return Err(Error::invalid(format!(
                "mixture map '{name}': projector is bound to {}×{} texels but {} is {w}×{h}",
                f.width(),
                f.height(),
                raster.source().display()
            )));
        }
        let mut normalised = vec![0f32; w * h * k];
        let mut has_zero_texel = false;
        for row in 0..h {
            for col in 0..w {
                let t = row * w + col;
                let mut sum = 0.0;
                for band in 0..k {
                    let a = raster.value(band, col, row);
                    if a < 0.0 {
                        return Err(Error::invalid(format!(
                            "mixture map '{name}': abundance {} in band {} at texel (col {col}, \
                             row {row}) of {}: expected abundances ≥ 0",
                            a as f32, // as stored (samples are at most 32-bit)
                            band + 1,
                            raster.source().display()
                        )));
                    }
                    sum += a;
                }
                if sum > 0.0 {
                    for band in 0..k {
                        normalised[t * k + band] = (raster.value(band, col, row) / sum) as f32;
                    }
                } else {
                    has_zero_texel = true;
                }
            }
        }
        Ok(MixtureMap {
            name: name.to_string(),
            projector,
            sampling,
            materials,
            normalised,
            has_zero_texel,
        })
    }

    pub fn materials(&self) -> &[MaterialId] {
        &self.materials
    }
    /// Whether some texel keeps the surface's material (all abundances 0).
    pub fn has_zero_texel(&self) -> bool {
        self.has_zero_texel
    }

    /// The blend at a hit; off the image where extend is `none` everything is kept.
    #[inline]
    pub fn blend(&self, hit: &Hit) -> Blend {
        let mut b = Blend {
            items: [(MaterialId(0), 0.0); MAX_CONTRIBUTIONS],
            len: 0,
            keep: 0.0,
        };
        let k = self.materials.len();
        let mut weights = [0f64; MAX_CONTRIBUTIONS];
        match self.sampling {
            Sampling::Nearest => match self.projector.nearest(hit) {
                Some(t) => self.add_texel(t, 1.0, &mut weights, &mut b.keep),
                None => b.keep = 1.0,
            },
            Sampling::Bilinear => match self.projector.bilinear(hit) {
                Some(q) => {
                    for (t, w) in q.texels.into_iter().zip(q.weights) {
                        if w > 0.0 {
                            self.add_texel(t, w, &mut weights, &mut b.keep);
                        }
                    }
                }
                None => b.keep = 1.0,
            },
        }
        for (m, &w) in self.materials.iter().zip(&weights[..k]) {
            if w > 0.0 {
                b.items[b.len] = (*m, w);
                b.len += 1;
            }
        }
        b
    }

    #[inline]
    fn add_texel(&self, t: Texel, w: f64, weights: &mut [f64; MAX_CONTRIBUTIONS], keep: &mut f64) {
        let k = self.materials.len();
        let i = self.projector.frame().index(t) * k;
        let a = &self.normalised[i..i + k];
        if a.iter().all(|&x| x == 0.0) {
            *keep += w;
        } else {
            for (acc, &x) in weights.iter_mut().zip(a) {
                *acc += w * x as f64;
            }
        }
    }
}

impl MaterialLevel for MixtureMap {
    fn name(&self) -> &str {
        &self.name
    }
    fn label(&self) -> &'static str {
        "mixture map"
    }
    fn projector(&self) -> &Projector {
        &self.projector
    }
    #[inline]
    fn choose(&self, _hit: &Hit) -> Choice {
        Choice::Blend
    }
    #[inline]
    fn blend(&self, hit: &Hit) -> Blend {
        MixtureMap::blend(self, hit)
    }
    /// One outcome: every listed material, plus the surface's own share where a texel's
    /// abundances are all zero or a point is off the image under `extend = "none"`.
    fn outcomes(&self) -> Vec<Outcome> {
        let f = self.projector.frame();
        let off = f.extend_x == Extend::None || f.extend_y == Extend::None;
        vec![Outcome {
            targets: self
                .materials
                .iter()
                .map(|&m| Target::Material(m))
                .collect(),
            keeps: self.has_zero_texel || off,
        }]
    }
}
