//! ENVI image reader. (Implementation to come with the foundation issue.)

use std::path::Path;

use super::header::EnviHeader;
use crate::error::{Error, Result};
use crate::io::raster::Raster;

/// A whole ENVI image read into memory as f32, pixel-interleaved (BIP):
/// `data[(line·samples + sample)·bands + band]`.
#[derive(Debug, Clone)]
pub struct EnviImage {
    pub header: EnviHeader,
    pub data: Vec<f32>,
}

/// Read an ENVI image given its header or its data file.
pub fn read_envi_image(path: &Path) -> Result<EnviImage> {
    Err(Error::invalid(format!(
        "{}: ENVI image reading is not implemented yet",
        path.display()
    )))
}

/// Read an ENVI image (header or data path) as a map raster in its native sample type.
pub fn read_envi_raster(path: &Path) -> Result<Raster> {
    Err(Error::invalid(format!(
        "{}: ENVI raster reading is not implemented yet",
        path.display()
    )))
}
