//! CSV curve files (SPEC §7): a header row of names, the first column the wavelength, every
//! further column one curve. Wavelengths are µm unless the first header cell names nm
//! (`wavelength_nm`, `nm`, `Wavelength (nm)`) or every value is > 100 (SPEC §1).
//! Lines starting with `#` are comments (mottle writes provenance there); blank lines are
//! skipped. One record a line: a quoted cell may hold commas but not a line break.

use std::path::Path;

use super::CurveFile;
use crate::error::{Error, Result};
use crate::io::atomic::AtomicFile;
use crate::spectral::{CurveFamily, WavelengthUnit, Wavelengths};

/// Read a CSV curve file.
pub fn read_csv(path: &Path) -> Result<CurveFile> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse_csv(&text, path)
}

/// Parse CSV text; `path` names the source in messages (with 1-based line numbers).
pub fn parse_csv(text: &str, path: &Path) -> Result<CurveFile> {
    // Lines are numbered here and each is split by the csv crate on its own: the crate's record
    // positions skip comment and blank lines (a row after a `#` line was reported one line and
    // several bytes early), and messages must name the true line.
    let mut records = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| {
            let t = l.trim_start();
            !t.trim_end().is_empty() && !t.starts_with('#')
        })
        .map(|(n, l)| {
            split_record(l)
                .map(|r| (n, r))
                .map_err(|e| csv_error(path, n, e))
        });
    let (header_line, header) = match records.next() {
        Some(r) => r?,
        None => {
            return Err(Error::parse(
                path,
                None,
                "the file is empty: expected a header row",
            ));
        }
    };
    if header[0].parse::<f64>().is_ok() {
        return Err(Error::parse(
            path,
            Some(header_line),
            format!(
                "the first row starts with the number '{}': expected a header row of names \
                 (a wavelength column title such as wavelength_um, then one name per curve)",
                &header[0]
            ),
        ));
    }
    if header.len() < 2 {
        return Err(Error::parse(
            path,
            Some(header_line),
            "the header has one column: expected a wavelength column and at least one curve",
        ));
    }
    // The unit is a word of the first header cell: `wavelength_nm`, `Wavelength (um)`, `nm` …
    // (whole words only, so a column called `wavenumber` declares nothing).
    let declared = header[0]
        .split(|c: char| !c.is_alphanumeric())
        .find_map(WavelengthUnit::parse);
    let names: Vec<String> = header.iter().skip(1).map(str::to_string).collect();
    if let Some(i) = names.iter().position(|n| n.is_empty()) {
        return Err(Error::parse(
            path,
            Some(header_line),
            format!("column {} has an empty name in the header row", i + 2),
        ));
    }
    let n = names.len();
    let mut wl = Vec::new();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); n];
    for rec in records {
        let (line, rec) = rec?;
        if rec.iter().all(str::is_empty) {
            continue; // a row of empty cells, as spreadsheets export at the end
        }
        if rec.len() != n + 1 {
            return Err(Error::parse(
                path,
                Some(line),
                format!("row has {} cells, but the header has {}", rec.len(), n + 1),
            ));
        }
        for (c, cell) in rec.iter().enumerate() {
            let what = if c == 0 {
                "wavelength".to_string()
            } else {
                format!("'{}'", names[c - 1])
            };
            let v: f64 = match cell.parse() {
                Ok(v) => v,
                Err(_) if cell.is_empty() => {
                    return Err(Error::parse(
                        path,
                        Some(line),
                        format!("column {} ({what}) is empty", c + 1),
                    ));
                }
                Err(_) => {
                    return Err(Error::parse(
                        path,
                        Some(line),
                        format!("column {} ({what}): '{cell}' is not a number", c + 1),
                    ));
                }
            };
            if !v.is_finite() {
                return Err(Error::parse(
                    path,
                    Some(line),
                    format!(
                        "column {} ({what}) is {cell}: expected a finite number",
                        c + 1
                    ),
                ));
            }
            if c == 0 {
                if let Some(&prev) = wl.last()
                    && v <= prev
                {
                    return Err(Error::parse(
                        path,
                        Some(line),
                        format!(
                            "wavelength {v} does not increase (previous row: {prev}): \
                             wavelengths must be strictly increasing without duplicates"
                        ),
                    ));
                }
                wl.push(v);
            } else {
                columns[c - 1].push(v);
            }
        }
    }
    if wl.is_empty() {
        return Err(Error::parse(path, None, "no data rows after the header"));
    }
    let unit = WavelengthUnit::resolve(declared, &wl).map_err(|e| e.context(path.display()))?;
    let mut notes = Vec::new();
    if unit == WavelengthUnit::Nanometers {
        notes.push(format!(
            "{}: wavelengths read as nanometres and converted to µm",
            path.display()
        ));
    }
    let grid = Wavelengths::from_unit(wl, unit).map_err(|e| e.context(path.display()))?;
    let values: Vec<f64> = columns.into_iter().flatten().collect();
    let family = CurveFamily::new(grid, names, values).map_err(|e| e.context(path.display()))?;
    Ok(CurveFile { family, notes })
}

/// Split one line into trimmed cells (quotes as in RFC 4180).
fn split_record(line: &str) -> std::result::Result<::csv::StringRecord, ::csv::Error> {
    let mut reader = ::csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(::csv::Trim::All)
        .from_reader(line.as_bytes());
    reader
        .records()
        .next()
        .unwrap_or_else(|| Ok(::csv::StringRecord::new()))
}

fn csv_error(path: &Path, line: usize, e: ::csv::Error) -> Error {
    Error::parse(path, Some(line), format!("not valid CSV: {e}"))
}

/// Write a family as CSV (`wavelength_um` first column, shortest round-trip numbers), with
/// `description` as `#` comment lines before the header.
pub fn write_csv(path: &Path, family: &CurveFamily, description: Option<&str>) -> Result<()> {
    use std::fmt::Write as _;
    let mut s = String::with_capacity(family.values().len() * 12);
    if let Some(d) = description {
        for l in d.lines() {
            let _ = writeln!(s, "# {l}");
        }
    }
    s.push_str("wavelength_um");
    for n in family.names() {
        s.push(',');
        s.push_str(&n.replace([',', '"', '\n'], "_"));
    }
    s.push('\n');
    for (b, w) in family.wavelengths().as_slice().iter().enumerate() {
        let _ = write!(s, "{w}");
        for i in 0..family.n_curves() {
            let _ = write!(s, ",{}", family.curve(i)[b]);
        }
        s.push('\n');
    }
    let mut f = AtomicFile::create(path)?;
    f.write_all(s.as_bytes())?;
    f.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_is_a_whole_word_of_the_first_header_cell() {
        let t = "Wavelength (nm),a\n400,0.1\n500,0.3\n";
        let f = parse_csv(t, Path::new("x.csv")).unwrap();
        assert_eq!(f.family.wavelengths().as_slice(), &[0.4, 0.5]);
        // "wavenumber" contains "um" but declares no unit; 4000 and 5000 are then taken as nm.
        let t = "wavenumber,a\n4000,0.1\n5000,0.3\n";
        let f = parse_csv(t, Path::new("x.csv")).unwrap();
        assert_eq!(f.family.wavelengths().as_slice(), &[4.0, 5.0]);
    }

    #[test]
    fn reads_nm_header_and_converts() {
        let t = "wavelength_nm,a,b\n400,0.1,0.2\n500,0.3,0.4\n";
        let f = parse_csv(t, Path::new("x.csv")).unwrap();
        assert_eq!(f.family.wavelengths().as_slice(), &[0.4, 0.5]);
        assert_eq!(f.family.curve(1), &[0.2, 0.4]);
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse_csv("wavelength_um,a\n0.4,0.1\n0.4,0.2\n", Path::new("x.csv")).unwrap_err();
        assert!(e.to_string().starts_with("x.csv:3:"), "{e}");
        let e = parse_csv("wavelength_um,a\n0.4,\n", Path::new("x.csv")).unwrap_err();
        assert!(
            e.to_string().contains("x.csv:2") && e.to_string().contains("empty"),
            "{e}"
        );
        let e = parse_csv("wavelength_um,a\n0.4,nan\n", Path::new("x.csv")).unwrap_err();
        assert!(e.to_string().contains("finite"), "{e}");
        let e = parse_csv("wavelength_um,a,b\n0.4,0.1\n", Path::new("x.csv")).unwrap_err();
        assert!(e.to_string().contains("2 cells"), "{e}");
        let e = parse_csv("0.4,0.1\n0.5,0.2\n", Path::new("x.csv")).unwrap_err();
        assert!(
            e.to_string().starts_with("x.csv:1:") && e.to_string().contains("header row"),
            "{e}"
        );
    }

    #[test]
    fn crlf_and_comment_lines_keep_true_line_numbers() {
        let t = "# made by hand\r\nwavelength_um,a\r\n0.4,0.1\r\n\r\n0.4,0.2\r\n";
        let e = parse_csv(t, Path::new("x.csv")).unwrap_err().to_string();
        assert!(e.starts_with("x.csv:5:"), "{e}");
        let t = "wavelength_um,a\r\n0.4,0.1\r\n0.5,x\r\n";
        let e = parse_csv(t, Path::new("x.csv")).unwrap_err().to_string();
        assert!(
            e.starts_with("x.csv:3:") && e.contains("'x' is not a number"),
            "{e}"
        );
    }
}
