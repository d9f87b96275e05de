//! GeoTIFF output: tiled, DEFLATE-compressed, band-interleaved images with their map
//! registration (geokeys), no-data value and band metadata, written streamed
//! ([`GeoTiffWriter`]), optionally laid out as a Cloud-Optimized GeoTIFF. Reading GeoTIFF is
//! `io::raster::tiff` (pixels) and `io::georef` (geokeys).

mod ifd;
mod metadata;
mod writer;

pub use metadata::BandMetadata;
pub use writer::{DEFLATE_LEVEL, GeoTiffWriter, SCALE_FACTOR_KEY, STRIP_BUDGET, TiffLayout};
