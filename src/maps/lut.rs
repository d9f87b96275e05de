//! `DcLut`: the look-up table of a material map — exact DCs and DC ranges → material or hole,
//! and the rule for DCs the table does not list (docs/theory.md §5; the `mix` weights are eq. 23).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::geometry::MaterialId;

/// What a material map does with a DC its table does not list.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum UnlistedRule {
    /// The material of the nearest listed DC; a DC exactly half-way goes to the lower one
    /// (DIRSIG's "pure", the default).
    #[default]
    Nearest,
    /// The two bracketing listed DCs' materials blended linearly by DC distance: for listed
    /// DCs d₀ < dc < d₁, weight (d₁ − dc)/(d₁ − d₀) for d₀'s material and (dc − d₀)/(d₁ − d₀)
    /// for d₁'s (DIRSIG's "mixed"). Below the lowest or above the highest listed DC there is
    /// only one neighbour, whose material is used alone.
    Mix,
    /// The surface keeps its own material.
    Keep,
    /// An unlisted DC anywhere in the image is a load-time error.
    Error,
}

impl UnlistedRule {
    pub fn name(self) -> &'static str {
        match self {
            UnlistedRule::Nearest => "nearest",
            UnlistedRule::Mix => "mix",
            UnlistedRule::Keep => "keep",
            UnlistedRule::Error => "error",
        }
    }
}

/// What a LUT entry points at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Target {
    /// The `null` material: no surface.
    Hole,
    Material(MaterialId),
}

/// A material map's verdict for one DC.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Assignment {
    /// The surface keeps its own material (and its own other maps).
    Keep,
    /// One target.
    One(Target),
    /// A blend of two targets: `low` with weight 1 − `weight_high`, `high` with `weight_high`
    /// (0 < `weight_high` < 1).
    Mix {
        low: Target,
        high: Target,
        weight_high: f64,
    },
}

impl Assignment {
    /// The targets this assignment can reach.
    pub fn targets(&self) -> impl Iterator<Item = Target> {
        let (a, b) = match *self {
            Assignment::Keep => (None, None),
            Assignment::One(t) => (Some(t), None),
            Assignment::Mix { low, high, .. } => (Some(low), Some(high)),
        };
        a.into_iter().chain(b)
    }
}

/// One table entry: every DC in `low..=high` → `target` (an exact DC has `low == high`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LutEntry {
    pub low: u32,
    pub high: u32,
    pub target: Target,
}

impl LutEntry {
    pub fn exact(dc: u32, target: Target) -> Self {
        LutEntry {
            low: dc,
            high: dc,
            target,
        }
    }
    pub fn range(low: u32, high: u32, target: Target) -> Self {
        LutEntry { low, high, target }
    }
    fn describe(&self) -> String {
        if self.low == self.high {
            format!("dc = {}", self.low)
        } else {
            format!("dc = [{}, {}]", self.low, self.high)
        }
    }
}

/// The checked table: entries sorted by DC, no overlaps, all within the image's bit depth.
#[derive(Debug, Clone, PartialEq)]
pub struct DcLut {
    entries: Vec<LutEntry>,
    rule: UnlistedRule,
}

impl DcLut {
    /// Check and sort `entries` for an image of `bits` bits per sample (8 or 16).
    pub fn new(mut entries: Vec<LutEntry>, rule: UnlistedRule, bits: u32) -> Result<Self> {
        if entries.is_empty() {
            return Err(Error::invalid(
                "the LUT is empty: expected at least one { dc = …, material = … } entry",
            ));
        }
        let max = (1u64 << bits) - 1;
        for e in &entries {
            if e.low > e.high {
                return Err(Error::invalid(format!(
                    "LUT entry {}: a DC range must be [low, high] with low ≤ high",
                    e.describe()
                )));
            }
            if e.high as u64 > max {
                return Err(Error::invalid(format!(
                    "LUT entry {} is outside the {bits}-bit range 0–{max} of the image",
                    e.describe()
                )));
            }
        }
        entries.sort_by_key(|e| e.low);
        for w in entries.windows(2) {
            if w[1].low <= w[0].high {
                return Err(Error::invalid(format!(
                    "LUT entries {} and {} overlap: every DC may be listed once",
                    w[0].describe(),
                    w[1].describe()
                )));
            }
        }
        Ok(DcLut { entries, rule })
    }

    pub fn rule(&self) -> UnlistedRule {
        self.rule
    }
    pub fn entries(&self) -> &[LutEntry] {
        &self.entries
    }

    /// The assignment of `dc`; `None` when `dc` is unlisted and the rule is `error`.
    pub fn resolve(&self, dc: u32) -> Option<Assignment> {
        let i = self.entries.partition_point(|e| e.high < dc);
        if let Some(e) = self.entries.get(i).filter(|e| e.low <= dc) {
            return Some(Assignment::One(e.target));
        }
        // Unlisted: the nearest listed DC below (the high end of entry i − 1) and above (the low
        // end of entry i); at least one exists because the table is not empty.
        let below = i.checked_sub(1).map(|k| self.entries[k]);
        let above = self.entries.get(i).copied();
        let one = |e: LutEntry| Some(Assignment::One(e.target));
        match self.rule {
            UnlistedRule::Keep => Some(Assignment::Keep),
            UnlistedRule::Error => None,
            UnlistedRule::Nearest => match (below, above) {
                (Some(b), Some(a)) if dc - b.high <= a.low - dc => one(b),
                (_, Some(a)) => one(a),
                (Some(b), None) => one(b),
                (None, None) => unreachable!("a DcLut is never empty"),
            },
            UnlistedRule::Mix => match (below, above) {
                (Some(b), Some(a)) if b.target == a.target => one(b),
                (Some(b), Some(a)) => Some(Assignment::Mix {
                    low: b.target,
                    high: a.target,
                    weight_high: (dc - b.high) as f64 / (a.low - b.high) as f64,
                }),
                (Some(e), None) | (None, Some(e)) => one(e),
                (None, None) => unreachable!("a DcLut is never empty"),
            },
        }
    }
}
