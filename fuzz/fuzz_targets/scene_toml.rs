//! Scene files: the text through the whole loader (`Scene::from_text`) in the fixed asset folder
//! `fuzz/scene_assets/`, then the render preparation and a few traced pixels.
//! The checks live in `fuzz/checks.rs`, shared with `tests/it/cli/fuzz_regressions.rs`.
#![no_main]

use libfuzzer_sys::fuzz_target;

#[path = "../checks.rs"]
mod checks;

fuzz_target!(|data: &[u8]| {
    let _ = checks::scene_toml(data);
});
