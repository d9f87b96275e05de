//! Curve-file formats against real data: USGS splib07 ASCII (fixtures made from the repository's
//! brick spectra), DIRSIG `.ems` (the shipped files), CSV (every shipped spectrum file) and the
//! joining of several files into one family.

use std::fs;
use std::path::{Path, PathBuf};

use mottle::io::curves::{CurveFile, ReadOptions, csv::read_csv, ems, read_curve_set, read_curves};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The shared data folder, if this checkout has one beside it (`MOTTLE_SHARED_DATA`,
/// `../shared/data`, or `../../shared/data` from a worktree).
fn shared_data() -> Option<PathBuf> {
    let mut c: Vec<PathBuf> = std::env::var_os("MOTTLE_SHARED_DATA")
        .map(PathBuf::from)
        .into_iter()
        .collect();
    c.push(repo().join("../shared/data"));
    c.push(repo().join("../../shared/data"));
    c.into_iter().find(|p| p.is_dir())
}

fn files_with_ext(dir: &Path, ext: &str) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == ext) {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// `.ems` files shipped in the repository, plus the shared ones when present.
fn shipped_ems() -> Vec<PathBuf> {
    let mut v = files_with_ext(&repo().join("data/dirsig"), "ems");
    match shared_data() {
        Some(s) => v.extend(files_with_ext(&s.join("dirsig"), "ems")),
        None => eprintln!("note: no shared data folder found; using the repository's .ems only"),
    }
    v
}

/// brick.csv as plain rows of text: header cells and, per row, the cells.
fn brick_rows() -> (Vec<String>, Vec<Vec<String>>) {
    let text = fs::read_to_string(repo().join("data/spectra/usgs_splib07/brick.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

/// Write the brick records of brick.csv in the splib07a layout: the wavelength file in `root`,
/// the records in `root/ChapterA_ArtificialMaterials/` (as in the USGS archive). Record `k`
/// gets the deleted value at the rows listed in `deleted[k]`.
fn write_usgs_bricks(root: &Path, deleted: &[&[usize]]) -> Vec<PathBuf> {
    let (header, rows) = brick_rows();
    let mut wl = String::from("splib07a Record=0: Wavelengths ASD 0.35-2.5 microns 2151 ch\n");
    for r in &rows {
        wl.push_str(&format!("{:.6}\n", r[0].parse::<f64>().unwrap()));
    }
    fs::write(
        root.join("splib07a_Wavelengths_ASD_0.35-2.5_microns_2151_ch.txt"),
        wl,
    )
    .unwrap();
    let chapter = root.join("ChapterA_ArtificialMaterials");
    fs::create_dir_all(&chapter).unwrap();
    let mut paths = Vec::new();
    for (k, name) in header.iter().enumerate().skip(1) {
        let title = name.replace('_', " ");
        let mut s = format!("splib07a Record={k}: {title}          ASDFRb AREF\n");
        for (i, r) in rows.iter().enumerate() {
            if deleted.get(k - 1).is_some_and(|d| d.contains(&i)) {
                s.push_str("-1.23e34\n");
            } else {
                s.push_str(&format!("{}\n", r[k]));
            }
        }
        let p = chapter.join(format!("splib07a_{name}_ASDFRb_AREF.txt"));
        fs::write(&p, s).unwrap();
        paths.push(p);
    }
    paths
}

fn opts() -> ReadOptions {
    ReadOptions::default()
}

#[test]
fn usgs_fixture_pair_drops_deleted_channels_and_keeps_real_values() {
    let rec =
        repo().join("tests/fixtures/curves/usgs/splib07a_Brick_GDS347_Paving_Tan_ASDFRb_AREF.txt");
    let f = read_curves(&rec, &opts()).unwrap();
    let (_, rows) = brick_rows();
    let deleted = [0, 1, 2, 1050, 2149, 2150];
    let kept: Vec<&Vec<String>> = rows
        .iter()
        .enumerate()
        .filter(|(i, _)| !deleted.contains(i))
        .map(|(_, r)| r)
        .collect();
    assert_eq!(f.family.names(), &["Brick_GDS347_Paving_Tan"]);
    assert_eq!(f.family.n_bands(), 2151 - 6);
    for (b, r) in kept.iter().enumerate() {
        assert_eq!(
            f.family.wavelengths().as_slice()[b],
            r[0].parse::<f64>().unwrap()
        );
        assert_eq!(f.family.curve(0)[b], r[1].parse::<f64>().unwrap());
    }
    let note = f.notes.join("\n");
    assert!(
        note.contains("6 deleted channels")
            && note.contains("0.35–0.352 µm (3)")
            && note.contains("1.4 µm (1)")
            && note.contains("2.499–2.5 µm (2)"),
        "{note}"
    );
}

#[test]
fn usgs_records_read_together_share_one_grid_and_drop_every_deleted_band() {
    let dir = tempfile::tempdir().unwrap();
    // Record 1 lacks rows 0–4, record 3 lacks row 1000 and 2150; the others are complete.
    let paths = write_usgs_bricks(dir.path(), &[&[0, 1, 2, 3, 4], &[], &[1000, 2150]]);
    let f = read_curve_set(&paths, &opts()).unwrap();
    let (header, rows) = brick_rows();
    let dropped = [0, 1, 2, 3, 4, 1000, 2150];
    let fam = &f.family;
    assert_eq!(fam.n_curves(), 7);
    assert_eq!(fam.n_bands(), 2151 - dropped.len());
    assert_eq!(fam.names(), &header[1..]);
    let kept: Vec<usize> = (0..rows.len()).filter(|i| !dropped.contains(i)).collect();
    for (i, name) in header[1..].iter().enumerate() {
        for (b, &row) in kept.iter().enumerate() {
            let expected: f64 = rows[row][i + 1].parse().unwrap();
            assert_eq!(fam.curve(i)[b], expected, "{name} row {row}");
        }
    }
    let note = f.notes.join("\n");
    assert!(
        note.contains("5 deleted channels (−1.23e34) dropped at 0.35–0.354 µm (5)"),
        "{note}"
    );
    assert!(
        note.contains("7 of 2151 bands dropped from all 7 records"),
        "{note}"
    );
    // The same family as the repository's CSV of these records, minus the dropped rows.
    let csv = read_csv(&repo().join("data/spectra/usgs_splib07/brick.csv")).unwrap();
    let restricted: Vec<f64> = (0..7)
        .flat_map(|i| kept.iter().map(move |&r| (i, r)))
        .map(|(i, r)| csv.family.curve(i)[r])
        .collect();
    assert_eq!(fam.values(), &restricted[..]);
}

#[test]
fn usgs_wavelength_file_must_be_unambiguous() {
    let dir = tempfile::tempdir().unwrap();
    let paths = write_usgs_bricks(dir.path(), &[]);
    let wl = dir
        .path()
        .join("splib07a_Wavelengths_ASD_0.35-2.5_microns_2151_ch.txt");

    // A second wavelength file with the same count in the same folder: ambiguous.
    let copy = dir.path().join("splib07a_Wavelengths_ASD_copy_2151_ch.txt");
    fs::copy(&wl, &copy).unwrap();
    let e = read_curves(&paths[0], &opts()).unwrap_err().to_string();
    assert!(
        e.contains("several wavelength files")
            && e.contains("_copy_")
            && e.contains("--wavelengths"),
        "{e}"
    );
    // An explicit file settles it.
    let chosen = ReadOptions {
        wavelengths: Some(wl.clone()),
        ..opts()
    };
    assert_eq!(
        read_curves(&paths[0], &chosen).unwrap().family.n_bands(),
        2151
    );
    fs::remove_file(&copy).unwrap();

    // Only a wavelength file of another count: the error lists what it found.
    fs::rename(&wl, dir.path().join("splib07a_Wavelengths_BECK_480_ch.txt")).unwrap();
    let beck: String = std::iter::once("splib07a Wavelengths BECK\n".to_string())
        .chain((0..480).map(|i| format!("{}\n", 0.2 + i as f64 * 0.005)))
        .collect();
    fs::write(
        dir.path().join("splib07a_Wavelengths_BECK_480_ch.txt"),
        beck,
    )
    .unwrap();
    let e = read_curves(&paths[0], &opts()).unwrap_err().to_string();
    assert!(
        e.contains("has 2151 values")
            && e.contains("no wavelength file with 2151 values")
            && e.contains("BECK_480_ch.txt (480 values)"),
        "{e}"
    );
    // An explicit file of the wrong length names both counts.
    let wrong = ReadOptions {
        wavelengths: Some(dir.path().join("splib07a_Wavelengths_BECK_480_ch.txt")),
        ..opts()
    };
    let e = read_curves(&paths[0], &wrong).unwrap_err().to_string();
    assert!(e.contains("2151 values") && e.contains("has 480"), "{e}");

    // No wavelength file at all.
    let lone = tempfile::tempdir().unwrap();
    let p = lone.path().join("rec.txt");
    fs::write(&p, "splib07a Record=1: X\n0.1\n0.2\n").unwrap();
    let e = read_curves(&p, &opts()).unwrap_err().to_string();
    assert!(
        e.contains("no file there has 'Wavelengths' in its name"),
        "{e}"
    );
}

#[test]
fn usgs_records_on_different_grids_are_refused_together() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a");
    let b = dir.path().join("b");
    fs::create_dir_all(&a).unwrap();
    fs::create_dir_all(&b).unwrap();
    fs::write(a.join("Wavelengths_A.txt"), "W\n0.4\n0.5\n").unwrap();
    fs::write(b.join("Wavelengths_B.txt"), "W\n0.4\n0.6\n").unwrap();
    fs::write(a.join("ra.txt"), "splib07a Record=1: A\n0.1\n0.2\n").unwrap();
    fs::write(b.join("rb.txt"), "splib07a Record=2: B\n0.1\n0.2\n").unwrap();
    let e = read_curve_set(&[a.join("ra.txt"), b.join("rb.txt")], &opts())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("must share a wavelength grid")
            && e.contains("Wavelengths_A.txt")
            && e.contains("Wavelengths_B.txt"),
        "{e}"
    );
    // A wavelength file given as a spectrum is refused with a hint.
    let e = read_curves(a.join("Wavelengths_A.txt"), &opts()).unwrap_err();
    assert!(
        matches!(e, mottle::Error::Usage(_)) && e.to_string().contains("--wavelengths"),
        "{e}"
    );
}

/// Value of the `.ems` line `line` (1-based), as its two text cells.
fn ems_line(path: &Path, line: usize) -> (String, String) {
    let text = fs::read_to_string(path).unwrap();
    let l = text.lines().nth(line - 1).unwrap();
    let mut t = l.split_whitespace();
    (t.next().unwrap().into(), t.next().unwrap().into())
}

#[test]
fn ems_old_format_is_read_on_an_increasing_micrometre_grid() {
    let p = repo().join("data/dirsig/grass_texture.ems");
    let f = ems::read_ems(&p).unwrap();
    let fam = &f.family;
    assert_eq!((fam.n_curves(), fam.n_bands()), (43, 396));
    assert_eq!(fam.names()[0], "grass_texture_0");
    assert_eq!(fam.names()[42], "grass_texture_42");
    let wl = fam.wavelengths().as_slice();
    assert_eq!(wl[0], 1e4 / 39850.0);
    assert_eq!(wl[395], 1e4 / 350.0);
    // Curve 0 occupies lines 94..=489 (its index line is 93); curve 42 ends at the last line.
    for (curve, line, band) in [(0, 94, 0), (0, 489, 395), (42, 93 + 42 * 397 + 200, 199)] {
        let (nu, e) = ems_line(&p, line);
        assert_eq!(wl[band], 1e4 / nu.parse::<f64>().unwrap(), "line {line}");
        // ρ = 1 − ε, exact in decimal: "0.950167" → 0.049833.
        let e: f64 = e.parse().unwrap();
        assert!(
            (fam.curve(curve)[band] - (1.0 - e)).abs() < 1e-15,
            "line {line}"
        );
    }
    let (_, e) = ems_line(&p, 489);
    assert_eq!(e, "0.957549");
    assert_eq!(fam.curve(0)[395], 0.042451);
    let (_, e) = ems_line(&p, 92 + 43 * 397); // the last line
    assert_eq!(e, "0.950167");
    assert_eq!(fam.curve(42)[395], 0.049833);
    assert!(
        f.notes.iter().any(|n| n.contains("angular weights")),
        "{:?}",
        f.notes
    );
}

#[test]
fn ems_new_format_keeps_the_file_grid() {
    let p = repo().join("data/dirsig/background_1.ems");
    let fam = ems::read_ems(&p).unwrap().family;
    assert_eq!((fam.n_curves(), fam.n_bands()), (1, 3879));
    assert_eq!(fam.wavelengths().first(), 0.35);
    assert_eq!(fam.wavelengths().last(), 14.983);
    assert!(
        fam.curve(0).iter().all(|&r| r == 0.02),
        "ε = 0.98 everywhere"
    );
}

#[test]
fn every_shipped_ems_survives_csv_and_back_exactly() {
    let dir = tempfile::tempdir().unwrap();
    for p in shipped_ems() {
        let a = ems::read_ems(&p).unwrap().family;
        let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
        let csv = dir.path().join(format!("{stem}.csv"));
        mottle::io::curves::write_curves(&csv, &a, &Default::default()).unwrap();
        let b = read_csv(&csv).unwrap().family;
        assert_eq!(a, b, "{}: CSV round trip", p.display());
        let out = dir.path().join(format!("{stem}.ems"));
        ems::write_ems(&out, &b).unwrap();
        let c = ems::read_ems(&out).unwrap().family;
        assert_eq!(a, c, "{}: .ems round trip", p.display());
    }
}

#[test]
fn measured_csv_curves_survive_ems_and_back_exactly() {
    // ρ from a CSV is not a complement of a short decimal; the decimal complement keeps it exact.
    let csv = read_csv(&repo().join("data/spectra/usgs_splib07/brick.csv"))
        .unwrap()
        .family;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("brick.ems");
    ems::write_ems(&out, &csv).unwrap();
    let back = ems::read_ems(&out).unwrap().family;
    assert_eq!(back.values(), csv.values());
    assert_eq!(back.wavelengths(), csv.wavelengths());
    assert_eq!(back.names()[6], "brick_6");
}

fn check_csv_reads(p: &Path) -> CurveFile {
    let f = read_curves(p, &opts()).unwrap_or_else(|e| panic!("{e}"));
    let header = fs::read_to_string(p).unwrap();
    let header = header.lines().find(|l| !l.starts_with('#')).unwrap();
    assert_eq!(
        f.family.n_curves(),
        header.split(',').count() - 1,
        "{}",
        p.display()
    );
    assert!(f.family.values().iter().all(|v| (-0.5..=1.5).contains(v)));
    f
}

#[test]
fn every_repository_spectrum_csv_reads() {
    let all = files_with_ext(&repo().join("data/spectra"), "csv");
    let curves: Vec<&PathBuf> = all
        .iter()
        .filter(|p| !p.to_string_lossy().ends_with(".samples.csv"))
        .collect();
    assert!(curves.len() >= 10, "{curves:?}");
    for p in curves {
        check_csv_reads(p);
    }
}

#[test]
fn every_shared_spectrum_csv_reads() {
    let Some(shared) = shared_data() else {
        eprintln!("note: no shared data folder (../shared/data) found; skipping");
        return;
    };
    let all = files_with_ext(&shared.join("spectra"), "csv");
    let mut n = 0;
    for p in &all {
        if p.to_string_lossy().ends_with(".samples.csv") {
            // Per-sample metadata, not curves: refused at its first row, naming the cell.
            let e = read_curves(p, &opts()).unwrap_err().to_string();
            assert!(
                e.contains(":2: column 1 (wavelength)") && e.contains("is not a number"),
                "{e}"
            );
        } else {
            check_csv_reads(p);
            n += 1;
        }
    }
    assert!(n >= 30, "only {n} curve files under {}", shared.display());
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    fs::write(&p, text).unwrap();
    p
}

#[test]
fn joining_different_grids_resamples_onto_the_first_inside_the_common_range() {
    let dir = tempfile::tempdir().unwrap();
    let a = write(
        dir.path(),
        "a.csv",
        "wavelength_um,a\n0.4,0.1\n0.5,0.2\n0.6,0.3\n0.7,0.4\n",
    );
    let b = write(dir.path(), "b.csv", "wavelength_nm,b\n450,0.5\n650,0.9\n");
    let f = read_curve_set(&[&a, &b], &opts()).unwrap();
    let fam = &f.family;
    assert_eq!(fam.wavelengths().as_slice(), &[0.5, 0.6]);
    assert_eq!(fam.curve(0), &[0.2, 0.3]);
    // b at 0.5 and 0.6 µm: a quarter and three quarters of the way from 0.5 to 0.9.
    assert!((fam.curve(1)[0] - 0.6).abs() < 1e-12 && (fam.curve(1)[1] - 0.8).abs() < 1e-12);
    let note = f.notes.join("\n");
    assert!(
        note.contains("b.csv: resampled") && note.contains("0.5–0.6 µm (2 bands)"),
        "{note}"
    );

    // Same grids are joined as they are, without a note.
    let c = write(
        dir.path(),
        "c.csv",
        "wavelength_um,c\n0.4,0\n0.5,0\n0.6,0\n0.7,1\n",
    );
    let f = read_curve_set(&[&a, &c], &opts()).unwrap();
    assert_eq!(f.family.n_bands(), 4);
    assert!(f.notes.is_empty(), "{:?}", f.notes);

    // Disjoint ranges cannot be joined; the message lists both.
    let d = write(dir.path(), "d.csv", "wavelength_um,d\n1.0,0.1\n1.1,0.2\n");
    let e = read_curve_set(&[&a, &d], &opts()).unwrap_err().to_string();
    assert!(
        e.contains("no wavelength range in common") && e.contains("d.csv 1–1.1 µm"),
        "{e}"
    );
}

#[test]
fn read_curves_equals_a_naive_reading_of_the_csv() {
    // Reference: split on commas by hand.
    let p = repo().join("data/spectra/earthlib/npv_bark.csv");
    let f = read_curves(&p, &opts()).unwrap().family;
    let text = fs::read_to_string(&p).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split(',').map(|c| c.trim().parse().unwrap()).collect())
        .collect();
    let nm = text
        .lines()
        .next()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .contains("nm");
    for (b, r) in rows.iter().enumerate() {
        let w = if nm { r[0] * 1e-3 } else { r[0] };
        assert_eq!(f.wavelengths().as_slice()[b], w);
        for i in 0..f.n_curves() {
            assert_eq!(f.curve(i)[b], r[i + 1]);
        }
    }
}
