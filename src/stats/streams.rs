//! One random stream per synthetic curve (docs/theory.md §2, determinism).
//!
//! Curve `index` of a family drawn with `seed` takes its standard normal draws (eq. 5) from the
//! ChaCha8 generator keyed by `seed` on stream `index`. A curve therefore depends only on
//! (expansion, seed, index): not on the number of curves drawn, on which thread draws it, or on
//! whether it is drawn alone ([`crate::stats::Expansion::curve`]) or with the whole family.
//!
//! ChaCha8 (`rand` 0.10, `chacha` feature) is a named algorithm with a fixed output, unlike
//! `StdRng`, whose algorithm may change between `rand` releases. Normal draws use `rand_distr`'s
//! `StandardNormal` (ziggurat).

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;

/// The key derived from a user seed, shared by all curve streams of one draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct CurveStreams {
    key: [u8; 32],
}

impl CurveStreams {
    /// Derive the ChaCha8 key from a 64-bit seed (rand's documented `seed_from_u64` expansion).
    pub fn new(seed: u64) -> Self {
        CurveStreams {
            key: ChaCha8Rng::seed_from_u64(seed).get_seed(),
        }
    }

    /// The generator of curve `index`: the keyed ChaCha8 on stream `index`, at its start.
    pub fn curve(&self, index: u64) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::from_seed(self.key);
        rng.set_stream(index);
        rng
    }

    /// Fill `z` with independent standard normal draws for curve `index`.
    pub fn standard_normals(&self, index: u64, z: &mut [f64]) {
        let mut rng = self.curve(index);
        for v in z.iter_mut() {
            *v = rng.sample(StandardNormal);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let s = CurveStreams::new(7);
        let (mut a, mut b, mut c) = ([0.0; 8], [0.0; 8], [0.0; 8]);
        s.standard_normals(3, &mut a);
        CurveStreams::new(7).standard_normals(3, &mut b);
        s.standard_normals(4, &mut c);
        assert_eq!(a, b);
        assert_ne!(a, c);
        let mut d = [0.0; 8];
        CurveStreams::new(8).standard_normals(3, &mut d);
        assert_ne!(a, d);
    }
}
