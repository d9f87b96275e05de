//! `mottle convert` as a user runs it: the built binary, real files, exit codes, messages and
//! the promise that a failed run leaves no output behind.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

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

fn mottle(args: &[&dyn AsRef<std::ffi::OsStr>]) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_mottle"));
    for a in args {
        cmd.arg(a);
    }
    cmd.output().expect("run mottle")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Files in `dir` (to prove a failed run left nothing, not even a temporary file).
fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    fs::write(&p, text).unwrap();
    p
}

/// Run `convert IN -o OUT` expecting failure with `code`; the message must contain every one of
/// `expected`, and the output folder must hold nothing new.
fn assert_refused(inputs: &[&Path], extra: &[&str], code: i32, expected: &[&str]) {
    let out_dir = tempfile::tempdir().unwrap();
    let out = out_dir.path().join("out.csv");
    let mut args: Vec<&dyn AsRef<std::ffi::OsStr>> = vec![&"convert"];
    for i in inputs {
        args.push(i);
    }
    args.push(&"-o");
    args.push(&out);
    for e in extra {
        args.push(e);
    }
    let o = mottle(&args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "stderr: {err}");
    for e in expected {
        assert!(err.contains(e), "expected {e:?} in stderr: {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(
        err.lines().filter(|l| l.starts_with("error:")).count(),
        1,
        "{err}"
    );
    assert!(
        listing(out_dir.path()).is_empty(),
        "left behind: {:?}",
        listing(out_dir.path())
    );
}

/// The `.ems` files shipped with the repository, plus the shared ones when present.
fn shipped_ems() -> Vec<PathBuf> {
    let mut dirs = vec![repo().join("data/dirsig")];
    match shared_data() {
        Some(s) => dirs.push(s.join("dirsig")),
        None => eprintln!("note: no shared data folder found; using the repository's .ems only"),
    }
    let mut v: Vec<PathBuf> = dirs
        .iter()
        .flat_map(|d| fs::read_dir(d).unwrap().map(|e| e.unwrap().path()))
        .filter(|p| p.extension().is_some_and(|x| x == "ems"))
        .collect();
    v.sort();
    v
}

#[test]
fn ems_csv_ems_csv_is_byte_identical_for_every_shipped_ems() {
    let files = shipped_ems();
    assert!(files.len() >= 3, "{files:?}");
    for src in files {
        let t = tempfile::tempdir().unwrap();
        // Curve names come from the file stem, so every step keeps the stem.
        let stem = src.file_stem().unwrap().to_string_lossy().into_owned();
        let step = |d: &str, ext: &str| {
            fs::create_dir_all(t.path().join(d)).unwrap();
            t.path().join(d).join(format!("{stem}.{ext}"))
        };
        let (csv1, ems2, csv3) = (step("a", "csv"), step("b", "ems"), step("c", "csv"));
        for (i, o) in [(&src, &csv1), (&csv1, &ems2), (&ems2, &csv3)] {
            let r = mottle(&[&"-q", &"convert", i, &"-o", o]);
            assert!(r.status.success(), "{}: {}", i.display(), stderr(&r));
            assert!(
                r.stderr.is_empty(),
                "--quiet prints nothing: {}",
                stderr(&r)
            );
        }
        let (a, c) = (fs::read(&csv1).unwrap(), fs::read(&csv3).unwrap());
        assert!(
            a == c,
            "{}: CSV after .ems → CSV → .ems → CSV differs",
            src.display()
        );
        // And the .ems written from it is a fixed point too.
        let ems4 = step("d", "ems");
        assert!(
            mottle(&[&"-q", &"convert", &csv3, &"-o", &ems4])
                .status
                .success()
        );
        assert_eq!(
            fs::read(&ems2).unwrap(),
            fs::read(&ems4).unwrap(),
            "{}",
            src.display()
        );
    }
}

#[test]
fn convert_joins_inputs_and_reports_in_json() {
    let t = tempfile::tempdir().unwrap();
    let brick = repo().join("data/spectra/usgs_splib07/brick.csv");
    let ems = repo().join("data/dirsig/background_1.ems");
    let out = t.path().join("joined.csv");
    let o = mottle(&[&"convert", &brick, &ems, &"-o", &out, &"--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON object");
    assert_eq!(j["curves"], 8);
    assert_eq!(j["bands"], 2151);
    assert_eq!(j["format"], "csv");
    assert_eq!(j["names"][7], "background_1_0");
    // background_1 (0.35–14.983 µm, irregular) is resampled onto brick's ASD grid, and says so.
    let err = stderr(&o);
    assert!(
        err.contains("background_1.ems: resampled from 0.35–14.983 µm (3879 bands)"),
        "{err}"
    );
    assert!(
        err.contains("note: wrote") && err.contains("8 curves"),
        "{err}"
    );
    let text = fs::read_to_string(&out).unwrap();
    assert!(
        text.starts_with("wavelength_um,Brick_GDS347_Paving_Tan,"),
        "{}",
        &text[..80]
    );
    // ε = 0.98 on every band of background_1, so ρ = 0.02 after resampling too.
    assert!(text.lines().skip(1).all(|l| l.ends_with(",0.02")));
}

#[test]
fn usgs_records_convert_with_and_without_wavelengths_flag() {
    let t = tempfile::tempdir().unwrap();
    let fx = repo().join("tests/fixtures/curves/usgs");
    let rec = fx.join("splib07a_Brick_GDS347_Paving_Tan_ASDFRb_AREF.txt");
    let wl = fx.join("splib07a_Wavelengths_ASD_0.35-2.5_microns_2151_ch.txt");
    let a = t.path().join("found.csv");
    let b = t.path().join("given.csv");
    let o = mottle(&[&"convert", &rec, &"-o", &a]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("6 deleted channels (−1.23e34) dropped"),
        "{}",
        stderr(&o)
    );
    let o = mottle(&[&"convert", &rec, &"--wavelengths", &wl, &"-o", &b]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(fs::read(&a).unwrap(), fs::read(&b).unwrap());
    assert_eq!(fs::read_to_string(&a).unwrap().lines().count(), 1 + 2145);
}

#[test]
fn percent_values_need_scale() {
    let t = tempfile::tempdir().unwrap();
    let p = write(
        t.path(),
        "percent.csv",
        "wavelength_um,a\n0.4,12.5\n0.5,45\n",
    );
    assert_refused(
        &[&p],
        &[],
        1,
        &["percent.csv", "45", "percent", "--scale 0.01"],
    );
    let out = t.path().join("fraction.csv");
    let o = mottle(&[&"convert", &p, &"--scale", &"0.01", &"-o", &out]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        fs::read_to_string(&out).unwrap(),
        "wavelength_um,a\n0.4,0.125\n0.5,0.45\n"
    );
    assert_refused(&[&p], &["--scale=-1"], 2, &["--scale -1", "positive"]);
}

#[test]
fn bad_csv_inputs_name_file_and_line() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "decreasing.csv",
            "wavelength_um,a\n0.4,0.1\n0.6,0.2\n0.5,0.3\n",
            &["decreasing.csv:4:", "0.5", "strictly increasing"],
        ),
        (
            "duplicate.csv",
            "wavelength_nm,a\n400,0.1\n400,0.2\n",
            &["duplicate.csv:3:", "400", "without duplicates"],
        ),
        (
            "nan.csv",
            "wavelength_um,a,b\n0.4,0.1,0.2\n0.5,NaN,0.2\n",
            &["nan.csv:3:", "column 2 ('a')", "NaN", "finite"],
        ),
        (
            "empty_cell.csv",
            "wavelength_um,a,b\n0.4,0.1,0.2\n0.5,0.3,\n",
            &["empty_cell.csv:3:", "column 3 ('b') is empty"],
        ),
        (
            "ragged.csv",
            "wavelength_um,a,b\n0.4,0.1,0.2\n0.5,0.3\n",
            &["ragged.csv:3:", "2 cells", "header has 3"],
        ),
        (
            "text.csv",
            "wavelength_um,a\n0.4,0.1\n0.5,high\n",
            &["text.csv:3:", "'high' is not a number"],
        ),
        (
            "no_header.csv",
            "0.4,0.1\n0.5,0.2\n",
            &["no_header.csv:1:", "header row"],
        ),
        (
            "crlf.csv",
            "# exported\r\nwavelength_um,a\r\n0.4,0.1\r\n0.4,0.2\r\n",
            &["crlf.csv:4:", "0.4"],
        ),
        ("empty.csv", "", &["empty.csv", "empty"]),
    ];
    for (name, text, expected) in cases {
        let p = write(d, name, text);
        assert_refused(&[&p], &[], 1, expected);
    }
}

#[test]
fn bad_ems_inputs_name_file_and_counts() {
    let t = tempfile::tempdir().unwrap();
    let weights = "1.0\n".repeat(91);
    let p = write(
        t.path(),
        "short.ems",
        &format!("3\n{weights}CURVE_BEGIN\n0.4\t0.9\n0.5\t0.8\nCURVE_BEGIN\n0.4\t0.7\n0.5\t0.6\n"),
    );
    assert_refused(&[&p], &[], 1, &["short.ems:1:", "says 3 curves", "holds 2"]);
    let p = write(
        t.path(),
        "grids.ems",
        &format!("2\n{weights}CURVE_BEGIN\n0.4\t0.9\n0.5\t0.8\nCURVE_BEGIN\n0.4\t0.7\n0.55\t0.6\n"),
    );
    assert_refused(
        &[&p],
        &[],
        1,
        &["grids.ems:98:", "curve 1 has 0.55 where curve 0 has 0.5"],
    );
    let p = write(t.path(), "truncated.ems", "1\n1.0\n1.0\n");
    assert_refused(
        &[&p],
        &[],
        1,
        &["truncated.ems", "after 2 of the 91 angular weights"],
    );
}

#[test]
fn bad_paths_and_extensions() {
    let t = tempfile::tempdir().unwrap();
    let good = repo().join("data/spectra/earthlib/npv_bark.csv");
    let missing = t.path().join("no_such_file.csv");
    assert_refused(&[&missing], &[], 1, &["no_such_file.csv", "No such file"]);
    let dir_as_file = t.path().join("folder.csv");
    fs::create_dir(&dir_as_file).unwrap();
    assert_refused(&[&dir_as_file], &[], 1, &["folder.csv"]);

    // Output in a missing folder: exit 1, the folder is named, nothing is created.
    let out = t.path().join("missing_dir/out.csv");
    let o = mottle(&[&"convert", &good, &"-o", &out]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("missing_dir") && stderr(&o).contains("does not exist"));
    assert!(!t.path().join("missing_dir").exists());

    // Unknown extensions are usage errors (exit 2), on input and on output.
    let odd = write(t.path(), "curves.xyz", "wavelength_um,a\n0.4,0.1\n");
    assert_refused(
        &[&odd],
        &[],
        2,
        &["curves.xyz", "unknown curve-file extension", ".csv"],
    );
    let out_dir = tempfile::tempdir().unwrap();
    for bad_out in ["out.xyz", "out.txt"] {
        let out = out_dir.path().join(bad_out);
        let o = mottle(&[&"convert", &good, &"-o", &out]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains(bad_out), "{}", stderr(&o));
    }
    assert!(listing(out_dir.path()).is_empty());

    // --wavelengths without a USGS input is a usage error.
    assert_refused(&[&good], &["--wavelengths", "w.txt"], 2, &["w.txt", "USGS"]);
    // A USGS record without any wavelength file says what it looked for.
    let rec = write(
        t.path(),
        "rec.txt",
        "splib07a Record=1: X ASDFRb AREF\n0.1\n0.2\n",
    );
    assert_refused(
        &[&rec],
        &[],
        1,
        &["rec.txt", "has 2 values", "--wavelengths"],
    );
    // No input at all: clap's usage error.
    let o = mottle(&[&"convert", &"-o", &t.path().join("x.csv")]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_failing_later_input_leaves_an_existing_output_untouched() {
    let t = tempfile::tempdir().unwrap();
    let good = repo().join("data/spectra/earthlib/npv_bark.csv");
    let bad = write(t.path(), "bad.csv", "wavelength_um,a\n0.4,0.1\n0.4,0.2\n");
    let out = write(t.path(), "out.csv", "previous content\n");
    let o = mottle(&[&"convert", &good, &bad, &"-o", &out]);
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(fs::read_to_string(&out).unwrap(), "previous content\n");
    assert_eq!(listing(t.path()), ["bad.csv", "out.csv"]);
}

#[test]
fn help_explains_formats_and_flags() {
    let o = mottle(&[&"convert", &"--help"]);
    assert!(o.status.success());
    let h = String::from_utf8_lossy(&o.stdout);
    for w in [
        ".csv",
        ".sli",
        ".ems",
        "USGS",
        "--scale",
        "--wavelengths",
        "--json",
        "1 − emissivity",
    ] {
        assert!(h.contains(w), "{w} missing from help:\n{h}");
    }
}

#[test]
fn csv_sli_csv_round_trip() {
    let t = tempfile::tempdir().unwrap();
    let src = repo().join("data/spectra/earthlib/npv_bark.csv");
    let (csv1, sli, csv2) = (
        t.path().join("a.csv"),
        t.path().join("b.sli"),
        t.path().join("c.csv"),
    );
    assert!(
        mottle(&[&"-q", &"convert", &src, &"-o", &csv1])
            .status
            .success()
    );
    let o = mottle(&[&"-q", &"convert", &csv1, &"-o", &sli]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = mottle(&[&"-q", &"convert", &sli, &"-o", &csv2]);
    assert!(o.status.success(), "{}", stderr(&o));
    // SLI stores float32 (see docs/formats-envi.md): names and wavelengths come back exactly,
    // values to float32 precision.
    let read = |p: &std::path::Path| {
        mottle::io::curves::read_curves(p, &Default::default())
            .unwrap()
            .family
    };
    let (a, b) = (read(&csv1), read(&csv2));
    assert_eq!(a.names(), b.names());
    assert_eq!(a.wavelengths(), b.wavelengths());
    for (x, y) in a.values().iter().zip(b.values()) {
        assert_eq!(*x as f32, *y as f32, "value {x} came back as {y}");
    }
}
