//! The sensor's noise (docs/theory.md eq. 52): a Gaussian draw added to every value with data,
//! of standard deviation σ_b per band (NEdL) or |value|/SNR. The draw of band b of pixel
//! (col, row) of the camera's image is the b-th normal of [`CounterNormals`] (a counter hash
//! keyed by the noise seed and the pixel, then Box–Muller, sixteen bands at a time), so a value
//! depends on (seed, pixel, band) only: the same on any thread count, strip size or window.

use super::normals::{BLOCK, CounterNormals, Lanes};
use crate::scene::Noise;

/// Noise draws for one render.
pub struct SensorNoise {
    noise: Noise,
    normals: CounterNormals,
}

impl SensorNoise {
    /// The noise `noise` drawn with `seed` ([`CounterNormals::new`]).
    pub fn new(noise: &Noise, seed: u64) -> SensorNoise {
        SensorNoise {
            noise: noise.clone(),
            normals: CounterNormals::new(seed),
        }
    }

    /// The same noise through the build `lanes` of the generator, or `None` when this CPU
    /// cannot run it (benchmarks and tests compare the builds; the bits are the same).
    pub fn with_lanes(self, lanes: Lanes) -> Option<SensorNoise> {
        Some(SensorNoise {
            normals: self.normals.with_lanes(lanes)?,
            ..self
        })
    }

    /// Add the noise of pixel (`col`, `row`) to its `values` (one per band).
    pub fn apply(&self, col: u32, row: u32, values: &mut [f32]) {
        match &self.noise {
            Noise::PerBand(sigma) => {
                let n = values.len().min(sigma.len());
                let (values, sigma) = (&mut values[..n], &sigma[..n]);
                self.normals
                    .for_blocks(col, row, n.div_ceil(BLOCK), |j, z| {
                        let (v, s) = (&mut values[j * BLOCK..], &sigma[j * BLOCK..]);
                        for ((v, s), z) in v.iter_mut().zip(s).zip(z) {
                            *v += s * z;
                        }
                    });
            }
            Noise::Snr(snr) => {
                let inv = 1.0 / snr;
                self.normals
                    .for_blocks(col, row, values.len().div_ceil(BLOCK), |j, z| {
                        for (v, z) in values[j * BLOCK..].iter_mut().zip(z) {
                            *v += v.abs() * inv * z;
                        }
                    });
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
