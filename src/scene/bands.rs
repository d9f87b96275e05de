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
    let table = read_wavelength_table(
        path,
        1..=2,
        "`wavelength` or `wavelength,fwhm`",
        "no band rows after the header",
    )?;
    let centres = Wavelengths::from_unit(table.column(0).collect(), table.unit)
        .map_err(|e| e.context(path.display()))?;
    let fwhm = (table.width == 2).then(|| table.column(1).map(|v| table.unit.to_um(v)).collect());
    Ok(BandTable { centres, fwhm })
}

/// A small CSV table of numbers whose first column is a wavelength (band files, noise tables):
/// a header row, then rows of finite numbers as wide as the header, `#` comments and blank
/// rows skipped. The wavelength unit comes from the first header cell ([`declared_unit`]) or,
/// without one, from the unit rule of docs/theory.md §1 applied to the first column.
pub(crate) struct WavelengthTable {
    /// Columns of the header (and of every row).
    pub width: usize,
    /// The rows' values, row after row, as written (wavelengths not yet converted).
    values: Vec<f64>,
    /// The unit of the first column.
    pub unit: WavelengthUnit,
}

impl WavelengthTable {
    /// Column `c` of every row, top to bottom.
    pub fn column(&self, c: usize) -> impl Iterator<Item = f64> + '_ {
        self.values.iter().skip(c).step_by(self.width).copied()
    }
}

/// Read a [`WavelengthTable`] whose header has a width in `widths` (`expected` says which, for
/// the message); `no_rows` is the message for a table without data rows.
pub(crate) fn read_wavelength_table(
    path: &Path,
    widths: std::ops::RangeInclusive<usize>,
    expected: &str,
    no_rows: &str,
) -> Result<WavelengthTable> {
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
    if !widths.contains(&header.len()) {
        return Err(Error::parse(
            path,
            line_of(&header),
            format!(
                "the header has {} columns: expected {expected}",
                header.len()
            ),
        ));
    }
    let width = header.len();
    let declared = declared_unit(&header[0]);
    let mut values = Vec::new();
    for rec in records {
        let rec = rec.map_err(csv_err)?;
        if rec.iter().all(str::is_empty) {
            continue;
        }
        if rec.len() != width {
            return Err(Error::parse(
                path,
                line_of(&rec),
                format!("row has {} cells, but the header has {width}", rec.len()),
            ));
        }
        for (c, cell) in rec.iter().enumerate() {
            match cell.parse::<f64>() {
                Ok(v) if v.is_finite() => values.push(v),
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
            }
        }
    }
    if values.is_empty() {
        return Err(Error::parse(path, None, no_rows.to_string()));
    }
    let wavelengths: Vec<f64> = values.iter().step_by(width).copied().collect();
    let unit =
        WavelengthUnit::resolve(declared, &wavelengths).map_err(|e| e.context(path.display()))?;
    Ok(WavelengthTable {
        width,
        values,
        unit,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::sensor_stage::read_noise_table;

    fn file(text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("table.csv");
        std::fs::write(&path, text).unwrap();
        (dir, path)
    }

    #[test]
    fn band_files_and_noise_tables_share_one_reader_and_its_messages() {
        let (_d, p) = file("wavelength_nm,fwhm\n# a comment\n500,10\n\n650,12\n");
        let bands = read_csv_bands(&p).unwrap();
        assert_eq!(bands.centres.as_slice(), &[0.5, 0.65]);
        assert_eq!(bands.fwhm.unwrap(), vec![0.01, 0.012]);
        let (_d, p) = file("wavelength_nm,nedl\n500,0.1\n650,0.2\n");
        assert_eq!(read_noise_table(&p).unwrap(), vec![(0.5, 0.1), (0.65, 0.2)]);

        let err = |r: Result<()>| r.unwrap_err().to_string();
        let (_d, p) = file("wavelength\n0.5\n");
        assert!(
            err(read_noise_table(&p).map(|_| ()))
                .contains(":1: the header has 1 columns: expected `wavelength,nedl`")
        );
        let (_d, p) = file("wavelength,fwhm,gain\n0.5,0.01,1\n");
        assert!(
            err(read_csv_bands(&p).map(|_| ()))
                .contains("the header has 3 columns: expected `wavelength` or `wavelength,fwhm`")
        );
        let (_d, p) = file("wavelength,nedl\n0.5,0.1\n0.6,x\n");
        assert!(
            err(read_noise_table(&p).map(|_| ()))
                .contains(":3: column 2 ('nedl'): 'x' is not a finite number")
        );
        let (_d, p) = file("wavelength,fwhm\n0.5\n");
        assert!(
            err(read_csv_bands(&p).map(|_| ()))
                .contains(":2: row has 1 cells, but the header has 2")
        );
        let (_d, p) = file("wavelength\n# nothing\n");
        assert!(err(read_csv_bands(&p).map(|_| ())).contains("no band rows after the header"));
        let (_d, p) = file("");
        assert!(
            err(read_noise_table(&p).map(|_| ()))
                .contains("the file is empty: expected a header row")
        );
    }
}
