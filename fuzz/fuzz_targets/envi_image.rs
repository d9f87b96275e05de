//! ENVI images: `header NUL data`, read both ways. When both readers accept the file they agree
//! on every value (`read_envi_image`: BIP f32; `read_envi_raster`: band-sequential native
//! samples, which alone refuses non-finite floats).
//! The checks live in `fuzz/checks.rs`, shared with `tests/it/cli/fuzz_regressions.rs`.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../checks.rs"]
mod checks;

fuzz_target!(|data: &[u8]| {
    let _ = checks::envi_image(data);
});
