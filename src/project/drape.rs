//! `DrapeProjector`: the vertical (tiling) projection of SPEC §4 / seed §6.2.1.1.

use glam::{DVec2, DVec3};
use serde::{Deserialize, Serialize};

use super::frame::{Texel, TexelFrame};
use crate::error::{Error, Result};

/// Which image corner sits at the insert point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Origin {
    /// The image's upper-left corner is at the insert point (the seed's rule, the default).
    #[default]
    UpperLeft,
    /// The image's lower-left corner is at the insert point (a GIS-style "cartesian" origin).
    LowerLeft,
}

/// Projects a world point straight down onto an image laid on the x-y plane.
///
/// One texel covers `gsd_x × gsd_y` world units. Columns grow with +x and rows with −y:
///
/// * `origin = upper-left`: col = (x − x₀)/gsd_x, row = (y₀ − y)/gsd_y;
/// * `origin = lower-left`: col = (x − x₀)/gsd_x, row = H − (y − y₀)/gsd_y.
///
/// z is ignored. The quotients are IEEE divisions in `f64` (not multiplications by 1/gsd), so a
/// point whose offset from the insert point is an exact multiple of the gsd — integer UTM metres
/// with gsd 30, or binary fractions such as 0.25 — lands exactly on the texel border and goes to
/// the texel right-below it ([`TexelFrame`]'s rule). With a decimal gsd like 0.1, which `f64`
/// cannot hold exactly, the border is where the rounded quotient reaches the integer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrapeProjector {
    insert: DVec2,
    gsd: DVec2,
    origin: Origin,
    frame: TexelFrame,
}

impl DrapeProjector {
    /// A drape of `frame`'s image with its `origin` corner at `insert` (x₀, y₀) and texel size
    /// `gsd` = (gsd_x, gsd_y). Both gsd values must be finite and > 0, the insert point finite.
    pub fn new(insert: DVec2, gsd: DVec2, origin: Origin, frame: TexelFrame) -> Result<Self> {
        for (name, v) in [("gsd_x", gsd.x), ("gsd_y", gsd.y)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(format!(
                    "drape projector {name} = {v}: expected a finite texel size > 0 (world \
                     units per texel)"
                )));
            }
        }
        if !insert.is_finite() {
            return Err(Error::invalid(format!(
                "drape projector insert point ({}, {}): expected finite coordinates",
                insert.x, insert.y
            )));
        }
        Ok(DrapeProjector {
            insert,
            gsd,
            origin,
            frame,
        })
    }

    pub fn frame(&self) -> &TexelFrame {
        &self.frame
    }
    pub fn insert(&self) -> DVec2 {
        self.insert
    }
    pub fn gsd(&self) -> DVec2 {
        self.gsd
    }
    pub fn origin(&self) -> Origin {
        self.origin
    }

    /// Grid coordinates (col, row) of world point `p` (unflipped, before extend).
    #[inline]
    pub fn grid(&self, p: DVec3) -> DVec2 {
        let col = (p.x - self.insert.x) / self.gsd.x;
        let row = match self.origin {
            Origin::UpperLeft => (self.insert.y - p.y) / self.gsd.y,
            Origin::LowerLeft => self.frame.height() as f64 - (p.y - self.insert.y) / self.gsd.y,
        };
        DVec2::new(col, row)
    }

    /// The texel under world point `p`, or `None` off the image where extend is `none`.
    #[inline]
    pub fn texel(&self, p: DVec3) -> Option<Texel> {
        self.frame.nearest(self.grid(p))
    }
}
