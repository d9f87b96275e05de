//! `CurveMap`: the DC is a direct index into the material's curve family (DIRSIG's CurveMap;
//! docs/theory.md eq. 25).

use super::material_map::{check_categorical, dcs};
use crate::error::{Error, Result};
use crate::io::raster::Raster;
use crate::project::{Projector, Texel};
use crate::trace::Hit;

/// A curve map: texel DC `d` → curve `d` of the family.
#[derive(Debug, Clone)]
pub struct CurveMap {
    name: String,
    projector: Projector,
    /// Per texel (row-major): the DC.
    index: Vec<u16>,
    /// The largest DC and the first texel holding it (for the family-size check).
    max_dc: (u32, Texel),
}

impl CurveMap {
    /// A curve map of `raster` (one band, 8- or 16-bit).
    pub fn new(name: &str, raster: &Raster, projector: Projector) -> Result<Self> {
        check_categorical(name, "curve map", raster, &projector)?;
        let w = raster.width();
        let mut max_dc = (0, Texel { col: 0, row: 0 });
        let mut index = Vec::with_capacity(w * raster.height());
        for (i, dc) in dcs(raster).enumerate() {
            if dc > max_dc.0 || i == 0 {
                max_dc = (
                    dc,
                    Texel {
                        col: i % w,
                        row: i / w,
                    },
                );
            }
            index.push(dc as u16);
        }
        Ok(CurveMap {
            name: name.to_string(),
            projector,
            index,
            max_dc,
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn projector(&self) -> &Projector {
        &self.projector
    }
    /// The largest DC in the image.
    pub fn max_dc(&self) -> u32 {
        self.max_dc.0
    }

    /// Check that every DC is a curve of a family of `n_curves` curves (of `material`).
    pub fn check_family(&self, material: &str, n_curves: usize) -> Result<()> {
        let (dc, t) = self.max_dc;
        if dc as usize >= n_curves {
            return Err(Error::invalid(format!(
                "curve map '{}': DC {dc} at texel (col {}, row {}) is not a curve of material \
                 '{material}', whose family has {n_curves} curves (indices 0–{})",
                self.name,
                t.col,
                t.row,
                n_curves - 1
            )));
        }
        Ok(())
    }

    /// The curve index at a hit; `None` off the image where extend is `none`.
    #[inline]
    pub fn curve_at(&self, hit: &Hit) -> Option<u32> {
        let t = self.projector.nearest(hit)?;
        Some(self.index[self.projector.frame().index(t)] as u32)
    }
}
