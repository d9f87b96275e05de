//! `mottle expand` with several input files on different grids, `--json`, `--decimals`, and
//! `mottle stats` (text and JSON) on the result.

use crate::support::expand::{data, mottle, spectra, stderr};
use mottle::io::curves::{ReadOptions, WriteOptions, read_curves, write_curves};
use mottle::spectral::Wavelengths;

#[test]
fn inputs_on_different_grids_are_resampled_onto_the_first() {
    let dir = tempfile::tempdir().unwrap();
    // Second file: the same class on a coarser 10 nm grid over 0.5–2.0 µm.
    let asphalt = spectra("earthlib/built_asphalt.csv");
    let coarse = Wavelengths::new((0..=150).map(|k| 0.5 + 0.01 * k as f64).collect()).unwrap();
    let second = dir.path().join("coarse.csv");
    write_curves(
        &second,
        &asphalt.resample(&coarse).unwrap(),
        &WriteOptions::default(),
    )
    .unwrap();
    let first = data("spectra/earthlib/built_asphalt.csv");
    let out = dir.path().join("fam.csv");
    let o = mottle(
        &[
            "expand",
            first.to_str().unwrap(),
            second.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--count",
            "40",
            "--json",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let notes = stderr(&o);
    let kept = asphalt.restrict(0.5, 2.0).unwrap();
    assert!(
        notes.contains(&format!(
            "within the range every input covers: {} (of 180 bands)",
            kept.wavelengths().describe()
        )),
        "{notes}"
    );
    assert!(
        notes.contains("coarse.csv: resampled from 0.5–2 µm (151 bands)"),
        "{notes}"
    );
    let fam = read_curves(&out, &ReadOptions::default()).unwrap().family;
    assert_eq!(fam.n_curves(), 40);
    assert_eq!(fam.wavelengths(), kept.wavelengths());
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        json["quality"]["against"]["curves"], 36,
        "both files' curves are the class"
    );
    assert_eq!(json["seed"], 1995);
    assert_eq!(json["decomposition"], "thin_svd");
    // Values are written with at most 7 decimals.
    let text = std::fs::read_to_string(&out).unwrap();
    let row = text.lines().nth(2).unwrap();
    assert!(
        row.split(',')
            .skip(1)
            .all(|v| v.split('.').nth(1).is_none_or(|d| d.len() <= 7)),
        "{row}"
    );
}

#[test]
fn stats_reports_text_and_json() {
    let dir = tempfile::tempdir().unwrap();
    let measured = data("spectra/earthlib/bare_sand.csv");
    let out = dir.path().join("sand.csv");
    let o = mottle(
        &[
            "expand",
            measured.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--count",
            "3000",
            "--full-precision",
            "--seed",
            "2",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let o = mottle(
        &[
            "stats",
            out.to_str().unwrap(),
            "--against",
            measured.to_str().unwrap(),
        ],
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8(o.stdout).unwrap();
    for needle in [
        "curves (N)            3000",
        "bands (B)             180",
        "effective rank        38",
        "measured curves       39 (effective rank 38)",
        "covariance error",
    ] {
        assert!(text.contains(needle), "missing '{needle}' in\n{text}");
    }
    let o = mottle(&["stats", out.to_str().unwrap(), "--json"], &[]);
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(json["curves"], 3000);
    assert_eq!(json["effective_rank"], 38);
    assert!(json["against"].is_null());
    assert_eq!(
        json["zero_fraction"], 0.0,
        "sand is far from zero: nothing clipped"
    );
}
