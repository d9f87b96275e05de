//! Criterion benchmarks of the curve-set expansion:
//!
//! - `expand_20x2151`: 20 measured curves × 2151 bands (the first 20 of USGS splib07
//!   `mineral_feldspar.csv` from the shared data folder — `$MOTTLE_SHARED_DATA` or
//!   `../shared/data`; without it, the first 20 of the repository's marsh-canopy curves, 1742
//!   bands) → 10 000 curves;
//! - `expand_500x224`: a full-rank class, 500 curves × 224 bands (marsh canopy resampled to
//!   224 bands over 0.40–2.40 µm, 500 curves drawn from it plus N(0, 0.003²) white noise) →
//!   10 000 curves.
//!
//! - `expand_5x1856`: 5 conifer-needle curves × 1856 bands → 100 curves (compute only);
//! - `synthesis_19x2151x32`: the back-transform kernel alone, AVX2-dispatched and baseline;
//! - `csv_row_10000`: printing one CSV row of 10 000 values (7 decimals, and shortest);
//! - `ems_text_61x2151`: the `.ems` text of one streamed block, 61 curves × 2151 bands (7
//!   decimals, and full precision).
//!
//! The two large jobs have `compute` (build the expansion and draw the family, in memory) and
//! `end_to_end` (read the input CSV, expand, draw band by band and write the CSV at 7 decimals —
//! what `mottle expand` does). Outputs go to
//! /dev/shm when it exists, so the disk is not timed. `bench/run_expand_bench.sh` runs the same
//! jobs through the CLI and numpy.

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{Criterion, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;

use mottle::io::curves::csv::write_csv_bands;
use mottle::io::curves::numerals::Precision;
use mottle::io::curves::{ReadOptions, WriteOptions, read_curves, write_curves};
use mottle::spectral::{CurveFamily, Wavelengths};
use mottle::stats::{Clip, Expansion};

fn repo(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

fn first_curves(f: &CurveFamily, n: usize) -> CurveFamily {
    let names = f.names()[..n].to_vec();
    CurveFamily::new(
        f.wavelengths().clone(),
        names,
        f.values()[..n * f.n_bands()].to_vec(),
    )
    .unwrap()
}

fn rank_deficient_input() -> CurveFamily {
    // The shared data folder: $MOTTLE_SHARED_DATA, or ../shared/data beside the repository.
    let base = std::env::var_os("MOTTLE_SHARED_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo("../shared/data"));
    let shared = base.join("spectra/usgs_splib07/mineral_feldspar.csv");
    let (path, what) = if shared.exists() {
        (shared, "mineral_feldspar.csv")
    } else {
        (
            repo("data/spectra/usgs_splib07/vegetation_marsh_canopy.csv"),
            "marsh canopy (shared data absent)",
        )
    };
    let f = first_curves(
        &read_curves(&path, &ReadOptions::default()).unwrap().family,
        20,
    );
    eprintln!(
        "rank-deficient input: 20 curves of {what}, {} bands",
        f.n_bands()
    );
    f
}

fn full_rank_input() -> CurveFamily {
    let marsh = read_curves(
        repo("data/spectra/usgs_splib07/vegetation_marsh_canopy.csv"),
        &ReadOptions::default(),
    )
    .unwrap()
    .family;
    let grid = Wavelengths::new((0..224).map(|k| 0.40 + 2.0 * k as f64 / 223.0).collect()).unwrap();
    let class = marsh.resample(&grid).unwrap();
    let drawn = Expansion::from_family(&class)
        .unwrap()
        .draw(500, 7, Clip::None)
        .unwrap();
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(7);
    let noisy: Vec<f64> = drawn
        .values()
        .iter()
        .map(|v| (v + 0.003 * rng.sample::<f64, _>(StandardNormal)).max(0.0))
        .collect();
    CurveFamily::new(grid, drawn.names().to_vec(), noisy).unwrap()
}

/// What `mottle expand IN -o OUT --count 10000` does: read, decompose, draw band by band and
/// write the CSV at 7 decimals (no family is built).
fn end_to_end(input: &Path, output: &Path) {
    let measured = read_curves(input, &ReadOptions::default()).unwrap().family;
    let e = Expansion::from_family(&measured).unwrap();
    let draw = e.band_major(10_000, 1995, Clip::Zero).unwrap();
    write_csv_bands(
        output,
        Some("bench"),
        e.wavelengths(),
        &Expansion::curve_names(10_000),
        Precision::Decimals(7),
        &|bands, tile| {
            draw.fill_bands(bands, tile);
        },
    )
    .unwrap();
}

fn bench_job(c: &mut Criterion, name: &str, input: CurveFamily) {
    let dir = if Path::new("/dev/shm").is_dir() {
        tempfile::tempdir_in("/dev/shm").unwrap()
    } else {
        tempfile::tempdir().unwrap()
    };
    let in_path = dir.path().join("in.csv");
    write_curves(&in_path, &input, &WriteOptions::default()).unwrap();
    let out_path = dir.path().join("out.csv");
    let mut g = c.benchmark_group(name);
    g.sample_size(10);
    g.bench_function("compute", |b| {
        b.iter(|| {
            let e = Expansion::from_family(black_box(&input)).unwrap();
            black_box(e.draw(10_000, 1995, Clip::Zero).unwrap())
        })
    });
    g.bench_function("end_to_end", |b| b.iter(|| end_to_end(&in_path, &out_path)));
    g.finish();
}

/// The small case: 5 conifer-needle curves × 1856 bands → the default 100 curves.
fn bench_small(c: &mut Criterion) {
    let conifer = read_curves(
        repo("data/spectra/usgs_splib07/vegetation_conifer_needles.csv"),
        &ReadOptions::default(),
    )
    .unwrap()
    .family;
    let mut g = c.benchmark_group("expand_5x1856");
    g.bench_function("compute_100", |b| {
        b.iter(|| {
            let e = Expansion::from_family(black_box(&conifer)).unwrap();
            black_box(e.draw(100, 1995, Clip::Zero).unwrap())
        })
    });
    g.finish();
}

/// The back-transform kernel alone (rank 19, 2151 bands, 32 curves — one parallel task), in the
/// dispatched version (AVX2 where available) and the baseline one.
fn bench_kernel(c: &mut Criterion) {
    use mottle::stats::synthesis::{synthesise, synthesise_portable};
    let (b, r, n) = (2151, 19, 32);
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(1);
    let location: Vec<f64> = (0..b).map(|_| rng.random::<f64>()).collect();
    let loadings: Vec<f64> = (0..r * b).map(|_| rng.random::<f64>() - 0.5).collect();
    let z: Vec<f64> = (0..n * r).map(|_| rng.sample(StandardNormal)).collect();
    let mut out = vec![0.0; n * b];
    let mut g = c.benchmark_group("synthesis_19x2151x32");
    g.bench_function("dispatched", |bch| {
        bch.iter(|| synthesise(&location, &loadings, black_box(&z), &mut out))
    });
    g.bench_function("portable", |bch| {
        bch.iter(|| synthesise_portable(&location, &loadings, black_box(&z), &mut out))
    });
    g.finish();
}

/// Printing one CSV row of 10 000 reflectances (uniform in 0..1, as drawn) at the default 7
/// decimals and at full precision.
fn bench_row_text(c: &mut Criterion) {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(3);
    let row: Vec<f64> = (0..10_000).map(|_| rng.random::<f64>()).collect();
    let mut out = Vec::new();
    let mut buf = zmij::Buffer::new();
    let mut g = c.benchmark_group("csv_row_10000");
    for (name, p) in [
        ("decimals_7", Precision::Decimals(7)),
        ("shortest", Precision::Shortest),
    ] {
        g.bench_function(name, |bch| {
            bch.iter(|| {
                out.clear();
                p.push_row(&mut out, black_box(&row), &mut buf);
                black_box(out.len())
            })
        });
    }
    g.finish();
}

/// The `.ems` text of 61 curves × 2151 bands (one block of the streamed writer: 1 MiB of values)
/// of reflectances uniform in 0..1, rounded to 7 decimals as `mottle expand` writes them, and at
/// full precision.
fn bench_ems_text(c: &mut Criterion) {
    use mottle::io::curves::ems::format_ems;
    use mottle::io::curves::numerals::round_to_decimals;
    let (n, b) = (61, 2151);
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(5);
    let wl = Wavelengths::new((0..b).map(|i| 0.35 + 0.001 * i as f64).collect()).unwrap();
    let full: Vec<f64> = (0..n * b).map(|_| rng.random::<f64>()).collect();
    let rounded = full.iter().map(|&v| round_to_decimals(v, 7)).collect();
    let names: Vec<String> = (0..n).map(|i| format!("c{i}")).collect();
    let mut g = c.benchmark_group("ems_text_61x2151");
    for (name, values) in [("decimals_7", rounded), ("full_precision", full)] {
        let family = CurveFamily::new(wl.clone(), names.clone(), values).unwrap();
        g.bench_function(name, |bch| {
            bch.iter(|| black_box(format_ems(&family).len()))
        });
    }
    g.finish();
}

fn benches(c: &mut Criterion) {
    bench_ems_text(c);
    bench_row_text(c);
    bench_kernel(c);
    bench_small(c);
    bench_job(c, "expand_20x2151", rank_deficient_input());
    bench_job(c, "expand_500x224", full_rank_input());
}

criterion_group!(expand, benches);
criterion_main!(expand);
