//! USGS Spectral Library Version 7 (splib07a/b) ASCII files (docs/formats-curves.md).
//!
//! A record is a title line then one reflectance value a line:
//!
//! ```text
//! splib07a Record=7536: Brick GDS347 Paving Tan             ASDFRb AREF
//!  -1.23e34
//!   0.0473565
//!   …
//! ```
//!
//! Its wavelengths (µm) are in a separate file of the same shape, shared by every record of one
//! spectrometer, e.g. `splib07a_Wavelengths_ASD_0.35-2.5_microns_2151_ch.txt`. The value
//! −1.23e34 marks a deleted channel (no valid measurement); such bands are dropped.
//!
//! Finding the wavelength file: an explicit path ([`super::ReadOptions::wavelengths`]), else the
//! one file whose name contains `Wavelengths` and whose value count equals the record's, looked
//! for in the record's folder and, if none is there, in its parent folder (the USGS archive keeps
//! the wavelength files at the top and the records in `ChapterX_…` subfolders).
//!
//! Several records read together ([`read_usgs_set`]) must share one grid, and a band deleted in
//! any of them is dropped from all, so the family stays on one grid.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use super::CurveFile;
use crate::error::{Error, Result};
use crate::spectral::{CurveFamily, WavelengthUnit, Wavelengths};

/// Values at or below this mark deleted channels (USGS writes −1.23e34).
const DELETED_BELOW: f64 = -1e33;

/// A title line and its one-value-a-line column, as read from a record or wavelength file.
#[derive(Debug, Clone)]
pub struct UsgsColumn {
    pub path: PathBuf,
    pub title: String,
    pub values: Vec<f64>,
    /// 1-based line of each value (blank lines are skipped).
    pub lines: Vec<usize>,
}

impl UsgsColumn {
    /// Read a title line and one number a line. Errors name the file and line.
    pub fn read(path: &Path) -> Result<UsgsColumn> {
        let text = crate::io::text::read_text(path)?;
        Self::parse(&text, path)
    }

    /// Parse the text of a USGS ASCII column; `path` names it in messages.
    pub fn parse(text: &str, path: &Path) -> Result<UsgsColumn> {
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim()));
        let title = match lines.next() {
            Some((_, t)) if !t.is_empty() && t.parse::<f64>().is_err() => t.to_string(),
            Some((_, t)) => {
                return Err(Error::parse(
                    path,
                    Some(1),
                    format!(
                        "'{t}' is not a USGS title line: expected a title such as \
                         'splib07a Record=1234: Brick GDS347 ASDFRb AREF' before the values"
                    ),
                ));
            }
            None => return Err(Error::parse(path, None, "the file is empty")),
        };
        let mut values = Vec::new();
        let mut numbers = Vec::new();
        for (n, l) in lines.filter(|(_, l)| !l.is_empty()) {
            match l.parse::<f64>() {
                Ok(v) if v.is_finite() => {
                    values.push(v);
                    numbers.push(n);
                }
                _ => {
                    return Err(Error::parse(
                        path,
                        Some(n),
                        format!(
                            "'{l}' is not a finite number: a USGS ASCII file holds one value a \
                             line after its title (−1.23e34 for a deleted channel)"
                        ),
                    ));
                }
            }
        }
        if values.is_empty() {
            return Err(Error::parse(
                path,
                None,
                "no values after the title line: expected one value a line",
            ));
        }
        Ok(UsgsColumn {
            path: path.to_path_buf(),
            title,
            values,
            lines: numbers,
        })
    }

    /// The unit the title of a wavelength file declares (`microns` in splib07), else decided
    /// from the values (docs/theory.md §1).
    fn wavelength_unit(&self) -> Result<WavelengthUnit> {
        let t = self.title.to_ascii_lowercase();
        let declared = if t.contains("micron") || t.contains("micromet") {
            Some(WavelengthUnit::Micrometers)
        } else if t.contains("nanomet")
            || t.split(|c: char| !c.is_alphanumeric()).any(|w| w == "nm")
        {
            Some(WavelengthUnit::Nanometers)
        } else {
            None
        };
        let valid: Vec<f64> = self
            .values
            .iter()
            .cloned()
            .filter(|&v| v > DELETED_BELOW)
            .collect();
        WavelengthUnit::resolve(declared, &valid).map_err(|e| e.context(self.path.display()))
    }
}

/// The curve name of a record: the title after `Record=N:` without the trailing spectrometer and
/// measurement-type codes (`ASDFRb AREF`), runs of other characters than `A–Z a–z 0–9 . + -`
/// replaced by `_` — the column names of the repository's USGS CSV files.
pub fn record_name(title: &str, path: &Path) -> String {
    let after = match title.find("Record=") {
        Some(i) => title[i..].split_once(':').map_or("", |(_, rest)| rest),
        None => title,
    };
    let mut tokens: Vec<&str> = after.split_whitespace().collect();
    let is_measurement =
        |t: &str| (3..=5).contains(&t.len()) && t.bytes().all(|c| c.is_ascii_uppercase());
    let is_instrument = |t: &str| {
        t.starts_with(|c: char| c.is_ascii_uppercase())
            && t.bytes().all(|c| c.is_ascii_alphanumeric())
    };
    if tokens.len() >= 3
        && is_measurement(tokens[tokens.len() - 1])
        && is_instrument(tokens[tokens.len() - 2])
    {
        tokens.truncate(tokens.len() - 2);
    }
    let mut name = String::new();
    for c in tokens.join(" ").chars() {
        if c.is_ascii_alphanumeric() || matches!(c, '.' | '+' | '-') {
            name.push(c);
        } else if !name.ends_with('_') {
            name.push('_');
        }
    }
    let name = name.trim_matches('_');
    if name.is_empty() {
        path.file_stem()
            .map_or_else(|| "usgs".into(), |s| s.to_string_lossy().into_owned())
    } else {
        name.to_string()
    }
}

/// Read one USGS record with its wavelength file (explicit, or found as the module docs say).
pub fn read_usgs(path: &Path, wavelengths: Option<&Path>) -> Result<CurveFile> {
    read_usgs_set(&[path], wavelengths)
}

/// Read several USGS records as one family: they must share a wavelength grid, and every band
/// deleted (−1.23e34) in any record is dropped from all of them, with a note saying how many
/// and where. Curves follow the order of `paths`.
pub fn read_usgs_set(paths: &[&Path], wavelengths: Option<&Path>) -> Result<CurveFile> {
    let mut finder = WavelengthFinder::default();
    let explicit = wavelengths.map(UsgsColumn::read).transpose()?;
    let mut records = Vec::with_capacity(paths.len());
    for &p in paths {
        let rec = UsgsColumn::read(p)?;
        if is_wavelength_file(&rec) {
            return Err(Error::usage(format!(
                "{} is a USGS wavelength file, not a spectrum: give it with --wavelengths",
                p.display()
            )));
        }
        let wl = match &explicit {
            Some(w) => {
                check_value_counts(&rec, w)?;
                w.clone()
            }
            None => finder.find(&rec)?,
        };
        records.push((rec, wl));
    }
    let (first, first_wl) = &records[0];
    for (rec, wl) in &records[1..] {
        if wl.values != first_wl.values {
            return Err(Error::invalid(format!(
                "USGS records read together must share a wavelength grid: {} uses {} ({} \
                 channels) but {} uses {} ({} channels); convert them separately, then join the \
                 CSV files (mottle resamples those onto the first file's grid)",
                first.path.display(),
                first_wl.path.display(),
                first_wl.values.len(),
                rec.path.display(),
                wl.path.display(),
                wl.values.len()
            )));
        }
    }
    build_family(&records)
}

/// Parse one record and its wavelength file from their text (the byte-level entry point the
/// fuzz targets use); `record_path` and `wavelengths_path` name them in messages. The same
/// checks as [`read_usgs`] with an explicit wavelength file.
pub fn parse_usgs(
    record: &str,
    record_path: &Path,
    wavelengths: &str,
    wavelengths_path: &Path,
) -> Result<CurveFile> {
    let rec = UsgsColumn::parse(record, record_path)?;
    let wl = UsgsColumn::parse(wavelengths, wavelengths_path)?;
    check_value_counts(&rec, &wl)?;
    build_family(&[(rec, wl)])
}

/// A record and its wavelength file must have one value per channel each.
fn check_value_counts(rec: &UsgsColumn, w: &UsgsColumn) -> Result<()> {
    if w.values.len() != rec.values.len() {
        return Err(Error::invalid(format!(
            "{} has {} values, but the wavelength file {} has {}: expected the wavelength file of \
             this record's spectrometer",
            rec.path.display(),
            rec.values.len(),
            w.path.display(),
            w.values.len()
        )));
    }
    Ok(())
}

fn is_wavelength_file(col: &UsgsColumn) -> bool {
    let name = col
        .path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    name.contains("Wavelengths") || col.title.contains("Wavelengths")
}

fn build_family(records: &[(UsgsColumn, UsgsColumn)]) -> Result<CurveFile> {
    let wl_col = &records[0].1;
    let b = wl_col.values.len();
    let unit = wl_col.wavelength_unit()?;
    // A band is kept when its wavelength and every record's value are valid.
    let mut keep: Vec<bool> = wl_col.values.iter().map(|&w| w > DELETED_BELOW).collect();
    for (rec, _) in records {
        for (k, &v) in keep.iter_mut().zip(&rec.values) {
            *k &= v > DELETED_BELOW;
        }
    }
    let kept: Vec<usize> = (0..b).filter(|&i| keep[i]).collect();
    let um = |i: usize| unit.to_um(wl_col.values[i]);
    if kept.is_empty() {
        return Err(Error::invalid(format!(
            "{}: every channel is deleted (−1.23e34) in at least one record: no band is left",
            records[0].0.path.display()
        )));
    }
    for w in kept.windows(2) {
        if um(w[1]) <= um(w[0]) {
            return Err(Error::parse(
                &wl_col.path,
                Some(wl_col.lines[w[1]]),
                format!(
                    "wavelength {} does not increase (previous: {}): wavelengths must be strictly \
                     increasing without duplicates",
                    wl_col.values[w[1]], wl_col.values[w[0]]
                ),
            ));
        }
    }
    let mut notes = Vec::new();
    if unit == WavelengthUnit::Nanometers {
        notes.push(format!(
            "{}: wavelengths read as nanometres and converted to µm",
            wl_col.path.display()
        ));
    }
    for (rec, _) in records {
        let own: Vec<usize> = (0..b).filter(|&i| rec.values[i] <= DELETED_BELOW).collect();
        if !own.is_empty() {
            notes.push(format!(
                "{}: {} deleted channel{} (−1.23e34) dropped at {}",
                rec.path.display(),
                own.len(),
                if own.len() == 1 { "" } else { "s" },
                describe_runs(&own, &um)
            ));
        }
    }
    let bad_wl: Vec<usize> = (0..b)
        .filter(|&i| wl_col.values[i] <= DELETED_BELOW)
        .collect();
    if !bad_wl.is_empty() {
        notes.push(format!(
            "{}: {} deleted wavelength{} dropped (lines {})",
            wl_col.path.display(),
            bad_wl.len(),
            if bad_wl.len() == 1 { "" } else { "s" },
            bad_wl
                .iter()
                .map(|&i| wl_col.lines[i].to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    if records.len() > 1 && kept.len() < b {
        let dropped: Vec<usize> = (0..b).filter(|&i| !keep[i]).collect();
        notes.push(format!(
            "{} of {b} bands dropped from all {} records because at least one record has no \
             valid value there: {}",
            dropped.len(),
            records.len(),
            describe_runs(&dropped, &um)
        ));
    }
    let grid = Wavelengths::new(kept.iter().map(|&i| um(i)).collect())
        .map_err(|e| e.context(wl_col.path.display()))?;
    let mut names = Vec::with_capacity(records.len());
    let mut values = Vec::with_capacity(records.len() * kept.len());
    for (rec, _) in records {
        names.push(record_name(&rec.title, &rec.path));
        values.extend(kept.iter().map(|&i| rec.values[i]));
    }
    let family = CurveFamily::new(grid, names, values)?;
    Ok(CurveFile { family, notes })
}

/// Band indices as wavelength runs, for notes: `0.35–0.352 µm (3), 2.5 µm (1)`; at most six
/// runs are listed.
fn describe_runs(indices: &[usize], um: &dyn Fn(usize) -> f64) -> String {
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for &i in indices {
        match runs.last_mut() {
            Some((_, end)) if *end + 1 == i => *end = i,
            _ => runs.push((i, i)),
        }
    }
    let mut parts: Vec<String> = runs
        .iter()
        .take(6)
        .map(|&(a, b)| {
            if a == b {
                format!("{} µm (1)", um(a))
            } else {
                format!("{}–{} µm ({})", um(a), um(b), b - a + 1)
            }
        })
        .collect();
    if runs.len() > 6 {
        parts.push(format!("and {} more runs", runs.len() - 6));
    }
    parts.join(", ")
}

/// Finds (and caches) the wavelength files next to records.
#[derive(Default)]
struct WavelengthFinder {
    /// Per folder: the `*Wavelengths*` files in it.
    folders: HashMap<PathBuf, Candidates>,
}

/// The `*Wavelengths*` files of one folder: those that read as a USGS column, and the others
/// with the error reading them gave. A malformed file matters only if it is the one that would
/// be used, so it is set aside rather than failing every record of the folder.
#[derive(Default)]
struct Candidates {
    read: Vec<UsgsColumn>,
    unreadable: Vec<(PathBuf, String)>,
}

/// The channel count a splib07 wavelength file's name declares (`…_2151_ch.txt` → 2151).
fn declared_channels(path: &Path) -> Option<usize> {
    let stem = path.file_stem()?.to_str()?;
    let before = stem.strip_suffix("_ch")?;
    before.rsplit('_').next()?.parse().ok()
}

impl WavelengthFinder {
    fn find(&mut self, rec: &UsgsColumn) -> Result<UsgsColumn> {
        let n = rec.values.len();
        let folder = match rec.path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let mut searched = Vec::new();
        let mut seen: Vec<String> = Vec::new();
        let parent = folder.parent().filter(|p| !p.as_os_str().is_empty());
        for dir in std::iter::once(folder.as_path()).chain(parent) {
            let cands = self.candidates(dir)?;
            let matching: Vec<&UsgsColumn> =
                cands.read.iter().filter(|c| c.values.len() == n).collect();
            // An unreadable file whose name declares this record's channel count would have
            // been chosen (or competed): its error is the one to report.
            if let Some((p, e)) = cands
                .unreadable
                .iter()
                .find(|(p, _)| declared_channels(p) == Some(n))
            {
                return Err(Error::invalid(format!(
                    "{} has {n} values; the wavelength file {} (named for {n} channels) cannot be \
                     read: {e}",
                    rec.path.display(),
                    p.display()
                )));
            }
            match matching.len() {
                1 => return Ok(matching[0].clone()),
                0 => {}
                _ => {
                    return Err(Error::invalid(format!(
                        "{} has {n} values and several wavelength files in {} have as many: {}; \
                         choose one with --wavelengths",
                        rec.path.display(),
                        dir.display(),
                        matching
                            .iter()
                            .map(|c| c.path.display().to_string())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )));
                }
            }
            let had_candidates = !cands.read.is_empty() || !cands.unreadable.is_empty();
            seen.extend(
                cands
                    .read
                    .iter()
                    .map(|c| format!("{} ({} values)", c.path.display(), c.values.len())),
            );
            seen.extend(
                cands
                    .unreadable
                    .iter()
                    .map(|(p, e)| format!("{} (skipped, unreadable: {e})", p.display())),
            );
            searched.push(dir.display().to_string());
            if had_candidates {
                break; // the record's own folder has wavelength files, none fitting: stop here
            }
        }
        Err(Error::invalid(format!(
            "{} has {n} values, but no wavelength file with {n} values was found in {}: {}; give \
             the wavelength file with --wavelengths",
            rec.path.display(),
            searched.join(" or "),
            if seen.is_empty() {
                "no file there has 'Wavelengths' in its name".to_string()
            } else {
                format!("found {}", seen.join(", "))
            }
        )))
    }

    fn candidates(&mut self, dir: &Path) -> Result<&Candidates> {
        if !self.folders.contains_key(dir) {
            let mut found = Candidates::default();
            let entries = std::fs::read_dir(dir).map_err(|e| Error::io(dir, e))?;
            let mut paths: Vec<PathBuf> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.is_file()
                        && p.file_name()
                            .is_some_and(|n| n.to_string_lossy().contains("Wavelengths"))
                })
                .collect();
            paths.sort();
            for p in paths {
                match UsgsColumn::read(&p) {
                    Ok(c) => found.read.push(c),
                    Err(e) => found.unreadable.push((p, e.to_string())),
                }
            }
            self.folders.insert(dir.to_path_buf(), found);
        }
        Ok(&self.folders[dir])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn record_names_follow_the_csv_convention() {
        let p = Path::new("x.txt");
        assert_eq!(
            record_name(
                "splib07a Record=7536: Brick GDS347 Paving Tan      ASDFRb AREF",
                p
            ),
            "Brick_GDS347_Paving_Tan"
        );
        assert_eq!(
            record_name(" splib07a Record=5932: Kaolinite CM5  BECKb AREF", p),
            "Kaolinite_CM5"
        );
        assert_eq!(
            record_name("splib07a Record=1: Cotton_Fabric GDS437 White", p),
            "Cotton_Fabric_GDS437_White"
        );
        assert_eq!(
            record_name("splib07a Record=1: Sage (dry), 1.5% H2O", p),
            "Sage_dry_1.5_H2O"
        );
        assert_eq!(record_name("splib07a Record=1:", p), "x");
    }

    #[test]
    fn column_errors_name_the_line() {
        let e = UsgsColumn::parse("0.1\n0.2\n", Path::new("r.txt"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("r.txt:1:") && e.contains("title"), "{e}");
        let e = UsgsColumn::parse("t\n0.1\n\nabc\n", Path::new("r.txt"))
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("r.txt:4:") && e.contains("'abc'"), "{e}");
        let e = UsgsColumn::parse("t\n", Path::new("r.txt"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("no values"), "{e}");
    }

    #[test]
    fn a_malformed_wavelength_file_matters_only_when_it_would_be_used() {
        let d = tempfile::tempdir().unwrap();
        let write = |name: &str, text: &str| std::fs::write(d.path().join(name), text).unwrap();
        write(
            "splib07a_Wavelengths_T_3_ch.txt",
            "W microns\n0.4\n0.5\n0.6\n",
        );
        write(
            "splib07a_Wavelengths_BROKEN_2_ch.txt",
            "W microns\n0.4\nhalf\n",
        );
        write(
            "three.txt",
            "splib07a Record=1: Three ASDFRa AREF\n0.1\n0.2\n0.3\n",
        );
        write("two.txt", "splib07a Record=2: Two ASDFRa AREF\n0.1\n0.2\n");
        write(
            "four.txt",
            "splib07a Record=3: Four ASDFRa AREF\n0.1\n0.2\n0.3\n0.4\n",
        );
        // The good 3-channel file is found although a sibling is malformed.
        let f = read_usgs(&d.path().join("three.txt"), None).unwrap();
        assert_eq!(f.family.wavelengths().as_slice(), &[0.4, 0.5, 0.6]);
        // The malformed file is the one named for 2 channels: its own error is the message.
        let e = read_usgs(&d.path().join("two.txt"), None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("two.txt has 2 values; the wavelength file")
                && e.contains("BROKEN_2_ch.txt (named for 2 channels) cannot be read")
                && e.contains("BROKEN_2_ch.txt:3: 'half'"),
            "{e}"
        );
        // No file fits 4 channels: the message lists the skipped one with its error.
        let e = read_usgs(&d.path().join("four.txt"), None)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("T_3_ch.txt (3 values)")
                && e.contains("BROKEN_2_ch.txt (skipped, unreadable:"),
            "{e}"
        );
    }
}
