//! The uniform random curve choice keyed by texel (SPEC §2, last paragraph): a deterministic
//! hash of (seed, material, texel), so every ray that lands in one texel gets the same curve, on
//! any number of threads.
//!
//! Shared by the random mode of [`super::TextureMap`] and, for a texture-less selection, the
//! `select` command: both call [`random_curve`].

/// SplitMix64's output function (Steele, Lea & Flood 2014): a bijective 64-bit mixer with full
/// avalanche. Written out here because it is six lines and its constants are the standard ones.
#[inline]
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A stable 64-bit key of a material name (FNV-1a), so the random pattern of a material does not
/// change when other materials are added to or removed from a scene.
pub fn material_key(name: &str) -> u64 {
    name.bytes().fold(0xCBF2_9CE4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01B3)
    })
}

/// The hash of (seed, material key, col, row): SplitMix64 applied after folding in each part.
#[inline]
pub fn texel_hash(seed: u64, material: u64, col: u64, row: u64) -> u64 {
    let h = splitmix64(seed);
    let h = splitmix64(h ^ material);
    let h = splitmix64(h ^ col);
    splitmix64(h ^ row)
}

/// Map a 64-bit hash onto `0..n` by the multiply-shift `⌊hash · n / 2⁶⁴⌋` (Lemire), which is
/// uniform up to a bias below n/2⁶⁴ and needs no division.
#[inline]
pub fn uniform_index(hash: u64, n: u32) -> u32 {
    ((hash as u128 * n as u128) >> 64) as u32
}

/// The curve (in `0..n_curves`) of texel (col, row) of a material in random mode.
#[inline]
pub fn random_curve(seed: u64, material: u64, col: u64, row: u64, n_curves: u32) -> u32 {
    uniform_index(texel_hash(seed, material, col, row), n_curves)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_matches_the_reference_sequence() {
        // Reference: the first outputs of the SplitMix64 generator seeded with 0 (state advanced
        // by the golden gamma before each output), as in Vigna's splitmix64.c.
        assert_eq!(splitmix64(0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(splitmix64(0x9E37_79B9_7F4A_7C15), 0x6E78_9E6A_A1B9_65F4);
    }

    #[test]
    fn uniform_index_covers_the_range_ends() {
        assert_eq!(uniform_index(0, 43), 0);
        assert_eq!(uniform_index(u64::MAX, 43), 42);
        assert_eq!(uniform_index(1 << 63, 2), 1);
    }
}
