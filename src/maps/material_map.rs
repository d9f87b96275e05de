//! `MaterialMap`: a classification image whose DCs pick the material of the surface (docs/theory.md
//! §5).

use super::lut::{Assignment, DcLut};
use crate::error::{Error, Result};
use crate::io::raster::{Raster, Samples};
use crate::project::{Projector, Texel};
use crate::trace::Hit;

/// A material map: image DC → [`DcLut`] → material, hole, blend or "keep".
///
/// The image is resolved through the table once, when the map is built: every texel stores the
/// index of its DC's [`Assignment`], so a hit costs one projection and two array reads.
#[derive(Debug, Clone)]
pub struct MaterialMap {
    name: String,
    projector: Projector,
    /// Per texel (row-major): index into `outcomes`.
    texel_outcome: Vec<u16>,
    /// The assignment of every distinct DC that occurs in the image.
    outcomes: Vec<Assignment>,
}

impl MaterialMap {
    /// Resolve `raster` (one band, 8- or 16-bit) through `lut`. `projector` must be bound to the
    /// raster's size. With the rule `error`, a DC missing from the table is reported here, with
    /// the first texel that holds it.
    pub fn new(name: &str, raster: &Raster, projector: Projector, lut: &DcLut) -> Result<Self> {
        check_categorical(name, "material map", raster, &projector)?;
        let mut id_of_dc: Vec<Option<u16>> = vec![None; 1 << raster.bit_depth().unwrap_or(8)];
        let mut outcomes = Vec::new();
        let mut texel_outcome = Vec::with_capacity(raster.width() * raster.height());
        for (i, dc) in dcs(raster).enumerate() {
            let slot = &mut id_of_dc[dc as usize];
            let id = match *slot {
                Some(id) => id,
                None => {
                    let a = lut.resolve(dc).ok_or_else(|| {
                        let listed: Vec<String> = lut
                            .entries()
                            .iter()
                            .map(|e| match e.low == e.high {
                                true => e.low.to_string(),
                                false => format!("{}–{}", e.low, e.high),
                            })
                            .collect();
                        Error::invalid(format!(
                            "material map '{name}': DC {dc} at texel (col {}, row {}) of {} is \
                             not in the LUT (listed: {}) and unlisted = \"error\": add it, or \
                             choose unlisted = nearest, mix or keep",
                            i % raster.width(),
                            i / raster.width(),
                            raster.source().display(),
                            listed.join(", ")
                        ))
                    })?;
                    let id = outcomes.len() as u16; // ≤ 65 536 distinct DCs: fits
                    outcomes.push(a);
                    *slot = Some(id);
                    id
                }
            };
            texel_outcome.push(id);
        }
        Ok(MaterialMap {
            name: name.to_string(),
            projector,
            texel_outcome,
            outcomes,
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn projector(&self) -> &Projector {
        &self.projector
    }
    /// Every assignment that some texel of the image makes (for the chain checks).
    pub fn outcomes(&self) -> &[Assignment] {
        &self.outcomes
    }

    /// The assignment at a hit; [`Assignment::Keep`] off the image where extend is `none`.
    #[inline]
    pub fn assign(&self, hit: &Hit) -> Assignment {
        match self.projector.nearest(hit) {
            Some(t) => self.assign_texel(t),
            None => Assignment::Keep,
        }
    }

    /// The assignment of one image texel.
    #[inline]
    pub fn assign_texel(&self, t: Texel) -> Assignment {
        let i = self.projector.frame().index(t);
        self.outcomes[self.texel_outcome[i] as usize]
    }
}

/// The checks every categorical (integer-valued) map makes on its image.
pub(crate) fn check_categorical(
    name: &str,
    kind: &str,
    raster: &Raster,
    projector: &Projector,
) -> Result<()> {
    if raster.bands() != 1 {
        return Err(Error::invalid(format!(
            "{kind} '{name}': {} has {} bands: a {kind} reads one band (set band = k, 1-based)",
            raster.source().display(),
            raster.bands()
        )));
    }
    if raster.bit_depth().is_none() {
        return Err(Error::invalid(format!(
            "{kind} '{name}': {} holds float samples: a {kind} needs integer DCs (an 8- or \
             16-bit image)",
            raster.source().display()
        )));
    }
    let f = projector.frame();
    if (f.width(), f.height()) != (raster.width(), raster.height()) {
        return Err(Error::invalid(format!(
            "{kind} '{name}': projector is bound to {}×{} texels but {} is {}×{}",
            f.width(),
            f.height(),
            raster.source().display(),
            raster.width(),
            raster.height()
        )));
    }
    Ok(())
}

/// The DCs of an integer single-band raster, row-major.
pub(crate) fn dcs(raster: &Raster) -> Box<dyn Iterator<Item = u32> + '_> {
    match raster.samples() {
        Samples::U8(v) => Box::new(v.iter().map(|&d| d as u32)),
        Samples::U16(v) => Box::new(v.iter().map(|&d| d as u32)),
        Samples::F32(_) => Box::new(std::iter::empty()),
    }
}
