//! `Extend`: what one image axis does beyond the image edge (docs/theory.md eq. 21).

use serde::{Deserialize, Serialize};

/// The rule for texel indices outside `0..n` on one axis.
///
/// With `n` texels on the axis and an integer texel index `k` of the unbounded grid:
///
/// | rule     | index used                                           | period |
/// |----------|------------------------------------------------------|--------|
/// | `repeat` | `k mod n` (Euclidean: −1 → n − 1)                    | n      |
/// | `mirror` | `m = k mod 2n`; `m` if `m < n`, else `2n − 1 − m`     | 2n     |
/// | `clamp`  | `k` clamped to `0..=n−1`                             | –      |
/// | `none`   | no texel: the surface keeps its unmapped property    | –      |
///
/// `mirror` repeats the edge texel once (…, 1, 0, 0, 1, …, n−1, n−1, n−2, …), so the mapped
/// pattern is continuous across every image edge.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Extend {
    /// Tile the image (the seed's behaviour, and the default).
    #[default]
    Repeat,
    /// Tile with every other copy mirrored.
    Mirror,
    /// Continue the edge texel.
    Clamp,
    /// Nothing beyond the image: the map does not apply there.
    None,
}

impl Extend {
    /// The image index (in `0..n`) that grid index `k` reads, or `None` off the image with
    /// [`Extend::None`]. `n` must be at least 1.
    #[inline]
    pub fn apply(self, k: i64, n: usize) -> Option<usize> {
        // Inside the image (the common case): one unsigned compare covers k < 0 too.
        if (k as u64) < n as u64 {
            return Some(k as usize);
        }
        self.beyond(k, n as i64)
    }

    /// [`Extend::apply`] for an index off the image.
    #[inline]
    fn beyond(self, k: i64, n: i64) -> Option<usize> {
        match self {
            Extend::Repeat => Some(euclid_mod(k, n) as usize),
            Extend::Mirror => {
                let m = euclid_mod(k, 2 * n);
                Some(if m < n { m } else { 2 * n - 1 - m } as usize)
            }
            Extend::Clamp => Some(k.clamp(0, n - 1) as usize),
            Extend::None => None,
        }
    }

    /// The name used in configuration files.
    pub fn name(self) -> &'static str {
        match self {
            Extend::Repeat => "repeat",
            Extend::Mirror => "mirror",
            Extend::Clamp => "clamp",
            Extend::None => "none",
        }
    }
}

/// `k mod n`, Euclidean (in `0..n` for negative `k` too), for `n ≥ 1`.
///
/// Image sizes are very often powers of two (textures of 512 or 1024 texels), and then the
/// Euclidean remainder is the low bits of `k` in two's complement: `k & (n − 1)` (−1 → n − 1).
/// That costs one AND instead of a 64-bit integer division, which a drape tiling a small texture
/// over a large scene pays on almost every hit; other sizes take `rem_euclid`.
#[inline]
fn euclid_mod(k: i64, n: i64) -> i64 {
    if n & (n - 1) == 0 {
        k & (n - 1)
    } else {
        k.rem_euclid(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_rule_on_a_three_texel_axis() {
        let ks = -7..=7i64;
        let got = |e: Extend| ks.clone().map(|k| e.apply(k, 3)).collect::<Vec<_>>();
        let s = |v: &[usize]| v.iter().map(|&i| Some(i)).collect::<Vec<_>>();
        assert_eq!(
            got(Extend::Repeat),
            s(&[2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1, 2, 0, 1])
        );
        assert_eq!(
            got(Extend::Mirror),
            s(&[0, 0, 1, 2, 2, 1, 0, 0, 1, 2, 2, 1, 0, 0, 1])
        );
        assert_eq!(
            got(Extend::Clamp),
            s(&[0, 0, 0, 0, 0, 0, 0, 0, 1, 2, 2, 2, 2, 2, 2])
        );
        let none = got(Extend::None);
        assert_eq!(none[7..10], [Some(0), Some(1), Some(2)]);
        assert!(none[..7].iter().chain(&none[10..]).all(Option::is_none));
    }

    #[test]
    fn power_of_two_sizes_take_the_same_texels_as_other_sizes_would() {
        // The mask fast path against the definition, on both sides of zero and far away.
        for n in [1i64, 2, 4, 8, 512, 1024] {
            for k in (-3000..3000).chain([i64::MIN, i64::MIN + 1, i64::MAX, -(1 << 40) - 3]) {
                assert_eq!(euclid_mod(k, n), k.rem_euclid(n), "k = {k}, n = {n}");
            }
        }
    }

    #[test]
    fn extreme_indices_do_not_overflow() {
        for e in [Extend::Repeat, Extend::Mirror, Extend::Clamp] {
            for k in [i64::MIN, i64::MAX] {
                assert!(e.apply(k, 5).unwrap() < 5);
            }
        }
    }
}
