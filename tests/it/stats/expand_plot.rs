//! `mottle plot` / `FamilyPlot`: a PNG of the requested size with the envelope, the mean line,
//! the measured curves and rendered text (the bundled font works), the same bytes on every run,
//! and no file when the output is wrong.

use crate::support::expand::{listing, mottle, spectra, stderr};
use mottle::plot::FamilyPlot;
use mottle::stats::{Clip, Expansion};

fn decode(png_bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::io::Cursor::new(png_bytes));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    (info.width, info.height, buf[..info.buffer_size()].to_vec())
}

fn count(rgb: &[u8], pred: impl Fn(u8, u8, u8) -> bool) -> usize {
    rgb.chunks_exact(3)
        .filter(|p| pred(p[0], p[1], p[2]))
        .count()
}

#[test]
fn plot_shows_envelope_mean_measured_curves_and_text() {
    let measured = spectra("earthlib/built_asphalt.csv");
    let family = Expansion::from_family(&measured)
        .unwrap()
        .draw(500, 1, Clip::Zero)
        .unwrap();
    let mut plot = FamilyPlot::new(&family);
    plot.measured = Some(&measured);
    plot.size = (900, 500);
    let png_bytes = plot.render_png().unwrap();
    assert_eq!(
        png_bytes,
        plot.render_png().unwrap(),
        "rendering is deterministic"
    );
    let (w, h, rgb) = decode(&png_bytes);
    assert_eq!((w, h), (900, 500));
    // Mean line (20, 60, 170), envelope fill (a pale blue blend), dark measured lines.
    assert!(count(&rgb, |r, g, b| (r, g, b) == (20, 60, 170)) > 500);
    assert!(
        count(&rgb, |r, g, b| b > 200
            && r > 150
            && r < 230
            && g > 170
            && g < 235)
            > 5000
    );
    assert!(count(&rgb, |r, g, b| r < 90 && g < 90 && b < 90) > 500);
    // The x-axis title sits centred below the axis: dark anti-aliased glyph pixels there.
    let text_pixels = (h - 30..h)
        .flat_map(|y| (w / 2 - 80..w / 2 + 80).map(move |x| (x, y)))
        .filter(|&(x, y)| {
            let i = 3 * (y * w + x) as usize;
            rgb[i] < 128 && rgb[i + 1] < 128 && rgb[i + 2] < 128
        })
        .count();
    assert!(
        text_pixels > 100,
        "no axis title drawn ({text_pixels} dark pixels)"
    );
}

#[test]
fn cli_plot_writes_png_and_refuses_bad_outputs() {
    let dir = tempfile::tempdir().unwrap();
    let measured = crate::support::expand::data("spectra/earthlib/built_asphalt.csv");
    let fam = dir.path().join("fam.csv");
    let o = mottle(
        &[
            "expand",
            measured.to_str().unwrap(),
            "-o",
            fam.to_str().unwrap(),
            "--count",
            "50",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let png_path = dir.path().join("fig.png");
    let o = mottle(
        &[
            "plot",
            fam.to_str().unwrap(),
            "--against",
            measured.to_str().unwrap(),
            "-o",
            png_path.to_str().unwrap(),
            "--size",
            "640x400",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (w, h, _) = decode(&std::fs::read(&png_path).unwrap());
    assert_eq!((w, h), (640, 400));

    let before = listing(dir.path());
    let bad = dir.path().join("missing").join("fig.png");
    let o = mottle(
        &["plot", fam.to_str().unwrap(), "-o", bad.to_str().unwrap()],
        &[],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("does not exist"), "{}", stderr(&o));
    let not_png = dir.path().join("fig.jpg");
    let o = mottle(
        &[
            "plot",
            fam.to_str().unwrap(),
            "-o",
            not_png.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains(".png"), "{}", stderr(&o));
    let o = mottle(
        &[
            "plot",
            fam.to_str().unwrap(),
            "-o",
            png_path.to_str().unwrap(),
            "--size",
            "10x10",
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert_eq!(listing(dir.path()), before, "nothing new was written");
}

#[test]
fn the_legend_calls_measured_curves_measured() {
    use mottle::plot::FamilyKind;
    let dir = tempfile::tempdir().unwrap();
    let measured_csv = crate::support::expand::data("spectra/earthlib/built_asphalt.csv");
    assert_eq!(FamilyKind::of_file(&measured_csv), FamilyKind::Measured);
    for ext in ["csv", "sli", "ems"] {
        let out = dir.path().join(format!("family.{ext}"));
        let o = mottle(
            &[
                "-q",
                "expand",
                measured_csv.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--count",
                "20",
            ],
            &[],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(FamilyKind::of_file(&out), FamilyKind::Synthetic, "{ext}");
    }
    // A measured family plotted against itself: every entry says "measured".
    let measured = spectra("earthlib/built_asphalt.csv");
    let mut plot = FamilyPlot::new(&measured);
    plot.kind = FamilyKind::of_file(&measured_csv);
    plot.measured = Some(&measured);
    let labels = plot.legend_labels();
    assert_eq!(
        labels,
        [
            "measured mean ± 2σ",
            "measured (18 curves)",
            "5 of the 18 measured curves",
            "measured mean"
        ],
    );
    assert!(
        labels.iter().all(|l| !l.contains("synthetic")),
        "{labels:?}"
    );
    // The labels are what is drawn: the picture of a synthetic family's legend differs.
    let drawn = plot.render_png().unwrap();
    plot.kind = FamilyKind::Synthetic;
    assert_ne!(drawn, plot.render_png().unwrap());
}
