//! ENVI headers (decoded lossily, as `EnviHeader::read` does). A header accepted must survive the
//! writer: `to_text` then `parse` keeps the layout and the spectral lists (names may have `,{}`
//! replaced, so only their count is compared).
//! The checks live in `fuzz/checks.rs`, shared with `tests/it/cli/fuzz_regressions.rs`.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../checks.rs"]
mod checks;

fuzz_target!(|data: &[u8]| {
    let _ = checks::envi_header(data);
});
