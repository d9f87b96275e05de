//! Band definition files for the `[sensor]` section: centres (and optionally FWHM) from a CSV
//! table or from an ENVI header's `wavelength` and `fwhm` keys.

use std::path::Path;

use crate::error::{Error, Result};
use crate::io::envi::EnviHeader;
use crate::spectral::{WavelengthUnit, Wavelengths};

/// Band centres in µm and, when the file gives them, FWHM in µm.
#[derive(Debug, Clone, PartialEq)]
pub struct BandTable {
    pub centres: Wavelengths,
    pub fwhm: Option<Vec<f64>>,
}

/// Read bands from `path`: an ENVI header (`.hdr`) or a CSV table.
pub fn read_bands(path: &Path) -> Result<BandTable> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "hdr" => read_envi_bands(path),
        "csv" => read_csv_bands(path),
        _ => Err(Error::usage(format!(
            "{}: unknown band-file extension '{ext}': expected .csv (columns wavelength[, fwhm]) \
             or .hdr (ENVI header with `wavelength` and optionally `fwhm`)",
            path.display()
        ))),
    }
}

/// Bands from an ENVI header: `wavelength` (required) and `fwhm` (optional), both in the
/// header's `wavelength units` (or the unit rule of docs/theory.md §1 when it has none).
fn read_envi_bands(path: &Path) -> Result<BandTable> {
    let header = EnviHeader::read(path)?;
    let Some(raw) = &header.wavelength else {
        return Err(Error::parse(
            path,
            None,
            "the header has no `wavelength` key: expected band centres",
        ));
    };
    let unit = WavelengthUnit::resolve(header.wavelength_units, raw)
        .map_err(|e| e.context(path.display()))?;
    let centres =
        Wavelengths::from_unit(raw.clone(), unit).map_err(|e| e.context(path.display()))?;
    let fwhm = match &header.fwhm {
        None => None,
        Some(f) if f.len() != raw.len() => {
            return Err(Error::parse(
                path,
                None,
                format!(
                    "`fwhm` has {} values but `wavelength` has {}: expected one per band",
                    f.len(),
                    raw.len()
                ),
            ));
        }
        Some(f) => Some(f.iter().map(|&v| unit.to_um(v)).collect()),
    };
    Ok(BandTable { centres, fwhm })
}

/// The wavelength unit a CSV header cell names (`wavelength_nm`, `nm`, `um` …), if any.
pub(crate) fn declared_unit(cell: &str) -> Option<WavelengthUnit> {
    let first = cell.to_ascii_lowercase();
    if first.contains("nm") || first.contains("nanomet") {
        Some(WavelengthUnit::Nanometers)
    } else if ["um", "µm", "μm", "microm", "micron"]
        .iter()
        .any(|u| first.contains(u))
    {
        Some(WavelengthUnit::Micrometers)
    } else {
        None
    }
}

/// Bands from a CSV table: a header row, then one band per row — the centre in the first column
/// and, optionally, the FWHM in the second. The unit comes from the first header cell
/// (`wavelength_nm`, `nm`, `um` …) or, without one, from the unit rule of docs/theory.md §1; FWHM
/// use the same unit.
fn read_csv_bands(path: &Path) -> Result<BandTable> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut reader = ::csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .flexible(true)
        .trim(::csv::Trim::All)
        .from_reader(text.as_bytes());
    let line_of = |r: &::csv::StringRecord| r.position().map(|p| p.line() as usize);
    let csv_err = |e: ::csv::Error| {
        Error::parse(
            path,
            e.position().map(|p| p.line() as usize),
            format!("not valid CSV: {e}"),
        )
    };
    let mut records = reader.records();
    let header = match records.next() {
        Some(r) => r.map_err(csv_err)?,
        None => {
            return Err(Error::parse(
                path,
                None,
                "the file is empty: expected a header row",
            ));
        }
    };
    if header.is_empty() || header.len() > 2 {
        return Err(Error::parse(
            path,
            line_of(&header),
            format!(
                "the header has {} columns: expected `wavelength` or `wavelength,fwhm`",
                header.len()
            ),
        ));
    }
    let has_fwhm = header.len() == 2;
    let declared = declared_unit(&header[0]);
    let (mut centres, mut fwhm) = (Vec::new(), Vec::new());
    for rec in records {
        let rec = rec.map_err(csv_err)?;
        if rec.iter().all(str::is_empty) {
            continue;
        }
        if rec.len() != header.len() {
            return Err(Error::parse(
                path,
                line_of(&rec),
                format!(
                    "row has {} cells, but the header has {}",
                    rec.len(),
                    header.len()
                ),
            ));
        }
        for (c, cell) in rec.iter().enumerate() {
            let v = match cell.parse::<f64>() {
                Ok(v) if v.is_finite() => v,
                _ => {
                    return Err(Error::parse(
                        path,
                        line_of(&rec),
                        format!(
                            "column {} ('{}'): '{cell}' is not a finite number",
                            c + 1,
                            &header[c]
                        ),
                    ));
                }
            };
            if c == 0 {
                centres.push(v)
            } else {
                fwhm.push(v)
            }
        }
    }
    if centres.is_empty() {
        return Err(Error::parse(path, None, "no band rows after the header"));
    }
    let unit =
        WavelengthUnit::resolve(declared, &centres).map_err(|e| e.context(path.display()))?;
    Ok(BandTable {
        centres: Wavelengths::from_unit(centres, unit).map_err(|e| e.context(path.display()))?,
        fwhm: has_fwhm.then(|| fwhm.into_iter().map(|v| unit.to_um(v)).collect()),
    })
}
