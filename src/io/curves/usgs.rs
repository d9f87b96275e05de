//! USGS splib07 ASCII curve files. (Implementation to come with the foundation issue.)

use std::path::Path;

use super::CurveFile;
use crate::error::{Error, Result};

/// Read a USGS splib07 ASCII record with its wavelength file.
pub fn read_usgs(path: &Path) -> Result<CurveFile> {
    Err(Error::invalid(format!(
        "{}: USGS ASCII reading is not implemented yet",
        path.display()
    )))
}
