//! `type = "curve"`: the DC is a direct index into the material's curve family (DIRSIG's
//! CurveMap; docs/theory.md eq. 25) — its configuration, its loading and its evaluation.
//!
//! ```toml
//! [[map]]
//! type = "curve"
//! image = "maps/soil_curves.png"
//! projector = { type = "drape", insert = [0.0, 0.0], gsd = 1.0 }
//! ```

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::chain::MapSetBuilder;
use super::kind::{CurveLevel, LoadContext, MapKind, map_kind_common};
use super::load::{attach_to, categorical, in_map, read_image};
use super::material_map::{check_categorical, dcs};
use crate::error::{Error, Result};
use crate::io::raster::Raster;
use crate::project::{Projector, ProjectorConfig, Sampling, Texel};
use crate::trace::Hit;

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

impl MapKind for CurveMapConfig {
    map_kind_common!("curve map", image);

    /// One map, shared by every material it is attached to (each checks its family's size).
    fn load(&self, cx: &LoadContext<'_>, builder: &mut MapSetBuilder) -> Result<()> {
        let attach = attach_to(&self.attach_to, cx)?;
        categorical(self.sampling, cx.what)?;
        let raster = read_image(&self.image, self.band, cx)?;
        let projector = self
            .projector
            .build_on(&raster)
            .map_err(|e| in_map(cx.what, e))?;
        let map = CurveMap::new(cx.name, &raster, projector)?;
        for m in attach {
            builder.add_curve_level(map.clone(), m)?;
        }
        Ok(())
    }
}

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

    /// The largest DC in the image.
    pub fn max_dc(&self) -> u32 {
        self.max_dc.0
    }
}

impl CurveLevel for CurveMap {
    fn name(&self) -> &str {
        &self.name
    }
    fn label(&self) -> &'static str {
        "curve map"
    }
    fn projector(&self) -> &Projector {
        &self.projector
    }
    /// Every DC must be a curve of the family.
    fn check_family(&self, material: &str, n_curves: usize) -> Result<()> {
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

    #[inline]
    fn curve_at(&self, hit: &Hit) -> Option<u32> {
        let t = self.projector.nearest(hit)?;
        Some(self.index[self.projector.frame().index(t)] as u32)
    }
}
