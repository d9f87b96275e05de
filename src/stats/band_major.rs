//! Drawing a family band by band, for outputs whose rows are bands (CSV: one row per
//! wavelength, one column per curve), without ever holding the C × B family.
//!
//! The r standard normals of each of the C curves are drawn once, from the same per-curve
//! streams as [`Expansion::draw`] ([`super::streams`]), and kept transposed: z_t is r × C, so
//! row j holds draw j of every curve. Band b of curve i is then
//!
//! ```text
//! value(b, i) = location_b + Σⱼ z_ij·L_jb        (SPEC 6-9, j = 0, 1, … in that order)
//! ```
//!
//! — the same sequence of IEEE operations as [`super::synthesis::synthesise`] (start at the
//! location, add each product in turn; no fused multiply-add) — then exp for the log-normal
//! model and the clipping rule, exactly as [`Expansion::curve_into`] does. Every value is
//! therefore bit-identical to `expansion.curve(seed, i, clip)[b]` (tested), here computed across
//! curves: the vectors run over i, with L_jb broadcast.
//!
//! Memory: z_t is C·r values (1.5 MB for 10 000 curves of rank 19), plus the caller's tiles.

use std::ops::Range;

use rayon::prelude::*;

use super::clip::{Clip, ClipCounts};
use super::expansion::{Expansion, Model};
use super::streams::CurveStreams;
use crate::error::{Error, Result};

/// Curves per cache block of [`BandMajorDraw::fill_bands`]: r rows of 512 draws (78 kB at rank
/// 19) stay in cache while every band of a tile is computed from them.
const CURVE_BLOCK: usize = 512;

/// Curves whose draws one parallel task makes (they have their own streams, so the split does
/// not change any value).
const DRAW_CHUNK: usize = 256;

/// A family of `count` curves (indices 0 … count − 1) drawn with one seed and clipping rule,
/// produced band by band. Made by [`Expansion::band_major`].
#[derive(Debug, Clone)]
pub struct BandMajorDraw<'a> {
    expansion: &'a Expansion,
    clip: Clip,
    count: usize,
    /// r × count, row-major: z_t[j·count + i] = standard normal j of curve i.
    z_t: Vec<f64>,
}

impl Expansion {
    /// Prepare the band-by-band draw of curves 0 … `count` − 1 with `seed` and `clip`: the
    /// normal draws of every curve (in parallel), nothing else. Refuses 0 curves and counts
    /// whose draws cannot be held.
    pub fn band_major(&self, count: usize, seed: u64, clip: Clip) -> Result<BandMajorDraw<'_>> {
        if count == 0 {
            return Err(Error::usage(
                "--count 0: expected at least 1 synthetic curve",
            ));
        }
        let r = self.rank();
        let len = count
            .checked_mul(r)
            .filter(|&l| l <= isize::MAX as usize / 8)
            .ok_or_else(|| {
                Error::usage(format!(
                    "--count {count}: the {r} normal draws of each of {count} curves do not fit \
                     in memory"
                ))
            })?;
        let streams = CurveStreams::new(seed);
        // Curve-major first (each curve's stream fills its r draws), then transposed.
        let mut z = vec![0.0; len];
        z.par_chunks_mut(DRAW_CHUNK * r)
            .enumerate()
            .for_each(|(k, chunk)| {
                for (c, zc) in chunk.chunks_exact_mut(r).enumerate() {
                    streams.standard_normals((k * DRAW_CHUNK + c) as u64, zc);
                }
            });
        let mut z_t = vec![0.0; len];
        z_t.par_chunks_mut(count).enumerate().for_each(|(j, row)| {
            for (i, v) in row.iter_mut().enumerate() {
                *v = z[i * r + j];
            }
        });
        Ok(BandMajorDraw {
            expansion: self,
            clip,
            count,
            z_t,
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
        synthesise_bands(
            e.location(),
            e.loadings(),
            &self.z_t,
            self.count,
            bands,
            tile,
        );
        if e.model() == Model::LogNormal {
            tile.iter_mut().for_each(|v| *v = v.exp());
        }
        self.clip.apply(tile)
    }
}

/// tile[t·C + i] = location[b] + Σⱼ z_t[j·C + i]·loadings[j·B + b], b = bands.start + t, j
/// ascending. Compiled for AVX2 where the CPU has it (the same bits: no fused multiply-add).
fn synthesise_bands(
    location: &[f64],
    loadings: &[f64],
    z_t: &[f64],
    count: usize,
    bands: Range<usize>,
    tile: &mut [f64],
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU supports AVX2, checked just above.
        unsafe { synthesise_bands_avx2(location, loadings, z_t, count, bands, tile) };
        return;
    }
    synthesise_bands_body(location, loadings, z_t, count, bands, tile);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn synthesise_bands_avx2(
    location: &[f64],
    loadings: &[f64],
    z_t: &[f64],
    count: usize,
    bands: Range<usize>,
    tile: &mut [f64],
) {
    synthesise_bands_body(location, loadings, z_t, count, bands, tile);
}

#[inline(always)]
fn synthesise_bands_body(
    location: &[f64],
    loadings: &[f64],
    z_t: &[f64],
    count: usize,
    bands: Range<usize>,
    tile: &mut [f64],
) {
    let mut t = 0;
    while t + BAND_TILE <= bands.len() {
        tile_rows::<BAND_TILE>(location, loadings, z_t, count, bands.start + t, &mut tile[t * count..]);
        t += BAND_TILE;
    }
    while t < bands.len() {
        tile_rows::<1>(location, loadings, z_t, count, bands.start + t, &mut tile[t * count..]);
        t += 1;
    }
}

/// Bands computed together: each draw z_ij loaded once serves this many bands.
const BAND_TILE: usize = 4;
/// Curves per register tile (two AVX2 vectors): BAND_TILE × LANES sums stay in registers while
/// the r terms are added.
const LANES: usize = 8;

/// Rows `first … first + NB − 1` of the tile (`rows` starts at row `first`), for every curve.
#[inline(always)]
fn tile_rows<const NB: usize>(
    location: &[f64],
    loadings: &[f64],
    z_t: &[f64],
    count: usize,
    first: usize,
    rows: &mut [f64],
) {
    let b = location.len();
    let r = loadings.len() / b;
    let full = count - count % LANES;
    for c0 in (0..full).step_by(CURVE_BLOCK) {
        let c1 = (c0 + CURVE_BLOCK).min(full);
        for i in (c0..c1).step_by(LANES) {
            let mut acc = [[0.0f64; LANES]; NB];
            for (t, a) in acc.iter_mut().enumerate() {
                *a = [location[first + t]; LANES];
            }
            for j in 0..r {
                let z = &z_t[j * count + i..j * count + i + LANES];
                let l = &loadings[j * b + first..j * b + first + NB];
                for t in 0..NB {
                    for k in 0..LANES {
                        acc[t][k] += z[k] * l[t];
                    }
                }
            }
            for (t, a) in acc.iter().enumerate() {
                rows[t * count + i..t * count + i + LANES].copy_from_slice(a);
            }
        }
    }
    for i in full..count {
        for t in 0..NB {
            let mut acc = location[first + t];
            for j in 0..r {
                acc += z_t[j * count + i] * loadings[j * b + first + t];
            }
            rows[t * count + i] = acc;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectral::{CurveFamily, Wavelengths};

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
                let count = CURVE_BLOCK + DRAW_CHUNK + 3;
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
