//! `mottle select` on bad input: one clear message naming the value, the right exit code, and
//! no output file left behind; and the accepted edge cases (multi-channel image with a band
//! choice, constant texture, ENVI index map).

use std::path::Path;

use crate::support::select::*;
use mottle::io::raster::png_write::{write_png_gray8, write_png_rgb8};
use mottle::io::raster::{BandSelection, Samples, read_raster};

/// A small family of real spectra: EarthLib bare soil, 17 curves, 0.40–2.45 µm.
fn soil() -> String {
    data("spectra/earthlib/bare_soil_santa_barbara.csv")
        .display()
        .to_string()
}

fn gray(dir: &Path, name: &str, w: usize, h: usize, f: impl Fn(usize, usize) -> u8) -> String {
    let v: Vec<u8> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| f(x, y))
        .collect();
    let p = dir.join(name);
    write_png_gray8(&p, w, h, &v).unwrap();
    p.display().to_string()
}

/// Run `mottle select ARGS -o DIR/out.bil`; return (exit code, stderr, stdout).
fn select(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let out = dir.join("out.bil").display().to_string();
    let mut all = vec!["select", "--family"];
    let fam = soil();
    all.push(&fam);
    all.extend_from_slice(args);
    all.extend_from_slice(&["-o", &out]);
    let o = mottle(&all, &[]);
    (
        o.status.code().unwrap(),
        stderr(&o),
        String::from_utf8_lossy(&o.stdout).into_owned(),
    )
}

/// Assert a failure with `code` whose message contains every one of `parts`, and that the
/// folder holds only the listed input files afterwards.
fn fails(dir: &Path, args: &[&str], code: i32, parts: &[&str], inputs: &[&str]) {
    let (c, err, _) = select(dir, args);
    assert_eq!(c, code, "exit code for {args:?}: {err}");
    for p in parts {
        assert!(err.contains(p), "message for {args:?} lacks '{p}': {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(listing(dir), inputs, "files left by {args:?}");
}

#[test]
fn bad_bandpasses_are_refused_and_named() {
    let dir = tempfile::tempdir().unwrap();
    let t = gray(dir.path(), "t.png", 8, 8, |x, y| (x * 30 + y) as u8);
    let i = &["t.png"];
    // EarthLib's grid is 0.01 µm: 0.601–0.609 holds no point.
    fails(
        dir.path(),
        &["--texture", &t, "--bandpass", "0.601:0.609"],
        1,
        &["0.601–0.609 µm", "no grid point", "0.0100 µm", "t.png"],
        i,
    );
    fails(
        dir.path(),
        &["--texture", &t, "--bandpass", "0.7:0.6"],
        2,
        &["--bandpass 0.7:0.6", "must be below"],
        i,
    );
    fails(
        dir.path(),
        &["--texture", &t, "--bandpass", "0.6:0.6"],
        2,
        &["must be below"],
        i,
    );
    fails(
        dir.path(),
        &["--texture", &t, "--bandpass", "2.6:2.8"],
        1,
        &["2.6–2.8 µm", "outside the family's range", "0.4–2.45 µm"],
        i,
    );
    fails(
        dir.path(),
        &["--texture", &t, "--bandpass", "0.3:0.7"],
        1,
        &["0.3–0.7 µm", "outside"],
        i,
    );
    fails(
        dir.path(),
        &["--texture", &t, "--bandpass", "red"],
        2,
        &["--bandpass red", "expected A:B"],
        i,
    );
    fails(
        dir.path(),
        &["--texture", &t, "--bandpass", "0.6:abc"],
        2,
        &["--bandpass 0.6:abc", "'abc' is not a wavelength"],
        i,
    );
    fails(
        dir.path(),
        &["--texture", &t],
        2,
        &["--texture", "t.png has no --bandpass"],
        i,
    );
    fails(
        dir.path(),
        &["--bandpass", "0.6:0.7", "--texture", &t],
        2,
        &["comes before any --texture"],
        i,
    );
    fails(
        dir.path(),
        &[],
        2,
        &["--texture IMG --bandpass A:B", "--random"],
        i,
    );
}

#[test]
fn multi_channel_texture_needs_a_band_and_then_uses_it() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h) = (16, 8);
    let rgb: Vec<u8> = (0..w * h)
        .flat_map(|p| [(p * 2) as u8, (255 - p) as u8, 7])
        .collect();
    let p = dir.path().join("rgb.png");
    write_png_rgb8(&p, w, h, &rgb).unwrap();
    let t = p.display().to_string();
    fails(
        dir.path(),
        &["--texture", &t, "--bandpass", "0.6:0.7"],
        1,
        &["rgb.png has 3 bands", "--texture-band"],
        &["rgb.png"],
    );
    fails(
        dir.path(),
        &[
            "--texture",
            &t,
            "--texture-band",
            "4",
            "--bandpass",
            "0.6:0.7",
        ],
        1,
        &["band 4 requested", "3 band(s)"],
        &["rgb.png"],
    );
    fails(
        dir.path(),
        &[
            "--texture",
            &t,
            "--texture-band",
            "0",
            "--bandpass",
            "0.6:0.7",
        ],
        2,
        &["0"],
        &["rgb.png"],
    );

    // --texture-band 2 selects the green channel: the same map as that channel saved as gray.
    let green = gray(dir.path(), "green.png", w, h, |x, y| {
        (255 - (y * w + x)) as u8
    });
    let idx = |name: &str| dir.path().join(name).display().to_string();
    let (c, err, _) = select(
        dir.path(),
        &[
            "--texture",
            &t,
            "--texture-band",
            "2",
            "--bandpass",
            "0.6:0.7",
            "--index-map",
            &idx("a.png"),
        ],
    );
    assert_eq!(c, 0, "{err}");
    let (c, err, _) = select(
        dir.path(),
        &[
            "--texture",
            &green,
            "--bandpass",
            "0.6:0.7",
            "--index-map",
            &idx("b.png"),
        ],
    );
    assert_eq!(c, 0, "{err}");
    let a = read_raster(idx("a.png"), BandSelection::Single).unwrap();
    let b = read_raster(idx("b.png"), BandSelection::Single).unwrap();
    assert_eq!(a.samples(), b.samples());
}

#[test]
fn textures_of_different_sizes_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let a = gray(dir.path(), "a.png", 8, 8, |x, y| (x + y) as u8);
    let b = gray(dir.path(), "b.png", 8, 6, |x, y| (x * y) as u8);
    fails(
        dir.path(),
        &[
            "--texture",
            &a,
            "--bandpass",
            "0.6:0.7",
            "--texture",
            &b,
            "--bandpass",
            "0.8:0.9",
        ],
        1,
        &["b.png is 8×6 but", "a.png is 8×8", "same size"],
        &["a.png", "b.png"],
    );
}

#[test]
fn constant_texture_is_allowed_and_reported() {
    let dir = tempfile::tempdir().unwrap();
    let t = gray(dir.path(), "flat.png", 8, 4, |_, _| 90);
    let (c, err, out) = select(
        dir.path(),
        &["--texture", &t, "--bandpass", "0.6:0.7", "--json"],
    );
    assert_eq!(c, 0, "{err}");
    assert!(
        err.contains("flat.png is constant") && err.contains("nearest the family's mean"),
        "{err}"
    );
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(j["curves_used"], 1);
    assert!(j["bands"][0]["correlation"].is_null());
    assert!(j["notes"][0].as_str().unwrap().contains("is constant"));
    // The chosen curve is the one whose 0.6–0.7 µm mean is nearest the family's mean.
    let fam = measured("spectra/earthlib/bare_soil_santa_barbara.csv");
    let means = mottle::select::bandpass_mean(&fam, 0.6, 0.7).unwrap();
    let mu = means.iter().sum::<f64>() / means.len() as f64;
    let nearest = (0..means.len())
        .min_by(|&a, &b| (means[a] - mu).abs().total_cmp(&(means[b] - mu).abs()))
        .unwrap();
    let counts = j["pixels_per_curve"].as_array().unwrap();
    assert_eq!(counts[nearest], 32, "{counts:?}");
}

#[test]
fn output_problems_are_named_and_leave_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let t = gray(dir.path(), "t.png", 8, 8, |x, y| (x * 30 + y) as u8);
    let i = &["t.png"];
    let args = |extra: &[&str]| {
        let mut v = vec!["--texture", t.as_str(), "--bandpass", "0.6:0.7"];
        v.extend_from_slice(extra);
        v.into_iter().map(String::from).collect::<Vec<String>>()
    };
    let run = |extra: &[&str], code: i32, parts: &[&str]| {
        let a = args(extra);
        let a: Vec<&str> = a.iter().map(String::as_str).collect();
        fails(dir.path(), &a, code, parts, i);
    };
    let hdr = dir.path().join("out.hdr").display().to_string();
    run(
        &["--index-map", &hdr],
        2,
        &["--index-map", "out.hdr", "also writes"],
    );
    run(
        &["--interleave", "bsq"],
        2,
        &["out.bil asks for bil", "--interleave is bsq"],
    );
    run(&["--interleave", "zig"], 2, &["zig"]);
    let nowhere = dir.path().join("missing/idx.png").display().to_string();
    run(
        &["--index-map", &nowhere],
        1,
        &["missing", "does not exist"],
    );
    // --random rules (clap): needs --size, excludes --texture.
    fails(dir.path(), &["--random"], 2, &["--size"], i);
    fails(
        dir.path(),
        &["--random", "--size", "4x4", "--texture", &t],
        2,
        &["--texture"],
        i,
    );
    fails(
        dir.path(),
        &["--random", "--size", "4by4"],
        2,
        &["--size 4by4", "WxH"],
        i,
    );
    fails(dir.path(), &["--seed", "3"], 2, &["--random"], i);
    // A cube folder that does not exist.
    let o = mottle(
        &[
            "select",
            "--family",
            &soil(),
            "--texture",
            &t,
            "--bandpass",
            "0.6:0.7",
            "-o",
            "/nonexistent-dir-q/c.bil",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("/nonexistent-dir-q"), "{}", stderr(&o));
}

#[test]
fn envi_index_map_and_header_output_name() {
    let dir = tempfile::tempdir().unwrap();
    let t = gray(dir.path(), "t.png", 8, 8, |x, y| (x * 30 + y) as u8);
    let cube_hdr = dir.path().join("cube.hdr").display().to_string();
    let idx = dir.path().join("idx.hdr").display().to_string();
    let fam = soil();
    let o = mottle(
        &[
            "select",
            "-q",
            "--family",
            &fam,
            "--texture",
            &t,
            "--bandpass",
            "0.6:0.7",
            "-o",
            &cube_hdr,
            "--interleave",
            "bip",
            "--index-map",
            &idx,
        ],
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        o.stderr.is_empty(),
        "--quiet prints nothing: {}",
        stderr(&o)
    );
    assert_eq!(
        listing(dir.path()),
        ["cube.bip", "cube.hdr", "idx.hdr", "idx.img", "t.png"]
    );
    let h = mottle::io::envi::EnviHeader::read(&dir.path().join("idx.hdr")).unwrap();
    assert_eq!(
        (h.samples, h.lines, h.bands, h.data_type),
        (8, 8, 1, mottle::io::envi::DataType::U16)
    );
    let idx = read_u16(&dir.path().join("idx.img"));
    let r = texture(&dir.path().join("t.png"));
    let fam = measured("spectra/earthlib/bare_soil_santa_barbara.csv");
    let naive = naive_select(&fam, &[(&r, (0.6, 0.7))]);
    assert_eq!(idx.iter().map(|&v| v as u32).collect::<Vec<_>>(), naive);
    let Samples::U8(_) = r.samples() else {
        panic!()
    };
}
