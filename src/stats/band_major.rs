//! Drawing a family band by band, for outputs whose rows are bands (CSV: one row per
//! wavelength, one column per curve), without ever holding the C × B family.
//!
//! The r standard normals of each of the C curves are drawn once, from the same per-curve
//! streams as [`Expansion::draw`] ([`super::streams`]), and kept by groups of [`LANES`] curves:
//! group g holds draw j of its curves 8g … 8g + 7 side by side, for j = 0 … r − 1, so the sums
//! below read each group's draws as one contiguous run. Band b of curve i is then
//!
//! ```text
//! value(b, i) = location_b + Σⱼ z_ij·L_jb        (docs/theory.md eq. 6, j = 0, 1, … in that order)
//! ```
//!
//! — the same sequence of IEEE operations as [`super::synthesis::synthesise`] (start at the
//! location, add each product in turn; no fused multiply-add) — then exp for the log-normal
//! model and the clipping rule, exactly as [`Expansion::curve_into`] does. Every value is
//! therefore bit-identical to `expansion.curve(seed, i, clip)[b]` (tested), here computed across
//! curves: the vectors run over the curves of a group, with L_jb broadcast.
//!
//! Memory: C·r values (1.5 MB for 10 000 curves of rank 19), plus the caller's tiles.

use std::ops::Range;

use rayon::prelude::*;

use super::clip::{Clip, ClipCounts};
use super::expansion::{Expansion, curve_buffer};
use super::streams::CurveStreams;
use crate::error::Result;

/// Curves per group (two AVX2 vectors): [`BAND_TILE`] × LANES sums stay in registers while the
/// r terms are added.
const LANES: usize = 8;
/// Bands computed together: each draw loaded once serves this many bands.
const BAND_TILE: usize = 4;
/// Groups whose draws one parallel task makes (every curve has its own stream, so the split
/// does not change any value).
const GROUPS_PER_TASK: usize = 32;

/// A family of `count` curves (indices 0 … count − 1) drawn with one seed and clipping rule,
/// produced band by band. Made by [`Expansion::band_major`].
#[derive(Debug, Clone)]
pub struct BandMajorDraw<'a> {
    expansion: &'a Expansion,
    clip: Clip,
    count: usize,
    /// ⌈count / LANES⌉ groups of r × LANES draws: z[(g·r + j)·LANES + k] = standard normal j
    /// of curve g·LANES + k (0 for the missing curves of a last, partial group).
    z: Vec<f64>,
}

impl Expansion {
    /// Prepare the band-by-band draw of curves 0 … `count` − 1 with `seed` and `clip`: the
    /// normal draws of every curve (in parallel), nothing else. Refuses 0 curves and counts
    /// whose draws cannot be held.
    pub fn band_major(&self, count: usize, seed: u64, clip: Clip) -> Result<BandMajorDraw<'_>> {
        let r = self.rank();
        let mut z = curve_buffer(count, count.div_ceil(LANES).checked_mul(r * LANES), || {
            format!("the {r} normal draws of each of {count} curves")
        })?;
        let streams = CurveStreams::new(seed);
        z.par_chunks_mut(GROUPS_PER_TASK * r * LANES)
            .enumerate()
            .for_each(|(task, chunk)| {
                let mut draws = vec![0.0; r];
                for (g, group) in chunk.chunks_exact_mut(r * LANES).enumerate() {
                    let first = (task * GROUPS_PER_TASK + g) * LANES;
                    for k in 0..LANES.min(count - first) {
                        streams.standard_normals((first + k) as u64, &mut draws);
                        for (j, &d) in draws.iter().enumerate() {
                            group[j * LANES + k] = d;
                        }
                    }
                }
            });
        Ok(BandMajorDraw {
            expansion: self,
            clip,
            count,
            z,
        })
    }
}

impl BandMajorDraw<'_> {
    /// Number of curves C.
    pub fn n_curves(&self) -> usize {
        self.count
    }

    /// Fill `tile` with bands `bands` of every curve: `bands.len()` rows of C values, row t =
    /// band `bands.start + t`, value i of a row = curve i. Returns what the clipping rule changed.
    pub fn fill_bands(&self, bands: Range<usize>, tile: &mut [f64]) -> ClipCounts {
        let e = self.expansion;
        assert!(
            bands.end <= e.n_bands() && tile.len() == bands.len() * self.count,
            "fill_bands needs bands inside the grid and a tile of bands × curves values"
        );
        synthesise_bands(e.location(), e.loadings(), &self.z, bands, tile);
        e.finish_values(self.clip, tile)
    }
}

/// tile[t·C + i] = location[b] + Σⱼ z_ij·loadings[j·B + b], b = bands.start + t, j ascending.
/// Compiled for AVX2 where the CPU has it (the same bits: no fused multiply-add).
fn synthesise_bands(
    location: &[f64],
    loadings: &[f64],
    z: &[f64],
    bands: Range<usize>,
    tile: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        unsafe { synthesise_bands_avx2(location, loadings, z, bands, tile) };
        return;
    }
    synthesise_bands_body(location, loadings, z, bands, tile);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn synthesise_bands_avx2(
    location: &[f64],
    loadings: &[f64],
    z: &[f64],
    bands: Range<usize>,
    tile: &mut [f64],
) {
    synthesise_bands_body(location, loadings, z, bands, tile);
}

#[inline(always)]
fn synthesise_bands_body(
    location: &[f64],
    loadings: &[f64],
    z: &[f64],
    bands: Range<usize>,
    tile: &mut [f64],
) {
    if bands.is_empty() {
        return;
    }
    let b = location.len();
    let r = loadings.len() / b;
    let count = tile.len() / bands.len();
    // Group after group (its r × 8 draws stay in the L1 cache), all bands of the tile.
    for (g, zg) in z.chunks_exact(r * LANES).enumerate() {
        let first_curve = g * LANES;
        let curves = LANES.min(count - first_curve);
        let mut t = 0;
        while t + BAND_TILE <= bands.len() {
            let sums = group_sums::<BAND_TILE>(location, loadings, zg, bands.start + t);
            for (u, s) in sums.iter().enumerate() {
                let row = (t + u) * count + first_curve;
                tile[row..row + curves].copy_from_slice(&s[..curves]);
            }
            t += BAND_TILE;
        }
        while t < bands.len() {
            let [s] = group_sums::<1>(location, loadings, zg, bands.start + t);
            let row = t * count + first_curve;
            tile[row..row + curves].copy_from_slice(&s[..curves]);
            t += 1;
        }
    }
}

/// The values of bands `first … first + NB − 1` for the LANES curves of one group (`zg`: its
/// r × LANES draws): location, then each term z_j·L_jb added in turn, j ascending.
#[inline(always)]
fn group_sums<const NB: usize>(
    location: &[f64],
    loadings: &[f64],
    zg: &[f64],
    first: usize,
) -> [[f64; LANES]; NB] {
    let b = location.len();
    let mut acc = [[0.0f64; LANES]; NB];
    for (t, a) in acc.iter_mut().enumerate() {
        *a = [location[first + t]; LANES];
    }
    for (j, z) in zg.chunks_exact(LANES).enumerate() {
        let l = &loadings[j * b + first..j * b + first + NB];
        for t in 0..NB {
            for k in 0..LANES {
                acc[t][k] += z[k] * l[t];
            }
        }
    }
    acc
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectral::{CurveFamily, Wavelengths};
    use crate::stats::Model;

    /// Every value equals the same band of the curve drawn alone, for both models and every
    /// clipping rule, with tiles that do not start at band 0 and a count that is not a multiple
    /// of the blocks.
    #[test]
    fn bands_equal_curves_drawn_alone() {
        let b = 37;
        let wl = Wavelengths::new((0..b).map(|k| 0.4 + 0.01 * k as f64).collect()).unwrap();
        let values: Vec<f64> = (0..6 * b)
            .map(|i| 0.05 + 0.04 * ((i * 7919 % 101) as f64 / 101.0))
            .collect();
        let names = (0..6).map(|i| format!("m{i}")).collect();
        let measured = CurveFamily::new(wl, names, values).unwrap();
        for model in [Model::Gaussian, Model::LogNormal] {
            let e = Expansion::with_options(
                &measured,
                &super::super::ExpansionOptions {
                    model,
                    ..Default::default()
                },
            )
            .unwrap();
            for clip in [Clip::Zero, Clip::None, Clip::Unit] {
                let count = GROUPS_PER_TASK * LANES + 2 * LANES + 3;
                let draw = e.band_major(count, 11, clip).unwrap();
                let bands = 5..16;
                let mut tile = vec![0.0; bands.len() * count];
                let counts = draw.fill_bands(bands.clone(), &mut tile);
                let mut expected = ClipCounts::default();
                for i in 0..count {
                    let curve = e.curve(11, i as u64, clip);
                    for (t, band) in bands.clone().enumerate() {
                        assert_eq!(
                            tile[t * count + i].to_bits(),
                            curve[band].to_bits(),
                            "{model:?} {clip:?} curve {i} band {band}"
                        );
                    }
                    let mut raw = e.curve(11, i as u64, Clip::None)[bands.clone()].to_vec();
                    expected = expected + clip.apply(&mut raw);
                }
                assert_eq!(counts, expected, "{model:?} {clip:?}");
            }
        }
    }
}
