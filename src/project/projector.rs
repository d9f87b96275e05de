//! `Projector`: the drape or UV projector a map carries, behind one type.

use glam::DVec2;

use super::drape::DrapeProjector;
use super::frame::{Texel, TexelFrame};
use super::sample::Bilinear;
use super::uv::UvProjector;
use crate::trace::Hit;

/// The projector of one map, bound to the map image's size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Projector {
    Drape(DrapeProjector),
    Uv(UvProjector),
}

impl Projector {
    /// The image frame (size, flips, extends).
    #[inline]
    pub fn frame(&self) -> &TexelFrame {
        match self {
            Projector::Drape(d) => d.frame(),
            Projector::Uv(u) => u.frame(),
        }
    }

    /// Whether the projector needs texture coordinates on the geometry.
    pub fn needs_uvs(&self) -> bool {
        matches!(self, Projector::Uv(_))
    }

    /// Grid coordinates of a hit; `None` for a UV projector on a hit without UVs (geometry that
    /// the scene loader should have refused, see [`crate::maps::MapSet::check_geometry`]).
    #[inline]
    pub fn grid(&self, hit: &Hit) -> Option<DVec2> {
        match self {
            Projector::Drape(d) => Some(d.grid(hit.point)),
            Projector::Uv(u) => Some(u.grid(hit.uv()?)),
        }
    }

    /// The texel that contains the hit (nearest sampling). Always inlined into the maps'
    /// evaluation, which calls it once per map on the chain.
    #[inline(always)]
    pub fn nearest(&self, hit: &Hit) -> Option<Texel> {
        match self {
            Projector::Drape(d) => d.texel(hit.point),
            Projector::Uv(u) => u.texel(hit.uv()?),
        }
    }

    /// The four texels and weights around the hit (bilinear sampling).
    #[inline]
    pub fn bilinear(&self, hit: &Hit) -> Option<Bilinear> {
        self.frame().bilinear(self.grid(hit)?)
    }
}
