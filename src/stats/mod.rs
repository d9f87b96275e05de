//! Statistics of curve families: the expansion of a few measured curves into many (docs/theory.md
//! §2) and the quality report (docs/theory.md §7).
//!
//! One concept a file, in the order the data flows:
//!
//! - [`moments`] — mean vector (eq. 1), centred data, covariance (eq. 2);
//! - [`basis`] — the principal basis Σ = E Λ Eᵀ (eq. 3), by thin SVD or eigendecomposition;
//! - [`lognormal`] — the moment-matched log-normal alternative to clipping;
//! - [`streams`] — one ChaCha8 random stream per synthetic curve;
//! - [`synthesis`] — the back-transform x = E z + m (eq. 6) for a block of curves;
//! - [`clip`] — what happens to values below 0 (and above 1);
//! - [`expansion`] — [`Expansion`], the generator a renderer builds once and draws from;
//! - [`band_major`] — the same curves drawn band by band, for writers of one row per band;
//! - [`quality`] — [`QualityReport`], docs/theory.md §7;
//! - [`expand_plan`] — [`ExpandPlan`], how a drawn family reaches its file (streamed or in
//!   memory, with its provenance).

pub mod band_major;
pub mod basis;
pub mod clip;
pub mod expand_plan;
pub mod expansion;
pub mod lognormal;
pub mod moments;
pub mod quality;
pub mod streams;
pub mod synthesis;

pub use band_major::BandMajorDraw;
pub use basis::{DecompositionPath, PrincipalBasis, RANK_TOLERANCE};
pub use clip::{Clip, ClipCounts};
pub use expand_plan::{
    ExpandOutput, ExpandPlan, ExpandProgress, ExpandRoute, ExpandStage, provenance_line,
    provenance_sidecar,
};
pub use expansion::{DEFAULT_SEED, Expansion, ExpansionOptions, Model, PathChoice};
pub use quality::{Comparison, QualityReport};
