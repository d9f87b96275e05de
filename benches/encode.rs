//! The ENVI encoding of a render's strip alone (docs/render.md "The output path"): two lines of
//! 2048 pixels of the demo's records (613 values a pixel: reflectance, shaded and radiance on
//! 199 bands, then the truth and labels), one cube of 199 float32 bands taken from each record
//! and encoded as BIL lines, one thread. `cargo bench --bench encode`.
//!
//! Each encoded line is handed to a stand-in for the cube's writing thread that gives back a
//! buffer it wrote earlier — 48 MiB of them in turn, as many as a render keeps in flight — so
//! the encoder writes into memory that has left the cache, as it does in a render. Criterion
//! prints the values a second (ns a value = 1 / that).

use std::cell::RefCell;
use std::collections::VecDeque;
use std::convert::Infallible;
use std::hint::black_box;
use std::sync::Mutex;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mottle::io::envi::{BlockLayout, DataType, Interleave, Part, encode_parts_par};

const WIDTH: usize = 2048;
const LINES: usize = 2;
const BANDS: usize = 199;
/// Values of one of the demo's pixel records.
const RECORD: usize = 613;
/// Bytes a cube keeps waiting for its writing thread in a render.
const IN_FLIGHT: usize = 48 << 20;

fn encode(c: &mut Criterion) {
    let records: Vec<f32> = (0..WIDTH * LINES * RECORD)
        .map(|i| (i % 977) as f32 * 1e-3)
        .collect();
    let block = BlockLayout {
        samples: WIDTH,
        bands: BANDS,
        lines: LINES,
        interleave: Interleave::Bil,
        data_type: DataType::F32,
    };
    let line_bytes = WIDTH * BANDS * 4;
    // The writing thread's queue: buffers handed over, given back oldest first.
    let queue: Mutex<VecDeque<Vec<u8>>> = Mutex::new(
        (0..IN_FLIGHT / line_bytes)
            .map(|_| vec![1u8; line_bytes])
            .collect(),
    );
    let written = RefCell::new(0usize);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a pool of one thread");
    let mut g = c.benchmark_group("encode");
    g.throughput(Throughput::Elements((WIDTH * LINES * BANDS) as u64));
    g.bench_function("bil-f32-2048x2x199-from-613-value-records", |b| {
        b.iter(|| {
            pool.install(|| {
                let pixel = |i: usize| &records[i * RECORD + BANDS..i * RECORD + 2 * BANDS];
                let put = |_: &Part, bytes: &mut Vec<u8>| {
                    let mut q = queue.lock().expect("queue");
                    let spare = q.pop_front().expect("a spare buffer");
                    q.push_back(std::mem::replace(bytes, spare));
                    Ok::<(), Infallible>(())
                };
                encode_parts_par(block, &pixel, &put, &|_| unreachable!("whole pixels"))
                    .expect("encoded");
            });
            *written.borrow_mut() += 1;
        })
    });
    g.finish();
    black_box(written.into_inner());
}

criterion_group!(benches, encode);
criterion_main!(benches);
