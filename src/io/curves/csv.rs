//! CSV curve files (SPEC §7). (Implementation to come with the foundation issue.)

use std::path::Path;

use super::CurveFile;
use crate::error::{Error, Result};
use crate::spectral::CurveFamily;

/// Read a CSV curve file: header row of names, first column wavelength.
pub fn read_csv(path: &Path) -> Result<CurveFile> {
    Err(Error::invalid(format!("{}: CSV reading is not implemented yet", path.display())))
}

/// Write a family as CSV (`wavelength_um` first column), with `description` as a `#` comment.
pub fn write_csv(path: &Path, _family: &CurveFamily, _description: Option<&str>) -> Result<()> {
    Err(Error::invalid(format!("{}: CSV writing is not implemented yet", path.display())))
}
