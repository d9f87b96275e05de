//! `TextureSelector`: one curve index per texture pixel (docs/theory.md eqs. 11–16).
//!
//! Built once from a family and one or more co-registered texture bands. Integer textures are
//! resolved once per possible digital count (a look-up table); float textures by binary search
//! over the sorted curve z-scores; several bands by the least sum of squared z differences (with
//! a joint table when the bands have at most 2¹⁶ DC combinations, e.g. two 8-bit bands). Rows are
//! resolved in parallel; every pixel's choice depends only on its own DCs, so the map is the
//! same on any number of threads.

use rayon::prelude::*;

use super::bandpass::bandpass_mean;
use super::moments::{BandMoments, mean_std, texture_mean_std, z};
use super::rule::ZRule;
use crate::error::{Error, Result};
use crate::io::raster::{Raster, Samples};
use crate::spectral::CurveFamily;

/// One texture band: a single-band image and the bandpass `[a, b]` (µm) it was taken in.
#[derive(Debug, Clone)]
pub struct TextureBand {
    pub raster: Raster,
    pub bandpass: (f64, f64),
}

/// Largest joint DC table built for integer textures (entries).
const MAX_TABLE: usize = 1 << 16;

/// Chooses, for every pixel of one or more co-registered texture bands, the curve whose
/// bandpass-mean z-scores are nearest the pixel's z-scores: argminᵢ Σₖ (Zᵢₖ − Zₖ)², ties to the
/// lowest i.
#[derive(Debug, Clone)]
pub struct TextureSelector {
    width: usize,
    height: usize,
    /// Chosen curve of every pixel, row-major.
    index: Vec<u32>,
    /// Per band: (μ_r, σ_r) of the curves' bandpass means and (μ_t, σ_t) of the texture.
    moments: Vec<BandMoments>,
    /// Per band: the bandpass mean r̄ᵢ of every curve (eq. 11).
    curve_means: Vec<Vec<f64>>,
    rule: ZRule,
    /// For integer textures with few DC combinations: the choice for every combination.
    table: Option<DcTable>,
}

/// The choice for every combination of integer DCs: entry Σₖ dcₖ·strideₖ.
#[derive(Debug, Clone)]
struct DcTable {
    levels: Vec<usize>,
    strides: Vec<usize>,
    choice: Vec<u32>,
}

impl DcTable {
    /// The slot of `dcs` when every one is an integer inside its band's range.
    #[inline]
    fn slot(&self, dcs: &[f64]) -> Option<usize> {
        let mut s = 0;
        for ((&dc, &levels), &stride) in dcs.iter().zip(&self.levels).zip(&self.strides) {
            if !(dc >= 0.0 && dc < levels as f64 && dc.fract() == 0.0) {
                return None;
            }
            s += dc as usize * stride;
        }
        Some(s)
    }
}

impl TextureSelector {
    /// Resolve every pixel of `bands` (all the same size, one band each) against `family`.
    ///
    /// Errors name the texture file: a texture with several bands, textures of different sizes,
    /// and every bandpass problem of [`bandpass_mean`] (prefixed with the texture it belongs
    /// to). A constant texture is allowed: its Z is 0 everywhere, so every pixel takes the curve
    /// whose bandpass mean is nearest the family's mean.
    pub fn new(family: &CurveFamily, bands: &[TextureBand]) -> Result<Self> {
        let first = bands
            .first()
            .ok_or_else(|| Error::usage("curve selection needs at least one texture band"))?;
        let (w, h) = (first.raster.width(), first.raster.height());
        let mut curve_z = Vec::new();
        let mut curve_means = Vec::new();
        let mut moments = Vec::new();
        for band in bands {
            let r = &band.raster;
            if r.bands() != 1 {
                return Err(Error::invalid(format!(
                    "{} has {} bands: choose one (1-based, e.g. --texture-band 1)",
                    r.source().display(),
                    r.bands()
                )));
            }
            if (r.width(), r.height()) != (w, h) {
                return Err(Error::invalid(format!(
                    "{} is {}×{} but {} is {w}×{h}: texture bands must be the same size",
                    r.source().display(),
                    r.width(),
                    r.height(),
                    first.raster.source().display()
                )));
            }
            let (a, b) = band.bandpass;
            let means = bandpass_mean(family, a, b)
                .map_err(|e| e.context(format!("texture {}", r.source().display())))?;
            let (fm, fs) = mean_std(&means);
            let (tm, ts) = texture_mean_std(r);
            curve_z.push(means.iter().map(|&m| z(m, fm, fs)).collect::<Vec<f64>>());
            curve_means.push(means);
            moments.push(BandMoments {
                family_mean: fm,
                family_std: fs,
                texture_mean: tm,
                texture_std: ts,
            });
        }
        let rule = ZRule::new(&curve_z);
        let table = build_table(&rule, &moments, bands);
        let mut sel = TextureSelector {
            width: w,
            height: h,
            index: vec![0; w * h],
            moments,
            curve_means,
            rule,
            table,
        };
        sel.resolve_pixels(bands);
        Ok(sel)
    }

    /// Fill the index map, rows in parallel.
    fn resolve_pixels(&mut self, bands: &[TextureBand]) {
        let w = self.width;
        let mut index = std::mem::take(&mut self.index);
        let this = &*self;
        index.par_chunks_mut(w).enumerate().for_each(|(row, out)| {
            let range = row * w..(row + 1) * w;
            match (&this.table, bands) {
                // The common case, one integer band: a plain table look-up per pixel.
                (Some(t), [b]) => match b.raster.samples() {
                    Samples::U8(v) => gather(out, &v[range], &t.choice),
                    Samples::U16(v) => gather(out, &v[range], &t.choice),
                    Samples::F32(_) => unreachable!("tables are built for integer textures only"),
                },
                // One float band: binary search over the sorted curve z-scores.
                (None, [b]) if let Samples::F32(v) = b.raster.samples() => {
                    let m = this.moments[0];
                    for (o, &dc) in out.iter_mut().zip(&v[range]) {
                        *o = this
                            .rule
                            .nearest_sorted(z(dc as f64, m.texture_mean, m.texture_std));
                    }
                }
                // Several bands: the least sum of squared z differences.
                _ => {
                    let mut dcs = vec![0.0; bands.len()];
                    for (col, o) in out.iter_mut().enumerate() {
                        for (d, b) in dcs.iter_mut().zip(bands) {
                            *d = b.raster.value(0, col, row);
                        }
                        *o = this.select_bands(&dcs);
                    }
                }
            }
        });
        self.index = index;
    }

    pub fn width(&self) -> usize {
        self.width
    }
    pub fn height(&self) -> usize {
        self.height
    }
    /// Number of texture bands.
    pub fn n_bands(&self) -> usize {
        self.moments.len()
    }
    /// Number of curves of the family.
    pub fn n_curves(&self) -> usize {
        self.rule.n_curves()
    }
    /// The chosen curve of pixel (col, row); O(1).
    #[inline]
    pub fn index_at(&self, col: usize, row: usize) -> u32 {
        self.index[row * self.width + col]
    }
    /// The whole index map, row-major.
    pub fn index_map(&self) -> &[u32] {
        &self.index
    }
    /// Statistics of each texture band, in the order given.
    pub fn moments(&self) -> &[BandMoments] {
        &self.moments
    }
    /// The bandpass mean r̄ᵢ (eq. 11) of every curve, for each texture band in the order given.
    pub fn curve_means(&self) -> &[Vec<f64>] {
        &self.curve_means
    }

    /// The curve for digital count `dc` of a one-band selector: O(1) through the look-up table
    /// for integer DCs of an 8/16-bit texture, else a binary search. Any DC is accepted (it is
    /// turned into Z with the texture's μ_t and σ_t), not only those present in the texture.
    ///
    /// Panics when the selector has several bands (use [`TextureSelector::select_bands`]).
    #[inline]
    pub fn select(&self, dc: f64) -> u32 {
        self.select_bands(std::slice::from_ref(&dc))
    }

    /// The curve for one DC per texture band (in the order given to [`TextureSelector::new`]).
    ///
    /// Panics when `dcs` does not hold one value per band.
    pub fn select_bands(&self, dcs: &[f64]) -> u32 {
        assert_eq!(
            dcs.len(),
            self.n_bands(),
            "select_bands needs one DC per texture band"
        );
        if let Some(t) = &self.table
            && let Some(s) = t.slot(dcs)
        {
            return t.choice[s];
        }
        choose_dcs(&self.rule, &self.moments, dcs)
    }
}

/// The curve for raw DCs: z-scores (eq. 14) then the rule.
fn choose_dcs(rule: &ZRule, moments: &[BandMoments], dcs: &[f64]) -> u32 {
    const STACK: usize = 8;
    let zt = |(dc, m): (&f64, &BandMoments)| z(*dc, m.texture_mean, m.texture_std);
    if dcs.len() <= STACK {
        let mut zs = [0.0; STACK];
        for (o, v) in zs.iter_mut().zip(dcs.iter().zip(moments).map(zt)) {
            *o = v;
        }
        rule.choose(&zs[..dcs.len()])
    } else {
        let zs: Vec<f64> = dcs.iter().zip(moments).map(zt).collect();
        rule.choose(&zs)
    }
}

/// The DC table, when every band is integer and the combinations are few enough.
fn build_table(rule: &ZRule, moments: &[BandMoments], bands: &[TextureBand]) -> Option<DcTable> {
    let levels: Vec<usize> = bands
        .iter()
        .map(|b| b.raster.bit_depth().map(|d| 1usize << d))
        .collect::<Option<_>>()?;
    let total = levels
        .iter()
        .try_fold(1usize, |acc, &l| acc.checked_mul(l))?;
    if total > MAX_TABLE {
        return None;
    }
    let mut strides = vec![1usize; levels.len()];
    for k in (0..levels.len().saturating_sub(1)).rev() {
        strides[k] = strides[k + 1] * levels[k + 1];
    }
    let choice = (0..total)
        .into_par_iter()
        .map(|s| {
            let dcs: Vec<f64> = levels
                .iter()
                .zip(&strides)
                .map(|(&l, &st)| ((s / st) % l) as f64)
                .collect();
            choose_dcs(rule, moments, &dcs)
        })
        .collect();
    Some(DcTable {
        levels,
        strides,
        choice,
    })
}

/// `out[x] = table[dc[x]]`.
#[inline]
fn gather<T: Copy + Into<usize>>(out: &mut [u32], dcs: &[T], table: &[u32]) {
    for (o, &d) in out.iter_mut().zip(dcs) {
        *o = table[d.into()];
    }
}
