//! The sensor's noise (docs/theory.md eq. 42): a Gaussian draw added to every value with data,
//! of standard deviation σ_b per band (NEdL) or |value|/SNR. The draws of pixel (col, row) of
//! the camera's image come from the ChaCha8 generator keyed by the noise seed on stream
//! `row·2³² + col`, band after band, so a value depends on (seed, pixel, band) only: the same
//! on any thread count, strip size or window. Normal draws use `rand_distr`'s `StandardNormal`
//! (ziggurat).

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;

use crate::scene::Noise;

/// Noise draws for one render.
pub struct SensorNoise {
    noise: Noise,
    key: [u8; 32],
}

impl SensorNoise {
    /// The noise `noise` drawn with `seed` (rand's documented `seed_from_u64` expansion).
    pub fn new(noise: &Noise, seed: u64) -> SensorNoise {
        SensorNoise {
            noise: noise.clone(),
            key: ChaCha8Rng::seed_from_u64(seed).get_seed(),
        }
    }

    /// The generator of pixel (`col`, `row`) of the camera's image, at its start.
    fn pixel_stream(&self, col: u32, row: u32) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::from_seed(self.key);
        rng.set_stream(((row as u64) << 32) | col as u64);
        rng
    }

    /// Add the noise of pixel (`col`, `row`) to its `values` (one per band).
    pub fn apply(&self, col: u32, row: u32, values: &mut [f32]) {
        let mut rng = self.pixel_stream(col, row);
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
