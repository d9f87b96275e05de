//! Reader for pgm rasters. (Implementation to come with the foundation issue.)

use std::path::Path;

use super::Raster;
use crate::error::{Error, Result};

/// Read every band of a pgm image.
pub fn read_pgm(path: &Path) -> Result<Raster> {
    Err(Error::invalid(format!(
        "{}: pgm reading is not implemented yet",
        path.display()
    )))
}
