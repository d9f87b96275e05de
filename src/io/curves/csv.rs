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
///
/// Rows (one per band) are formatted in parallel batches and written in order, so the bytes do
/// not depend on the thread count; a 10 000-curve × 2151-band family is ~200 MB of text.
pub fn write_csv(path: &Path, family: &CurveFamily, description: Option<&str>) -> Result<()> {
    use rayon::prelude::*;
    use std::fmt::Write as _;
    use std::sync::Mutex;
    /// Rows (bands) per task. Values are stored curve after curve, so a row takes one value from
    /// every curve, B values apart: a task first gathers its rows from each curve (8 values, one
    /// cache line) into a row-major block, then formats the block.
    const ROWS_PER_TASK: usize = 8;
    /// Tasks per batch: small enough that a batch's text stays in cache until it is written.
    const TASKS_PER_BATCH: usize = 8;

    let mut head = String::new();
    if let Some(d) = description {
        for l in d.lines() {
            let _ = writeln!(head, "# {l}");
        }
    }
    head.push_str("wavelength_um");
    for n in family.names() {
        head.push(',');
        head.push_str(&n.replace([',', '"', '\n'], "_"));
    }
    head.push('\n');
    let mut f = AtomicFile::create(path)?;
    f.write_all(head.as_bytes())?;

    let wl = family.wavelengths().as_slice();
    let (n, b) = (family.n_curves(), family.n_bands());
    let values = family.values();
    // Text buffers go back to the pool once written, so they stay allocated (and warm).
    let pool: Mutex<Vec<Vec<u8>>> = Mutex::new(Vec::new());
    let format_rows = |block: &mut Vec<f64>, first: usize| {
        let last = (first + ROWS_PER_TASK).min(b);
        let rows = last - first;
        // block[r * n + i] = curve i at band first + r.
        block.resize(rows * n, 0.0);
        for i in 0..n {
            for (r, &v) in values[i * b + first..i * b + last].iter().enumerate() {
                block[r * n + i] = v;
            }
        }
        let mut out = pool
            .lock()
            .map(|mut p| p.pop())
            .ok()
            .flatten()
            .unwrap_or_default();
        out.clear();
        out.reserve(rows * (n + 1) * 11);
        let mut buf = zmij::Buffer::new();
        for r in 0..rows {
            push_number(&mut out, wl[first + r], &mut buf);
            for &v in &block[r * n..(r + 1) * n] {
                out.push(b',');
                push_number(&mut out, v, &mut buf);
            }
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
            .map_init(Vec::new, format_rows)
            .collect()
    };
    let write_parts = |f: &mut AtomicFile, parts: Vec<Vec<u8>>| -> Result<()> {
        for p in parts {
            f.write_all(&p)?;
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

/// Append `v` as the shortest decimal that reads back as the same `f64`, in plain (never
/// exponent) notation — what `format!("{v}")` prints — several times faster than `fmt`:
///
/// - values with at most 7 decimals (measured spectra, and everything `mottle expand` writes by
///   default) are printed from the integer v·10⁷ (see [`push_seven_decimals`]);
/// - other values with 1e-5 ≤ |v| < 1e16 go through `zmij` (Schubfach), minus the `.0` it puts
///   after whole numbers;
/// - the rest (where zmij would use exponent notation) through `fmt`.
///
/// (When two shortest decimals are equally close — only for values with a short exact binary
/// expansion, in practice above 10⁶ — zmij and `fmt` may pick different ones; both read back to
/// the same `f64`.)
fn push_number(out: &mut Vec<u8>, v: f64, buf: &mut zmij::Buffer) {
    if v != 0.0 && v.abs() < 1e8 {
        // Truncating v·10⁷ ± 0.5 rounds to nearest (up to the last bit, which the check covers).
        let k = (v * 1e7 + 0.5f64.copysign(v)) as i64;
        if k as f64 / 1e7 == v {
            push_seven_decimals(out, k);
            return;
        }
    }
    let s = buf.format_finite(v);
    if !s.as_bytes().contains(&b'e') {
        out.extend_from_slice(s.strip_suffix(".0").unwrap_or(s).as_bytes());
    } else {
        use std::io::Write as _;
        let _ = write!(out, "{v}");
    }
}

/// Print k·10⁻⁷ with trailing zeros removed. When v = k/10⁷ exactly in floating point (the
/// caller checks), v is the double nearest to that decimal, and that decimal is v's unique
/// shortest representation: any other decimal with ≤ 7 decimals differs by ≥ 10⁻⁷, more than
/// the spacing of doubles below 10⁸, so it reads back as another double. |k| < 10¹⁵.
fn push_seven_decimals(out: &mut Vec<u8>, k: i64) {
    // Room for the longest number is appended first (a fixed-size copy, inlined), the digits are
    // written in place — pairs from a table, as in the `itoa` crate — and the rest is cut off.
    // (Building the text in a stack array and copying it out would stall on store forwarding.)
    let start = out.len();
    out.extend_from_slice(&[b'0'; 24]);
    let text = &mut out[start..start + 24];
    let mut len = 0;
    if k < 0 {
        text[0] = b'-';
        len = 1;
    }
    let k = k.unsigned_abs();
    let (int, frac) = (k / 10_000_000, (k % 10_000_000) as u32);
    if int < 10 {
        text[len] = b'0' + int as u8;
        len += 1;
    } else {
        let digits = int.ilog10() as usize + 1;
        let mut x = int;
        for j in (0..digits).rev() {
            text[len + j] = b'0' + (x % 10) as u8;
            x /= 10;
        }
        len += digits;
    }
    if frac != 0 {
        text[len] = b'.';
        let f = &mut text[len + 1..len + 8];
        f[0] = b'0' + (frac / 1_000_000) as u8;
        f[1..3].copy_from_slice(pair(frac / 10_000 % 100));
        f[3..5].copy_from_slice(pair(frac / 100 % 100));
        f[5..7].copy_from_slice(pair(frac % 100));
        let mut digits = 7;
        while f[digits - 1] == b'0' {
            digits -= 1;
        }
        len += 1 + digits;
    }
    out.truncate(start + len);
}

/// The two decimal digits of `n` < 100.
fn pair(n: u32) -> &'static [u8] {
    const PAIRS: &[u8; 200] = b"0001020304050607080910111213141516171819\
        2021222324252627282930313233343536373839\
        4041424344454647484950515253545556575859\
        6061626364656667686970717273747576777879\
        8081828384858687888990919293949596979899";
    let i = 2 * n as usize;
    &PAIRS[i..i + 2]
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

    /// The fast number formatting reads back bit for bit, is as short as `{}` (both shortest),
    /// never uses exponent notation, and equals `{}` outside exact ties: whole numbers, both
    /// sides of the exponent-notation thresholds, signed zeros, random bit patterns.
    #[test]
    fn fast_numbers_round_trip_like_display() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(1);
        let mut cases = vec![
            0.0,
            -0.0,
            1.0,
            -3.0,
            0.5,
            1e-5,
            9.999999e-6,
            1.00000001e-5,
            1e15,
            9.999999999999998e15,
            1e16,
            1e22,
            123456789012.0,
            0.1 + 0.2,
            f64::MAX,
            f64::MIN_POSITIVE,
            5e-324,
            2.5e-7,
            0.0427576,
            2.151,
        ];
        for _ in 0..200_000 {
            cases.push(f64::from_bits(rng.random::<u64>()));
            cases.push(rng.random::<f64>());
            cases.push((rng.random::<f64>() * 1e7).round() / 1e7);
            cases.push(rng.random::<f64>() * 10f64.powi(rng.random_range(-8..18)));
        }
        let mut buf = zmij::Buffer::new();
        let mut differ = 0;
        for v in cases.iter().copied().filter(|v| v.is_finite()) {
            let mut out = Vec::new();
            push_number(&mut out, v, &mut buf);
            let text = String::from_utf8(out).unwrap();
            let display = format!("{v}");
            assert_eq!(
                text.parse::<f64>().unwrap().to_bits(),
                v.to_bits(),
                "{text}"
            );
            assert_eq!(text.len(), display.len(), "{text} vs {display}");
            assert!(!text.contains('e'), "{text}");
            if v.abs() < 1e6 {
                differ += usize::from(text != display);
            }
        }
        // Ties need a short exact binary expansion; among random doubles below 10⁶ (with 20 or
        // more fractional bits) there are none. Above, e.g. 725395297810742.25 prints as …742.2
        // (zmij) or …742.3 (fmt).
        assert_eq!(differ, 0);
        for v in [
            0.0,
            -0.0,
            1.0,
            0.0427576,
            2.151,
            1e15,
            3e-7,
            -0.25,
            12.5,
            99999999.9999999,
            1e-7,
        ] {
            let mut out = Vec::new();
            push_number(&mut out, v, &mut buf);
            assert_eq!(String::from_utf8(out).unwrap(), format!("{v}"));
        }
    }
}
