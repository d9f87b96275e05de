//! DIRSIG `.ems`. A family read must survive the writer bit for bit: `format_ems` then
//! `parse_ems` gives the same grid and values (the exact-decimal promise of `ems.rs`).
//! The checks live in `fuzz/checks.rs`, shared with `tests/it/cli/fuzz_regressions.rs`.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../checks.rs"]
mod checks;

fuzz_target!(|data: &[u8]| {
    let _ = checks::curves_ems(data);
});
