//! `Expansion`: a few measured curves of one class turned into a generator of many synthetic
//! curves with the same mean vector and covariance (docs/theory.md §2).
//!
//! Build it once ([`Expansion::from_family`]): it keeps the mean m (eq. 1) and the principal basis
//! of the covariance (eqs. 2–3). Each synthetic curve then takes independent normal draws
//! zⱼ ~ N(0, λⱼ) (eq. 5) and is x = E z + m (eq. 6), followed by the clipping rule. Curve `index` of
//! a draw with `seed` uses its own random stream ([`super::streams`]), so
//! [`Expansion::draw`] on any number of threads and [`Expansion::curve`] for one index return the
//! same bits.
//!
//! ```
//! use mottle::spectral::{CurveFamily, Wavelengths};
//! use mottle::stats::{Clip, Expansion};
//!
//! let wl = Wavelengths::new(vec![0.5, 0.6, 0.7]).unwrap();
//! let measured = CurveFamily::new(
//!     wl,
//!     vec!["a".into(), "b".into(), "c".into()],
//!     vec![0.10, 0.20, 0.30, 0.12, 0.25, 0.31, 0.09, 0.18, 0.33],
//! )
//! .unwrap();
//! let expansion = Expansion::from_family(&measured).unwrap();
//! let family = expansion.draw(1000, 42, Clip::Zero).unwrap();
//! assert_eq!(family.n_curves(), 1000);
//! // Curve 17 drawn alone is curve 17 of the family.
//! assert_eq!(expansion.curve(42, 17, Clip::Zero), family.curve(17));
//! ```

use rayon::prelude::*;

use super::basis::{DecompositionPath, PrincipalBasis};
use super::clip::{Clip, ClipCounts};
use super::lognormal;
use super::moments::{centred_matrix, covariance_from_centred, mean_vector};
use super::streams::CurveStreams;
use super::synthesis::synthesise;
use crate::error::{Error, Result};
use crate::spectral::{CurveFamily, Wavelengths};

/// The seed used when none is given: 1995, the year of Schott et al.'s texture paper that the
/// expansion comes from. Written into every expanded file's metadata.
pub const DEFAULT_SEED: u64 = 1995;

/// Curves drawn per parallel task. Fixed, so the split does not depend on the thread count
/// (and it would not matter anyway: every curve has its own stream).
const CHUNK: usize = 32;

/// The distribution synthetic curves are drawn from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Model {
    /// docs/theory.md §2: multivariate normal with the measured mean and covariance (then clipped).
    #[default]
    Gaussian,
    /// Moment-matched multivariate log-normal ([`super::lognormal`]): positive by construction,
    /// same mean and covariance up to the positive-definite projection of its log covariance.
    LogNormal,
}

impl Model {
    /// Parse `gaussian` or `lognormal`.
    pub fn parse(text: &str) -> Result<Self> {
        match text.trim().to_ascii_lowercase().replace('-', "").as_str() {
            "gaussian" | "normal" => Ok(Model::Gaussian),
            "lognormal" => Ok(Model::LogNormal),
            _ => Err(Error::usage(format!(
                "'{text}' is not a model: expected gaussian (docs/theory.md §2, clipped) or lognormal \
                 (positive by construction, moment-matched)"
            ))),
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Model::Gaussian => "gaussian",
            Model::LogNormal => "lognormal",
        }
    }
}

/// Which decomposition to use; `Auto` follows docs/theory.md §2 (thin SVD when N − 1 < B).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PathChoice {
    #[default]
    Auto,
    Force(DecompositionPath),
}

/// Options for building an [`Expansion`].
#[derive(Debug, Clone, Copy, Default)]
pub struct ExpansionOptions {
    pub model: Model,
    /// Only for the Gaussian model; the log-normal model always uses the eigen path.
    pub path: PathChoice,
}

/// A generator of synthetic curves for one material class.
#[derive(Debug, Clone)]
pub struct Expansion {
    wavelengths: Wavelengths,
    model: Model,
    n_source: usize,
    /// (eq. 1) The measured mean, in reflectance.
    mean: Vec<f64>,
    /// Where draws are centred in the drawing space: m (Gaussian) or μ (log space).
    location: Vec<f64>,
    /// Principal basis of the drawing-space covariance.
    basis: PrincipalBasis,
    /// Row j = √λⱼ·eⱼ, r×B row-major: x = location + Σⱼ (standard normal)ⱼ · row j.
    loadings: Vec<f64>,
    /// Band pairs the log-normal moment match could not represent (see [`super::lognormal`]).
    unmatched_pairs: usize,
}

impl Expansion {
    /// The docs/theory.md §2 expansion (Gaussian model, automatic path) of a measured family.
    pub fn from_family(family: &CurveFamily) -> Result<Self> {
        Self::with_options(family, &ExpansionOptions::default())
    }

    /// Build an expansion with a chosen model and path. Refuses fewer than two curves and
    /// curves that are all identical (zero covariance).
    pub fn with_options(family: &CurveFamily, opts: &ExpansionOptions) -> Result<Self> {
        let n = family.n_curves();
        let b = family.n_bands();
        if n < 2 {
            return Err(Error::invalid(format!(
                "an expansion needs at least 2 measured curves (the covariance divides by N − 1), \
                 got {n} ('{}')",
                family.names()[0]
            )));
        }
        if (1..n).all(|i| family.curve(i) == family.curve(0)) {
            return Err(Error::invalid(format!(
                "all {n} measured curves are identical ('{}' …): their covariance is zero, so \
                 every synthetic curve would be a copy of that one curve; give measured curves \
                 that differ",
                family.names()[0]
            )));
        }
        let mean = mean_vector(family);
        let centred = centred_matrix(family, &mean);
        let (location, basis, unmatched_pairs) = match opts.model {
            Model::Gaussian => {
                let path = match opts.path {
                    PathChoice::Auto => DecompositionPath::for_shape(n, b),
                    PathChoice::Force(p) => p,
                };
                let basis = match path {
                    DecompositionPath::ThinSvd => PrincipalBasis::from_centred(centred.as_ref())?,
                    DecompositionPath::Eigen => PrincipalBasis::from_covariance(
                        covariance_from_centred(centred.as_ref()).as_ref(),
                    )?,
                };
                (mean.clone(), basis, 0)
            }
            Model::LogNormal => {
                let cov = covariance_from_centred(centred.as_ref());
                let (mu, log_cov, raised) =
                    lognormal::log_space_moments(&mean, cov.as_ref(), family.wavelengths())?;
                (
                    mu,
                    PrincipalBasis::from_covariance(log_cov.as_ref())?,
                    raised,
                )
            }
        };
        if basis.rank() == 0 {
            return Err(Error::invalid(format!(
                "the {n} measured curves have no variance above round-off: every synthetic curve \
                 would be their mean"
            )));
        }
        let mut loadings = Vec::with_capacity(basis.rank() * b);
        for (j, &lambda) in basis.eigenvalues().iter().enumerate() {
            let s = lambda.sqrt();
            loadings.extend(basis.vector(j).iter().map(|e| s * e));
        }
        Ok(Expansion {
            wavelengths: family.wavelengths().clone(),
            model: opts.model,
            n_source: n,
            mean,
            location,
            basis,
            loadings,
            unmatched_pairs,
        })
    }

    /// Draw `count` curves named `synthetic_00001` … (curve `i` is named `i + 1`).
    pub fn draw(&self, count: usize, seed: u64, clip: Clip) -> Result<CurveFamily> {
        Ok(self.draw_with_counts(count, seed, clip)?.0)
    }

    /// [`Expansion::draw`], also returning how many values the clipping rule changed.
    pub fn draw_with_counts(
        &self,
        count: usize,
        seed: u64,
        clip: Clip,
    ) -> Result<(CurveFamily, ClipCounts)> {
        self.draw_with_progress(count, seed, clip, &|_| {})
    }

    /// [`Expansion::draw_with_counts`] calling `progress(curves_done)` after every chunk (from
    /// any thread), for progress bars.
    pub fn draw_with_progress(
        &self,
        count: usize,
        seed: u64,
        clip: Clip,
        progress: &(dyn Fn(usize) + Sync),
    ) -> Result<(CurveFamily, ClipCounts)> {
        let mut values = self.allocate(count)?;
        let b = self.n_bands();
        let counts = self.draw_into(0, seed, clip, &mut values, &|block| {
            progress(block.len() / b)
        })?;
        let family = CurveFamily::new(self.wavelengths.clone(), Self::curve_names(count), values)?;
        Ok((family, counts))
    }

    /// A zeroed buffer for `count` curves (count × B values), refusing 0 and sizes that cannot
    /// be allocated.
    pub fn allocate(&self, count: usize) -> Result<Vec<f64>> {
        let b = self.n_bands();
        curve_buffer(count, count.checked_mul(b), || {
            format!("{count} curves × {b} bands")
        })
    }

    /// The model's transform and the clipping rule on drawn values x (any number of whole or
    /// partial curves: both act value by value): eˣ under the log-normal model, then `clip`.
    pub(super) fn finish_values(&self, clip: Clip, values: &mut [f64]) -> ClipCounts {
        if self.model == Model::LogNormal {
            values.iter_mut().for_each(|v| *v = v.exp());
        }
        clip.apply(values)
    }

    /// Draw curves `first, first + 1, …` into `out` (curve after curve, B values each; its
    /// length must be a whole number of curves), in parallel. The same bits as
    /// [`Expansion::curve`] for each index. `after_block` sees every block of curves as soon as
    /// it is drawn (while it is in cache), from any thread: for progress bars, or to round the
    /// values for output.
    pub fn draw_into(
        &self,
        first: u64,
        seed: u64,
        clip: Clip,
        out: &mut [f64],
        after_block: &(dyn Fn(&mut [f64]) + Sync),
    ) -> Result<ClipCounts> {
        let b = self.n_bands();
        if !out.len().is_multiple_of(b) {
            return Err(Error::invalid(format!(
                "a buffer of {} values does not hold a whole number of {b}-band curves",
                out.len()
            )));
        }
        let streams = CurveStreams::new(seed);
        Ok(out
            .par_chunks_mut(CHUNK * b)
            .enumerate()
            .map(|(k, block)| {
                let c = self.fill_block(&streams, first + (k * CHUNK) as u64, clip, block);
                after_block(block);
                c
            })
            .reduce(ClipCounts::default, |a, c| a + c))
    }

    /// Names of a drawn family: `synthetic_00001` … (curve index i is named i + 1; at least five
    /// digits, more for larger families).
    pub fn curve_names(count: usize) -> Vec<String> {
        let width = count.to_string().len().max(5);
        (1..=count)
            .map(|i| format!("synthetic_{i:0width$}"))
            .collect()
    }

    /// Curve `index` of the family drawn with `seed` (identical to `draw(n, seed, clip)` row
    /// `index` for any n > index).
    pub fn curve(&self, seed: u64, index: u64, clip: Clip) -> Vec<f64> {
        let mut out = vec![0.0; self.n_bands()];
        self.curve_into(seed, index, clip, &mut out);
        out
    }

    /// [`Expansion::curve`] into a caller's buffer of B values (no allocation but the draws).
    pub fn curve_into(&self, seed: u64, index: u64, clip: Clip, out: &mut [f64]) -> ClipCounts {
        assert_eq!(
            out.len(),
            self.n_bands(),
            "curve_into needs a buffer of one value per band"
        );
        self.fill_block(&CurveStreams::new(seed), index, clip, out)
    }

    /// Draw consecutive curves `first, first + 1, …` into `out` (a whole number of curves).
    fn fill_block(
        &self,
        streams: &CurveStreams,
        first: u64,
        clip: Clip,
        out: &mut [f64],
    ) -> ClipCounts {
        let b = self.n_bands();
        let r = self.rank();
        let c_count = out.len() / b;
        let mut z = vec![0.0; c_count * r];
        for (c, zc) in z.chunks_exact_mut(r).enumerate() {
            streams.standard_normals(first + c as u64, zc);
        }
        synthesise(&self.location, &self.loadings, &z, out);
        self.finish_values(clip, out)
    }

    pub fn wavelengths(&self) -> &Wavelengths {
        &self.wavelengths
    }
    pub fn n_bands(&self) -> usize {
        self.wavelengths.len()
    }
    /// Number of measured curves N the expansion was built from.
    pub fn n_source(&self) -> usize {
        self.n_source
    }
    pub fn model(&self) -> Model {
        self.model
    }
    /// (eq. 1) The measured mean vector (reflectance).
    pub fn mean(&self) -> &[f64] {
        &self.mean
    }
    /// Row j = √λⱼ·eⱼ of the back-transform (r × B, row-major).
    pub(super) fn loadings(&self) -> &[f64] {
        &self.loadings
    }
    /// Centre of the draws in the drawing space: the mean (Gaussian) or μ (log space).
    pub fn location(&self) -> &[f64] {
        &self.location
    }
    /// The principal basis: eigenvalues λ and eigenvectors E of the drawing-space covariance.
    pub fn basis(&self) -> &PrincipalBasis {
        &self.basis
    }
    /// Retained eigenvalues λ₁ ≥ … ≥ λ_r.
    pub fn eigenvalues(&self) -> &[f64] {
        self.basis.eigenvalues()
    }
    /// Effective rank r (eigenvalues above 1e-12 of the largest).
    pub fn rank(&self) -> usize {
        self.basis.rank()
    }
    /// The decomposition that was used.
    pub fn path(&self) -> DecompositionPath {
        self.basis.path()
    }
    /// Band pairs whose log-normal moment match was impossible (always 0 for the Gaussian).
    pub fn unmatched_pairs(&self) -> usize {
        self.unmatched_pairs
    }
    /// Exact mean and covariance of the unclipped model: (m, E Λ Eᵀ) for the Gaussian, the
    /// log-normal moments ([`lognormal::reflectance_moments`]) otherwise. O(r·B²).
    pub fn model_moments(&self) -> (Vec<f64>, faer::Mat<f64>) {
        match self.model {
            Model::LogNormal => lognormal::reflectance_moments(&self.location, &self.basis),
            Model::Gaussian => (self.mean.clone(), self.basis.covariance()),
        }
    }
}

/// A zeroed buffer of `len` values for `count` synthetic curves (`len` = `None` when the size
/// overflowed), refusing 0 curves and sizes that cannot be allocated; `what` describes the
/// buffer for the message ("20 curves × 2151 bands").
pub(super) fn curve_buffer(
    count: usize,
    len: Option<usize>,
    what: impl FnOnce() -> String,
) -> Result<Vec<f64>> {
    if count == 0 {
        return Err(Error::usage(
            "--count 0: expected at least 1 synthetic curve",
        ));
    }
    let len = len
        .filter(|&l| l <= isize::MAX as usize / 8)
        .ok_or_else(|| Error::usage(format!("--count {count}: {} do not fit in memory", what())))?;
    Ok(vec![0.0; len])
}
