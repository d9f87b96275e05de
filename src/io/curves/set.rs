//! Several curve files read as one family (the `IN...` of `mottle convert` and `expand`).
//!
//! Files on the same grid are simply joined. When the grids differ, the family takes the first
//! file's grid restricted to the wavelength range every file covers, and the other files are
//! resampled onto it by linear interpolation ([`CurveFamily::resample`]; nothing is
//! extrapolated); a note says so. USGS splib07 ASCII records are read together
//! ([`super::usgs::read_usgs_set`]) so that a band deleted in one record is dropped from all.

use std::path::{Path, PathBuf};

use super::{CurveFile, CurveFormat, ReadOptions, read_curves, usgs};
use crate::error::{Error, Result};
use crate::spectral::CurveFamily;

/// Read `paths` (any supported formats) into one family, curves in the order given.
pub fn read_curve_set<P: AsRef<Path>>(paths: &[P], opts: &ReadOptions) -> Result<CurveFile> {
    if paths.is_empty() {
        return Err(Error::usage(
            "no curve file given: expected at least one input",
        ));
    }
    let paths: Vec<&Path> = paths.iter().map(AsRef::as_ref).collect();
    // Every extension is checked before anything is read.
    let formats = paths
        .iter()
        .map(|p| CurveFormat::from_path(p))
        .collect::<Result<Vec<_>>>()?;
    let usgs_paths: Vec<&Path> = paths
        .iter()
        .zip(&formats)
        .filter(|(_, f)| **f == CurveFormat::UsgsAscii)
        .map(|(p, _)| *p)
        .collect();
    if let Some(w) = &opts.wavelengths
        && usgs_paths.is_empty()
    {
        return Err(Error::usage(format!(
            "a wavelength file ({}) was given, but no input is a USGS splib07 ASCII record \
             (.txt): other formats carry their own wavelengths",
            w.display()
        )));
    }

    let mut notes = Vec::new();
    let mut usgs_curves = Vec::new().into_iter();
    if !usgs_paths.is_empty() {
        let group = usgs::read_usgs_set(&usgs_paths, opts.wavelengths.as_deref())?;
        notes.extend(group.notes);
        let fam = group.family;
        let split = (0..fam.n_curves())
            .map(|i| {
                CurveFamily::new(
                    fam.wavelengths().clone(),
                    vec![fam.names()[i].clone()],
                    fam.curve(i).to_vec(),
                )
            })
            .collect::<Result<Vec<_>>>()?;
        usgs_curves = split.into_iter();
    }

    let mut pieces: Vec<(PathBuf, CurveFamily)> = Vec::with_capacity(paths.len());
    for (p, f) in paths.iter().zip(&formats) {
        let family = if *f == CurveFormat::UsgsAscii {
            let one = usgs_curves.next().expect("one curve per USGS record");
            one.apply_scale(opts.scale, &p.display().to_string())?
        } else {
            let file = read_curves(p, opts)?;
            notes.extend(file.notes);
            file.family
        };
        pieces.push((p.to_path_buf(), family));
    }
    let family = join(pieces, &mut notes)?;
    note_repeated_names(&family, &mut notes);
    Ok(CurveFile { family, notes })
}

/// Join families, resampling onto the first one's grid within the common range when they differ.
fn join(pieces: Vec<(PathBuf, CurveFamily)>, notes: &mut Vec<String>) -> Result<CurveFamily> {
    concat_all(onto_first_grid(pieces, notes)?.into_iter())
}

/// Put every family on the first one's grid, restricted to the wavelength range they all cover
/// (the others resampled by linear interpolation), with a note for each change. The families are
/// returned in order, not joined, so a caller can keep them apart (`mottle stats` compares the
/// first with the rest).
pub fn onto_first_grid(
    pieces: Vec<(PathBuf, CurveFamily)>,
    notes: &mut Vec<String>,
) -> Result<Vec<CurveFamily>> {
    let first_grid = pieces[0].1.wavelengths().clone();
    if pieces.iter().all(|(_, f)| *f.wavelengths() == first_grid) {
        return Ok(pieces.into_iter().map(|(_, f)| f).collect());
    }
    let lo = pieces
        .iter()
        .map(|(_, f)| f.wavelengths().first())
        .fold(f64::NEG_INFINITY, f64::max);
    let hi = pieces
        .iter()
        .map(|(_, f)| f.wavelengths().last())
        .fold(f64::INFINITY, f64::min);
    let ranges = || {
        pieces
            .iter()
            .map(|(p, f)| format!("{} {}", p.display(), f.wavelengths().describe()))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let target = if lo <= hi {
        pieces[0].1.restrict(lo, hi).ok()
    } else {
        None
    };
    let Some(first) = target else {
        return Err(Error::invalid(format!(
            "the inputs have no wavelength range in common (with a band of the first file in \
             it), so they cannot be joined: {}",
            ranges()
        )));
    };
    let target = first.wavelengths().clone();
    if target.len() < first_grid.len() {
        notes.push(format!(
            "the inputs' grids differ; the family uses the grid of {} within the range every \
             input covers: {} (of {} bands)",
            pieces[0].0.display(),
            target.describe(),
            first_grid.len()
        ));
    }
    let mut out = Vec::with_capacity(pieces.len());
    for (p, f) in pieces {
        if *f.wavelengths() == first_grid {
            out.push(f.restrict(lo, hi)?);
        } else {
            notes.push(format!(
                "{}: resampled from {} onto {} by linear interpolation",
                p.display(),
                f.wavelengths().describe(),
                target.describe()
            ));
            out.push(f.resample(&target).map_err(|e| e.context(p.display()))?);
        }
    }
    Ok(out)
}

fn concat_all(mut families: impl Iterator<Item = CurveFamily>) -> Result<CurveFamily> {
    let first = families.next().expect("at least one family");
    families.try_fold(first, CurveFamily::concat)
}

fn note_repeated_names(family: &CurveFamily, notes: &mut Vec<String>) {
    let mut sorted: Vec<&String> = family.names().iter().collect();
    sorted.sort();
    let mut repeated: Vec<&str> = sorted
        .windows(2)
        .filter(|w| w[0] == w[1])
        .map(|w| w[0].as_str())
        .collect();
    repeated.dedup();
    if !repeated.is_empty() {
        notes.push(format!(
            "{} curve name{} appear{} more than once: {}",
            repeated.len(),
            if repeated.len() == 1 { "" } else { "s" },
            if repeated.len() == 1 { "s" } else { "" },
            repeated.join(", ")
        ));
    }
}
