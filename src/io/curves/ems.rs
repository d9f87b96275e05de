//! DIRSIG `.ems` emissivity files. (Implementation to come with the foundation issue.)

use std::path::Path;

use super::CurveFile;
use crate::error::{Error, Result};
use crate::spectral::CurveFamily;

/// Read a `.ems` file (either format) as reflectance = 1 − emissivity on an increasing µm grid.
pub fn read_ems(path: &Path) -> Result<CurveFile> {
    Err(Error::invalid(format!(
        "{}: .ems reading is not implemented yet",
        path.display()
    )))
}

/// Write a family as a `CURVE_BEGIN` `.ems` file (emissivity = 1 − reflectance).
pub fn write_ems(path: &Path, _family: &CurveFamily) -> Result<()> {
    Err(Error::invalid(format!(
        "{}: .ems writing is not implemented yet",
        path.display()
    )))
}
