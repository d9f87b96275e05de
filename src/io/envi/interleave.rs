//! The one strided writer of ENVI layouts: pixel values, handed over pixel by pixel, placed at
//! their position in the file's interleave and encoded in its data type.
//!
//! A block of `lines` whole lines of an image `samples` wide with `bands` bands is laid out as
//! (values counted from the block's start; `l` line, `x` sample, `k` band):
//!
//! ```text
//! BIP  (l·samples + x)·bands + k        line step samples·bands, sample step bands, band step 1
//! BIL  (l·bands + k)·samples + x        line step bands·samples, sample step 1, band step samples
//! BSQ  (k·lines + l)·samples + x        line step samples, sample step 1, band step lines·samples
//! ```
//!
//! (BSQ as `[band][line][sample]` of the block, which [`CubeWriter`](super::CubeWriter) writes
//! band plane by band plane at their offsets in the file). The three are one loop with
//! different steps, monomorphised per data type so that the inner loop is a copy of a
//! fixed-size little-endian value: ~10⁸ values a render go through it.

use super::header::{DataType, Interleave};
use super::transpose::transpose_f32_planes;

/// A value that can be stored in every ENVI data type mottle writes. Conversions to integer
/// types round (floats) and saturate at the type's range; NaN becomes 0.
pub trait Sample: Copy {
    /// The values as `f32`, when they are `f32` already (the vector transposition's input).
    fn as_f32s(values: &[Self]) -> Option<&[f32]> {
        let _ = values;
        None
    }
    fn to_f32(self) -> f32;
    fn to_f64(self) -> f64;
    fn to_u8(self) -> u8;
    fn to_u16(self) -> u16;
    fn to_i16(self) -> i16;
}

impl Sample for f32 {
    #[inline(always)]
    fn as_f32s(values: &[f32]) -> Option<&[f32]> {
        Some(values)
    }
    #[inline(always)]
    fn to_f32(self) -> f32 {
        self
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn to_u8(self) -> u8 {
        self.round() as u8
    }
    #[inline(always)]
    fn to_u16(self) -> u16 {
        self.round() as u16
    }
    #[inline(always)]
    fn to_i16(self) -> i16 {
        self.round() as i16
    }
}

/// Unsigned integers (labels, counts): exact in every type that holds them, saturated beyond.
macro_rules! unsigned_sample {
    ($t:ty) => {
        impl Sample for $t {
            #[inline(always)]
            fn to_f32(self) -> f32 {
                self as f32
            }
            #[inline(always)]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline(always)]
            fn to_u8(self) -> u8 {
                u8::try_from(self).unwrap_or(u8::MAX)
            }
            #[inline(always)]
            fn to_u16(self) -> u16 {
                u16::try_from(self).unwrap_or(u16::MAX)
            }
            #[inline(always)]
            fn to_i16(self) -> i16 {
                i16::try_from(self).unwrap_or(i16::MAX)
            }
        }
    };
}
unsigned_sample!(u8);
unsigned_sample!(u16);
unsigned_sample!(u32);

/// Where consecutive lines, samples and bands of a block sit, in values (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Steps {
    line: usize,
    sample: usize,
    band: usize,
}

impl Steps {
    fn of(interleave: Interleave, samples: usize, bands: usize, lines: usize) -> Steps {
        match interleave {
            Interleave::Bip => Steps {
                line: samples * bands,
                sample: bands,
                band: 1,
            },
            Interleave::Bil => Steps {
                line: bands * samples,
                sample: 1,
                band: samples,
            },
            Interleave::Bsq => Steps {
                line: samples,
                sample: 1,
                band: lines * samples,
            },
        }
    }
}

/// The shape of a block of whole lines in a file: its size, interleave and data type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BlockLayout {
    pub samples: usize,
    pub bands: usize,
    pub lines: usize,
    pub interleave: Interleave,
    pub data_type: DataType,
}

impl BlockLayout {
    /// Bytes of the block.
    pub fn bytes(&self) -> usize {
        self.samples * self.bands * self.lines * self.data_type.size()
    }
}

/// Encode the block's `samples × lines` pixels — row-major, each item one pixel's `bands`
/// values — into `out` (resized to the block), in the block's interleave and data type, little
/// endian. Returns the number of pixels taken; it is short of the block, and the rest of `out`
/// zero, when `pixels` ends early, and a pixel of another length than `bands` stops it there.
pub fn encode_pixels<'a, T: Sample + 'a>(
    block: BlockLayout,
    pixels: impl Iterator<Item = &'a [T]>,
    out: &mut Vec<u8>,
) -> usize {
    out.clear();
    out.resize(block.bytes(), 0);
    let steps = Steps::of(block.interleave, block.samples, block.bands, block.lines);
    match block.data_type {
        DataType::F32 => place(block, steps, pixels, out, |v| v.to_f32().to_le_bytes()),
        DataType::F64 => place(block, steps, pixels, out, |v| v.to_f64().to_le_bytes()),
        DataType::U8 => place(block, steps, pixels, out, |v| [v.to_u8()]),
        DataType::U16 => place(block, steps, pixels, out, |v| v.to_u16().to_le_bytes()),
        DataType::I16 => place(block, steps, pixels, out, |v| v.to_i16().to_le_bytes()),
    }
}

/// [`encode_pixels`] for one data type of `N` bytes, `encode` giving a value's bytes.
#[inline(always)]
fn place<'a, T: Sample + 'a, const N: usize>(
    block: BlockLayout,
    steps: Steps,
    mut pixels: impl Iterator<Item = &'a [T]>,
    out: &mut [u8],
    encode: impl Fn(T) -> [u8; N],
) -> usize {
    let mut taken = 0;
    for l in 0..block.lines {
        for x in 0..block.samples {
            let Some(px) = pixels.next().filter(|p| p.len() == block.bands) else {
                return taken;
            };
            let base = l * steps.line + x * steps.sample;
            for (k, &v) in px.iter().enumerate() {
                let o = (base + k * steps.band) * N;
                out[o..o + N].copy_from_slice(&encode(v));
            }
            taken += 1;
        }
    }
    taken
}

/// A part of a block, as [`encode_parts_par`] hands it over.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Part {
    /// Line `l` of the block (BIL, BIP): its bytes, as they sit in the file.
    Line(usize),
    /// Bands `k0..k1` (BSQ): each band's plane of the block (`lines × samples` values), one
    /// after the other.
    Bands(std::ops::Range<usize>),
}

/// Where [`encode_parts_par`] hands each encoded part: `put(part, bytes)`, on the worker that
/// encoded it. `put` may take the buffer (leaving another, e.g. one already written, in its
/// place): the next part is encoded into whatever it leaves.
pub type PutPart<'p, E> = dyn Fn(&Part, &mut Vec<u8>) -> Result<(), E> + Sync + 'p;

thread_local! {
    /// A worker's buffer for the parts it encodes (kept: a part is a megabyte or so, and a
    /// fresh one per part would be page-faulted in every time).
    static PART_BYTES: std::cell::RefCell<Vec<u8>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// [`encode_pixels`] in parts on the current rayon pool, `pixel(i)` giving pixel `i` of the
/// block (row-major): each part is encoded on a worker into its buffer and handed at once to
/// `put(part, bytes)` there (which writes it, or hands it to a writing thread), so the
/// block is never whole in memory. The parts are cut along the block's outermost dimension —
/// lines for BIL and BIP, groups of bands for BSQ — and are contiguous in the block's layout;
/// concatenated in order they are [`encode_pixels`]'s bytes. The sample-major layouts (BIL,
/// BSQ) are transposed eight pixels at a time ([`GROUP`]). A pixel whose length is not the
/// block's `bands` fails its part with `bad_pixel(i)`; the first failure in part order is
/// returned.
pub fn encode_parts_par<'a, T: Sample + Sync + 'a, E: Send>(
    block: BlockLayout,
    pixel: &(dyn Fn(usize) -> &'a [T] + Sync),
    put: &PutPart<'_, E>,
    bad_pixel: &(dyn Fn(usize) -> E + Sync),
) -> Result<(), E> {
    match block.data_type {
        DataType::F32 => parts_par(block, pixel, put, bad_pixel, |v| v.to_f32().to_le_bytes()),
        DataType::F64 => parts_par(block, pixel, put, bad_pixel, |v| v.to_f64().to_le_bytes()),
        DataType::U8 => parts_par(block, pixel, put, bad_pixel, |v| [v.to_u8()]),
        DataType::U16 => parts_par(block, pixel, put, bad_pixel, |v| v.to_u16().to_le_bytes()),
        DataType::I16 => parts_par(block, pixel, put, bad_pixel, |v| v.to_i16().to_le_bytes()),
    }
}

/// Pixels transposed together by [`encode_parts_par`]: each band's eight values go out as one
/// 32-byte run (float32) while the eight pixels' records are read in step. Measured on the
/// 2-core VM (a 2048-pixel line of 199 bands from 613-value records): 2.0 ns a value, against
/// 10.5 one pixel at a time, 3.0 for groups of 4 or 16 and 4.9 for 64 × 16 cache blocks.
const GROUP: usize = 8;

/// [`encode_parts_par`] for one data type of `N` bytes.
fn parts_par<'a, T: Sample + Sync + 'a, E: Send, const N: usize>(
    block: BlockLayout,
    pixel: &(dyn Fn(usize) -> &'a [T] + Sync),
    put: &PutPart<'_, E>,
    bad_pixel: &(dyn Fn(usize) -> E + Sync),
    encode: impl Fn(T) -> [u8; N] + Sync,
) -> Result<(), E> {
    use rayon::prelude::*;
    let (s, b, lines) = (block.samples, block.bands, block.lines);
    // A line's pixels, from pixel `first` (or the first of the wrong length).
    let line_pixels = |first: usize, px: &mut Vec<&'a [T]>| {
        px.clear();
        for i in first..first + s {
            let p = pixel(i);
            if p.len() != b {
                return Err(bad_pixel(i));
            }
            px.push(p);
        }
        Ok(())
    };
    let parts: Vec<Part> = match block.interleave {
        Interleave::Bil | Interleave::Bip => (0..lines).map(Part::Line).collect(),
        Interleave::Bsq => {
            // A few parts a thread, each reading the block's pixels once.
            let per = b.div_ceil(4 * rayon::current_num_threads()).max(1);
            (0..b.div_ceil(per))
                .map(|t| Part::Bands(t * per..((t + 1) * per).min(b)))
                .collect()
        }
    };
    // Bands of a line's pixels into planes: `f32` into a float32 file by the vector path
    // ([`transpose_f32_planes`]), anything else one value at a time.
    let planes = |px: &[&'a [T]],
                  f32s: &mut Vec<&'a [f32]>,
                  bands: std::ops::Range<usize>,
                  plane: usize,
                  at: usize,
                  bytes: &mut [u8]| {
        if block.data_type == DataType::F32 {
            f32s.clear();
            f32s.extend(px.iter().map_while(|p| T::as_f32s(p)));
            if f32s.len() == px.len() {
                return transpose_f32_planes(f32s, bands, plane, at, bytes);
            }
        }
        transpose_planes(px, bands, plane, at, bytes, &encode)
    };
    let outcome: Vec<Result<(), E>> = parts
        .par_iter()
        .map_init(Default::default, |(px, f32s), part| {
            PART_BYTES.with_borrow_mut(|bytes| {
                match part {
                    &Part::Line(l) => {
                        bytes.resize(s * b * N, 0);
                        line_pixels(l * s, px)?;
                        if block.interleave == Interleave::Bip {
                            for (d, p) in bytes.chunks_exact_mut(b * N).zip(px.iter()) {
                                for (o, &v) in d.chunks_exact_mut(N).zip(p.iter()) {
                                    o.copy_from_slice(&encode(v));
                                }
                            }
                        } else {
                            planes(px, f32s, 0..b, s * N, 0, bytes);
                        }
                    }
                    Part::Bands(bands) => {
                        let plane = lines * s * N;
                        bytes.resize(bands.len() * plane, 0);
                        for l in 0..lines {
                            line_pixels(l * s, px)?;
                            // Line l of each of the part's band planes.
                            planes(px, f32s, bands.clone(), plane, l * s * N, bytes);
                        }
                    }
                }
                put(part, bytes)
            })
        })
        .collect();
    outcome.into_iter().collect()
}

/// Bands `bands` of one line's pixels `px`, band k's values at byte `(k − bands.start) ·
/// plane + at` of `dst`, eight pixels at a time.
#[inline]
pub(super) fn transpose_planes<T: Sample, const N: usize>(
    px: &[&[T]],
    bands: std::ops::Range<usize>,
    plane: usize,
    at: usize,
    dst: &mut [u8],
    encode: &impl Fn(T) -> [u8; N],
) {
    let k0 = bands.start;
    for (g, group) in px.chunks(GROUP).enumerate() {
        let x0 = g * GROUP;
        for k in bands.clone() {
            let o = (k - k0) * plane + at + x0 * N;
            let run = &mut dst[o..o + group.len() * N];
            for (d, p) in run.chunks_exact_mut(N).zip(group) {
                d.copy_from_slice(&encode(p[k]));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// The value of (line, sample, band) in the test images: distinct, and exact in every type.
    fn value(l: usize, x: usize, k: usize) -> u32 {
        ((l * 37 + x * 5 + k * 3) % 120 + 1) as u32
    }

    /// The naive reference: each value's byte offset straight from the ENVI definitions of the
    /// whole file (not of a block), one value at a time.
    fn reference(
        samples: usize,
        lines: usize,
        bands: usize,
        il: Interleave,
        dt: DataType,
    ) -> Vec<u8> {
        let size = dt.size();
        let mut out = vec![0u8; samples * lines * bands * size];
        for l in 0..lines {
            for x in 0..samples {
                for k in 0..bands {
                    let index = match il {
                        Interleave::Bsq => k * lines * samples + l * samples + x,
                        Interleave::Bil => l * bands * samples + k * samples + x,
                        Interleave::Bip => l * samples * bands + x * bands + k,
                    };
                    let v = value(l, x, k);
                    let bytes: Vec<u8> = match dt {
                        DataType::U8 => vec![v as u8],
                        DataType::I16 => (v as i16).to_le_bytes().to_vec(),
                        DataType::U16 => (v as u16).to_le_bytes().to_vec(),
                        DataType::F32 => (v as f32).to_le_bytes().to_vec(),
                        DataType::F64 => (v as f64).to_le_bytes().to_vec(),
                    };
                    out[index * size..(index + 1) * size].copy_from_slice(&bytes);
                }
            }
        }
        out
    }

    const TYPES: [DataType; 5] = [
        DataType::U8,
        DataType::I16,
        DataType::U16,
        DataType::F32,
        DataType::F64,
    ];
    const INTERLEAVES: [Interleave; 3] = [Interleave::Bsq, Interleave::Bil, Interleave::Bip];

    /// One block of a whole image, from records of `stride` values with the pixel's bands at
    /// `offset` (other values in the record are decoys), as f32 and as u32 sources.
    #[test]
    fn a_whole_image_block_equals_the_naive_layout_for_every_interleave_and_type() {
        for (samples, lines, bands) in [
            (1, 1, 1),
            (3, 5, 7),
            (7, 3, 1),
            (5, 1, 3),
            (2, 9, 4),
            (19, 3, 41),
            (16, 2, 16),
        ] {
            let (stride, offset) = (bands + 3, 2);
            let mut f = vec![-7.0f32; samples * lines * stride];
            let mut u = vec![9999u32; samples * lines * stride];
            for l in 0..lines {
                for x in 0..samples {
                    for k in 0..bands {
                        let i = (l * samples + x) * stride + offset + k;
                        f[i] = value(l, x, k) as f32;
                        u[i] = value(l, x, k);
                    }
                }
            }
            for il in INTERLEAVES {
                for dt in TYPES {
                    let block = BlockLayout {
                        samples,
                        bands,
                        lines,
                        interleave: il,
                        data_type: dt,
                    };
                    let want = reference(samples, lines, bands, il, dt);
                    let mut got = Vec::new();
                    let n = encode_pixels(
                        block,
                        f.chunks_exact(stride).map(|r| &r[offset..offset + bands]),
                        &mut got,
                    );
                    assert_eq!(n, samples * lines);
                    assert_eq!(
                        got, want,
                        "f32 source, {samples}×{lines}×{bands} {il:?} {dt:?}"
                    );
                    let n = encode_pixels(
                        block,
                        u.chunks_exact(stride).map(|r| &r[offset..offset + bands]),
                        &mut got,
                    );
                    assert_eq!(n, samples * lines);
                    assert_eq!(
                        got, want,
                        "u32 source, {samples}×{lines}×{bands} {il:?} {dt:?}"
                    );
                    // In parts, in parallel, each part placed where it belongs in the block.
                    let record = |i: usize| &f[i * stride + offset..i * stride + offset + bands];
                    let placed = std::sync::Mutex::new(vec![0xA5u8; want.len()]);
                    let size = dt.size();
                    let handed = AtomicUsize::new(0);
                    let put = |part: &Part, bytes: &mut Vec<u8>| {
                        let at = match part {
                            Part::Line(l) => l * samples * bands * size,
                            Part::Bands(k) => k.start * lines * samples * size,
                        };
                        // Every other part takes the buffer, as a writing thread does, and
                        // leaves a used one of another length with old bytes in its place:
                        // the next part must be encoded over whatever it finds.
                        let taken;
                        let bytes = if handed.fetch_add(1, Ordering::Relaxed).is_multiple_of(2) {
                            taken = std::mem::replace(bytes, vec![0xEE; 7]);
                            &taken
                        } else {
                            &*bytes
                        };
                        placed.lock().unwrap()[at..at + bytes.len()].copy_from_slice(bytes);
                        Ok::<(), usize>(())
                    };
                    encode_parts_par(block, &record, &put, &|i| i).unwrap();
                    assert_eq!(
                        placed.into_inner().unwrap(),
                        want,
                        "in parts, {samples}×{lines}×{bands} {il:?} {dt:?}"
                    );
                }
            }
        }
    }

    /// A `samples × lines × bands` cube of [`value`]s written through
    /// [`CubeWriter`](crate::io::envi::CubeWriter) by `feed(writer, records, values a line)`
    /// equals the naive layout, in every interleave and type.
    fn assert_fed_cube_is_naive(
        (samples, lines, bands): (usize, usize, usize),
        feed: impl Fn(&mut crate::io::envi::CubeWriter, &[f32], usize),
    ) {
        let records: Vec<f32> = (0..lines)
            .flat_map(|l| (0..samples).flat_map(move |x| (0..bands).map(move |k| (l, x, k))))
            .map(|(l, x, k)| value(l, x, k) as f32)
            .collect();
        for il in INTERLEAVES {
            for dt in TYPES {
                let dir = tempfile::tempdir().unwrap();
                let path = dir.path().join("cube.img");
                let header = crate::io::envi::EnviHeader::new(samples, lines, bands, dt, il);
                let mut w = crate::io::envi::CubeWriter::create(&path, header).unwrap();
                feed(&mut w, &records, samples * bands);
                w.finish().unwrap();
                let got = std::fs::read(&path).unwrap();
                assert_eq!(
                    got,
                    reference(samples, lines, bands, il, dt),
                    "{il:?} {dt:?}"
                );
            }
        }
    }

    /// In blocks of 2, 1 and 2 lines (a BSQ block goes to three places in the file).
    #[test]
    fn a_cube_written_in_odd_blocks_equals_the_naive_layout() {
        let bands = 7;
        assert_fed_cube_is_naive((3, 5, bands), |w, records, per_line| {
            w.write_lines(&records[..2 * per_line]).unwrap();
            w.write_pixels(records[2 * per_line..3 * per_line].chunks(bands))
                .unwrap();
            w.write_lines(&records[3 * per_line..]).unwrap();
        });
    }

    /// Fed both ways — lines, then blocks in parts through the writing thread (wide and deep
    /// enough for the vector transposition), then lines again — on a pool of two threads.
    #[test]
    fn a_cube_fed_lines_and_parallel_parts_equals_the_naive_layout() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        let (samples, bands) = (19, 17);
        assert_fed_cube_is_naive((samples, 6, bands), |w, records, per_line| {
            w.write_lines(&records[..per_line]).unwrap();
            let from = |first: usize| {
                move |i: usize| &records[(first + i) * bands..(first + i + 1) * bands]
            };
            pool.install(|| {
                w.write_pixels_par(2 * samples, &from(samples)).unwrap();
                w.write_pixels_par(samples, &from(3 * samples)).unwrap();
            });
            w.write_lines(&records[4 * per_line..]).unwrap();
        });
    }

    #[test]
    fn integer_types_round_and_saturate() {
        let block = |dt| BlockLayout {
            samples: 5,
            bands: 1,
            lines: 1,
            interleave: Interleave::Bil,
            data_type: dt,
        };
        let values = [-3.0f32, 1.5, 2.49, 70000.0, f32::NAN];
        let mut out = Vec::new();
        encode_pixels(block(DataType::U8), values.chunks(1), &mut out);
        assert_eq!(out, [0, 2, 2, 255, 0]);
        encode_pixels(block(DataType::U16), values.chunks(1), &mut out);
        let u16s: Vec<u16> = out
            .chunks(2)
            .map(|c| u16::from_le_bytes([c[0], c[1]]))
            .collect();
        assert_eq!(u16s, [0, 2, 2, 65535, 0]);
        encode_pixels(block(DataType::I16), values.chunks(1), &mut out);
        let i16s: Vec<i16> = out
            .chunks(2)
            .map(|c| i16::from_le_bytes([c[0], c[1]]))
            .collect();
        assert_eq!(i16s, [-3, 2, 2, 32767, 0]);
        let labels = [0u32, 254, 255, 256, 70000];
        encode_pixels(block(DataType::U8), labels.chunks(1), &mut out);
        assert_eq!(out, [0, 254, 255, 255, 255]);
        encode_pixels(block(DataType::U16), labels.chunks(1), &mut out);
        let u16s: Vec<u16> = out
            .chunks(2)
            .map(|c| u16::from_le_bytes([c[0], c[1]]))
            .collect();
        assert_eq!(u16s, [0, 254, 255, 256, 65535]);
    }

    #[test]
    fn short_input_or_a_pixel_of_the_wrong_length_stops_the_block() {
        let block = BlockLayout {
            samples: 2,
            bands: 2,
            lines: 2,
            interleave: Interleave::Bip,
            data_type: DataType::U8,
        };
        let mut out = Vec::new();
        assert_eq!(encode_pixels(block, [1u8, 2, 3, 4].chunks(2), &mut out), 2);
        assert_eq!(out, [1, 2, 3, 4, 0, 0, 0, 0]);
        assert_eq!(encode_pixels(block, [1u8, 2, 3].chunks(2), &mut out), 1);
    }
}
