//! CSV curve files, then the percent check every reader applies.
//! The checks live in `fuzz/checks.rs`, shared with `tests/it/cli/fuzz_regressions.rs`.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../checks.rs"]
mod checks;

fuzz_target!(|data: &[u8]| {
    let _ = checks::curves_csv(data);
});
