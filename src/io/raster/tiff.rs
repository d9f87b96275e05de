//! Reader for tiff rasters. (Implementation to come with the foundation issue.)

use std::path::Path;

use super::Raster;
use crate::error::{Error, Result};

/// Read every band of a tiff image.
pub fn read_tiff(path: &Path) -> Result<Raster> {
    Err(Error::invalid(format!(
        "{}: tiff reading is not implemented yet",
        path.display()
    )))
}
