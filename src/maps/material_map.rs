//! `type = "material"`: a classification image whose DCs pick the material of the surface
//! through a look-up table (docs/theory.md §5) — its configuration, its loading and its
//! evaluation.
//!
//! ```toml
//! [[map]]
//! type = "material"
//! name = "landcover"
//! image = "maps/bahamas_classes.png"
//! projector = { type = "drape", insert = [0.0, 7680.0], gsd = 30.0 }
//! unlisted = "nearest"
//! lut = [
//!   { dc = 0, material = "water" },
//!   { dc = [80, 90], material = "vegetation" },
//!   { dc = 255, material = "null" },
//! ]
//! ```

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::chain::MapSetBuilder;
use super::kind::{Choice, LoadContext, MapKind, MaterialLevel, Outcome, map_kind_common};
use super::load::{attach_to, categorical, in_map, read_image};
use super::lut::{Assignment, DcLut, LutEntry, Target, UnlistedRule};
use crate::error::{Error, Result};
use crate::io::raster::{Raster, Samples};
use crate::project::{Extend, Projector, ProjectorConfig, Sampling, Texel};
use crate::trace::Hit;

/// `type = "material"`: DC → material through a look-up table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialMapConfig {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The materials whose surfaces the map applies to.
    pub attach_to: Vec<String>,
    /// An 8- or 16-bit classification image.
    pub image: PathBuf,
    /// 1-based band of a multi-band image (required when it has several).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band: Option<usize>,
    pub projector: ProjectorConfig,
    /// Only `nearest` is allowed (DCs are labels).
    #[serde(default)]
    pub sampling: Sampling,
    /// What an unlisted DC does: `nearest` (default), `mix`, `keep` or `error`.
    #[serde(default)]
    pub unlisted: UnlistedRule,
    pub lut: Vec<LutEntryConfig>,
}

/// One LUT entry: an exact DC or an inclusive range, and a material name (`"null"`: a hole).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LutEntryConfig {
    pub dc: DcSpec,
    pub material: String,
}

/// `dc = 12` or `dc = [10, 19]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(
    untagged,
    expecting = "a DC (an integer ≥ 0) or a DC range [low, high]"
)]
pub enum DcSpec {
    One(i64),
    Range([i64; 2]),
}

impl DcSpec {
    /// The inclusive range `(low, high)`.
    fn range(self) -> (i64, i64) {
        match self {
            DcSpec::One(d) => (d, d),
            DcSpec::Range([a, b]) => (a, b),
        }
    }
    /// As written: `12` or `[10, 19]`.
    fn describe(self) -> String {
        match self {
            DcSpec::One(d) => d.to_string(),
            DcSpec::Range([a, b]) => format!("[{a}, {b}]"),
        }
    }
}

impl MapKind for MaterialMapConfig {
    map_kind_common!("material map", image);

    fn load(&self, cx: &LoadContext<'_>, builder: &mut MapSetBuilder) -> Result<()> {
        let what = cx.what;
        let attach = attach_to(&self.attach_to, cx)?;
        categorical(self.sampling, what)?;
        let raster = read_image(&self.image, self.band, cx)?;
        let projector = self
            .projector
            .build_on(&raster)
            .map_err(|e| in_map(what, e))?;
        let bits = raster.bit_depth().ok_or_else(|| {
            Error::invalid(format!(
                "{what}: {} holds float samples: a material map needs integer DCs (an 8- or \
                 16-bit image)",
                raster.source().display()
            ))
        })?;
        let mut entries = Vec::with_capacity(self.lut.len());
        for e in &self.lut {
            let (low, high) = e.dc.range();
            let entry_what = format!("{what}: LUT entry dc = {}", e.dc.describe());
            let dc = |v: i64| {
                u32::try_from(v).map_err(|_| {
                    Error::invalid(format!(
                        "{entry_what}: DC {v} is outside the {bits}-bit range 0–{} of {}",
                        (1u64 << bits) - 1,
                        raster.source().display()
                    ))
                })
            };
            let target = match cx.registry.resolve(&e.material, &entry_what)? {
                None => Target::Hole,
                Some(m) => Target::Material(m),
            };
            entries.push(LutEntry::range(dc(low)?, dc(high)?, target));
        }
        let lut = DcLut::new(entries, self.unlisted, bits)
            .map_err(|e| in_map(&format!("{what} ({})", raster.source().display()), e))?;
        let map = MaterialMap::new(cx.name, &raster, projector, &lut)?;
        builder.add_material_level(map, &attach)
    }

    fn can_cut_holes(&self) -> bool {
        self.lut.iter().any(|e| e.material == super::NULL_MATERIAL)
    }
    fn assigns(&self, material: &str) -> bool {
        self.lut.iter().any(|e| e.material == material)
    }
    /// Only when no LUT entry names the material itself, unlisted DCs do not keep it, and no
    /// point is off the image under `extend = "none"`.
    fn replaces_everywhere(&self, material: &str) -> std::result::Result<(), String> {
        let (x, y) = self.projector.extends();
        if self.assigns(material)
            || self.unlisted == UnlistedRule::Keep
            || x == Some(Extend::None)
            || y == Some(Extend::None)
        {
            return Err(format!(
                "its material map '{}' can leave it in place (a LUT entry naming it, unlisted = \
                 \"keep\" or extend = \"none\"), and it has no curves to show there",
                self.name.as_deref().unwrap_or("?")
            ));
        }
        Ok(())
    }
}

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

impl MaterialLevel for MaterialMap {
    fn name(&self) -> &str {
        &self.name
    }
    fn label(&self) -> &'static str {
        "material map"
    }
    fn projector(&self) -> &Projector {
        &self.projector
    }
    #[inline]
    fn choose(&self, hit: &Hit) -> Choice {
        Choice::Assign(self.assign(hit))
    }
    fn outcomes(&self) -> Vec<Outcome> {
        self.outcomes
            .iter()
            .map(|a| Outcome {
                targets: a.targets().collect(),
                keeps: false,
            })
            .collect()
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
