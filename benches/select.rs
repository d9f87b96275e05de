//! Criterion benchmarks of curve selection. The end-to-end figures against numpy and
//! `dd` come from `bench/select_peers.sh`; these isolate the parts:
//!
//! - `selector/*`: building a `TextureSelector` on a 2048×2048 texture (tiled from the real
//!   `grass.png`) with a 100-curve × 224-band family: 8-bit (look-up table), float (binary
//!   search), and the plain per-pixel argmin over all curves for comparison;
//! - `cube/bil_256`: writing a 256×256×224 float32 BIL cube (58.7 MB) to `/dev/shm` (or the temp
//!   folder);
//! - `random/2048`: the per-texel random choice for a 2048×2048 map.

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mottle::io::envi::{CubeWriter, Interleave};
use mottle::io::raster::{BandSelection, Raster, Samples, read_raster};
use mottle::select::{
    TextureBand, TextureSelector, ZRule, cube_header, random_index_map, write_selection_cube, z,
};
use mottle::spectral::{CurveFamily, Wavelengths};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

/// 100 smooth random curves on 224 bands, 0.4–2.5 µm (the shape does not matter for speed).
fn family() -> CurveFamily {
    let wl: Vec<f64> = (0..224).map(|k| 0.4 + 2.1 * k as f64 / 223.0).collect();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut values = Vec::new();
    for _ in 0..100 {
        let (a, b): (f64, f64) = (rng.random(), rng.random());
        values.extend(
            wl.iter()
                .map(|w| 0.05 + 0.3 * a + 0.1 * b * (3.0 * w).sin()),
        );
    }
    let names = (0..100).map(|i| format!("c{i}")).collect();
    CurveFamily::new(Wavelengths::new(wl).unwrap(), names, values).unwrap()
}

fn tiled_grass(n: usize) -> Raster {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/data/textures/grass.png");
    let g = read_raster(path, BandSelection::Single).unwrap();
    let Samples::U8(v) = g.samples() else {
        panic!("8-bit")
    };
    let (w, h) = (g.width(), g.height());
    let big: Vec<u8> = (0..n * n)
        .map(|p| v[((p / n) % h) * w + (p % n) % w])
        .collect();
    Raster::new(n, n, 1, Samples::U8(big), "grass-tiled").unwrap()
}

fn selector(c: &mut Criterion) {
    let fam = family();
    let tex = tiled_grass(2048);
    let Samples::U8(v) = tex.samples() else {
        unreachable!()
    };
    let float = Raster::new(
        2048,
        2048,
        1,
        Samples::F32(v.iter().map(|&d| d as f32 * 0.37 + 0.1).collect()),
        "f",
    )
    .unwrap();
    let bp = (0.6, 0.7);
    let mut g = c.benchmark_group("selector");
    g.sample_size(10);
    g.throughput(Throughput::Elements(2048 * 2048));
    g.bench_function("u8_table_2048", |b| {
        b.iter(|| {
            TextureSelector::new(
                &fam,
                &[TextureBand {
                    raster: tex.clone(),
                    bandpass: bp,
                }],
            )
            .unwrap()
        })
    });
    g.bench_function("f32_binary_search_2048", |b| {
        b.iter(|| {
            TextureSelector::new(
                &fam,
                &[TextureBand {
                    raster: float.clone(),
                    bandpass: bp,
                }],
            )
            .unwrap()
        })
    });
    // The reference: every pixel tries every curve.
    let sel = TextureSelector::new(
        &fam,
        &[TextureBand {
            raster: tex.clone(),
            bandpass: bp,
        }],
    )
    .unwrap();
    let m = sel.moments()[0];
    let cz: Vec<f64> = sel.curve_means()[0]
        .iter()
        .map(|&r| z(r, m.family_mean, m.family_std))
        .collect();
    let rule = ZRule::new(&[cz]);
    g.bench_function("naive_argmin_2048", |b| {
        b.iter(|| {
            v.iter()
                .map(|&d| rule.argmin(&[z(d as f64, m.texture_mean, m.texture_std)]))
                .collect::<Vec<u32>>()
        })
    });
    g.finish();
}

fn cube(c: &mut Criterion) {
    let fam = family();
    let sel = TextureSelector::new(
        &fam,
        &[TextureBand {
            raster: tiled_grass(256),
            bandpass: (0.6, 0.7),
        }],
    )
    .unwrap();
    let dir = if std::path::Path::new("/dev/shm").is_dir() {
        tempfile::tempdir_in("/dev/shm").unwrap()
    } else {
        tempfile::tempdir().unwrap()
    };
    let path = dir.path().join("bench.bil");
    let mut g = c.benchmark_group("cube");
    g.sample_size(10);
    g.throughput(Throughput::Bytes(256 * 256 * 224 * 4));
    g.bench_function("bil_256", |b| {
        b.iter(|| {
            let w =
                CubeWriter::create(&path, cube_header(&fam, 256, 256, Interleave::Bil)).unwrap();
            write_selection_cube(w, &fam, sel.index_map(), |_| {}).unwrap();
        })
    });
    g.finish();
}

fn random(c: &mut Criterion) {
    let mut g = c.benchmark_group("random");
    g.throughput(Throughput::Elements(2048 * 2048));
    g.sample_size(10);
    g.bench_function("2048", |b| {
        b.iter(|| random_index_map(black_box(5), 1, 2048, 2048, 100))
    });
    g.finish();
}

criterion_group!(benches, selector, cube, random);
criterion_main!(benches);
