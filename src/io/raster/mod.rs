//! Map and texture rasters (SPEC §4): PNG, PGM (P2/P5), TIFF/GeoTIFF and ENVI images with 8-bit,
//! 16-bit or 32-bit float samples, one or several bands.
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

/// Read a raster, choosing the format by extension (`.png`, `.pgm`, `.tif`/`.tiff`, and ENVI by
/// `.hdr` or a data file with a `.hdr` beside it).
pub fn read_raster(path: impl AsRef<Path>, sel: BandSelection) -> Result<Raster> {
    let path = path.as_ref();
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let raster = match ext.as_str() {
        "png" => png::read_png(path)?,
        "pgm" | "pnm" => pgm::read_pgm(path)?,
        "tif" | "tiff" => tiff::read_tiff(path)?,
        _ => crate::io::envi::read_envi_raster(path)?,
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
pub mod png;
pub mod png_write;
pub mod tiff;
mod tiff_ifd;
