//! `Evaluation`: what the maps make of one hit — a hole, or a short weighted list of
//! (material, curve index) the renderer sums, without copying any curve.

use super::registry::MaterialId;

/// The most entries one hit can produce. A map chain that could produce more is refused when
/// the maps are loaded.
pub const MAX_CONTRIBUTIONS: usize = 8;

/// One term of the reflectance at a hit: `weight × curve `curve` of `material`'s family.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contribution {
    pub weight: f64,
    pub material: MaterialId,
    pub curve: u32,
}

/// A fixed-capacity list of contributions whose weights sum to 1 (no allocation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contributions {
    items: [Contribution; MAX_CONTRIBUTIONS],
    len: usize,
}

impl Contributions {
    const EMPTY: Contribution = Contribution {
        weight: 0.0,
        material: MaterialId(0),
        curve: 0,
    };

    fn new() -> Self {
        Contributions {
            items: [Self::EMPTY; MAX_CONTRIBUTIONS],
            len: 0,
        }
    }

    /// The contributions, in the order the map chain produced them.
    #[inline]
    pub fn as_slice(&self) -> &[Contribution] {
        &self.items[..self.len]
    }
}

impl std::ops::Deref for Contributions {
    type Target = [Contribution];
    fn deref(&self) -> &[Contribution] {
        self.as_slice()
    }
}

/// The result of evaluating the maps at a hit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Evaluation {
    /// The surface is not there (a `null` material): the ray continues.
    Hole,
    /// The surface reflects Σ weight · curve; the weights sum to 1.
    Surface(Contributions),
}

impl Evaluation {
    pub fn is_hole(&self) -> bool {
        matches!(self, Evaluation::Hole)
    }
    /// The contributions (empty for a hole).
    pub fn contributions(&self) -> &[Contribution] {
        match self {
            Evaluation::Hole => &[],
            Evaluation::Surface(c) => c.as_slice(),
        }
    }
    /// (material, curve) when the hit has exactly one contribution.
    pub fn single(&self) -> Option<(MaterialId, u32)> {
        match self.contributions() {
            [c] => Some((c.material, c.curve)),
            _ => None,
        }
    }
}

/// Collects contributions and hole weight while a map chain is walked.
///
/// **Partial holes.** A blend can end partly in holes (a `mix` LUT rule between a material and
/// `null`, or a mixed-in material whose own material map cuts a hole there). If the hole weight
/// is more than one half the hit is a hole; otherwise the hole part is dropped and the other
/// weights are scaled back to sum 1.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Accumulator {
    list: Contributions,
    hole: f64,
}

impl Accumulator {
    #[inline]
    pub(crate) fn new() -> Self {
        Accumulator {
            list: Contributions::new(),
            hole: 0.0,
        }
    }

    #[inline]
    pub(crate) fn hole(&mut self, weight: f64) {
        self.hole += weight;
    }

    /// Add a contribution; the same (material, curve) reached twice is merged.
    #[inline]
    pub(crate) fn push(&mut self, weight: f64, material: MaterialId, curve: u32) {
        let l = &mut self.list;
        if let Some(c) = l.items[..l.len]
            .iter_mut()
            .find(|c| c.material == material && c.curve == curve)
        {
            c.weight += weight;
            return;
        }
        // The chain analysis at load time guarantees room; stay safe if it were ever wrong.
        debug_assert!(l.len < MAX_CONTRIBUTIONS, "map chain exceeded its checked capacity");
        if l.len < MAX_CONTRIBUTIONS {
            l.items[l.len] = Contribution {
                weight,
                material,
                curve,
            };
            l.len += 1;
        }
    }

    #[inline]
    pub(crate) fn finish(mut self) -> Evaluation {
        if self.list.len == 0 || self.hole > 0.5 {
            return Evaluation::Hole;
        }
        // Scale to sum 1: drops a minority hole part, and removes the round-off of products.
        let total: f64 = self.list.as_slice().iter().map(|c| c.weight).sum();
        for c in &mut self.list.items[..self.list.len] {
            c.weight /= total;
        }
        Evaluation::Surface(self.list)
    }
}
