//! CSV curve files (docs/formats-curves.md): a header row of names, the first column the wavelength, every
//! further column one curve. Wavelengths are µm unless the first header cell names nm
//! (`wavelength_nm`, `nm`, `Wavelength (nm)`) or every value is > 100 (docs/theory.md §1).
//! Lines starting with `#` are comments (mottle writes provenance there); blank lines are
//! skipped. One record a line: a quoted cell may hold commas but not a line break.

use std::borrow::Cow;
use std::ops::Range;
use std::path::Path;

use super::CurveFile;
use super::numerals::{Precision, push_shortest};
use crate::error::{Error, Result};
use crate::io::atomic::AtomicFile;
use crate::spectral::{CurveFamily, WavelengthUnit, Wavelengths};

/// Read a CSV curve file.
pub fn read_csv(path: &Path) -> Result<CurveFile> {
    let text = crate::io::text::read_text(path)?;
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
    let names: Vec<String> = header.iter().skip(1).map(|c| c.to_string()).collect();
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
        if rec.iter().all(|c| c.is_empty()) {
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
            // The column's label for a message, made only when there is one to give.
            let what = || {
                if c == 0 {
                    "wavelength".to_string()
                } else {
                    format!("'{}'", names[c - 1])
                }
            };
            let v: f64 = match cell.parse() {
                Ok(v) => v,
                Err(_) if cell.is_empty() => {
                    return Err(Error::parse(
                        path,
                        Some(line),
                        format!("column {} ({}) is empty", c + 1, what()),
                    ));
                }
                Err(_) => {
                    return Err(Error::parse(
                        path,
                        Some(line),
                        format!("column {} ({}): '{cell}' is not a number", c + 1, what()),
                    ));
                }
            };
            if !v.is_finite() {
                return Err(Error::parse(
                    path,
                    Some(line),
                    format!(
                        "column {} ({}) is {cell}: expected a finite number",
                        c + 1,
                        what()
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
///
/// Lines without a quote or a carriage return — every data row of a curve file — are split at
/// their commas directly: that is what the csv crate does with such a line (its default
/// dialect has no escape or comment character), and building a csv reader for each of a few
/// thousand lines cost more than parsing their numbers. Other lines go through the csv crate.
fn split_record(line: &str) -> std::result::Result<Vec<Cow<'_, str>>, ::csv::Error> {
    if !line.contains(['"', '\r']) {
        return Ok(line
            .split(',')
            .map(|c| Cow::Borrowed(c.trim_ascii()))
            .collect());
    }
    let mut reader = ::csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(::csv::Trim::All)
        .from_reader(line.as_bytes());
    let record = reader
        .records()
        .next()
        .unwrap_or_else(|| Ok(::csv::StringRecord::new()))?;
    Ok(record.iter().map(|c| Cow::Owned(c.to_string())).collect())
}

fn csv_error(path: &Path, line: usize, e: ::csv::Error) -> Error {
    Error::parse(path, Some(line), format!("not valid CSV: {e}"))
}

/// Write a family as CSV (`wavelength_um` first column, shortest round-trip numbers), with
/// `description` as `#` comment lines before the header.
pub fn write_csv(path: &Path, family: &CurveFamily, description: Option<&str>) -> Result<()> {
    let (n, b) = (family.n_curves(), family.n_bands());
    let values = family.values();
    // Values are stored curve after curve, so a row takes one value from every curve, B values
    // apart: each curve gives the rows of a task as one run (8 values, one cache line).
    let gather = |bands: Range<usize>, tile: &mut [f64]| {
        for i in 0..n {
            for (t, &v) in values[i * b + bands.start..i * b + bands.end]
                .iter()
                .enumerate()
            {
                tile[t * n + i] = v;
            }
        }
    };
    write_csv_bands(
        path,
        description,
        family.wavelengths(),
        family.names(),
        Precision::Shortest,
        &gather,
    )
}

/// Write a CSV curve table whose values are produced band by band: `fill(bands, tile)` puts the
/// values of bands `bands` of every curve into `tile` (row-major: `bands.len()` rows of
/// `names.len()` values, row t = band `bands.start + t`). Nothing else is held, so a table of
/// any size is written in a few MB — `mottle expand` draws its curves this way
/// ([`crate::stats::BandMajorDraw`]) without ever building the family.
///
/// Rows are filled and formatted in parallel tasks of [`ROWS_PER_TASK`] bands and written in
/// order while the next batch is formatted, so the bytes do not depend on the thread count.
pub fn write_csv_bands(
    path: &Path,
    description: Option<&str>,
    wavelengths: &Wavelengths,
    names: &[String],
    precision: Precision,
    fill: &(dyn Fn(Range<usize>, &mut [f64]) + Sync),
) -> Result<()> {
    use rayon::prelude::*;
    use std::fmt::Write as _;
    use std::io::Write as _;
    use std::sync::Mutex;
    /// Tasks per batch: small enough that a batch's text stays in cache until it is written.
    const TASKS_PER_BATCH: usize = 8;

    let mut head = String::new();
    if let Some(d) = description {
        for l in d.lines() {
            let _ = writeln!(head, "# {l}");
        }
    }
    head.push_str("wavelength_um");
    for n in names {
        head.push(',');
        head.push_str(&n.replace([',', '"', '\n'], "_"));
    }
    head.push('\n');
    let mut f = AtomicFile::create(path)?;
    f.write_all(head.as_bytes())?;
    // The parts are hundreds of kB: they go to the file directly, not through a copy in the
    // 1 MB write buffer.
    f.writer().flush().map_err(|e| Error::io(path, e))?;

    let wl = wavelengths.as_slice();
    let (n, b) = (names.len(), wl.len());
    // Text buffers go back to the pool once written, so they stay allocated (and warm).
    let pool: Mutex<Vec<Vec<u8>>> = Mutex::new(Vec::new());
    let format_rows = |(tile, buf): &mut (Vec<f64>, zmij::Buffer), first: usize| {
        let bands = first..(first + ROWS_PER_TASK).min(b);
        let rows = bands.len();
        tile.resize(rows * n, 0.0);
        fill(bands, &mut tile[..rows * n]);
        let mut out = pool
            .lock()
            .map(|mut p| p.pop())
            .ok()
            .flatten()
            .unwrap_or_default();
        out.clear();
        out.reserve(rows * (n + 1) * 11);
        for r in 0..rows {
            push_shortest(&mut out, wl[first + r], buf);
            precision.push_row(&mut out, &tile[r * n..(r + 1) * n], buf);
            out.push(b'\n');
        }
        out
    };
    // Batches of rows are formatted in parallel while the previous batch is being written.
    let format_batch = |batch: usize| -> Vec<Vec<u8>> {
        let end = (batch + ROWS_PER_TASK * TASKS_PER_BATCH).min(b);
        let starts: Vec<usize> = (batch..end).step_by(ROWS_PER_TASK).collect();
        starts
            .into_par_iter()
            .map_init(|| (Vec::new(), zmij::Buffer::new()), format_rows)
            .collect()
    };
    let write_parts = |f: &mut AtomicFile, parts: Vec<Vec<u8>>| -> Result<()> {
        for p in parts {
            f.writer()
                .get_mut()
                .write_all(&p)
                .map_err(|e| Error::io(path, e))?;
            if let Ok(mut pool) = pool.lock() {
                pool.push(p);
            }
        }
        Ok(())
    };
    let mut pending: Vec<Vec<u8>> = Vec::new();
    for batch in (0..b).step_by(ROWS_PER_TASK * TASKS_PER_BATCH) {
        let previous = std::mem::take(&mut pending);
        let file = &mut f;
        let (written, parts) = rayon::join(|| write_parts(file, previous), || format_batch(batch));
        written?;
        pending = parts;
    }
    write_parts(&mut f, pending)?;
    f.commit()
}

/// Bands per parallel task of [`write_csv_bands`]: `fill` gets tiles of at most this many rows.
pub const ROWS_PER_TASK: usize = 8;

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

    /// Plain lines are split at their commas and trimmed; a quoted cell (which may hold commas)
    /// goes through the csv crate — both as the crate alone would split them.
    #[test]
    fn plain_and_quoted_lines_split_like_the_csv_crate() {
        let t = "wavelength_um,\"a, 1\" ,\tb \n 0.4 , 0.1,0.2\n0.5,0.3 ,\t0.4\n";
        let f = parse_csv(t, Path::new("x.csv")).unwrap();
        assert_eq!(f.family.names(), &["a, 1", "b"]);
        assert_eq!(f.family.curve(0), &[0.1, 0.3]);
        assert_eq!(f.family.curve(1), &[0.2, 0.4]);
        for line in ["a, b ,c", " x ,,\t", "1,2", ",", "\"q\"\"x\",y", "a\rb,c"] {
            let mut reader = ::csv::ReaderBuilder::new()
                .has_headers(false)
                .flexible(true)
                .trim(::csv::Trim::All)
                .from_reader(line.as_bytes());
            let expected: Vec<String> = reader
                .records()
                .next()
                .unwrap()
                .unwrap()
                .iter()
                .map(str::to_string)
                .collect();
            let got: Vec<String> = split_record(line)
                .unwrap()
                .iter()
                .map(|c| c.to_string())
                .collect();
            assert_eq!(got, expected, "{line:?}");
        }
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
