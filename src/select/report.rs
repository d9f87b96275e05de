//! The quality report of a selection (docs/theory.md §7): per texture band, the Pearson
//! correlation (eq. 29) between the texture and the bandpass mean of the chosen curves, with μ
//! and σ of both; for the whole map, how many curves were used and how many pixels each took.

use rayon::prelude::*;

use super::moments::BandMoments;
use super::selector::{TextureBand, TextureSelector};
use crate::spectral::CurveFamily;

/// The report of one selection (texture-driven or random).
#[derive(Debug, Clone, serde::Serialize)]
pub struct SelectionReport {
    /// `texture` (docs/theory.md §3) or `random` (docs/theory.md eq. 17, no texture image).
    pub mode: &'static str,
    pub width: usize,
    pub height: usize,
    /// Curves in the family.
    pub curves_in_family: usize,
    /// Distinct curves chosen by at least one pixel.
    pub curves_used: usize,
    /// Pixels that chose each curve, in family order.
    pub pixels_per_curve: Vec<u64>,
    /// One entry per texture band (empty in random mode).
    pub bands: Vec<BandReport>,
    /// Things the user should know (constant texture, negative correlation …).
    pub notes: Vec<String>,
}

/// The report of one texture band.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BandReport {
    /// The texture file.
    pub texture: String,
    /// The declared bandpass `[a, b]`, µm.
    pub bandpass_um: [f64; 2],
    #[serde(flatten)]
    pub moments: BandMoments,
    /// Pearson correlation between the texture's DCs and the bandpass mean of each pixel's
    /// chosen curve; `None` (JSON null) when either is constant.
    pub correlation: Option<f64>,
}

impl SelectionReport {
    /// The report of a texture-driven selection made from `bands`.
    pub fn for_texture(sel: &TextureSelector, bands: &[TextureBand], family: &CurveFamily) -> Self {
        let mut report = Self::counts(
            "texture",
            sel.width(),
            sel.height(),
            sel.index_map(),
            sel.n_curves(),
        );
        for (k, b) in bands.iter().enumerate() {
            let m = sel.moments()[k];
            let means = &sel.curve_means()[k];
            let correlation = pearson(sel, |col, row| b.raster.value(0, col, row), means);
            let name = b.raster.source().display().to_string();
            let (lo, hi) = b.bandpass;
            if m.texture_std == 0.0 {
                let i = sel.index_at(0, 0);
                report.notes.push(format!(
                    "{name} is constant (every pixel is {}): its z-score is 0 everywhere, so every \
                     pixel takes curve {i} ('{}'), the one whose {lo}–{hi} µm mean is nearest the \
                     family's mean",
                    m.texture_mean,
                    family.names()[i as usize]
                ));
            } else if m.family_std == 0.0 {
                report.notes.push(format!(
                    "every curve of the family has the same mean in {lo}–{hi} µm, so {name} \
                     cannot drive the choice there"
                ));
            } else if let Some(r) = correlation
                && r < 0.0
            {
                report.notes.push(format!(
                    "{name}: the chosen curves' {lo}–{hi} µm mean is anti-correlated with the \
                     texture (r = {r:.3}); check the bandpass: a wrong bandpass reverses contrast"
                ));
            }
            report.bands.push(BandReport {
                texture: name,
                bandpass_um: [lo, hi],
                moments: m,
                correlation,
            });
        }
        report
    }

    /// The report of a map without texture bands (the random mode).
    pub fn counts(
        mode: &'static str,
        width: usize,
        height: usize,
        index: &[u32],
        n_curves: usize,
    ) -> Self {
        let mut pixels_per_curve = vec![0u64; n_curves];
        for &i in index {
            pixels_per_curve[i as usize] += 1;
        }
        SelectionReport {
            mode,
            width,
            height,
            curves_in_family: n_curves,
            curves_used: pixels_per_curve.iter().filter(|&&c| c > 0).count(),
            pixels_per_curve,
            bands: Vec::new(),
            notes: Vec::new(),
        }
    }
}

/// Pearson correlation over all pixels between x = `texture(col, row)` and
/// y = `means[chosen curve]`, two-pass with per-row partial sums added in row order (the same
/// result on any number of threads). `None` when either variable is constant.
fn pearson(
    sel: &TextureSelector,
    texture: impl Fn(usize, usize) -> f64 + Sync,
    means: &[f64],
) -> Option<f64> {
    let (w, h) = (sel.width(), sel.height());
    let n = (w * h) as f64;
    let y = |col, row| means[sel.index_at(col, row) as usize];
    let sum_rows = |f: &(dyn Fn(usize) -> [f64; 3] + Sync)| -> [f64; 3] {
        let rows: Vec<[f64; 3]> = (0..h).into_par_iter().map(f).collect();
        rows.iter()
            .fold([0.0; 3], |a, r| [a[0] + r[0], a[1] + r[1], a[2] + r[2]])
    };
    let [sx, sy, _] = sum_rows(&|row| {
        (0..w).fold([0.0; 3], |a, col| {
            [a[0] + texture(col, row), a[1] + y(col, row), 0.0]
        })
    });
    let (mx, my) = (sx / n, sy / n);
    let [sxx, syy, sxy] = sum_rows(&|row| {
        (0..w).fold([0.0; 3], |a, col| {
            let (dx, dy) = (texture(col, row) - mx, y(col, row) - my);
            [a[0] + dx * dx, a[1] + dy * dy, a[2] + dx * dy]
        })
    });
    if sxx > 0.0 && syy > 0.0 {
        Some((sxy / (sxx.sqrt() * syy.sqrt())).clamp(-1.0, 1.0))
    } else {
        None
    }
}
