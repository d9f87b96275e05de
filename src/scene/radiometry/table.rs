//! The tabulated spectra radiometry reads (a solar irradiance, an atmosphere): numbers in
//! columns, and a spectrum on its own wavelength grid, linear between its points.

use std::path::Path;

use crate::error::{Error, Result};
use crate::spectral::Wavelengths;

/// One data row of a table: its 1-based line and its numbers.
pub(super) struct Row {
    pub line: usize,
    pub values: Vec<f64>,
}

/// The numeric rows of `text` (named `path` in messages): fields separated by commas, tabs or
/// spaces; blank lines and lines starting with `#` are skipped, and so are lines before the
/// first numeric one (a header). A row with fewer than `min_columns` numbers, or a field that is
/// not a number after the first numeric row, is an error naming its line.
pub(super) fn numeric_rows(path: &Path, text: &str, min_columns: usize) -> Result<Vec<Row>> {
    let mut rows = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|f| !f.is_empty())
            .collect();
        let parsed: Vec<Option<f64>> = fields.iter().map(|f| f.parse::<f64>().ok()).collect();
        if rows.is_empty() && parsed.first().is_none_or(Option::is_none) {
            continue; // a header line
        }
        let err = |msg: String| Error::parse(path, Some(i + 1), msg);
        if let Some(k) = parsed.iter().position(Option::is_none) {
            return Err(err(format!(
                "column {} is '{}': expected a number",
                k + 1,
                fields[k]
            )));
        }
        if fields.len() < min_columns {
            return Err(err(format!(
                "{} column(s): expected at least {min_columns}",
                fields.len()
            )));
        }
        rows.push(Row {
            line: i + 1,
            values: parsed.into_iter().flatten().collect(),
        });
    }
    if rows.len() < 2 {
        return Err(Error::parse(
            path,
            None,
            format!("{} data row(s): expected at least 2", rows.len()),
        ));
    }
    Ok(rows)
}

/// The wavelength column (µm) of `rows` as a grid; an error names the line of a value that is
/// not positive or not greater than the one before.
pub(super) fn grid_of(path: &Path, rows: &[Row], to_um: f64) -> Result<Wavelengths> {
    for pair in rows.windows(2) {
        let (a, b) = (pair[0].values[0], pair[1].values[0]);
        if !(a > 0.0 && b > a) {
            return Err(Error::parse(
                path,
                Some(pair[1].line),
                format!(
                    "wavelength {b} after {a}: expected positive wavelengths in increasing order"
                ),
            ));
        }
    }
    Wavelengths::new(rows.iter().map(|r| r.values[0] * to_um).collect())
        .map_err(|e| Error::parse(path, None, e.to_string()))
}

/// Check that a column's value is finite and not negative (and at most `max`).
pub(super) fn check_value(
    path: &Path,
    row: &Row,
    column: usize,
    name: &str,
    max: Option<f64>,
) -> Result<f64> {
    let v = row.values[column];
    let ok = v.is_finite() && v >= 0.0 && max.is_none_or(|m| v <= m);
    if !ok {
        let range = match max {
            Some(m) => format!("0 ≤ {name} ≤ {m}"),
            None => format!("a finite {name} ≥ 0"),
        };
        return Err(Error::parse(
            path,
            Some(row.line),
            format!("{name} (column {}) is {v}: expected {range}", column + 1),
        ));
    }
    Ok(v)
}

/// A quantity tabulated on a wavelength grid, linear between its points.
#[derive(Debug, Clone, PartialEq)]
pub struct Tabulated {
    pub grid: Wavelengths,
    pub values: Vec<f64>,
}

impl Tabulated {
    /// The value at `x` (µm), linearly interpolated; `x` is clamped to the grid's range (the
    /// callers check coverage first).
    pub fn at(&self, x: f64) -> f64 {
        let g = self.grid.as_slice();
        if g.len() == 1 {
            return self.values[0];
        }
        let x = x.clamp(g[0], g[g.len() - 1]);
        let j = g.partition_point(|&s| s <= x).clamp(1, g.len() - 1);
        let t = (x - g[j - 1]) / (g[j] - g[j - 1]);
        self.values[j - 1] * (1.0 - t) + self.values[j] * t
    }
}

/// Check that `grid` (of the table `what`) covers `needed` (µm, the sensor bands' range):
/// the message names both ranges.
pub(super) fn check_covers(what: &str, grid: &Wavelengths, needed: (f64, f64)) -> Result<()> {
    let tol = 1e-9 * grid.last().abs().max(1.0);
    if needed.0 < grid.first() - tol || needed.1 > grid.last() + tol {
        return Err(Error::invalid(format!(
            "{what} covers {}–{} µm, but the sensor bands need {}–{} µm: expected a table \
             that covers every band (with FWHM: ±1.5·FWHM around each centre)",
            grid.first(),
            grid.last(),
            round(needed.0),
            round(needed.1)
        )));
    }
    Ok(())
}

fn round(x: f64) -> f64 {
    (x * 1e9).round() / 1e9
}
