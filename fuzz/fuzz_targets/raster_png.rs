//! PNG rasters: `parse_png` on any bytes. Must return Ok or Err, never panic, hang or
//! allocate more than the file can hold.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = mottle::io::raster::png::parse_png(data, Path::new("fuzz.png"));
});
