//! Standard normal draws keyed by (pixel, band), sixteen at a time (docs/theory.md eq. 52):
//! the generator behind the sensor's noise.
//!
//! **The generator**, for pair index c of a pixel whose 96-bit key is (k₀, k₁, k₂) (from
//! the noise seed and the pixel's column and row by SplitMix64's mixer):
//!
//! ```text
//! a = (c ⊕ k₀)·γ mod 2³²,   h_u = H(a ⊕ k₁),   h_v = H(a ⊕ k₂)   (counter hash, 32 bits)
//! u = fl(⌊h_u / 2⌋ + ½) · 2⁻³¹ ∈ [2⁻³², 1],   r = √(−2 ln u)       (radius)
//! θ = q·π/2 + φ,   q = ⌊h_v / 2³⁰⌋,   φ = (h_v mod 2³⁰ − 2²⁹) · (π/2) / 2³⁰  (angle)
//! z₁ = r cos θ,   z₂ = r sin θ                                       (Box–Muller)
//! ```
//!
//! (fl: rounded to f32, as the code computes it — the ½ is lost for h_u ≥ 2²⁵, and u = 1,
//! z = ±0, has probability ≈ 2⁻²⁵; φ may round to ±π/4 at the ends.)
//!
//! H is Wellons' `lowbias32` integer mixer (hash-prospector, 2018: xorshift-multiply in two
//! rounds, a bijection of 32 bits with a measured avalanche bias of 0.17 ‰) and γ = 2³²/φ
//! (odd, so c ↦ a is a bijection too). For a fixed pixel c ↦ (h_u, h_v) is a keyed
//! pseudo-random function: no state, no sequence, a value depends on (key, pixel, band) only;
//! two pixels hash unrelated inputs unless all 64 bits of (k₀, k₁) agree. θ is uniform on the
//! circle (any fixed offset of a uniform angle is uniform, so the quadrant q and the offset
//! φ ∈ [−π/4, π/4] come straight from the hash's bits: no range reduction). Box and Muller
//! (1958) then give two independent standard normals. The smallest u is 2⁻³², so
//! |z| ≤ √(64 ln 2) ≈ 6.66 — the tail is cut at 6.66 σ, where a normal has probability
//! 2.7·10⁻¹¹.
//!
//! **The block**: bands 16j … 16j + 15 of a pixel are block j; its lane ℓ = 0 … 7 is pair
//! c = 8j + ℓ, whose z₁ is band 16j + ℓ and z₂ band 16j + 8 + ℓ. Every lane does the same
//! operations, so the block is eight-wide data-parallel code: with AVX2 one register a
//! quantity, without it two SSE2 registers.
//!
//! **Same bytes on every machine**: ln is the artanh series on the mantissa (`ln` below), sin and
//! cos Cephes' single-precision polynomials (S. L. Moshier, *Methods and Programs for
//! Mathematical Functions*, 1989: `sinf`, `cosf`), each within 2 ulp of f32 (a test checks
//! against f64), written out here instead of libm calls so that they vectorise; the division
//! and the square root are IEEE's (correctly rounded). Rust never contracts
//! a·b + c into a fused multiply-add, so the AVX2 build ([`Lanes::Avx2`], chosen at run time)
//! and the portable build ([`Lanes::Portable`], the target's baseline: SSE2 on x86-64) do the same IEEE
//! operations in the same order and give the same bits (a test compares them).
//!
//! Written by hand because no well-kept crate draws normals this way: `rand_distr`'s
//! ziggurat is scalar with data-dependent branches (≈ 6.7 ns a value here, with the per-pixel
//! stream), and the counter-based crates give uniforms, not a vectorised transform.

use std::f32::consts::FRAC_PI_2;

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

/// Bands a block: eight pairs of normals.
pub const BLOCK: usize = 16;
const PAIRS: usize = BLOCK / 2;

/// Which build of the block kernel runs (the same bits either way).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lanes {
    /// Eight lanes as two SSE2 registers (the x86-64 baseline; whatever the target has
    /// elsewhere).
    Portable,
    /// Eight lanes in one AVX2 register (x86-64 with AVX2, detected at run time).
    Avx2,
}

impl Lanes {
    /// The fastest build this CPU runs.
    pub fn detect() -> Lanes {
        if Lanes::Avx2.is_available() {
            Lanes::Avx2
        } else {
            Lanes::Portable
        }
    }

    /// Whether this CPU runs `self`.
    pub fn is_available(self) -> bool {
        match self {
            Lanes::Portable => true,
            #[cfg(target_arch = "x86_64")]
            Lanes::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(not(target_arch = "x86_64"))]
            Lanes::Avx2 => false,
        }
    }
}

/// SplitMix64's output function (Steele, Lea & Flood 2014; the finaliser of MurmurHash3 with
/// Stafford's constants): a bijective mix of 64 bits.
#[inline(always)]
fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// SplitMix64's increment (2⁶⁴/φ, odd).
const GOLDEN_GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

/// H: Wellons' `lowbias32`, a bijection of 32 bits.
#[inline(always)]
fn lowbias32(mut x: u32) -> u32 {
    x ^= x >> 16;
    x = x.wrapping_mul(0x7feb_352d);
    x ^= x >> 15;
    x = x.wrapping_mul(0x846c_a68b);
    x ^ (x >> 16)
}

/// The normals of one render: a 64-bit key from its seed.
#[derive(Clone, Copy, Debug)]
pub struct CounterNormals {
    key: u64,
    lanes: Lanes,
}

impl CounterNormals {
    /// The normals of `seed`, whose key is the first draw of ChaCha8 seeded with it (rand's
    /// documented `seed_from_u64`), so that nearby seeds give unrelated keys; the fastest
    /// [`Lanes`] of this CPU.
    pub fn new(seed: u64) -> CounterNormals {
        CounterNormals {
            key: ChaCha8Rng::seed_from_u64(seed).random(),
            lanes: Lanes::detect(),
        }
    }

    /// The same draws through the build `lanes`, or `None` when this CPU cannot run it.
    pub fn with_lanes(self, lanes: Lanes) -> Option<CounterNormals> {
        lanes
            .is_available()
            .then_some(CounterNormals { lanes, ..self })
    }

    /// The build that runs.
    pub fn lanes(&self) -> Lanes {
        self.lanes
    }

    /// The key of pixel (`col`, `row`).
    #[inline]
    pub fn pixel(&self, col: u32, row: u32) -> PixelKey {
        let p = mix64(self.key ^ mix64(((row as u64) << 32) | col as u64));
        let q = mix64(p.wrapping_add(GOLDEN_GAMMA));
        PixelKey([p as u32, (p >> 32) as u32, q as u32])
    }

    /// Call `each(j, z)` for the blocks j = 0, 1, … of pixel (`col`, `row`) until `blocks`
    /// blocks, z holding the block's 16 normals (bands 16j … 16j + 15), in the build
    /// [`Self::lanes`]: `each` is inlined into it, so whatever it does with z vectorises too.
    #[inline(always)]
    pub fn for_blocks(
        &self,
        col: u32,
        row: u32,
        blocks: usize,
        each: impl FnMut(usize, &[f32; BLOCK]),
    ) {
        let key = self.pixel(col, row);
        match self.lanes {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Lanes::Avx2` is only set when the CPU has AVX2 (`with_lanes`, `detect`).
            Lanes::Avx2 => unsafe { blocks_avx2(key, blocks, each) },
            _ => blocks_portable(key, blocks, each),
        }
    }

    /// The first `out.len()` normals of pixel (`col`, `row`), band after band.
    pub fn fill(&self, col: u32, row: u32, out: &mut [f32]) {
        self.for_blocks(col, row, out.len().div_ceil(BLOCK), |j, z| {
            let o = &mut out[j * BLOCK..];
            let n = o.len().min(BLOCK);
            o[..n].copy_from_slice(&z[..n]);
        });
    }
}

/// The three 32-bit words that key one pixel's counter hash.
#[derive(Clone, Copy, Debug)]
pub struct PixelKey([u32; 3]);

impl PixelKey {
    /// Pairs c₀ … c₀ + N − 1 (module docs), lane by lane: their z₁ in `z1`, z₂ in `z2`. The
    /// same code whatever the build, which the compiler turns into N-wide vector code.
    #[inline(always)]
    fn pairs<const N: usize>(&self, c0: u32, z1: &mut [f32; N], z2: &mut [f32; N]) {
        let [k0, k1, k2] = self.0;
        for (l, (z1, z2)) in z1.iter_mut().zip(z2).enumerate() {
            let a = ((c0 + l as u32) ^ k0).wrapping_mul(0x9e37_79b9);
            let (hu, hv) = (lowbias32(a ^ k1), lowbias32(a ^ k2));
            let r = radius(hu);
            let (cos, sin) = unit_circle(hv);
            *z1 = r * cos;
            *z2 = r * sin;
        }
    }
}

/// √(−2 ln u) of the uniform u = (⌊h/2⌋ + ½)·2⁻³¹ ∈ [2⁻³², 1].
#[inline(always)]
fn radius(h: u32) -> f32 {
    let u = ((h >> 1) as i32 as f32 + 0.5) * (1.0 / 2_147_483_648.0);
    (-2.0 * ln(u)).sqrt()
}

/// ln u for a normal positive u (here u ≥ 2⁻³²): u = m·2ᵉ with m ∈ [√½, √2), and
/// ln m = 2 artanh s = 2s·(1 + s²/3 + s⁴/5 + s⁶/7 + s⁸/9 + …), s = (m − 1)/(m + 1), |s| ≤ 0.172:
/// the series cut after s⁸ is off by less than 2s·s¹⁰/11, 2·10⁻⁹ of the value.
#[inline(always)]
fn ln(u: f32) -> f32 {
    const SQRT_HALF: f32 = std::f32::consts::FRAC_1_SQRT_2;
    let bits = u.to_bits();
    // u = m·2^e with m ∈ [½, 1), then m ∈ [√½, √2).
    let e = (bits >> 23) as i32 - 126;
    let m = f32::from_bits((bits & 0x007f_ffff) | 0x3f00_0000);
    let small = m < SQRT_HALF;
    let e = if small { e - 1 } else { e } as f32;
    let m = if small { m + m } else { m };
    let s = (m - 1.0) / (m + 1.0);
    let w = s * s;
    let p = (((w * (1.0 / 9.0) + 1.0 / 7.0) * w + 1.0 / 5.0) * w + 1.0 / 3.0) * w;
    let t = s + s;
    (t + t * p) + e * std::f32::consts::LN_2
}

/// (cos θ, sin θ) of the angle θ = q·π/2 + φ of the hash `h` (module docs): Cephes `cosf` and
/// `sinf` on φ ∈ [−π/4, π/4] (the end rounded to f32), turned by q quarter turns.
#[inline(always)]
fn unit_circle(h: u32) -> (f32, f32) {
    let q = h >> 30;
    let phi = ((h & 0x3fff_ffff) as i32 - (1 << 29)) as f32 * (FRAC_PI_2 / 1_073_741_824.0);
    let z = phi * phi;
    let sin = ((-1.951_529_6e-4 * z + 8.332_161e-3) * z - 1.666_665_5e-1) * z * phi + phi;
    let cos = ((2.443_315_7e-5 * z - 1.388_731_6e-3) * z + 4.166_664_6e-2) * z * z - 0.5 * z + 1.0;
    // Turned by q·π/2: q = 1 → (−sin, cos), 2 → (−cos, −sin), 3 → (sin, −cos).
    let (x, y) = if q & 1 == 1 { (sin, cos) } else { (cos, sin) };
    let x_sign = ((q + 1) & 2) << 30;
    let y_sign = (q & 2) << 30;
    (
        f32::from_bits(x.to_bits() ^ x_sign),
        f32::from_bits(y.to_bits() ^ y_sign),
    )
}

/// Block after block: the values are those of the lanes.
#[inline(always)]
fn blocks_inline(key: PixelKey, blocks: usize, mut each: impl FnMut(usize, &[f32; BLOCK])) {
    let mut z = [0.0f32; BLOCK];
    for j in 0..blocks {
        let (z1, z2) = z.split_at_mut(PAIRS);
        key.pairs::<PAIRS>(
            (j * PAIRS) as u32,
            z1.try_into().expect("PAIRS"),
            z2.try_into().expect("PAIRS"),
        );
        each(j, &z);
    }
}

fn blocks_portable(key: PixelKey, blocks: usize, each: impl FnMut(usize, &[f32; BLOCK])) {
    blocks_inline(key, blocks, each)
}

/// The same code as [`blocks_portable`] compiled for AVX2 (no FMA: the same operations).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn blocks_avx2(key: PixelKey, blocks: usize, each: impl FnMut(usize, &[f32; BLOCK])) {
    blocks_inline(key, blocks, each)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// |a − b| in units of the f32 spacing (ulp) at b ≠ 0.
    fn ulps(a: f32, b: f64) -> f64 {
        let ulp = f64::from(f32::EPSILON) * 2f64.powi(b.abs().log2().floor() as i32);
        (f64::from(a) - b).abs() / ulp
    }

    /// Hashes spread over all 32 bits (and both ends of each range).
    fn hashes() -> impl Iterator<Item = u32> {
        (0..200_000u32)
            .map(|i| lowbias32(i.wrapping_mul(2_654_435_761)))
            .chain([
                0,
                1,
                2,
                3,
                u32::MAX,
                u32::MAX - 1,
                1 << 30,
                1 << 31,
                3 << 30,
            ])
    }

    #[test]
    fn ln_sin_cos_are_within_two_ulps_of_f64() {
        let (mut ln_err, mut sin_err, mut cos_err) = (0f64, 0f64, 0f64);
        for h in hashes() {
            let u = ((h >> 1) as i32 as f32 + 0.5) * (1.0 / 2_147_483_648.0);
            assert!((2f32.powi(-32)..=1.0).contains(&u));
            if u < 1.0 {
                ln_err = ln_err.max(ulps(ln(u), f64::from(u).ln()));
            } else {
                assert_eq!(ln(u), 0.0);
            }
            // The turned angle's cos and sin against f64's at θ = q·π/2 + φ.
            let phi = ((h & 0x3fff_ffff) as i32 - (1 << 29)) as f32 * (FRAC_PI_2 / 1_073_741_824.0);
            assert!(phi.abs() <= std::f32::consts::FRAC_PI_4);
            let theta = f64::from(h >> 30) * std::f64::consts::FRAC_PI_2 + f64::from(phi);
            let (cos, sin) = unit_circle(h);
            if phi != 0.0 {
                sin_err = sin_err.max(ulps(sin, theta.sin()));
                cos_err = cos_err.max(ulps(cos, theta.cos()));
            }
        }
        assert!(ln_err <= 2.0, "ln: {ln_err} ulp");
        assert!(sin_err <= 2.0, "sin: {sin_err} ulp");
        assert!(cos_err <= 2.0, "cos: {cos_err} ulp");
    }

    #[test]
    fn the_tail_ends_at_the_smallest_uniform() {
        // h_u = 0 or 1: u = 2⁻³², the largest radius, √(64 ln 2).
        let r_max = (64.0 * std::f64::consts::LN_2).sqrt();
        for h in [0, 1] {
            assert!((f64::from(radius(h)) - r_max).abs() < 1e-5 * r_max);
        }
        assert!((6.66..6.661).contains(&r_max));
        assert_eq!(radius(u32::MAX), 0.0);
    }

    #[test]
    fn both_builds_give_the_same_bits() {
        let n = CounterNormals::new(11);
        let portable = n.with_lanes(Lanes::Portable).unwrap();
        let Some(avx2) = n.with_lanes(Lanes::Avx2) else {
            eprintln!("no AVX2 on this CPU: only the portable build runs");
            return;
        };
        let (mut a, mut b) = (vec![0f32; 199], vec![0f32; 199]);
        for (col, row) in (0..4096u32).map(|i| (i % 61, i / 61)) {
            portable.fill(col, row, &mut a);
            avx2.fill(col, row, &mut b);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&a), bits(&b), "pixel ({col}, {row})");
        }
    }
}
