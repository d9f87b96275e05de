//! Texture-driven curve selection (SPEC §3): bandpass means, z-scores and the per-pixel choice of
//! a curve of a family from the brightness of one or more texture images.

mod selector;

pub use selector::{BandMoments, TextureBand, TextureSelector, bandpass_mean};
