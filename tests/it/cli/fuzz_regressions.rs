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

#[path = "../../../fuzz/checks.rs"]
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
    // The BVH and a brute-force loop disagreed on which of two overlapping coplanar slivers
    // (4 km long) a ray meets first: their f32 distances differ by 5 ulps of round-off, more
    // than the box padding, at one true (f64) distance. Not a BVH fault; obj_mesh now accepts
    // such a near-tie (found by obj_mesh in 22 s).
    ("obj_mesh", "coplanar_slivers_near_tie", None),
    // The f32 triangle test put a 4 km sliver seen from 8 km 4 units too near (8075.97 for a
    // true 8080.00), ahead of surfaces truly at 8078.75; the BVH culled its box and answered
    // right, the brute-force loop ranked by f32 did not. obj_mesh now compares true distances
    // (found by obj_mesh after 100 s with the first fix; the f32 ranking is noted in
    // fuzz/README.md).
    ("obj_mesh", "sliver_f32_distance_error", None),
    // Crash: a vertex at y = −2·10²⁰⁹ (finite in f64) became infinite in the tracer's f32
    // frame, the boxes NaN, and a traversal entered an empty child and indexed slot 2²⁷ − 1 of
    // one triangle (found by obj_mesh after 60 s with the second fix). Now refused when the BVH
    // is built; rays too far for f32 see nothing.
    ("obj_mesh", "vertex_at_1e209", Some("the tracer works in f32 around the scene's centre, so every vertex must lie within 1e15 of it")),
    // Claims a scene file makes, bounded before anything is allocated or started by them
    // (found while writing scene_toml: each made the loader or the render preparation start a
    // million threads, draw 4·10⁶ × 5 curve values, or allocate per pixel of a 2⁴⁰-pixel image).
    ("scene_toml", "threads_1000000", Some("fuzz.toml:21: [render] threads = 1000000: expected 0 (one per core) to 1024")),
    ("scene_toml", "expand_4000000", Some("fuzz.toml:13: material 'soil': expand = 4000000: expected at most 65535 curves")),
    ("scene_toml", "size_1048576_square", Some("fuzz.toml:6: [camera]: camera size 1048576×1048576 = 1099511627776 pixels: expected at most 268435456")),
    // The "no triangles" refusal did not name the scene file.
    ("scene_toml", "no_objects", Some("fuzz.toml: the scene has no triangles")),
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
    let mut inputs: Vec<(Check, PathBuf)> = Vec::new();
    let mut counts = Vec::new();
    for (target, check) in TARGETS {
        let files = files(&root.join(target));
        counts.push(format!("{target} {}", files.len()));
        inputs.extend(files.into_iter().map(|f| (*check, f)));
    }
    eprintln!("replayed: {}", counts.join(", "));
    // Replayed on every core (a scene input loads a whole scene, and the scene inputs are most
    // of the time); each input is independent, so the verdict does not depend on the split.
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get());
    let chunk = inputs.len().div_ceil(workers).max(1);
    let failures: Vec<String> = std::thread::scope(|scope| {
        let handles: Vec<_> = inputs
            .chunks(chunk)
            .map(|part| {
                scope.spawn(move || {
                    part.iter()
                        .filter_map(|(check, input)| replay(*check, input).err())
                        .collect::<Vec<String>>()
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().expect("a replay worker"))
            .collect()
    });
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
