//! The sensor stage alone (docs/render.md "The sensor"): noise draws and the streamed PSF on a
//! demo-sized cube (512 × 512 pixels, 199 bands), one thread. `cargo bench --bench sensor`.
//!
//! `noise-draws-cpu/…` times one pixel of 199 bands in CPU time of the benchmark thread (it
//! stays meaningful on a shared machine; ns a draw = time / 199, and criterion prints the
//! draws a second): the generator of the sensor's noise in both its builds, against the
//! generator it replaced — a SplitMix64 stream per pixel with `rand_distr`'s ziggurat — as the
//! peer in the same run.

use std::convert::Infallible;
use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mottle::render::normals::Lanes;
use mottle::render::{PsfStream, SensorNoise};
use mottle::scene::{Noise, Psf};
use rand::{RngExt, TryRng};
use rand_distr::StandardNormal;

#[path = "support/cpu_time.rs"]
mod cpu_time;
use cpu_time::CpuTime;

const SIDE: usize = 512;
const BANDS: usize = 199;

fn noise(c: &mut Criterion) {
    let n = SensorNoise::new(&Noise::PerBand(vec![0.01; BANDS]), 1);
    let mut row = vec![0.3f32; SIDE * BANDS];
    c.bench_function("noise, one 512-pixel row of 199 bands", |b| {
        b.iter(|| {
            for (x, px) in row.chunks_exact_mut(BANDS).enumerate() {
                n.apply(x as u32, 7, px);
            }
        })
    });
}

/// The generator before the counter-based one: SplitMix64 (Steele, Lea & Flood 2014) started
/// per pixel, one ziggurat normal a value.
struct SplitMix64(u64);

impl SplitMix64 {
    fn pixel(key: u64, col: u32, row: u32) -> SplitMix64 {
        SplitMix64(mix64(key ^ mix64(((row as u64) << 32) | col as u64)))
    }
}

fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl TryRng for SplitMix64 {
    type Error = Infallible;
    fn try_next_u64(&mut self) -> Result<u64, Infallible> {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        Ok(mix64(self.0))
    }
    fn try_next_u32(&mut self) -> Result<u32, Infallible> {
        self.try_next_u64().map(|v| (v >> 32) as u32)
    }
    fn try_fill_bytes(&mut self, dst: &mut [u8]) -> Result<(), Infallible> {
        for chunk in dst.chunks_mut(8) {
            let v = self.try_next_u64()?.to_le_bytes();
            chunk.copy_from_slice(&v[..chunk.len()]);
        }
        Ok(())
    }
}

fn draws(c: &mut Criterion<CpuTime>) {
    let mut g = c.benchmark_group("noise-draws-cpu");
    g.throughput(Throughput::Elements(BANDS as u64));
    let sigma = vec![0.01; BANDS];
    let mut px = [0.3f32; BANDS];
    let mut x = 0u32;
    for (name, lanes) in [
        ("counter hash + Box-Muller, AVX2", Lanes::Avx2),
        (
            "counter hash + Box-Muller, portable (SSE2)",
            Lanes::Portable,
        ),
    ] {
        let Some(n) = SensorNoise::new(&Noise::PerBand(sigma.clone()), 1).with_lanes(lanes) else {
            eprintln!("{name}: not on this CPU");
            continue;
        };
        g.bench_function(format!("{name}, one pixel of 199 bands"), |b| {
            b.iter(|| {
                x = x.wrapping_add(1);
                n.apply(x & 511, x >> 9, black_box(&mut px));
            })
        });
    }
    g.bench_function(
        "SplitMix64 + ziggurat (before), one pixel of 199 bands",
        |b| {
            b.iter(|| {
                x = x.wrapping_add(1);
                let mut rng = SplitMix64::pixel(0x1234_5678_9abc_def0, x & 511, x >> 9);
                for (v, s) in black_box(&mut px).iter_mut().zip(&sigma) {
                    let z: f32 = rng.sample(StandardNormal);
                    *v += s * z;
                }
            })
        },
    );
    g.finish();
}

fn psf(c: &mut Criterion) {
    let psf = Psf::gaussian(1.5).unwrap();
    let row = vec![0.3f32; SIDE * BANDS];
    let valid = vec![true; SIDE];
    c.bench_function("psf fwhm 1.5, one 512-pixel row of 199 bands", |b| {
        let mut s = PsfStream::new(&psf, SIDE, 1 << 30, BANDS);
        b.iter(|| s.push_row(&row, &valid, &mut |_, _, _| Ok(())).unwrap())
    });
}

criterion_group!(benches, noise, psf);
criterion_group! {
    name = cpu_benches;
    config = Criterion::default().with_measurement(CpuTime);
    targets = draws
}
criterion_main!(benches, cpu_benches);
