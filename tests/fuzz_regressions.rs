//! Fuzzing results replayed on every `cargo test`, through the very checks the fuzz targets run
//! (`fuzz/checks.rs`):
//!
//! - `tests/fuzz_regressions/<target>/<name>`: each input that once crashed, hung or exhausted
//!   memory in a fuzz target (see `fuzz/README.md`), with the message it must now give in
//!   [`EXPECTED`];
//! - `fuzz/corpus_min/<target>/`: the minimised corpus of each target after its campaign
//!   (thousands of small inputs that between them reach every parser branch the fuzzer found),
//!   each of which must be handled without a panic.
//!
//! A new crasher: copy it from `fuzz/artifacts/<target>/` into
//! `tests/fuzz_regressions/<target>/` with a descriptive name, fix the parser, and add its line
//! to [`EXPECTED`].

use std::fs;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

#[path = "../fuzz/checks.rs"]
mod checks;

type Check = fn(&[u8]) -> Option<String>;

const TARGETS: &[(&str, Check)] = &[
    ("curves_csv", checks::curves_csv),
    ("curves_usgs", checks::curves_usgs),
    ("curves_ems", checks::curves_ems),
    ("envi_header", checks::envi_header),
    ("envi_sli", checks::envi_sli),
    ("envi_image", checks::envi_image),
    ("raster_pgm", checks::raster_pgm),
    ("raster_png", checks::raster_png),
    ("raster_tiff", checks::raster_tiff),
    ("scene_toml", checks::scene_toml),
    ("obj_mesh", checks::obj_mesh),
];

/// (target, regression file, piece of the message it must give; `None` = must be accepted).
#[rustfmt::skip]
const EXPECTED: &[(&str, &str, Option<&str>)] = &[
    // Out of memory before the fix: a 16×67108864 gray+alpha IHDR over 357 bytes made
    // `read_png` allocate a 2 GiB frame buffer (found by raster_png in 2 s on the unfixed code).
    ("raster_png", "oom_16x67108864_gray_alpha", Some("PNG declares 16×67108864 pixels")),
    // The same claim made by hand: 30000×30000 RGBA 16-bit (7.2 GB) over 68 bytes.
    ("raster_png", "huge_claim_rgba16", Some("more than the 68-byte file can hold")),
];

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut v: Vec<PathBuf> = entries.map(|e| e.unwrap().path()).collect();
    v.sort();
    v
}

/// Run `check` on `input`, turning a panic into an error naming the file.
fn replay(check: Check, input: &Path) -> Result<Option<String>, String> {
    let data = fs::read(input).unwrap();
    catch_unwind(AssertUnwindSafe(|| check(&data))).map_err(|p| {
        let what = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        format!("{}: panicked: {what}", input.display())
    })
}

fn check_of(target: &str) -> Check {
    TARGETS
        .iter()
        .find(|(t, _)| *t == target)
        .unwrap_or_else(|| panic!("unknown target {target}"))
        .1
}

#[test]
fn every_recorded_crasher_now_gives_its_message() {
    let root = repo().join("tests/fuzz_regressions");
    let mut failures = Vec::new();
    let mut seen = 0;
    for (target, _) in TARGETS {
        for input in files(&root.join(target)) {
            seen += 1;
            let name = input.file_name().unwrap().to_string_lossy().into_owned();
            let Some((_, _, want)) = EXPECTED.iter().find(|(t, n, _)| t == target && *n == name)
            else {
                failures.push(format!("{target}/{name}: no line in EXPECTED"));
                continue;
            };
            match (replay(check_of(target), &input), want) {
                (Err(panic), _) => failures.push(panic),
                (Ok(None), None) => {}
                (Ok(Some(msg)), Some(w)) if msg.contains(w) => {}
                (Ok(got), want) => {
                    failures.push(format!("{target}/{name}: gave {got:?}, expected {want:?}"))
                }
            }
        }
    }
    assert_eq!(
        seen,
        EXPECTED.len(),
        "EXPECTED lists files that are not there"
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_minimised_corpus_input_is_handled_without_panic() {
    let root = repo().join("fuzz/corpus_min");
    let mut failures = Vec::new();
    let mut counts = Vec::new();
    for (target, check) in TARGETS {
        let inputs = files(&root.join(target));
        counts.push(format!("{target} {}", inputs.len()));
        for input in inputs {
            if let Err(panic) = replay(*check, &input) {
                failures.push(panic);
            }
        }
    }
    eprintln!("replayed: {}", counts.join(", "));
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
