//! `Evaluation`: what the maps make of one hit — a hole, or a short weighted list of
//! (material, curve index) the renderer sums, without copying any curve.

use crate::geometry::MaterialId;

/// The most entries one hit can produce. A map chain that could produce more is refused when
/// the maps are loaded.
pub const MAX_CONTRIBUTIONS: usize = 8;

/// One term of the reflectance at a hit: `weight` × curve `curve` of `material`'s family, or,
/// where the material carries a reflectance image map (`image` ≥ 1), `weight` × the spectrum of
/// texel `curve` (row-major index) of that map, [`MapSet::spectrum`](super::MapSet::spectrum).
///
/// The weight is `f32` (the weights of one hit sum to 1 within f32 rounding, ~1e-7) so that a
/// whole [`Evaluation`] stays within 128 bytes and is returned in registers-and-stack moves
/// rather than a `memcpy` call, which measurably mattered at ~25 ns per hit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contribution {
    pub weight: f32,
    pub material: MaterialId,
    /// 0: `curve` is a curve of the material's family; k ≥ 1: `curve` is a texel of the
    /// scene's spectrum-level map k − 1. (It sits in what was padding: the size is unchanged.)
    pub image: u16,
    pub curve: u32,
}

impl Contribution {
    /// The spectrum-level map the contribution reads a texel of, if any.
    #[inline]
    pub fn image_map(&self) -> Option<usize> {
        (self.image > 0).then(|| self.image as usize - 1)
    }
}

/// The result of evaluating the maps at a hit: a hole (the surface is not there — a `null`
/// material — and the ray continues), or up to [`MAX_CONTRIBUTIONS`] contributions whose weights
/// sum to 1. A fixed-capacity value: building and returning it allocates nothing.
///
/// **Partial holes.** A blend can end partly in holes (a `mix` LUT rule between a material and
/// `null`, or a mixed-in material whose own material map cuts a hole there). If the hole weight
/// is more than one half the hit is a hole; otherwise the hole part is dropped and the other
/// weights are scaled back to sum 1.
#[derive(Clone, Copy)]
pub struct Evaluation {
    items: [Contribution; MAX_CONTRIBUTIONS],
    len: u8,
    /// Weight that ended in holes while the chain was walked.
    hole: f32,
}

// The size the layout above is chosen for (see `Contribution`).
const _: () = assert!(std::mem::size_of::<Evaluation>() <= 128);

/// Two evaluations are equal when their contributions are (all holes are equal).
impl PartialEq for Evaluation {
    fn eq(&self, other: &Self) -> bool {
        self.contributions() == other.contributions()
    }
}

impl std::fmt::Debug for Evaluation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.is_hole() {
            f.write_str("Hole")
        } else {
            f.debug_list().entries(self.contributions()).finish()
        }
    }
}

impl Evaluation {
    const EMPTY: Contribution = Contribution {
        weight: 0.0,
        material: MaterialId(0),
        image: 0,
        curve: 0,
    };

    /// Whether the hit is a hole (then there are no contributions).
    #[inline]
    pub fn is_hole(&self) -> bool {
        self.len == 0
    }

    /// The contributions in the order the map chain produced them (empty for a hole).
    #[inline]
    pub fn contributions(&self) -> &[Contribution] {
        &self.items[..self.len as usize]
    }

    /// (material, curve) when the hit has exactly one contribution.
    #[inline]
    pub fn single(&self) -> Option<(MaterialId, u32)> {
        match self.contributions() {
            [c] => Some((c.material, c.curve)),
            _ => None,
        }
    }

    /// The largest contribution (the first of equal ones); `None` for a hole.
    #[inline]
    pub fn largest(&self) -> Option<&Contribution> {
        let mut best: Option<&Contribution> = None;
        for c in self.contributions() {
            if best.is_none_or(|b| c.weight > b.weight) {
                best = Some(c);
            }
        }
        best
    }

    /// A hole: the surface is not there.
    pub(crate) const HOLE: Evaluation = Evaluation {
        items: [Self::EMPTY; MAX_CONTRIBUTIONS],
        len: 0,
        hole: 0.0,
    };

    /// The whole hit is curve `curve` of `material` (what [`Evaluation::start`], one
    /// [`Evaluation::push`] of weight 1 and [`Evaluation::finish`] give, built in one step).
    #[inline]
    pub(crate) fn one(material: MaterialId, curve: u32) -> Self {
        let mut e = Self::HOLE;
        e.items[0] = Contribution {
            weight: 1.0,
            material,
            image: 0,
            curve,
        };
        e.len = 1;
        e
    }

    /// An empty evaluation to accumulate into.
    #[inline]
    pub(crate) fn start() -> Self {
        Self::HOLE
    }

    #[inline]
    pub(crate) fn add_hole(&mut self, weight: f64) {
        self.hole += weight as f32;
    }

    /// Add a contribution; the same (material, curve) reached twice is merged.
    #[inline]
    pub(crate) fn push(&mut self, weight: f64, material: MaterialId, curve: u32) {
        self.push_from(weight, material, 0, curve);
    }

    /// Add a contribution of `curve` from `image` (see [`Contribution::image`]); the same
    /// (material, image, curve) reached twice is merged.
    #[inline]
    pub(crate) fn push_from(&mut self, weight: f64, material: MaterialId, image: u16, curve: u32) {
        let weight = weight as f32;
        let len = self.len as usize;
        if let Some(c) = self.items[..len]
            .iter_mut()
            .find(|c| c.material == material && c.image == image && c.curve == curve)
        {
            c.weight += weight;
            return;
        }
        // The chain analysis at load time guarantees room; stay safe if it were ever wrong.
        debug_assert!(
            len < MAX_CONTRIBUTIONS,
            "map chain exceeded its checked capacity"
        );
        if len < MAX_CONTRIBUTIONS {
            self.items[len] = Contribution {
                weight,
                material,
                image,
                curve,
            };
            self.len += 1;
        }
    }

    /// Apply the partial-hole rule and scale the weights to sum 1.
    #[inline]
    pub(crate) fn finish(&mut self) {
        if self.len == 1 && self.hole <= 0.5 {
            self.items[0].weight = 1.0; // the common case: one material, one curve
        } else if self.hole > 0.5 {
            self.len = 0;
        } else {
            // Drops a minority hole part, and removes the round-off of weight products.
            let total: f32 = self.contributions().iter().map(|c| c.weight).sum();
            for c in &mut self.items[..self.len as usize] {
                c.weight /= total;
            }
        }
        self.hole = 0.0;
    }
}
