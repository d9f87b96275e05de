//! The uniform random choice of docs/theory.md eq. 17 for a textured material without a texture
//! image: a deterministic hash of (seed, material, texel), so every ray that lands in the same
//! texel gets the same curve, on any thread, in any order.
//!
//! Hand-written (a few lines) rather than a keyed ChaCha8 stream per texel: the choice must be a
//! pure function of the texel, and SplitMix64's finaliser is a well-tested bijective mixer
//! (Steele, Lea & Flood, OOPSLA 2014) that costs a few nanoseconds.

use rayon::prelude::*;

/// SplitMix64's increment and output finaliser: a bijection of u64 with full avalanche.
#[inline]
pub fn splitmix64(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A stable 64-bit key of a material name (FNV-1a), so the random pattern of a material does not
/// change when other materials are added to or removed from a scene. The renderer keys texture
/// maps in random mode by this; `mottle select --random --material NAME` uses the same key.
pub fn material_key(name: &str) -> u64 {
    name.bytes().fold(0xCBF2_9CE4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01B3)
    })
}

/// The 64-bit hash of texel (col, row) of material `material_id` under `seed`: each input
/// passes through the mixer in turn, so changing any one of them changes the result
/// unpredictably.
#[inline]
pub fn texel_hash(seed: u64, material_id: u64, col: u64, row: u64) -> u64 {
    texel_hash_in(material_stream(seed, material_id), col, row)
}

/// The first half of [`texel_hash`], which depends on the map alone (seed, then material key):
/// a texture map computes it once and folds only each texel's column and row per hit.
#[inline]
pub fn material_stream(seed: u64, material_id: u64) -> u64 {
    splitmix64(splitmix64(seed) ^ material_id)
}

/// The second half of [`texel_hash`]: column, then row, folded into a [`material_stream`].
#[inline]
pub fn texel_hash_in(stream: u64, col: u64, row: u64) -> u64 {
    splitmix64(splitmix64(stream ^ col) ^ row)
}

/// A 64-bit hash mapped to `0..n` by a multiply-shift, ⌊h · n / 2⁶⁴⌋ (Lemire 2019); its bias is
/// below n / 2⁶⁴, far below anything a scene can show.
#[inline]
pub fn uniform_index(h: u64, n: u32) -> u32 {
    ((h as u128 * n as u128) >> 64) as u32
}

/// The curve (0..n_curves) of texel (col, row) of material `material_id` under `seed`:
/// [`uniform_index`]`(`[`texel_hash`]`(seed, material_id, col, row), n_curves)`.
///
/// Panics when `n_curves` is 0.
#[inline]
pub fn random_curve(seed: u64, material_id: u64, col: u64, row: u64, n_curves: u32) -> u32 {
    assert!(n_curves > 0, "random_curve needs at least one curve");
    uniform_index(texel_hash(seed, material_id, col, row), n_curves)
}

/// The random choice for every texel of a `width × height` map, row-major (rows in parallel).
pub fn random_index_map(
    seed: u64,
    material_id: u64,
    width: usize,
    height: usize,
    n_curves: u32,
) -> Vec<u32> {
    assert!(n_curves > 0, "random_index_map needs at least one curve");
    // The per-map half of the hash once, as a texture map does (see [`material_stream`]); the
    // same values as `random_curve` on every texel.
    let stream = material_stream(seed, material_id);
    let mut index = vec![0u32; width * height];
    index
        .par_chunks_mut(width.max(1))
        .enumerate()
        .for_each(|(row, out)| {
            for (col, o) in out.iter_mut().enumerate() {
                *o = uniform_index(texel_hash_in(stream, col as u64, row as u64), n_curves);
            }
        });
    index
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
    fn the_texel_hash_folds_seed_key_col_row_in_turn() {
        let by_hand = |s, k, c, r| splitmix64(splitmix64(splitmix64(splitmix64(s) ^ k) ^ c) ^ r);
        for (s, k, c, r) in [
            (0, 0, 0, 0),
            (7, material_key("bare"), 3, 5),
            (u64::MAX, 1, 2, 3),
        ] {
            assert_eq!(texel_hash(s, k, c, r), by_hand(s, k, c, r));
            assert_eq!(
                texel_hash_in(material_stream(s, k), c, r),
                by_hand(s, k, c, r)
            );
        }
        // ⌊h · n / 2⁶⁴⌋ at both ends and the middle.
        assert_eq!(uniform_index(0, 10), 0);
        assert_eq!(uniform_index(1 << 63, 10), 5);
        assert_eq!(uniform_index(u64::MAX, 10), 9);
    }

    #[test]
    fn material_key_is_fnv1a() {
        // FNV-1a of the empty string is the offset basis; of "a" the published test vector.
        assert_eq!(material_key(""), 0xCBF2_9CE4_8422_2325);
        assert_eq!(material_key("a"), 0xAF63_DC4C_8601_EC8C);
    }
}
