//! The sensor's noise (docs/theory.md eq. 52): a Gaussian draw added to every value with data,
//! of standard deviation σ_b per band (NEdL) or |value|/SNR. The draws of pixel (col, row) of
//! the camera's image come from its own counter-based stream ([`PixelStream`]: SplitMix64
//! keyed by the noise seed and the pixel), band after band, so a value depends on (seed, pixel,
//! band) only: the same on any thread count, strip size or window. Normal draws use
//! `rand_distr`'s `StandardNormal` (ziggurat).

use std::convert::Infallible;

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng, TryRng};
use rand_distr::StandardNormal;

use crate::scene::Noise;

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

/// The random stream of one pixel: SplitMix64 started at a state that mixes the key with the
/// pixel's position; draw k is mix64(start + (k + 1)·γ), a counter-based generator that
/// passes BigCrush. Written by hand (ten lines) because ChaCha8 set up per pixel cost 22 ns a
/// value on the 2-core VM — as much as the whole trace and shade of a pixel's 199 bands —
/// against ~3 ns for this with the ziggurat.
struct PixelStream {
    state: u64,
}

impl PixelStream {
    #[inline]
    fn new(key: u64, col: u32, row: u32) -> PixelStream {
        PixelStream {
            state: mix64(key ^ mix64(((row as u64) << 32) | col as u64)),
        }
    }
}

impl TryRng for PixelStream {
    type Error = Infallible;

    #[inline(always)]
    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        self.state = self.state.wrapping_add(GOLDEN_GAMMA);
        Ok(mix64(self.state))
    }

    #[inline(always)]
    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        self.try_next_u64().map(|v| (v >> 32) as u32)
    }

    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        for chunk in dst.chunks_mut(8) {
            let v = self.try_next_u64()?.to_le_bytes();
            chunk.copy_from_slice(&v[..chunk.len()]);
        }
        Ok(())
    }
}

/// Noise draws for one render.
pub struct SensorNoise {
    noise: Noise,
    key: u64,
}

impl SensorNoise {
    /// The noise `noise` drawn with `seed`, whose key is the first draw of ChaCha8 seeded
    /// with it (rand's documented `seed_from_u64`), so that nearby seeds give unrelated keys.
    pub fn new(noise: &Noise, seed: u64) -> SensorNoise {
        SensorNoise {
            noise: noise.clone(),
            key: ChaCha8Rng::seed_from_u64(seed).random(),
        }
    }

    /// Add the noise of pixel (`col`, `row`) to its `values` (one per band).
    pub fn apply(&self, col: u32, row: u32, values: &mut [f32]) {
        let mut rng = PixelStream::new(self.key, col, row);
        match &self.noise {
            Noise::PerBand(sigma) => {
                for (v, s) in values.iter_mut().zip(sigma) {
                    let z: f32 = rng.sample(StandardNormal);
                    *v += s * z;
                }
            }
            Noise::Snr(snr) => {
                let inv = 1.0 / snr;
                for v in values.iter_mut() {
                    let z: f32 = rng.sample(StandardNormal);
                    *v += v.abs() * inv * z;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_depends_on_seed_pixel_and_band_only() {
        let n = SensorNoise::new(&Noise::PerBand(vec![1.0; 4]), 7);
        let draw = |n: &SensorNoise, c, r| {
            let mut v = [0.0f32; 4];
            n.apply(c, r, &mut v);
            v
        };
        assert_eq!(
            draw(&n, 3, 5),
            draw(&SensorNoise::new(&Noise::PerBand(vec![1.0; 4]), 7), 3, 5)
        );
        assert_ne!(draw(&n, 3, 5), draw(&n, 5, 3));
        assert_ne!(
            draw(&n, 3, 5),
            draw(&SensorNoise::new(&Noise::PerBand(vec![1.0; 4]), 8), 3, 5)
        );
        // A band's draw does not depend on how many bands follow it.
        let short = SensorNoise::new(&Noise::PerBand(vec![1.0; 2]), 7);
        let mut v = [0.0f32; 2];
        short.apply(3, 5, &mut v);
        assert_eq!(v, draw(&n, 3, 5)[..2]);
        // σ = |value|/SNR: zero stays zero.
        let snr = SensorNoise::new(&Noise::Snr(10.0), 1);
        let mut z = [0.0f32, 1.0];
        snr.apply(0, 0, &mut z);
        assert_eq!(z[0], 0.0);
        assert!(z[1] != 1.0 && (z[1] - 1.0).abs() < 1.0);
    }
}
