//! `MixtureMap`: a multi-band abundance image; band k is the fraction of material k (docs/theory.md
//! eq. 24, DIRSIG's mixture or "fraction" map).

use super::evaluation::MAX_CONTRIBUTIONS;
use crate::error::{Error, Result};
use crate::geometry::MaterialId;
use crate::io::raster::Raster;
use crate::project::{Projector, Sampling, Texel};
use crate::trace::Hit;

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

    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn projector(&self) -> &Projector {
        &self.projector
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
