//! Texture-driven curve selection (SPEC §3): bandpass means, z-scores and the per-pixel choice of a curve.
