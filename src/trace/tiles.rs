//! Tiled parallel traversal of an image: tiles of whole rows are shaded in parallel (rayon), and
//! each strip of tiles is handed to a sequential sink in row order, so a renderer can stream the
//! cube to disk line by line while memory stays bounded.
//!
//! Every pixel's values depend only on the pixel (the shading function gets its coordinates and
//! nothing else that varies), so the output is identical on any number of threads.

use rayon::prelude::*;

use crate::error::{Error, Result};

/// How an image is cut into parallel work.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TileOrder {
    /// Rows per tile (one parallel task). Tiles span the full width: scanline order is what
    /// keeps consecutive rays coherent (research/crates.md §3 C).
    pub rows_per_tile: u32,
    /// Rows per strip: the unit handed to the sink, a multiple of `rows_per_tile`.
    pub rows_per_strip: u32,
}

impl TileOrder {
    /// Memory one strip may use.
    const STRIP_BYTES: usize = 64 << 20;
    /// Pixels per tile aimed for: large enough to amortise scheduling, small enough to balance.
    const TILE_PIXELS: usize = 4096;

    /// A tile and strip size for an image `width` pixels wide with `values_per_pixel` values of
    /// `value_bytes` bytes each.
    pub fn for_image(width: u32, values_per_pixel: usize, value_bytes: usize) -> TileOrder {
        let width = width.max(1) as usize;
        let rows_per_tile = (Self::TILE_PIXELS / width).clamp(1, 64);
        let row_bytes = width * values_per_pixel.max(1) * value_bytes.max(1);
        let tiles = (Self::STRIP_BYTES / (row_bytes * rows_per_tile)).clamp(1, 256);
        TileOrder {
            rows_per_tile: rows_per_tile as u32,
            rows_per_strip: (rows_per_tile * tiles) as u32,
        }
    }
}

/// A rayon pool of `threads` threads (0 = one per available core).
pub fn thread_pool(threads: usize) -> Result<rayon::ThreadPool> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::invalid(format!("cannot start {threads} worker thread(s): {e}")))
}

/// Shade every pixel of a `width × height` image, `values_per_pixel` values per pixel, and hand
/// the results to `sink` strip by strip, top to bottom.
///
/// - `init` makes per-worker scratch state (called once per rayon task, not per pixel);
/// - `shade(state, col, row, out)` fills `out` (`values_per_pixel` values) for one pixel;
/// - `sink(first_row, n_rows, values)` receives `n_rows` whole rows, pixel after pixel with
///   their values together (band-interleaved-by-pixel, what `CubeWriter::write_lines` takes).
///
/// The first error in row order stops the traversal after its strip and is returned (the same
/// error whatever the thread count).
#[allow(clippy::too_many_arguments)]
pub fn render_strips<T, S, I, F, W>(
    pool: &rayon::ThreadPool,
    width: u32,
    height: u32,
    values_per_pixel: usize,
    order: TileOrder,
    init: I,
    shade: F,
    mut sink: W,
) -> Result<()>
where
    T: Copy + Default + Send + Sync,
    I: Fn() -> S + Sync + Send,
    F: Fn(&mut S, u32, u32, &mut [T]) -> Result<()> + Sync + Send,
    W: FnMut(u32, u32, &[T]) -> Result<()>,
{
    let (w, vpp) = (width as usize, values_per_pixel);
    if w == 0 || height == 0 || vpp == 0 {
        return Err(Error::invalid(format!(
            "cannot trace a {width}×{height} image with {vpp} value(s) per pixel"
        )));
    }
    let rows_per_tile = order.rows_per_tile.max(1);
    let rows_per_strip = order.rows_per_strip.max(rows_per_tile) / rows_per_tile * rows_per_tile;
    let row_len = w * vpp;
    let mut buffer = vec![T::default(); rows_per_strip as usize * row_len];
    let mut first_row = 0u32;
    while first_row < height {
        let rows = rows_per_strip.min(height - first_row);
        let strip = &mut buffer[..rows as usize * row_len];
        let results: Vec<Result<()>> = pool.install(|| {
            strip
                .par_chunks_mut(rows_per_tile as usize * row_len)
                .enumerate()
                .map_init(&init, |state, (k, tile)| {
                    let row0 = first_row + k as u32 * rows_per_tile;
                    for (r, line) in tile.chunks_mut(row_len).enumerate() {
                        for (col, out) in line.chunks_mut(vpp).enumerate() {
                            shade(state, col as u32, row0 + r as u32, out)?;
                        }
                    }
                    Ok(())
                })
                .collect()
        });
        if let Some(e) = results.into_iter().find_map(Result::err) {
            return Err(e);
        }
        sink(first_row, rows, strip)?;
        first_row += rows;
    }
    Ok(())
}
