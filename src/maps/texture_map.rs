//! `TextureMap`: the curve of a material's family at each texel, chosen from one or more texture
//! images (docs/theory.md §3) or, without an image, uniformly at random per texel (docs/theory.md
//! eq. 17).

use crate::error::{Error, Result};
use crate::project::{Projector, Texel};
use crate::select::TextureSelector;
use crate::select::{material_stream, texel_hash_in, uniform_index};
use crate::trace::Hit;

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

    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn projector(&self) -> &Projector {
        &self.projector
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
