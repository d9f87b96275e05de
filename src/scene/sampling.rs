//! Where in a pixel its rays go: stratified sub-pixel positions drawn from ChaCha8 keyed by
//! (seed, pixel), so every tile order and thread count gives the same rays.

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

use crate::error::{Error, Result};

/// Stratified sub-pixel sampling.
///
/// - 1 ray per pixel: the pixel centre (no randomness), the usual point-sampled pixel grid;
/// - a square count n = m²: one ray in each cell of an m × m grid (jittered grid);
/// - any other count n: an n-rooks (Latin-square) pattern — one ray in each of n columns and
///   each of n rows of an n × n grid, the rows in a random permutation — so both axes stay
///   stratified.
///
/// Pixel `k` (= row · width + col) draws from ChaCha8 seeded by `seed` with stream `k`: the
/// permutation first (Fisher–Yates), then an (x, y) jitter pair per ray in order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PixelSampler {
    rays_per_pixel: u32,
    /// Side of the jittered grid when `rays_per_pixel` is a perfect square.
    grid: Option<u32>,
    key: [u8; 32],
}

impl PixelSampler {
    /// The largest count accepted: far beyond any sensible supersampling, small enough that a
    /// pixel's offsets fit in a stack-sized buffer.
    pub const MAX_RAYS_PER_PIXEL: u32 = 4096;

    pub fn new(rays_per_pixel: u32, seed: u64) -> Result<PixelSampler> {
        if rays_per_pixel == 0 || rays_per_pixel > Self::MAX_RAYS_PER_PIXEL {
            return Err(Error::invalid(format!(
                "rays_per_pixel = {rays_per_pixel}: expected 1 to {}",
                Self::MAX_RAYS_PER_PIXEL
            )));
        }
        let m = (rays_per_pixel as f64).sqrt().round() as u32;
        Ok(PixelSampler {
            rays_per_pixel,
            grid: (m * m == rays_per_pixel).then_some(m),
            key: ChaCha8Rng::seed_from_u64(seed).get_seed(),
        })
    }

    pub fn rays_per_pixel(&self) -> u32 {
        self.rays_per_pixel
    }

    /// Sub-pixel positions (each coordinate in [0, 1), from the pixel's upper-left corner) of
    /// all rays of pixel `pixel_index`, written to `out` (which must hold `rays_per_pixel`).
    pub fn offsets(&self, pixel_index: u64, out: &mut [[f64; 2]]) {
        let n = self.rays_per_pixel as usize;
        let out = &mut out[..n];
        if n == 1 {
            out[0] = [0.5, 0.5];
            return;
        }
        let mut rng = ChaCha8Rng::from_seed(self.key);
        rng.set_stream(pixel_index);
        match self.grid {
            Some(m) => {
                let m_f = m as f64;
                for (s, o) in out.iter_mut().enumerate() {
                    let (i, j) = ((s as u32 % m) as f64, (s as u32 / m) as f64);
                    let (jx, jy): (f64, f64) = (rng.random(), rng.random());
                    *o = [(i + jx) / m_f, (j + jy) / m_f];
                }
            }
            None => {
                // Rows: a random permutation of 0..n, stored temporarily in the y slots.
                for (s, o) in out.iter_mut().enumerate() {
                    o[1] = s as f64;
                }
                for s in (1..n).rev() {
                    let k = rng.random_range(0..=s);
                    let tmp = out[s][1];
                    out[s][1] = out[k][1];
                    out[k][1] = tmp;
                }
                let n_f = n as f64;
                for (s, o) in out.iter_mut().enumerate() {
                    let (jx, jy): (f64, f64) = (rng.random(), rng.random());
                    *o = [(s as f64 + jx) / n_f, (o[1] + jy) / n_f];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn offsets(n: u32, seed: u64, pixel: u64) -> Vec<[f64; 2]> {
        let s = PixelSampler::new(n, seed).unwrap();
        let mut v = vec![[0.0; 2]; n as usize];
        s.offsets(pixel, &mut v);
        v
    }

    #[test]
    fn one_ray_is_the_centre() {
        assert_eq!(offsets(1, 9, 5), vec![[0.5, 0.5]]);
    }

    #[test]
    fn square_counts_put_one_ray_in_each_cell() {
        for pixel in 0..50 {
            let v = offsets(9, 3, pixel);
            let mut cells: Vec<(u32, u32)> = v
                .iter()
                .map(|o| ((o[0] * 3.0) as u32, (o[1] * 3.0) as u32))
                .collect();
            cells.sort();
            let expect: Vec<(u32, u32)> =
                (0..3).flat_map(|j| (0..3).map(move |i| (i, j))).collect();
            let mut expect = expect;
            expect.sort();
            assert_eq!(cells, expect);
        }
    }

    #[test]
    fn other_counts_are_stratified_on_both_axes() {
        for pixel in 0..50 {
            let v = offsets(5, 3, pixel);
            let mut xs: Vec<u32> = v.iter().map(|o| (o[0] * 5.0) as u32).collect();
            let mut ys: Vec<u32> = v.iter().map(|o| (o[1] * 5.0) as u32).collect();
            xs.sort();
            ys.sort();
            assert_eq!(xs, vec![0, 1, 2, 3, 4]);
            assert_eq!(ys, vec![0, 1, 2, 3, 4]);
        }
    }

    #[test]
    fn keyed_by_seed_and_pixel_only() {
        assert_eq!(offsets(4, 1, 77), offsets(4, 1, 77));
        assert_ne!(offsets(4, 1, 77), offsets(4, 1, 78));
        assert_ne!(offsets(4, 1, 77), offsets(4, 2, 77));
    }

    #[test]
    fn bad_counts_are_refused() {
        assert!(PixelSampler::new(0, 0).is_err());
        assert!(
            PixelSampler::new(5000, 0)
                .unwrap_err()
                .to_string()
                .contains("5000")
        );
    }
}
