//! Spectral-curve files (docs/formats-curves.md): CSV, ENVI spectral library, USGS splib07 ASCII and DIRSIG
//! `.ems` emissivity files. [`read_curves`] and [`write_curves`] choose the format by extension.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::spectral::CurveFamily;

pub mod csv;
mod decimal;
pub mod ems;
pub mod numerals;
mod set;
pub mod usgs;

pub use set::{onto_first_grid, read_curve_set};

/// The curve-file formats mottle reads and writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurveFormat {
    /// Header row of names; first column wavelength (µm, or nm when the header says so).
    Csv,
    /// ENVI spectral library (`.sli` + `.hdr`).
    Sli,
    /// USGS splib07 ASCII (`.txt`: a title line, one value a line; wavelengths in another file).
    UsgsAscii,
    /// DIRSIG emissivity file (`.ems`); reflectance = 1 − emissivity.
    Ems,
}

impl CurveFormat {
    /// The format a path's extension names.
    pub fn from_path(path: &Path) -> Result<Self> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        match ext.as_str() {
            "csv" => Ok(CurveFormat::Csv),
            "sli" => Ok(CurveFormat::Sli),
            "txt" | "asc" => Ok(CurveFormat::UsgsAscii),
            "ems" => Ok(CurveFormat::Ems),
            _ => Err(Error::usage(format!(
                "{}: unknown curve-file extension '{ext}': expected .csv, .sli, .ems or .txt \
                 (USGS splib07 ASCII)",
                path.display()
            ))),
        }
    }
}

/// Options for reading curve files.
#[derive(Debug, Clone, Default)]
pub struct ReadOptions {
    /// Multiply reflectance by this factor (0.01 for percent files). Without it, percent-looking
    /// values are refused (docs/theory.md §1).
    pub scale: Option<f64>,
    /// The wavelength file of USGS splib07 ASCII records. Without it, the one file next to the
    /// record whose name contains `Wavelengths` and whose value count matches is used.
    pub wavelengths: Option<PathBuf>,
}

/// A family read from a file, with remarks the user should see (bands dropped, units converted…).
#[derive(Debug, Clone)]
pub struct CurveFile {
    pub family: CurveFamily,
    pub notes: Vec<String>,
}

/// Read a curve file of any supported format.
pub fn read_curves(path: impl AsRef<Path>, opts: &ReadOptions) -> Result<CurveFile> {
    let path = path.as_ref();
    let mut file = match CurveFormat::from_path(path)? {
        CurveFormat::Csv => csv::read_csv(path)?,
        CurveFormat::Sli => CurveFile {
            family: crate::io::envi::read_sli(path)?,
            notes: Vec::new(),
        },
        CurveFormat::UsgsAscii => usgs::read_usgs(path, opts.wavelengths.as_deref())?,
        CurveFormat::Ems => ems::read_ems(path)?,
    };
    file.family = file
        .family
        .apply_scale(opts.scale, &path.display().to_string())?;
    Ok(file)
}

/// Options for writing curve files.
#[derive(Debug, Clone, Default)]
pub struct WriteOptions {
    /// Free text stored in the file's metadata (SLI `description`, CSV `#` comment, `.ems` is
    /// plain numbers and has none): provenance such as the expansion seed.
    pub description: Option<String>,
}

/// The format of an output path, refusing extensions mottle cannot write (exit code 2). Call it
/// before any work so a wrong `-o` fails at once.
pub fn writable_format(path: impl AsRef<Path>) -> Result<CurveFormat> {
    let path = path.as_ref();
    match CurveFormat::from_path(path)? {
        CurveFormat::UsgsAscii => Err(usgs_not_writable(path)),
        f => Ok(f),
    }
}

fn usgs_not_writable(path: &Path) -> Error {
    Error::usage(format!(
        "{}: writing USGS ASCII is not supported: choose .csv, .sli or .ems",
        path.display()
    ))
}

/// Write a family in the format its extension names (`.csv`, `.sli`, `.ems`), atomically.
pub fn write_curves(
    path: impl AsRef<Path>,
    family: &CurveFamily,
    opts: &WriteOptions,
) -> Result<()> {
    let path = path.as_ref();
    match CurveFormat::from_path(path)? {
        CurveFormat::Csv => csv::write_csv(path, family, opts.description.as_deref()),
        CurveFormat::Sli => crate::io::envi::write_sli(path, family, opts.description.as_deref()),
        CurveFormat::Ems => ems::write_ems(path, family),
        CurveFormat::UsgsAscii => Err(usgs_not_writable(path)),
    }
}
