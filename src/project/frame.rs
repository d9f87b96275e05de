//! `TexelFrame`: a map image of W × H texels with its flips and per-axis extends, and the rule
//! that turns continuous grid coordinates into a texel (docs/theory.md eqs. 20–21).
//!
//! # Grid coordinates and the border rule
//!
//! A projector turns a hit into *grid coordinates* (c, r): texel (i, j) of the unflipped,
//! unbounded grid covers `i ≤ c < i + 1`, `j ≤ r < j + 1`. Intervals are half open, so **a point
//! exactly on a border between two texels belongs to the texel on its right (larger column) and
//! below it (larger row)**, and a point on a corner to the texel right-below it; the grid index is
//! simply `floor(c)`, `floor(r)`. For the drape projector "right" is +x and "below" is −y (for
//! either origin); for the UV projector right is +u and below is −v.
//!
//! Then, per axis, the [`Extend`] rule brings the grid index into the image (or gives up with
//! `none`), and `flip_x`/`flip_y` mirror the image itself: image column `W − 1 − i` instead of `i`.
//! Extend and flip commute, so their order does not matter.

use glam::DVec2;

use super::extend::Extend;

/// One texel of an image: column from the left, row from the top.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Texel {
    pub col: usize,
    pub row: usize,
}

/// The size of a map image and its edge and flip rules.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TexelFrame {
    width: usize,
    height: usize,
    pub flip_x: bool,
    pub flip_y: bool,
    pub extend_x: Extend,
    pub extend_y: Extend,
}

impl TexelFrame {
    /// A `width × height` frame with default rules (no flips, repeat on both axes).
    /// Both sizes must be at least 1 (checked by the [`crate::io::raster::Raster`] they come from);
    /// zero is treated as one.
    pub fn new(width: usize, height: usize) -> Self {
        TexelFrame {
            width: width.max(1),
            height: height.max(1),
            flip_x: false,
            flip_y: false,
            extend_x: Extend::Repeat,
            extend_y: Extend::Repeat,
        }
    }

    /// The same frame with flips.
    pub fn with_flips(mut self, flip_x: bool, flip_y: bool) -> Self {
        self.flip_x = flip_x;
        self.flip_y = flip_y;
        self
    }

    /// The same frame with per-axis extend rules.
    pub fn with_extend(mut self, extend_x: Extend, extend_y: Extend) -> Self {
        self.extend_x = extend_x;
        self.extend_y = extend_y;
        self
    }

    #[inline]
    pub fn width(&self) -> usize {
        self.width
    }
    #[inline]
    pub fn height(&self) -> usize {
        self.height
    }

    /// Row-major index of a texel (`row · W + col`).
    #[inline]
    pub fn index(&self, t: Texel) -> usize {
        t.row * self.width + t.col
    }

    /// The texel that contains grid point `g` (the border rule above), or `None` when `g` is off
    /// the image on an axis whose extend is `none` (or is not finite).
    ///
    /// Always inlined: a hit through a material map and a texture map calls it twice, and as a
    /// call it cost a quarter of a map evaluation (moving `Option<Texel>` through memory).
    #[inline(always)]
    pub fn nearest(&self, g: DVec2) -> Option<Texel> {
        // Within 2⁵¹ texels of the origin (every real scene) the floor needs no saturation;
        // the comparison is false for NaN and ±∞ as well, which go the general way.
        if g.x.abs() < SMALL_FLOOR_LIMIT && g.y.abs() < SMALL_FLOOR_LIMIT {
            return self.texel(floor_small(g.x), floor_small(g.y));
        }
        self.nearest_far(g)
    }

    /// The texel (i, j) = (⌊c⌋, ⌊r⌋) of the unbounded, unflipped grid that contains grid point
    /// `g` — before the extend and flip rules, which [`TexelFrame::texel`] then applies (so a
    /// caller can step to its neighbours, i ± 1 and j ± 1); `None` when `g` is not finite.
    #[inline(always)]
    pub fn grid_texel(g: DVec2) -> Option<(i64, i64)> {
        if g.x.abs() < SMALL_FLOOR_LIMIT && g.y.abs() < SMALL_FLOOR_LIMIT {
            return Some((floor_small(g.x), floor_small(g.y)));
        }
        g.is_finite().then(|| (floor_i64(g.x), floor_i64(g.y)))
    }

    /// [`TexelFrame::nearest`] for a grid point far from the origin or not finite.
    #[inline(never)]
    fn nearest_far(&self, g: DVec2) -> Option<Texel> {
        if !g.is_finite() {
            return None;
        }
        self.texel(floor_i64(g.x), floor_i64(g.y))
    }

    /// The image texel read by grid texel (`i`, `j`) after extend and flip.
    #[inline(always)]
    pub fn texel(&self, i: i64, j: i64) -> Option<Texel> {
        let col = self.extend_x.apply(i, self.width)?;
        let row = self.extend_y.apply(j, self.height)?;
        Some(self.flip(col, row))
    }

    #[inline]
    fn flip(&self, col: usize, row: usize) -> Texel {
        Texel {
            col: if self.flip_x {
                self.width - 1 - col
            } else {
                col
            },
            row: if self.flip_y {
                self.height - 1 - row
            } else {
                row
            },
        }
    }
}

/// ⌊x⌋ as an integer (saturating far beyond ±2⁶³).
///
/// Hand-written because `f64::floor` is a call into libm on the x86-64 baseline target (which
/// has no SSE4.1 `roundsd`), and that call was a fifth of the cost of a whole map evaluation.
/// Truncation toward zero, then one step down for negative non-integers, is exact for every
/// finite `x` with |x| < 2⁶³.
#[inline]
pub(crate) fn floor_i64(x: f64) -> i64 {
    let t = x as i64;
    if (t as f64) > x {
        t.saturating_sub(1)
    } else {
        t
    }
}

/// |x| below which [`floor_small`] is exact.
const SMALL_FLOOR_LIMIT: f64 = (1u64 << 51) as f64;

/// ⌊x⌋ for |x| < 2⁵¹, without the saturation checks of a float → integer cast.
///
/// Adding M = 1.5 · 2⁵² moves x into [2⁵², 2⁵³), where consecutive `f64`s are consecutive
/// integers, so the sum is M + x rounded to the nearest integer (ties to even, as M is even), and
/// its bit pattern minus M's is that integer, n. Then ⌊x⌋ = n, or n − 1 where n > x (x rounded
/// up). Every step is exact for |x| < 2⁵¹. About half the instructions of [`floor_i64`], which a
/// hit through two maps pays four times.
#[inline(always)]
fn floor_small(x: f64) -> i64 {
    const M: f64 = (3u64 << 51) as f64;
    let n = (x + M).to_bits() as i64 - M.to_bits() as i64;
    n - i64::from(n as f64 > x)
}

#[cfg(test)]
mod tests {
    use super::{SMALL_FLOOR_LIMIT, floor_i64, floor_small};

    #[test]
    fn floor_i64_matches_f64_floor() {
        let xs = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            2.999999999999,
            -2.000000001,
            1e15 + 0.5,
            -1e15 - 0.5,
            4503599627370495.5,
            -4503599627370495.5,
            9.0e18,
            -9.0e18,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
        ];
        for x in xs {
            assert_eq!(floor_i64(x), x.floor() as i64, "{x}");
        }
        assert_eq!(floor_i64(1e300), i64::MAX);
        let below_limit = f64::from_bits(SMALL_FLOOR_LIMIT.to_bits() - 1);
        for x in xs
            .into_iter()
            .filter(|x| x.abs() < SMALL_FLOOR_LIMIT)
            .chain([
                below_limit,
                -below_limit,
                2.5,
                3.5,
                -2.5,
                -3.5,
                1e-300,
                0.49999999999999994,
            ])
        {
            assert_eq!(floor_small(x), x.floor() as i64, "{x}");
        }
        for i in 0..100_000u64 {
            // Halves, near-integers and arbitrary values of every magnitude up to the limit.
            let h = crate::select::splitmix64(i);
            let x = f64::from_bits(h) % SMALL_FLOOR_LIMIT;
            let y = (h >> 12) as f64 / 4.0 - (1u64 << 50) as f64;
            for v in [x, y, y + 0.5, y - f64::EPSILON] {
                if v.is_finite() {
                    assert_eq!(floor_small(v), v.floor() as i64, "{v}");
                }
            }
        }
        assert_eq!(floor_i64(-1e300), i64::MIN);
    }
}
