//! Tiled parallel traversal of an image: square-ish tiles are shaded in parallel (rayon), and
//! each strip of tiles is handed to a sequential sink in row order, so a renderer can stream the
//! cube to disk line by line while memory stays bounded.
//!
//! Every pixel's values depend only on the pixel (the shading function gets its coordinates and
//! nothing else that varies), so the output is identical on any number of threads.

use std::sync::Mutex;
use std::time::Instant;

use rayon::prelude::*;

use super::cpu_clock::thread_cpu_seconds;
use crate::error::{Error, Result};

/// Where the time of a traversal went, each part measured where it happens.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StripTimes {
    /// Wall time of the parallel shading of the strips (the sink excluded), seconds.
    pub shade_wall: f64,
    /// CPU time the workers spent shading, summed over the threads (per-thread CPU clock around
    /// every tile), seconds; NaN where the platform has no per-thread clock.
    pub shade_cpu: f64,
    /// Wall time spent in the sink (e.g. writing the strips), seconds.
    pub sink_wall: f64,
}

/// How an image is cut into parallel work.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TileOrder {
    /// Tile size in pixels (one parallel task; pixels inside a tile go row by row). Small
    /// tiles keep consecutive rays coherent: on the benchmark terrain 16 × 16 tiles traced
    /// 10–30 % faster than whole scanlines.
    pub tile_width: u32,
    pub tile_height: u32,
    /// Rows per strip, the unit handed to the sink: a multiple of `tile_height`.
    pub rows_per_strip: u32,
}

impl TileOrder {
    /// Memory one strip may use: small enough that a strip's records are still in the
    /// processor's last-level cache when the sink reads them (to transpose them into the
    /// cubes' interleave) right after they are shaded. (With 64 MiB strips, that transposition
    /// read every record back from memory and took a quarter of a 2048²-pixel render's CPU.)
    const STRIP_BYTES: usize = 16 << 20;
    /// Tile side used by [`TileOrder::for_image`].
    pub const TILE: u32 = 16;

    /// 16 × 16 tiles and as many tile rows per strip as fit in [`Self::STRIP_BYTES`] (at most
    /// 16), for an image `width` pixels wide with `values_per_pixel` values of `value_bytes`.
    /// When 16 rows do not fit, the tiles are flatter and as wide for the same 256 pixels (8 ×
    /// 32 … 1 × 256, the tallest whose rows fit), and a strip is one row of them.
    pub fn for_image(width: u32, values_per_pixel: usize, value_bytes: usize) -> TileOrder {
        let row_bytes = width.max(1) as usize * values_per_pixel.max(1) * value_bytes.max(1);
        let mut tile_height = Self::TILE;
        while tile_height > 1 && tile_height as usize * row_bytes > Self::STRIP_BYTES {
            tile_height /= 2;
        }
        let tile_rows =
            (Self::STRIP_BYTES / (row_bytes * tile_height as usize)).clamp(1, 16) as u32;
        TileOrder {
            tile_width: Self::TILE * Self::TILE / tile_height,
            tile_height,
            rows_per_strip: tile_height * tile_rows,
        }
    }

    /// The tiles of a strip of `rows` rows starting at `first_row`, in the order they are
    /// numbered: tile rows top to bottom, tiles left to right. Each is (col0, row0, w, h).
    pub fn tiles(
        &self,
        width: u32,
        first_row: u32,
        rows: u32,
    ) -> impl Iterator<Item = (u32, u32, u32, u32)> {
        let (tw, th) = (self.tile_width.max(1), self.tile_height.max(1));
        (0..rows.div_ceil(th)).flat_map(move |j| {
            let row0 = first_row + j * th;
            let h = th.min(first_row + rows - row0);
            (0..width.div_ceil(tw)).map(move |i| (i * tw, row0, tw.min(width - i * tw), h))
        })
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
/// - `shade(state, col, row, out)` fills `out` (`values_per_pixel` values) for one pixel —
///   every value: `out` is a part of the strip buffer, holding an earlier strip's values;
/// - `sink(first_row, n_rows, values)` receives `n_rows` whole rows, pixel after pixel with
///   their values together (band-interleaved-by-pixel, what `CubeWriter::write_lines` takes).
///
/// The first error in tile order stops the traversal after its strip and is returned (the same
/// error whatever the thread count); nothing of that strip reaches the sink. On success, the
/// times of the shading (wall and the workers' CPU) and of the sink.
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
) -> Result<StripTimes>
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
    let order = TileOrder {
        tile_width: order.tile_width.max(1),
        tile_height: order.tile_height.max(1),
        rows_per_strip: order.rows_per_strip.max(order.tile_height.max(1)),
    };
    let row_len = w * vpp;
    let mut buffer = vec![T::default(); order.rows_per_strip as usize * row_len];
    let mut first_row = 0u32;
    let mut times = StripTimes::default();
    // The workers add their CPU time here once per tile (a tile is thousands of rays).
    let cpu = Mutex::new(0.0f64);
    while first_row < height {
        let rows = order.rows_per_strip.min(height - first_row);
        let tiles: Vec<_> = order.tiles(width, first_row, rows).collect();
        let shading = Instant::now();
        let strip = &mut buffer[..rows as usize * row_len];
        // Each tile shades straight into its rows of the strip: the strip is cut into the
        // tiles' row segments (disjoint slices, in the tiles' order), so no tile buffer is
        // allocated or copied.
        let (tw, th) = (order.tile_width as usize, order.tile_height as usize);
        let per_row = w.div_ceil(tw);
        let mut segments: Vec<Vec<&mut [T]>> = Vec::with_capacity(tiles.len());
        for band in strip.chunks_mut(th * row_len) {
            let first = segments.len();
            segments.extend((0..per_row).map(|_| Vec::with_capacity(th)));
            for row in band.chunks_mut(row_len) {
                for (i, seg) in row.chunks_mut(tw * vpp).enumerate() {
                    segments[first + i].push(seg);
                }
            }
        }
        let results: Vec<Result<()>> = pool.install(|| {
            segments
                .into_par_iter()
                .zip(&tiles)
                .map_init(&init, |state, (rows, &(col0, row0, _, _))| {
                    let t0 = thread_cpu_seconds();
                    for (r, seg) in rows.into_iter().enumerate() {
                        for (c, px) in seg.chunks_mut(vpp).enumerate() {
                            shade(state, col0 + c as u32, row0 + r as u32, px)?;
                        }
                    }
                    let used = thread_cpu_seconds() - t0;
                    if let Ok(mut total) = cpu.lock() {
                        *total += used;
                    }
                    Ok(())
                })
                .collect()
        });
        times.shade_wall += shading.elapsed().as_secs_f64();
        results.into_iter().collect::<Result<()>>()?;
        let sinking = Instant::now();
        sink(first_row, rows, strip)?;
        times.sink_wall += sinking.elapsed().as_secs_f64();
        first_row += rows;
    }
    times.shade_cpu = cpu.into_inner().unwrap_or(f64::NAN);
    Ok(times)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Square tiles while 16 rows of records fit a strip; flatter ones (always 256 pixels, a
    /// power-of-two height) and one tile row a strip beyond; a strip never over its budget
    /// unless a single row is.
    #[test]
    fn strips_fit_their_budget_and_tiles_keep_256_pixels() {
        let order = |w, vpp| {
            let o = TileOrder::for_image(w, vpp, 4);
            (o.tile_width, o.tile_height, o.rows_per_strip)
        };
        // 4 KB rows: 16 × 16 tiles, 16 tile rows a strip (the most).
        assert_eq!(order(1024, 1), (16, 16, 256));
        // The demo's 613 values a pixel at 512 (1.26 MB rows) and 2048 pixels (5.0 MB rows).
        assert_eq!(order(512, 613), (32, 8, 8));
        assert_eq!(order(2048, 613), (128, 2, 2));
        // A row larger than the budget: one-row tiles and strips.
        assert_eq!(order(100_000, 613), (256, 1, 1));
        for (w, vpp) in [(1, 1), (640, 224), (2048, 613), (4096, 50), (9000, 613)] {
            let (tw, th, rows) = order(w, vpp);
            assert_eq!(tw * th, 256, "{w} × {vpp}");
            assert!(th.is_power_of_two() && rows % th == 0, "{w} × {vpp}");
            let strip = rows as usize * w as usize * vpp * 4;
            assert!(th == 1 || strip <= TileOrder::STRIP_BYTES, "{w} × {vpp}");
        }
    }
}
