//! ENVI spectral libraries (`.sli` + `.hdr`). (Implementation to come with the foundation issue.)

use std::path::Path;

use crate::error::{Error, Result};
use crate::spectral::CurveFamily;

/// Read an ENVI spectral library (the `.sli` path; its header beside it).
pub fn read_sli(path: &Path) -> Result<CurveFamily> {
    Err(Error::invalid(format!(
        "{}: SLI reading is not implemented yet",
        path.display()
    )))
}

/// Write an ENVI spectral library with `spectra names`, `wavelength` and `description`.
pub fn write_sli(path: &Path, _family: &CurveFamily, _description: Option<&str>) -> Result<()> {
    Err(Error::invalid(format!(
        "{}: SLI writing is not implemented yet",
        path.display()
    )))
}
