//! Spectral data model (docs/theory.md §1): a wavelength grid in micrometres and a family of curves
//! on it.

mod family;
mod grid;
mod planck;

pub use family::CurveFamily;
pub use grid::{WavelengthUnit, Wavelengths, parse_wavelength};
pub use planck::planck_radiance;
