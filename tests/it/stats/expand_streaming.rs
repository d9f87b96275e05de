//! Issue 3, performance path: `mottle expand` to CSV draws the family band by band and prints
//! each value from its rounded integer, without building the family. Its output must be the
//! bytes of the straightforward path — draw the family curve by curve, round every value, write
//! it with `write_curves` — for every option that changes the values or their text; and
//! `--json` must report what `mottle stats` computes from the written file.

use crate::support::expand::{data, mottle, stderr};
use mottle::io::curves::{ReadOptions, WriteOptions, read_curves, write_curves};
use mottle::spectral::CurveFamily;
use mottle::stats::{Clip, Expansion, ExpansionOptions, Model};

/// The rounding `mottle expand` applied before the streaming writer, kept here as the
/// reference: x → round(x·10^d)/10^d to nearest with ties to even, −0 → 0, huge values kept.
fn round_values(values: &mut [f64], d: u32) {
    const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5·2⁵²
    let scale = 10f64.powi(d as i32);
    for v in values.iter_mut() {
        let x = *v * scale;
        if x.abs() < 2_251_799_813_685_248.0 {
            *v = ((x + MAGIC) - MAGIC) / scale + 0.0;
        }
    }
}

/// The text after the provenance comment line (which names the input path and version).
fn without_comment(bytes: &[u8]) -> &[u8] {
    assert_eq!(bytes[0], b'#');
    let end = bytes.iter().position(|&c| c == b'\n').unwrap();
    &bytes[end + 1..]
}

#[test]
fn streamed_csv_is_the_family_written_by_write_curves() {
    let dir = tempfile::tempdir().unwrap();
    // Conifer needles: dark in the short-wave infrared, so `--clip none` keeps negative values
    // and the default clips some; 5 curves × 1856 bands (the thin-SVD path).
    let input = data("spectra/usgs_splib07/vegetation_conifer_needles.csv");
    let measured = read_curves(&input, &ReadOptions::default()).unwrap().family;
    // 600 curves: more than one block of curves in every kernel, and not a multiple of 8.
    let count = 603;
    let cases: &[(&[&str], Model, Clip, Option<u32>)] = &[
        (&[], Model::Gaussian, Clip::Zero, Some(7)),
        (&["--decimals", "3"], Model::Gaussian, Clip::Zero, Some(3)),
        (&["--decimals", "11"], Model::Gaussian, Clip::Unit, Some(11)),
        (&["--full-precision"], Model::Gaussian, Clip::Zero, None),
        (&["--clip", "none"], Model::Gaussian, Clip::None, Some(7)),
        (
            &["--clip", "none", "--full-precision"],
            Model::Gaussian,
            Clip::None,
            None,
        ),
        (
            &["--model", "lognormal"],
            Model::LogNormal,
            Clip::Zero,
            Some(7),
        ),
    ];
    let mut saw_negative = false;
    for (k, &(extra, model, clip, decimals)) in cases.iter().enumerate() {
        let out = dir.path().join(format!("cli_{k}.csv"));
        let mut args = vec![
            "expand",
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--count",
            "603",
            "--seed",
            "31",
        ];
        args.extend_from_slice(extra);
        let o = mottle(&args, &[]);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        let streamed = std::fs::read(&out).unwrap();

        // The reference: the whole family, curve after curve, rounded, then `write_curves`.
        let e = Expansion::with_options(
            &measured,
            &ExpansionOptions {
                model,
                ..Default::default()
            },
        )
        .unwrap();
        let mut values = e.allocate(count).unwrap();
        e.draw_into(0, 31, clip, &mut values, &|_| {}).unwrap();
        saw_negative |= values.iter().any(|&v| v < 0.0);
        if let Some(d) = decimals {
            round_values(&mut values, d);
        }
        let family = CurveFamily::new(
            e.wavelengths().clone(),
            Expansion::curve_names(count),
            values,
        )
        .unwrap();
        let reference = dir.path().join(format!("ref_{k}.csv"));
        write_curves(
            &reference,
            &family,
            &WriteOptions {
                description: Some("reference".into()),
            },
        )
        .unwrap();
        let reference = std::fs::read(&reference).unwrap();
        assert!(
            without_comment(&streamed) == without_comment(&reference),
            "{extra:?}: the streamed CSV differs from write_curves of the same family"
        );
    }
    assert!(saw_negative, "--clip none should have kept negative values");
}

/// `--json` reports the quality of the written file: the same figures as `mottle stats` of
/// that file against the same measured curves.
#[test]
fn json_report_is_what_stats_computes_from_the_written_file() {
    let dir = tempfile::tempdir().unwrap();
    let input = data("spectra/usgs_splib07/vegetation_conifer_needles.csv");
    let out = dir.path().join("conifer.csv");
    let o = mottle(
        &[
            "expand",
            input.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--count",
            "400",
            "--json",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let expand: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let o = mottle(
        &[
            "stats",
            out.to_str().unwrap(),
            "--against",
            input.to_str().unwrap(),
            "--json",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let stats: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(expand["quality"], stats);
    // Conifer needles are clipped in the short-wave infrared: the figures are not trivial.
    assert!(stats["zero_fraction"].as_f64().unwrap() > 0.0);
    let clipped = &expand["clipped"];
    assert_eq!(clipped["values"], 400 * 1856);
    assert!(clipped["raised_to_zero"].as_u64().unwrap() > 0);
}

#[test]
fn streamed_sli_is_the_family_written_at_once() {
    let dir = tempfile::tempdir().unwrap();
    // 5 curves × 1856 bands → 500 curves: 8 blocks of whole curves, the last one partial.
    let input = data("spectra/usgs_splib07/vegetation_conifer_needles.csv");
    let input = input.to_str().unwrap();
    for extra in [&[][..], &["--clip", "none"], &["--full-precision"]] {
        let run = |name: &str, json: bool| {
            let out = dir.path().join(name);
            let mut args = vec!["-q", "expand", input, "-o", out.to_str().unwrap()];
            args.extend(["--count", "500", "--seed", "11"]);
            args.extend(extra);
            if json {
                args.push("--json");
            }
            let o = mottle(&args, &[]);
            assert!(o.status.success(), "{}", stderr(&o));
            let hdr = std::fs::read_to_string(out.with_extension("hdr")).unwrap();
            (std::fs::read(&out).unwrap(), hdr)
        };
        // --json writes the family drawn in memory with write_sli: the reference bytes.
        let (streamed, streamed_hdr) = run("streamed.sli", false);
        let (whole, whole_hdr) = run("whole.sli", true);
        assert_eq!(streamed.len(), 500 * 1856 * 4, "{extra:?}");
        assert!(streamed == whole, "{extra:?}: the data differ");
        assert_eq!(streamed_hdr, whole_hdr, "{extra:?}");
    }
}

#[test]
fn streamed_ems_is_the_family_of_the_streamed_csv() {
    let dir = tempfile::tempdir().unwrap();
    // 5 curves × 1856 bands → 500 curves: several blocks of whole curves, the last one partial.
    let input = data("spectra/usgs_splib07/vegetation_conifer_needles.csv");
    let input = input.to_str().unwrap();
    for extra in [
        &[][..],
        &["--clip", "none"],
        &["--full-precision"],
        &["--decimals", "3"],
    ] {
        let run = |name: &str| {
            let out = dir.path().join(name);
            let mut args = vec!["-q", "expand", input, "-o", out.to_str().unwrap()];
            args.extend(["--count", "500", "--seed", "11"]);
            args.extend(extra);
            let o = mottle(&args, &[]);
            assert!(o.status.success(), "{}", stderr(&o));
            out
        };
        let csv = read_curves(run("f.csv"), &ReadOptions::default())
            .unwrap()
            .family;
        let ems = run("f.ems");
        let text = std::fs::read_to_string(&ems).unwrap();
        // The bytes of the in-memory writer on the same values …
        assert!(
            text == mottle::io::curves::ems::format_ems(&csv),
            "{extra:?}: the .ems text differs from format_ems"
        );
        // … which read back as exactly those values (emissivity = exact decimal complement;
        // the reader refuses emissivities outside [0, 1], which `--clip none` makes).
        if extra.contains(&"none") {
            continue;
        }
        let back = mottle::io::curves::ems::parse_ems(&text, &ems)
            .unwrap()
            .family;
        assert_eq!(back.values(), csv.values(), "{extra:?}");
        assert!(
            dir.path().join("f.ems.provenance.txt").exists(),
            "{extra:?}: no sidecar"
        );
    }
}
