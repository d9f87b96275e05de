//! Issue 3, bad input: fewer than 2 curves, identical curves, a NaN, `--count 0`, an output in a
//! missing folder (and a few more). Each gives one clear message, a non-zero exit code (2 for a
//! wrong call, 1 for bad data) and leaves no output — not even a temporary file.

use std::path::Path;

use crate::support::expand::{listing, mottle, stderr};

/// Write `csv` as the input, run `mottle expand` into an empty folder, and return
/// (exit code, stderr, files left in the output folder).
fn expand(csv: &str, extra: &[&str]) -> (i32, String, Vec<String>) {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.csv");
    std::fs::write(&input, csv).unwrap();
    let out_dir = dir.path().join("out");
    std::fs::create_dir(&out_dir).unwrap();
    let out = out_dir.join("family.csv");
    let mut args = vec![
        "expand",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let o = mottle(&args, &[]);
    (o.status.code().unwrap(), stderr(&o), listing(&out_dir))
}

const GOOD: &str = "wavelength_um,a,b,c\n0.4,0.1,0.2,0.15\n0.5,0.2,0.3,0.22\n0.6,0.3,0.35,0.31\n";

#[test]
fn good_input_works() {
    let (code, err, files) = expand(GOOD, &["--count", "5"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(files, vec!["family.csv"]);
}

#[test]
fn one_curve_is_refused() {
    let (code, err, files) = expand("wavelength_um,a\n0.4,0.1\n0.5,0.2\n", &[]);
    assert_eq!(code, 1);
    assert!(
        err.contains("at least 2 measured curves") && err.contains("got 1"),
        "{err}"
    );
    assert!(files.is_empty(), "{files:?}");
}

#[test]
fn identical_curves_are_refused_and_explained() {
    let (code, err, files) = expand(
        "wavelength_um,a,b,c\n0.4,0.1,0.1,0.1\n0.5,0.2,0.2,0.2\n",
        &[],
    );
    assert_eq!(code, 1);
    assert!(err.contains("all 3 measured curves are identical"), "{err}");
    assert!(
        err.contains("covariance is zero") && err.contains("copy"),
        "{err}"
    );
    assert!(files.is_empty());
}

#[test]
fn nan_is_refused_with_file_and_line() {
    let (code, err, files) = expand("wavelength_um,a,b\n0.4,0.1,0.2\n0.5,NaN,0.3\n", &[]);
    assert_eq!(code, 1);
    assert!(err.contains("in.csv:3") && err.contains("finite"), "{err}");
    assert!(files.is_empty());
}

#[test]
fn count_zero_is_a_usage_error() {
    let (code, err, files) = expand(GOOD, &["--count", "0"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--count 0") && err.contains("at least 1"),
        "{err}"
    );
    assert!(files.is_empty());
}

#[test]
fn missing_output_folder_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.csv");
    std::fs::write(&input, GOOD).unwrap();
    let out = dir.path().join("no-such-folder").join("family.csv");
    let o = mottle(
        &[
            "expand",
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(1));
    let err = stderr(&o);
    assert!(
        err.contains("no-such-folder") && err.contains("does not exist"),
        "{err}"
    );
    assert_eq!(listing(dir.path()), vec!["in.csv"]);
}

#[test]
fn wrong_calls_exit_with_2() {
    for (extra, needle) in [
        (&["--clip", "half"][..], "half"),
        (&["--model", "beta"][..], "beta"),
        (&["--decimals", "0"][..], "decimals"),
    ] {
        let (code, err, files) = expand(GOOD, extra);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(err.contains(needle), "{err}");
        assert!(files.is_empty());
    }
    // An output format mottle cannot write.
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.csv");
    std::fs::write(&input, GOOD).unwrap();
    let out = dir.path().join("family.txt");
    let o = mottle(
        &[
            "expand",
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("USGS ASCII"), "{}", stderr(&o));
    assert!(!Path::new(&out).exists());
}

#[test]
fn lognormal_needs_positive_means() {
    let (code, err, files) = expand(
        "wavelength_um,a,b\n0.4,0.0,0.0\n0.5,0.2,0.3\n",
        &["--model", "lognormal"],
    );
    assert_eq!(code, 1);
    assert!(
        err.contains("0.4 µm") && err.contains("positive mean"),
        "{err}"
    );
    assert!(files.is_empty());
}

#[test]
fn files_without_a_common_range_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.csv");
    let b = dir.path().join("b.csv");
    std::fs::write(&a, GOOD).unwrap();
    std::fs::write(&b, "wavelength_um,x,y\n1.0,0.1,0.2\n1.1,0.2,0.3\n").unwrap();
    let out = dir.path().join("f.csv");
    let o = mottle(
        &[
            "expand",
            a.to_str().unwrap(),
            b.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("no wavelength range in common"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
}
