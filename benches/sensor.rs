//! The sensor stage alone (docs/render.md "The sensor"): noise draws and the streamed PSF on a
//! demo-sized cube (512 × 512 pixels, 199 bands), one thread. `cargo bench --bench sensor`.

use criterion::{Criterion, criterion_group, criterion_main};
use mottle::render::{PsfStream, SensorNoise};
use mottle::scene::{Noise, Psf};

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
criterion_main!(benches);
