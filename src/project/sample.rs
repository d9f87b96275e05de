//! Sampling a map at a grid point: the nearest texel (docs/theory.md eq. 20), or a bilinear blend
//! of four (eq. 22).

use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::extend::Extend;
use super::frame::{Texel, TexelFrame, floor_i64};

/// How a continuous map is read at a hit.
///
/// Categorical maps (material, texture and curve maps: their values are labels or indices) are
/// always read `nearest`; `bilinear` is for continuous maps (mixture abundances).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sampling {
    /// The texel that contains the point (the default).
    #[default]
    Nearest,
    /// Bilinear interpolation between the four texel centres around the point.
    Bilinear,
}

impl Sampling {
    pub fn name(self) -> &'static str {
        match self {
            Sampling::Nearest => "nearest",
            Sampling::Bilinear => "bilinear",
        }
    }
}

/// Four texels and their bilinear weights (they sum to 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bilinear {
    pub texels: [Texel; 4],
    pub weights: [f64; 4],
}

impl TexelFrame {
    /// Bilinear neighbours of grid point `g`.
    ///
    /// Texel (i, j) has its centre at grid point (i + ½, j + ½); the point is blended from the
    /// four centres around it with weights (1 − s)(1 − t), s(1 − t), (1 − s)t, st. At a texel
    /// centre this is that texel alone. Neighbours beyond the edge follow the axis' extend rule
    /// (so `repeat` blends across the seam with the opposite edge and `mirror` with the edge texel
    /// itself); with `none`, a point whose own texel is on the image is blended with the edge
    /// texel (clamped) and a point off the image gives `None`, as in [`TexelFrame::nearest`].
    #[inline]
    pub fn bilinear(&self, g: DVec2) -> Option<Bilinear> {
        self.nearest(g)?; // off the image with `none`, or not finite
        let p = g - DVec2::splat(0.5);
        let (i, j) = (floor_i64(p.x), floor_i64(p.y));
        let (s, t) = (p.x - i as f64, p.y - j as f64);
        let col = |k: i64| axis(self.extend_x, k, self.width());
        let row = |k: i64| axis(self.extend_y, k, self.height());
        let (c0, c1, r0, r1) = (col(i), col(i + 1), row(j), row(j + 1));
        let at = |c: usize, r: usize| Texel {
            col: if self.flip_x { self.width() - 1 - c } else { c },
            row: if self.flip_y {
                self.height() - 1 - r
            } else {
                r
            },
        };
        Some(Bilinear {
            texels: [at(c0, r0), at(c1, r0), at(c0, r1), at(c1, r1)],
            weights: [(1.0 - s) * (1.0 - t), s * (1.0 - t), (1.0 - s) * t, s * t],
        })
    }
}

/// A bilinear neighbour index: the extend rule, with `none` clamped (the point itself is known
/// to be on the image).
#[inline]
fn axis(e: Extend, k: i64, n: usize) -> usize {
    e.apply(k, n)
        .unwrap_or_else(|| k.clamp(0, n as i64 - 1) as usize)
}
