//! File formats: curve files, ENVI headers, spectral libraries and cubes, map rasters, and the
//! atomic-write discipline every writer follows.

pub mod atomic;
pub(crate) mod block_writer;
pub mod cube_format;
pub mod curves;
pub mod envi;
pub mod georef;
pub mod geotiff;
pub mod raster;
pub mod text;
