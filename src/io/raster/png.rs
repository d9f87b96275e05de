//! Reader for png rasters. (Implementation to come with the foundation issue.)

use std::path::Path;

use super::Raster;
use crate::error::{Error, Result};

/// Read every band of a png image.
pub fn read_png(path: &Path) -> Result<Raster> {
    Err(Error::invalid(format!("{}: png reading is not implemented yet", path.display())))
}
