//! Map and texture rasters (docs/theory.md §4): PNG, JPEG, WebP, PGM (P2/P5), TIFF/GeoTIFF and
//! ENVI images with 8-bit, 16-bit or 32-bit float samples, one or several bands.
//!
//! A [`Raster`] keeps its samples in their native type, band after band (band-sequential), so a
//! material map keeps its exact digital counts and an 8-bit texture can be resolved through a
//! 256-entry look-up table.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::io::georef::Georef;

/// Native sample storage of a raster, band-sequential: band `k` occupies
/// `[k·W·H, (k+1)·W·H)`, rows top to bottom, columns left to right.
#[derive(Debug, Clone, PartialEq)]
pub enum Samples {
    U8(Vec<u8>),
    U16(Vec<u16>),
    F32(Vec<f32>),
}

impl Samples {
    pub fn len(&self) -> usize {
        match self {
            Samples::U8(v) => v.len(),
            Samples::U16(v) => v.len(),
            Samples::F32(v) => v.len(),
        }
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Which bands of a multi-band file the caller wants.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BandSelection {
    /// The file must have exactly one band; several are an error asking for a band choice.
    Single,
    /// Band `k`, 1-based as in GDAL.
    One(usize),
    /// Every band (mixture maps).
    All,
}

/// A raster image: `bands` planes of `width × height` samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Raster {
    width: usize,
    height: usize,
    bands: usize,
    samples: Samples,
    source: PathBuf,
    /// The file's map registration: `None` without geo tags, `Some(Err(why))` when it has some
    /// that cannot be used (reported only if placement is asked for, see [`Raster::georef`]).
    placement: Option<std::result::Result<Georef, String>>,
}

impl Raster {
    /// Wrap samples; their count must be `width × height × bands`.
    pub fn new(
        width: usize,
        height: usize,
        bands: usize,
        samples: Samples,
        source: impl AsRef<Path>,
    ) -> Result<Self> {
        let source = source.as_ref().to_path_buf();
        if width == 0 || height == 0 || bands == 0 {
            return Err(Error::parse(
                &source,
                None,
                format!(
                    "image is {width}×{height} with {bands} band(s): expected a non-empty image"
                ),
            ));
        }
        let expect = width
            .checked_mul(height)
            .and_then(|p| p.checked_mul(bands))
            .ok_or_else(|| Error::parse(&source, None, "image dimensions overflow"))?;
        if samples.len() != expect {
            return Err(Error::parse(
                &source,
                None,
                format!(
                    "{width}×{height}×{bands} image needs {expect} samples, got {}",
                    samples.len()
                ),
            ));
        }
        if let Samples::F32(v) = &samples
            && let Some(i) = v.iter().position(|x| !x.is_finite())
        {
            return Err(Error::parse(
                &source,
                None,
                format!(
                    "pixel (col {}, row {}) of band {} is {}: expected a finite value",
                    i % width,
                    (i / width) % height,
                    i / (width * height) + 1,
                    v[i]
                ),
            ));
        }
        Ok(Raster {
            width,
            height,
            bands,
            samples,
            source,
            placement: None,
        })
    }

    /// The raster with the map registration its file declared (see [`Raster::georef`]).
    pub fn with_placement(
        mut self,
        placement: Option<std::result::Result<Georef, String>>,
    ) -> Self {
        self.placement = placement;
        self
    }

    /// Where the raster lies on the map, from its GeoTIFF geokeys or ENVI `map info`; an error
    /// naming the file when it has none or they cannot be used.
    pub fn georef(&self) -> Result<Georef> {
        match &self.placement {
            Some(Ok(g)) => Ok(*g),
            Some(Err(why)) => Err(Error::invalid(format!("{}: {why}", self.source.display()))),
            None => Err(Error::invalid(format!(
                "{}: has no map registration (GeoTIFF geokeys or an ENVI `map info`): expected \
                 a georeferenced image where `georeferenced = true`",
                self.source.display()
            ))),
        }
    }

    pub fn width(&self) -> usize {
        self.width
    }
    pub fn height(&self) -> usize {
        self.height
    }
    pub fn bands(&self) -> usize {
        self.bands
    }
    pub fn samples(&self) -> &Samples {
        &self.samples
    }
    /// The file the raster came from (for messages).
    pub fn source(&self) -> &Path {
        &self.source
    }
    /// Bits per sample for integer rasters (8 or 16); `None` for float rasters.
    pub fn bit_depth(&self) -> Option<u32> {
        match self.samples {
            Samples::U8(_) => Some(8),
            Samples::U16(_) => Some(16),
            Samples::F32(_) => None,
        }
    }

    /// Sample of `band` (0-based) at column `col`, row `row`, as f64.
    #[inline]
    pub fn value(&self, band: usize, col: usize, row: usize) -> f64 {
        let i = (band * self.height + row) * self.width + col;
        match &self.samples {
            Samples::U8(v) => v[i] as f64,
            Samples::U16(v) => v[i] as f64,
            Samples::F32(v) => v[i] as f64,
        }
    }

    /// One band (0-based) as a new single-band raster.
    pub fn band(&self, band: usize) -> Raster {
        let n = self.width * self.height;
        let r = band * n..(band + 1) * n;
        let samples = match &self.samples {
            Samples::U8(v) => Samples::U8(v[r].to_vec()),
            Samples::U16(v) => Samples::U16(v[r].to_vec()),
            Samples::F32(v) => Samples::F32(v[r].to_vec()),
        };
        Raster {
            width: self.width,
            height: self.height,
            bands: 1,
            samples,
            source: self.source.clone(),
            placement: self.placement.clone(),
        }
    }

    /// Apply a [`BandSelection`] to an all-bands raster just read from a file.
    pub fn select_bands(self, sel: BandSelection) -> Result<Raster> {
        match sel {
            BandSelection::All => Ok(self),
            BandSelection::Single if self.bands == 1 => Ok(self),
            BandSelection::Single => Err(Error::invalid(format!(
                "{} has {} bands: choose one (1-based, e.g. --texture-band 1)",
                self.source.display(),
                self.bands
            ))),
            BandSelection::One(k) if k >= 1 && k <= self.bands => Ok(self.band(k - 1)),
            BandSelection::One(k) => Err(Error::invalid(format!(
                "{}: band {k} requested, but the image has {} band(s) (bands are 1-based)",
                self.source.display(),
                self.bands
            ))),
        }
    }
}

/// The raster formats [`read_raster`] reads, as messages list them.
pub const RASTER_FORMATS: &str = "PNG (.png), JPEG (.jpg, .jpeg), WebP (.webp), PGM (.pgm), \
     TIFF or GeoTIFF (.tif, .tiff), or ENVI (the .hdr header, or a data file with its .hdr beside it)";

/// The file formats a map or texture raster can come in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RasterKind {
    Png,
    Jpeg,
    WebP,
    Pgm,
    Tiff,
    Envi,
}

impl RasterKind {
    /// The kind of the file at `path`: by its extension (`.png`, `.jpg`/`.jpeg`, `.webp`,
    /// `.pgm`/`.pnm`, `.tif`/`.tiff`, `.hdr`), else ENVI when an ENVI header lies beside it
    /// (`name.hdr` or `name.ext.hdr`: ENVI data files carry any extension), else by the file's
    /// first bytes (a photo saved without its usual extension). Anything else is an error that
    /// lists the formats mottle reads.
    pub fn of(path: &Path) -> Result<RasterKind> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "png" => return Ok(RasterKind::Png),
            "jpg" | "jpeg" => return Ok(RasterKind::Jpeg),
            "webp" => return Ok(RasterKind::WebP),
            "pgm" | "pnm" => return Ok(RasterKind::Pgm),
            "tif" | "tiff" => return Ok(RasterKind::Tiff),
            "hdr" => return Ok(RasterKind::Envi),
            _ => {}
        }
        let mut head = [0u8; 12];
        let got = {
            use std::io::Read;
            let mut f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
            let mut n = 0;
            while n < head.len() {
                match f.read(&mut head[n..]) {
                    Ok(0) => break,
                    Ok(k) => n += k,
                    Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                    Err(e) => return Err(Error::io(path, e)),
                }
            }
            n
        };
        let appended = PathBuf::from(format!("{}.hdr", path.display()));
        if crate::io::envi::header_path_for(path).is_file() || appended.is_file() {
            return Ok(RasterKind::Envi);
        }
        Self::sniff(&head[..got]).ok_or_else(|| {
            Error::parse(
                path,
                None,
                format!(
                    "not an image mottle reads (unknown extension and contents, and no ENVI \
                     header beside it): expected {RASTER_FORMATS}"
                ),
            )
        })
    }

    /// The kind a file's first bytes announce, if any.
    fn sniff(head: &[u8]) -> Option<RasterKind> {
        match head {
            [0x89, b'P', b'N', b'G', ..] => Some(RasterKind::Png),
            [0xFF, 0xD8, 0xFF, ..] => Some(RasterKind::Jpeg),
            [
                b'R',
                b'I',
                b'F',
                b'F',
                _,
                _,
                _,
                _,
                b'W',
                b'E',
                b'B',
                b'P',
                ..,
            ] => Some(RasterKind::WebP),
            [b'I', b'I', 42, 0, ..] | [b'M', b'M', 0, 42, ..] => Some(RasterKind::Tiff),
            [b'I', b'I', 43, 0, ..] | [b'M', b'M', 0, 43, ..] => Some(RasterKind::Tiff),
            [b'P', b'2' | b'5', c, ..] if c.is_ascii_whitespace() => Some(RasterKind::Pgm),
            _ => None,
        }
    }
}

/// Read a raster of any [`RasterKind`], then apply the band selection.
pub fn read_raster(path: impl AsRef<Path>, sel: BandSelection) -> Result<Raster> {
    let path = path.as_ref();
    let raster = match RasterKind::of(path)? {
        RasterKind::Png => png::read_png(path)?,
        RasterKind::Jpeg => photo::read_jpeg(path)?,
        RasterKind::WebP => photo::read_webp(path)?,
        RasterKind::Pgm => pgm::read_pgm(path)?,
        RasterKind::Tiff => tiff::read_tiff(path)?,
        RasterKind::Envi => crate::io::envi::read_envi_raster(path)?,
    };
    raster.select_bands(sel)
}

/// The map registration of a raster file, read from its header alone: GeoTIFF geokeys or an
/// ENVI `map info`. Other formats carry none, which is an error naming the file.
pub fn read_georef(path: impl AsRef<Path>) -> Result<Georef> {
    let path = path.as_ref();
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "tif" | "tiff" => tiff::read_tiff_georef(path),
        "png" | "pgm" | "pnm" | "jpg" | "jpeg" | "webp" => Err(Error::invalid(format!(
            "{}: a .{ext} image carries no map registration: expected a GeoTIFF or an ENVI \
             image with `map info` where `georeferenced = true`",
            path.display()
        ))),
        _ => {
            let (hdr_path, _) = crate::io::envi::locate_envi_files(path)?;
            let header = crate::io::envi::EnviHeader::read(&hdr_path)?;
            let hdr = hdr_path.display().to_string();
            match header.map_info.as_deref() {
                Some(m) => crate::io::georef::parse_map_info(m, &hdr),
                None => Err(Error::invalid(format!(
                    "{hdr}: has no `map info`: expected a georeferenced image where \
                     `georeferenced = true`"
                ))),
            }
        }
    }
}

pub mod pgm;
pub mod photo;
pub mod png;
pub mod png_write;
pub mod tiff;
mod tiff_ifd;
