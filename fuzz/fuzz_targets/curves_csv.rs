//! CSV curve files: `parse_csv` on any UTF-8 text (the reader refuses non-UTF-8 before parsing),
//! then the percent check every reader applies. Must return Ok or Err, never panic.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(file) = mottle::io::curves::csv::parse_csv(text, Path::new("fuzz.csv")) {
        let _ = file.family.apply_scale(None, "fuzz.csv");
    }
});
