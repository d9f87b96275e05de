mod convert_cli;
mod curve_formats;
mod envi_errors;
mod envi_roundtrip;
mod geotiff_write;
mod raster_errors;
mod raster_formats;
mod raster_photos;
