//! `DrapeProjector`: the vertical (tiling) projection of docs/theory.md eq. 18.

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
/// z is ignored. The quotients are IEEE divisions in `f64`, so a point whose offset from the
/// insert point is an exact multiple of the gsd — integer UTM metres with gsd 30, or binary
/// fractions such as 0.25 — lands exactly on the texel border and goes to the texel right-below
/// it ([`TexelFrame`]'s rule). With a decimal gsd like 0.1, which `f64` cannot hold exactly, the
/// border is where the rounded quotient reaches the integer.
///
/// When both gsd values are powers of two (0.25, 0.5, 1, 2 … — common for textures), the
/// division is done as a multiplication by 1/gsd, which is then exact and gives the same bits;
/// that is decided once, when the projector is built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DrapeProjector {
    insert: DVec2,
    gsd: DVec2,
    origin: Origin,
    frame: TexelFrame,
    /// (1/gsd_x, 1/gsd_y) when both are exact (see [`exact_reciprocal`]), for the multiplication
    /// that replaces the division; `None` otherwise.
    inv_gsd: Option<DVec2>,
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
        let inv_gsd = exact_reciprocal(gsd.x)
            .zip(exact_reciprocal(gsd.y))
            .map(|(x, y)| DVec2::new(x, y));
        Ok(DrapeProjector {
            insert,
            gsd,
            origin,
            frame,
            inv_gsd,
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
    ///
    /// For `lower-left`, H − (y − y₀)/gsd_y is computed as H + (y₀ − y)/gsd_y, which is bit for
    /// bit the same number (IEEE subtraction and division are exact under negation:
    /// y₀ − y = −(y − y₀), and so is the quotient); so both origins share one offset vector.
    #[inline(always)]
    pub fn grid(&self, p: DVec3) -> DVec2 {
        let offset = DVec2::new(p.x - self.insert.x, self.insert.y - p.y);
        let q = match self.inv_gsd {
            Some(inv) => offset * inv, // = offset / gsd exactly: gsd is a power of two
            None => offset / self.gsd,
        };
        match self.origin {
            Origin::UpperLeft => q,
            Origin::LowerLeft => DVec2::new(q.x, self.frame.height() as f64 + q.y),
        }
    }

    /// The texel under world point `p`, or `None` off the image where extend is `none`.
    #[inline(always)]
    pub fn texel(&self, p: DVec3) -> Option<Texel> {
        self.frame.nearest(self.grid(p))
    }
}

/// 1/g when multiplying by it is the same as dividing by `g` for every dividend: when g is a
/// power of two whose reciprocal is a normal number (then d · (1/g) and d / g are the same real
/// number, d scaled by a power of two, and IEEE arithmetic rounds it the same way, subnormal
/// and infinite results included). `None` for any other `g`.
fn exact_reciprocal(g: f64) -> Option<f64> {
    let r = 1.0 / g;
    let mantissa = |v: f64| v.to_bits() & ((1u64 << 52) - 1);
    (g.is_normal() && r.is_normal() && mantissa(g) == 0 && mantissa(r) == 0).then_some(r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::select::splitmix64;

    #[test]
    fn exact_reciprocals_only_for_powers_of_two() {
        for g in [1.0, 0.5, 0.25, 2.0, 1024.0, 2f64.powi(-30), 2f64.powi(1022)] {
            assert_eq!(exact_reciprocal(g), Some(1.0 / g), "{g}");
        }
        // 2¹⁰²³'s reciprocal is subnormal; the smallest subnormal's is infinite.
        for g in [30.0, 0.1, 3.0, 0.75, 2f64.powi(1023), f64::from_bits(1)] {
            assert_eq!(exact_reciprocal(g), None, "{g}");
        }
    }

    #[test]
    fn power_of_two_gsd_projects_exactly_as_the_divisions() {
        let frame = TexelFrame::new(7, 5);
        for (gsd, origin) in [
            (0.5, Origin::UpperLeft),
            (0.25, Origin::LowerLeft),
            (4.0, Origin::UpperLeft),
        ] {
            let insert = DVec2::new(500_000.0, 4_200_000.0);
            let d = DrapeProjector::new(insert, DVec2::new(gsd, 1.0), origin, frame).unwrap();
            assert!(d.inv_gsd.is_some());
            for i in 0..20_000u64 {
                let h = splitmix64(i);
                // Offsets on texel borders (multiples of the gsd) and anywhere, ± a few km.
                let on_border = |k: u64| (k % 20_000) as f64 * gsd - 5000.0;
                let anywhere = |k: u64| (k as f64 / u64::MAX as f64 - 0.5) * 1e4;
                let (dx, dy) = match i % 3 {
                    0 => (on_border(h), on_border(h >> 32)),
                    _ => (anywhere(h), anywhere(splitmix64(h))),
                };
                let p = DVec3::new(insert.x + dx, insert.y + dy, 0.0);
                let want_col = (p.x - insert.x) / gsd;
                let want_row = match origin {
                    Origin::UpperLeft => (insert.y - p.y) / 1.0,
                    Origin::LowerLeft => 5.0 - (p.y - insert.y) / 1.0,
                };
                let got = d.grid(p);
                assert_eq!(got.x.to_bits(), want_col.to_bits(), "{p}");
                assert_eq!(got.y.to_bits(), want_row.to_bits(), "{p}");
            }
        }
    }
}
