//! Figures of curve families (plotters, drawn into memory and written as PNG).
//!
//! - [`font`] — the bundled DejaVu Sans subset, so text needs no system fonts;
//! - [`family_plot`] — measured curves, the synthetic mean with a ±2σ envelope and a few
//!   synthetic curves against wavelength.

pub mod family_plot;
pub mod font;

pub use family_plot::{FamilyKind, FamilyPlot};
