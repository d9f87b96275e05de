//! [`GeoTiffWriter`]: a tiled, DEFLATE-compressed, band-interleaved GeoTIFF written from whole
//! image lines as they are produced, with bounded memory.
//!
//! Written by hand rather than with the `tiff` crate's encoder: tiff 0.11 writes strips only,
//! holds an image's strip table in memory until it is finished and cannot place the directory
//! before the data, which a Cloud-Optimized GeoTIFF needs. The structure here is small — one
//! directory ([`Ifd`]), tiles compressed with `flate2` — and the crate's decoder reads it back
//! in the tests.
//!
//! **Tiles.** Square, 256 × 256 unless a strip of 256 rows of the image (its width × bands ×
//! sample size × 256) would exceed [`STRIP_BUDGET`]; then 128, 64, 32 or 16. Edge tiles are
//! padded with zeros, as TIFF requires whole tiles.
//!
//! **Band interleave** (`PlanarConfiguration` = 2, GDAL's `INTERLEAVE=BAND`): each tile holds
//! one band. Hyperspectral cubes have tens to hundreds of bands; readers most often want a few of
//! them (a colour composite, a band ratio, one band per worker), and with pixel interleave every
//! one of those reads would decompress all bands of each tile. A whole spectrum costs one small
//! tile per band instead, which is the price of this choice.
//!
//! **Compression**: DEFLATE (`Compression` = 8, zlib streams) at level [`DEFLATE_LEVEL`], no
//! predictor. Measured on the demo's two cubes (tiles of 256², zlib-rs): level 1 compresses at
//! 54–65 MB/s to 1.54–1.75 : 1, level 6 (GDAL's default `ZLEVEL`) at 10 MB/s to 1.58–1.85 : 1 —
//! 5–6 times the time for 3–6 % smaller files. The floating-point predictor (3) made the files
//! 3–10 % *larger* and 15 % slower: mottle's spectra are means of a few curves of a family, so
//! neighbouring pixels repeat exact values, which DEFLATE finds without a predictor.
//!
//! **Streaming.** Lines are gathered into one strip of tile rows ([`STRIP_BUDGET`] at most,
//! whatever the image height); when the strip is full its tiles are compressed in parallel and
//! written out, and the strip buffer is reused. Two layouts ([`TiffLayout`]):
//!
//! * `Streamed` (`--format geotiff`): the tiles go to the file as they are compressed and the
//!   directory follows them at the end; the header's pointer to it is patched last. One pass.
//! * `CloudOptimized` (`--format cog`): the header, the directory and all its values come first,
//!   then the tiles in the order of the `TileOffsets` table (band by band, each band's tiles row
//!   by row, offsets increasing), as the COG layout asks. The compressed tiles wait in an
//!   unlinked spool file beside the output (nothing is left behind if the process dies) and are
//!   copied after the directory at the end. No overviews are written: a reader asking for a
//!   coarse level reads the full-resolution tiles.
//!
//! **BigTIFF** when the file may pass 4 GiB: decided from a bound on the compressed size when the
//! tiles are streamed, from the exact size for a COG.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::os::unix::fs::FileExt;
use std::path::{Path, PathBuf};

use flate2::Compression;
use flate2::write::ZlibEncoder;
use rayon::prelude::*;

use super::ifd::{Ifd, file_header, header_len};
use super::metadata::{BandMetadata, GDAL_METADATA, GDAL_NODATA, add_geokeys, nodata_text};
use crate::error::{Error, Result};
use crate::io::atomic::{AtomicFile, Staged};
use crate::io::envi::{BlockLayout, DataType, EnviHeader, Interleave, Sample, encode_pixels};
use crate::io::georef::Georef;

/// Largest strip of tile rows held in memory (bytes, uncompressed).
pub const STRIP_BUDGET: usize = 128 << 20;
/// zlib level of the tiles (module docs: 5–6 times faster than level 6, files 3–6 % larger).
pub const DEFLATE_LEVEL: u32 = 1;
/// The ENVI key a scaled integer cube names its scale by: physical = stored / factor.
pub const SCALE_FACTOR_KEY: &str = "reflectance scale factor";

/// Where the directory goes relative to the tiles (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TiffLayout {
    /// Tiles as they come, directory at the end.
    Streamed,
    /// Directory first, tiles after it in table order (a Cloud-Optimized GeoTIFF).
    CloudOptimized,
}

/// The tile grid of an image.
#[derive(Debug, Clone, Copy)]
struct TileGrid {
    width: usize,
    height: usize,
    bands: usize,
    tile: usize,
    across: usize,
    down: usize,
    size: usize,
}

impl TileGrid {
    fn new(width: usize, height: usize, bands: usize, size: usize) -> TileGrid {
        let tile = [256, 128, 64, 32]
            .into_iter()
            .find(|&t| t * width.next_multiple_of(t) * bands * size <= STRIP_BUDGET)
            .unwrap_or(16);
        TileGrid {
            width,
            height,
            bands,
            tile,
            across: width.div_ceil(tile),
            down: height.div_ceil(tile),
            size,
        }
    }
    /// Bytes of one padded row of one band in the strip.
    fn strip_row(&self) -> usize {
        self.across * self.tile * self.size
    }
    fn tiles(&self) -> usize {
        self.across * self.down * self.bands
    }
    /// Position of a tile in the `TileOffsets` table (TIFF 6.0 §15, planar: band-major).
    fn index(&self, band: usize, tile_row: usize, tile_col: usize) -> usize {
        (band * self.down + tile_row) * self.across + tile_col
    }
}

/// Writes a GeoTIFF line by line (module docs).
pub struct GeoTiffWriter {
    file: AtomicFile,
    /// `CloudOptimized`: the compressed tiles until the directory is written.
    spool: Option<BufWriter<File>>,
    layout: TiffLayout,
    grid: TileGrid,
    data_type: DataType,
    bigtiff: bool,
    metadata: BandMetadata,
    nodata: Option<f64>,
    georef: Option<Georef>,
    /// One strip of tile rows, band-major: `[band][row][padded column]` in file bytes.
    strip: Vec<u8>,
    strip_rows: usize,
    tile_row: usize,
    lines_done: usize,
    /// Offset (in the file, or the spool for a COG) and byte count of every tile, table order.
    tiles: Vec<(u64, u64)>,
    /// Bytes written to the file (streamed) or the spool (COG).
    pos: u64,
}

impl GeoTiffWriter {
    /// Start a GeoTIFF at `path` holding the image `header` describes: its size, bands and data
    /// type, `band names`, `wavelength` (+ `wavelength units`), `fwhm`, `description`, `data
    /// ignore value` (→ `GDAL_NODATA`) and `reflectance scale factor` (→ band scale 1/factor);
    /// its interleave does not matter. The map registration comes from
    /// [`set_georef`](Self::set_georef).
    pub fn create(path: impl AsRef<Path>, header: &EnviHeader, layout: TiffLayout) -> Result<Self> {
        Self::create_with(path.as_ref(), header, layout, false)
    }

    /// [`create`](Self::create) writing a BigTIFF whatever the size (for readers' tests and for
    /// images that will be appended to).
    pub fn create_bigtiff(
        path: impl AsRef<Path>,
        header: &EnviHeader,
        layout: TiffLayout,
    ) -> Result<Self> {
        Self::create_with(path.as_ref(), header, layout, true)
    }

    fn create_with(
        path: &Path,
        header: &EnviHeader,
        layout: TiffLayout,
        force_bigtiff: bool,
    ) -> Result<Self> {
        let (w, h, b) = (header.samples, header.lines, header.bands);
        if w == 0 || h == 0 || b == 0 {
            return Err(Error::invalid(format!(
                "{}: an image of {w}×{h}×{b} has no samples",
                path.display()
            )));
        }
        if w > u32::MAX as usize || h > u32::MAX as usize || b > u16::MAX as usize {
            return Err(Error::invalid(format!(
                "{}: {w}×{h} pixels × {b} bands: a TIFF holds at most 2³²−1 columns and rows and \
                 65535 bands",
                path.display()
            )));
        }
        let grid = TileGrid::new(w, h, b, header.data_type.size());
        let raw = (grid.across * grid.tile) as u64
            * (grid.down * grid.tile) as u64
            * b as u64
            * grid.size as u64;
        // zlib's worst case is the data plus ~0.03 % and a few bytes a stream; the directory adds
        // 16 bytes a tile and the metadata (≤ 1 MiB for 65535 bands' items is generous).
        let bound = raw + raw / 256 + 64 * grid.tiles() as u64 + (1 << 20) + 200 * b as u64;
        let bigtiff = force_bigtiff || (layout == TiffLayout::Streamed && bound > u32::MAX as u64);
        let mut file = AtomicFile::create(path)?;
        let spool = match layout {
            TiffLayout::Streamed => {
                file.write_all(&file_header(0, bigtiff))?;
                None
            }
            TiffLayout::CloudOptimized => {
                Some(BufWriter::with_capacity(1 << 20, spool_file(path)?))
            }
        };
        let pos = if spool.is_some() {
            0
        } else {
            header_len(bigtiff)
        };
        let scale = header
            .extra
            .iter()
            .find(|(k, _)| k == SCALE_FACTOR_KEY)
            .and_then(|(_, v)| v.trim().parse::<f64>().ok())
            .filter(|f| f.is_finite() && *f > 0.0)
            .map(|f| 1.0 / f);
        let metadata = BandMetadata {
            description: header.description.clone(),
            band_names: header.band_names.clone().unwrap_or_default(),
            wavelengths_um: header
                .wavelength
                .as_ref()
                .zip(header.wavelength_units)
                .map(|(w, u)| w.iter().map(|&v| u.to_um(v)).collect()),
            fwhm_um: header
                .fwhm
                .as_ref()
                .zip(header.wavelength_units)
                .map(|(w, u)| w.iter().map(|&v| u.to_um(v)).collect()),
            scale,
        };
        Ok(GeoTiffWriter {
            file,
            spool,
            layout,
            grid,
            data_type: header.data_type,
            bigtiff,
            metadata,
            nodata: header.data_ignore_value,
            georef: None,
            strip: vec![0; grid.tile * grid.strip_row() * b],
            strip_rows: 0,
            tile_row: 0,
            lines_done: 0,
            tiles: vec![(0, 0); grid.tiles()],
            pos,
        })
    }

    /// Register the image on the map; may come at any time before [`stage`](Self::stage).
    pub fn set_georef(&mut self, georef: &Georef) {
        self.georef = Some(*georef);
    }

    /// Image width, height and bands.
    pub fn width(&self) -> usize {
        self.grid.width
    }
    pub fn height(&self) -> usize {
        self.grid.height
    }
    pub fn bands(&self) -> usize {
        self.grid.bands
    }

    /// The tile edge in pixels.
    pub fn tile_size(&self) -> usize {
        self.grid.tile
    }

    /// Bytes of the strip buffer (what the writer holds besides one strip's compressed tiles).
    pub fn strip_bytes(&self) -> usize {
        self.strip.len()
    }

    /// Whether the file is a BigTIFF (known from the start for a streamed file, at the end for a
    /// COG).
    pub fn is_bigtiff(&self) -> bool {
        self.bigtiff
    }

    /// Append whole lines given one pixel at a time (row-major, each item that pixel's `bands`
    /// values in any [`Sample`] type), converted to the file's data type by the strided ENVI
    /// writer ([`encode_pixels`], BSQ order) into `scratch`.
    pub fn write_pixels_with<'a, T: Sample + 'a>(
        &mut self,
        pixels: impl ExactSizeIterator<Item = &'a [T]>,
        scratch: &mut Vec<u8>,
    ) -> Result<()> {
        let g = self.grid;
        let count = pixels.len();
        if !count.is_multiple_of(g.width) {
            return Err(self.error(format!(
                "a block of {count} pixels is not a whole number of lines of {}",
                g.width
            )));
        }
        let mut lines = count / g.width;
        if self.lines_done + lines > g.height {
            return Err(self.error(format!("writing past the last of {} lines", g.height)));
        }
        let mut pixels = pixels;
        let row = g.width * g.size;
        while lines > 0 {
            let n = lines.min(g.tile - self.strip_rows);
            let block = BlockLayout {
                samples: g.width,
                bands: g.bands,
                lines: n,
                interleave: Interleave::Bsq,
                data_type: self.data_type,
            };
            let taken = encode_pixels(block, pixels.by_ref().take(n * g.width), scratch);
            if taken != n * g.width {
                return Err(self.error(format!(
                    "pixel {taken} of a block does not have the image's {} bands",
                    g.bands
                )));
            }
            for k in 0..g.bands {
                for r in 0..n {
                    let src = &scratch[(k * n + r) * row..][..row];
                    let at = (k * g.tile + self.strip_rows + r) * g.strip_row();
                    self.strip[at..at + row].copy_from_slice(src);
                }
            }
            self.strip_rows += n;
            self.lines_done += n;
            lines -= n;
            if self.strip_rows == g.tile || self.lines_done == g.height {
                self.flush_strip()?;
            }
        }
        Ok(())
    }

    /// Compress the strip's tiles (in parallel) and write them out.
    fn flush_strip(&mut self) -> Result<()> {
        let g = self.grid;
        if self.strip_rows < g.tile {
            // The last strip: rows below the image are padding, not the previous strip's rows.
            for k in 0..g.bands {
                let from = (k * g.tile + self.strip_rows) * g.strip_row();
                let to = (k + 1) * g.tile * g.strip_row();
                self.strip[from..to].fill(0);
            }
        }
        let strip = &self.strip;
        let compressed: Vec<std::io::Result<Vec<u8>>> = (0..g.bands * g.across)
            .into_par_iter()
            .map(|j| compress_tile(strip, g, j / g.across, j % g.across))
            .collect();
        for (j, bytes) in compressed.into_iter().enumerate() {
            let bytes = bytes.map_err(|e| self.io_error(e))?;
            let (band, col) = (j / g.across, j % g.across);
            self.tiles[g.index(band, self.tile_row, col)] = (self.pos, bytes.len() as u64);
            match &mut self.spool {
                Some(spool) => spool.write_all(&bytes).map_err(|e| self.io_error(e))?,
                None => self.file.write_all(&bytes)?,
            }
            self.pos += bytes.len() as u64;
        }
        self.tile_row += 1;
        self.strip_rows = 0;
        Ok(())
    }

    /// The image's directory with the tile offsets `offsets` (table order).
    fn directory(&self, offsets: &[u64], bigtiff: bool) -> Ifd {
        let g = self.grid;
        let (bits, format) = match self.data_type {
            DataType::U8 => (8, 1),
            DataType::U16 => (16, 1),
            DataType::I16 => (16, 2),
            DataType::F32 => (32, 3),
            DataType::F64 => (64, 3),
        };
        let mut ifd = Ifd::default();
        ifd.longs(256, &[g.width as u32]); // ImageWidth
        ifd.longs(257, &[g.height as u32]); // ImageLength
        ifd.shorts(258, &vec![bits; g.bands]); // BitsPerSample
        ifd.shorts(259, &[8]); // Compression: Adobe DEFLATE (zlib)
        ifd.shorts(262, &[1]); // PhotometricInterpretation: BlackIsZero
        ifd.shorts(277, &[g.bands as u16]); // SamplesPerPixel
        ifd.shorts(284, &[2]); // PlanarConfiguration: separate planes (band interleave)
        ifd.longs(322, &[g.tile as u32]); // TileWidth
        ifd.longs(323, &[g.tile as u32]); // TileLength
        ifd.offsets(324, offsets, bigtiff); // TileOffsets
        let counts: Vec<u64> = self.tiles.iter().map(|t| t.1).collect();
        ifd.offsets(325, &counts, bigtiff); // TileByteCounts
        if g.bands > 1 {
            ifd.shorts(338, &vec![0; g.bands - 1]); // ExtraSamples: unspecified
        }
        ifd.shorts(339, &vec![format; g.bands]); // SampleFormat
        if let Some(georef) = &self.georef {
            add_geokeys(&mut ifd, georef);
        }
        if let Some(xml) = self.metadata.to_xml() {
            ifd.ascii(GDAL_METADATA, &xml);
        }
        if let Some(v) = self.nodata {
            ifd.ascii(GDAL_NODATA, &nodata_text(v));
        }
        ifd
    }

    /// Check every line was written and complete the file under its temporary name.
    pub fn stage(mut self) -> Result<Staged> {
        if self.lines_done != self.grid.height {
            return Err(self.error(format!(
                "only {} of {} lines were written",
                self.lines_done, self.grid.height
            )));
        }
        match self.layout {
            TiffLayout::Streamed => {
                if self.pos % 2 == 1 {
                    self.file.write_all(&[0])?;
                    self.pos += 1;
                }
                let offsets: Vec<u64> = self.tiles.iter().map(|t| t.0).collect();
                let ifd_at = self.pos;
                let ifd = self.directory(&offsets, self.bigtiff);
                if !self.bigtiff && ifd_at + ifd.len(false) > u32::MAX as u64 {
                    return Err(self.error("the classic TIFF passed 4 GiB".to_string()));
                }
                self.file.write_all(&ifd.encode(ifd_at, self.bigtiff))?;
                let path = self.file.path().to_path_buf();
                let w = self.file.writer();
                w.flush().map_err(|e| Error::io(&path, e))?;
                let head = file_header(ifd_at, self.bigtiff);
                w.get_ref()
                    .write_all_at(&head, 0)
                    .map_err(|e| Error::io(&path, e))?;
            }
            TiffLayout::CloudOptimized => self.write_cog()?,
        }
        self.file.stage()
    }

    /// Directory first, then the spooled tiles in table order.
    fn write_cog(&mut self) -> Result<()> {
        let mut spool = self.spool.take().expect("a COG has a spool");
        spool.flush().map_err(|e| self.io_error(e))?;
        let spool = spool
            .into_inner()
            .map_err(|e| self.io_error(e.into_error()))?;
        let data: u64 = self.tiles.iter().map(|t| t.1).sum();
        let placeholder = vec![0u64; self.tiles.len()];
        let classic = header_len(false) + self.directory(&placeholder, false).len(false) + data;
        self.bigtiff = self.bigtiff || classic > u32::MAX as u64;
        let bigtiff = self.bigtiff;
        let ifd_at = header_len(bigtiff);
        let data_at = ifd_at + self.directory(&placeholder, bigtiff).len(bigtiff);
        let mut offsets = Vec::with_capacity(self.tiles.len());
        let mut at = data_at;
        for &(_, n) in &self.tiles {
            offsets.push(at);
            at += n;
        }
        let ifd = self.directory(&offsets, bigtiff);
        self.file.write_all(&file_header(ifd_at, bigtiff))?;
        self.file.write_all(&ifd.encode(ifd_at, bigtiff))?;
        let mut buf = Vec::new();
        for &(from, n) in &self.tiles {
            buf.resize(n as usize, 0);
            spool
                .read_exact_at(&mut buf, from)
                .map_err(|e| self.io_error(e))?;
            self.file.write_all(&buf)?;
        }
        Ok(())
    }

    fn error(&self, msg: String) -> Error {
        Error::invalid(format!("{}: {msg}", self.file.path().display()))
    }

    fn io_error(&self, e: std::io::Error) -> Error {
        Error::io(self.file.path(), e)
    }
}

/// An anonymous file beside `path` for a COG's compressed tiles: created, then unlinked at once
/// so that it disappears with the process whatever happens.
fn spool_file(path: &Path) -> Result<File> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let spool: PathBuf =
        path.with_file_name(format!(".{name}.mottle-spool-{}", std::process::id()));
    let file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(true)
        .open(&spool)
        .map_err(|e| Error::io(&spool, e))?;
    std::fs::remove_file(&spool).map_err(|e| Error::io(&spool, e))?;
    Ok(file)
}

/// Tile (`band`, `col`) of the strip as one zlib stream.
fn compress_tile(strip: &[u8], g: TileGrid, band: usize, col: usize) -> std::io::Result<Vec<u8>> {
    let row = g.tile * g.size;
    let mut tile = Vec::with_capacity(g.tile * row);
    for r in 0..g.tile {
        let at = (band * g.tile + r) * g.strip_row() + col * row;
        tile.extend_from_slice(&strip[at..at + row]);
    }
    let mut z = ZlibEncoder::new(
        Vec::with_capacity(row * g.tile / 2),
        Compression::new(DEFLATE_LEVEL),
    );
    z.write_all(&tile)?;
    z.finish()
}
