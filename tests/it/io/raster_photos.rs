//! JPEG and WebP rasters: real photos (tests/fixtures/photos/, made from the repository's
//! textures; baseline JPEG and lossless WebP encoded here with the `image` crate) read band for
//! band, compared with the lossless source; files of unknown kind refused with the list of formats.

use std::path::{Path, PathBuf};
use std::process::Command;

use image::ImageEncoder;
use mottle::io::raster::{BandSelection, Raster, Samples, read_raster};

fn photos() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/photos")
}

fn read(p: &Path) -> Raster {
    read_raster(p, BandSelection::All).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn u8s(r: &Raster) -> &[u8] {
    match r.samples() {
        Samples::U8(v) => v,
        other => panic!("expected u8 samples, got {other:?}"),
    }
}

/// Band `k` of an 8-bit raster.
fn band(r: &Raster, k: usize) -> &[u8] {
    let n = r.width() * r.height();
    &u8s(r)[k * n..(k + 1) * n]
}

fn mean_abs_diff(a: &[u8], b: &[u8]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(&x, &y)| (x as f64 - y as f64).abs())
        .sum::<f64>()
        / a.len() as f64
}

/// The three-band source photo (R = grass, G = gravel, B = brick).
fn source() -> Raster {
    let r = read(&photos().join("rgb_source.png"));
    assert_eq!((r.width(), r.height(), r.bands()), (96, 96, 3));
    r
}

/// A lossy photo has the source's size and bands in the source's order: each band is within
/// `bound` DN (mean absolute difference) of its own source band and much farther from the other
/// two, so a channel swap or a wrong colour conversion cannot pass.
fn assert_close_to_source(photo: &Raster, bound: f64) {
    let src = source();
    assert_eq!(
        (photo.width(), photo.height(), photo.bands()),
        (96, 96, 3),
        "{}",
        photo.source().display()
    );
    for k in 0..3 {
        let own = mean_abs_diff(band(photo, k), band(&src, k));
        assert!(
            own < bound,
            "{} band {k}: mean |Δ| {own:.2} DN ≥ {bound}",
            photo.source().display()
        );
        for j in (0..3).filter(|&j| j != k) {
            let other = mean_abs_diff(band(photo, k), band(&src, j));
            assert!(other > 2.0 * own, "band {k} vs source band {j}: {other:.2}");
        }
    }
}

#[test]
fn progressive_rgb_jpeg_gives_three_bands_close_to_the_source() {
    let p = photos().join("rgb_progressive.jpg");
    // The fixture really is progressive: SOF2 (FF C2) and no baseline SOF0 (FF C0).
    let bytes = std::fs::read(&p).unwrap();
    assert!(bytes.windows(2).any(|w| w == [0xFF, 0xC2]));
    assert!(!bytes.windows(2).any(|w| w == [0xFF, 0xC0]));
    // 4:2:0 chroma subsampling on a fine texture (grass as red) costs about 14 DN in red, 7–10
    // in green and blue; a wrong channel order or colour transform would be about 40 DN off.
    assert_close_to_source(&read(&p), 16.0);
}

#[test]
fn cmyk_jpeg_is_converted_to_rgb_bands() {
    let p = photos().join("cmyk.jpg");
    let bytes = std::fs::read(&p).unwrap();
    // Four components in the frame header: SOF0, length (2 bytes), precision, height, width,
    // then the component count.
    let sof = bytes.windows(2).position(|w| w == [0xFF, 0xC0]).unwrap();
    assert_eq!(
        bytes[sof + 9],
        4,
        "the fixture is a four-component (CMYK) JPEG"
    );
    assert_close_to_source(&read(&p), 8.0);
}

#[test]
fn lossy_webp_gives_three_bands_close_to_the_source() {
    // Lossy WebP is always 4:2:0: the same errors as the progressive JPEG.
    assert_close_to_source(&read(&photos().join("rgb_lossy.webp")), 16.0);
}

#[test]
fn baseline_grey_and_rgb_jpeg_encoded_here_read_back() {
    let dir = tempfile::tempdir().unwrap();
    let src = source();
    let (w, h) = (src.width() as u32, src.height() as u32);
    // Grey: band 0 (grass) alone.
    let grey = band(&src, 0).to_vec();
    let p = dir.path().join("grey.jpeg");
    let f = std::fs::File::create(&p).unwrap();
    image::codecs::jpeg::JpegEncoder::new_with_quality(f, 95)
        .write_image(&grey, w, h, image::ExtendedColorType::L8)
        .unwrap();
    let r = read(&p);
    assert_eq!((r.width(), r.height(), r.bands()), (96, 96, 1));
    let d = mean_abs_diff(u8s(&r), &grey);
    assert!(d < 3.0, "grey baseline JPEG: mean |Δ| {d:.2} DN");

    // RGB, with an upper-case extension.
    let rgb: Vec<u8> = (0..(w * h) as usize)
        .flat_map(|i| (0..3).map(move |k| (k, i)))
        .map(|(k, i)| band(&src, k)[i])
        .collect();
    let p = dir.path().join("RGB.JPG");
    let f = std::fs::File::create(&p).unwrap();
    image::codecs::jpeg::JpegEncoder::new_with_quality(f, 95)
        .write_image(&rgb, w, h, image::ExtendedColorType::Rgb8)
        .unwrap();
    assert_close_to_source(&read(&p), 5.0);
}

#[test]
fn lossless_webp_reads_back_exactly_with_alpha_as_a_fourth_band() {
    let dir = tempfile::tempdir().unwrap();
    let src = source();
    let (w, h) = (src.width() as u32, src.height() as u32);
    let n = (w * h) as usize;
    let alpha: Vec<u8> = (0..n).map(|i| (i % 251) as u8).collect();
    let rgba: Vec<u8> = (0..n)
        .flat_map(|i| {
            [
                band(&src, 0)[i],
                band(&src, 1)[i],
                band(&src, 2)[i],
                alpha[i],
            ]
        })
        .collect();
    let p = dir.path().join("rgba.webp");
    let f = std::fs::File::create(&p).unwrap();
    image::codecs::webp::WebPEncoder::new_lossless(f)
        .write_image(&rgba, w, h, image::ExtendedColorType::Rgba8)
        .unwrap();
    let r = read(&p);
    assert_eq!(r.bands(), 4);
    for k in 0..3 {
        assert_eq!(band(&r, k), band(&src, k), "band {k}");
    }
    assert_eq!(band(&r, 3), &alpha[..]);
    // One band of it, as a texture map asks.
    let g = read_raster(&p, BandSelection::One(2)).unwrap();
    assert_eq!(u8s(&g), band(&src, 1));
}

#[test]
fn a_photo_without_its_extension_is_recognised_by_its_contents() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["rgb_progressive.jpg", "rgb_lossy.webp", "rgb_source.png"] {
        let renamed = dir.path().join(name.replace('.', "_"));
        std::fs::copy(photos().join(name), &renamed).unwrap();
        assert_eq!(
            read(&renamed).samples(),
            read(&photos().join(name)).samples(),
            "{name}"
        );
    }
}

#[test]
fn unknown_file_kind_lists_the_formats_mottle_reads() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("scan.bmp");
    std::fs::write(&p, b"BM not a format mottle reads").unwrap();
    let e = read_raster(&p, BandSelection::Single)
        .unwrap_err()
        .to_string();
    for want in [
        "scan.bmp",
        "not an image mottle reads",
        "PNG (.png)",
        "JPEG (.jpg, .jpeg)",
        "WebP (.webp)",
        "PGM (.pgm)",
        "TIFF or GeoTIFF (.tif, .tiff)",
        "ENVI (the .hdr header, or a data file with its .hdr beside it)",
    ] {
        assert!(e.contains(want), "{e:?} lacks {want:?}");
    }
    assert!(!e.contains("no ENVI header found"), "{e}");

    // A broken JPEG or WebP names the file and its kind.
    for (name, kind) in [("broken.jpg", "JPEG"), ("broken.webp", "WebP")] {
        let p = dir.path().join(name);
        std::fs::write(&p, b"definitely not an image").unwrap();
        let e = read_raster(&p, BandSelection::Single)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(name) && e.contains(&format!("not a readable {kind} file")),
            "{e}"
        );
    }
    // A truncated real JPEG too, without a panic.
    let bytes = std::fs::read(photos().join("rgb_progressive.jpg")).unwrap();
    let p = dir.path().join("cut.jpg");
    std::fs::write(&p, &bytes[..bytes.len() / 3]).unwrap();
    if let Err(e) = read_raster(&p, BandSelection::All) {
        assert!(e.to_string().contains("cut.jpg"), "{e}");
    }
}

/// `mottle select --texture photo.jpg` works (it failed with an ENVI-header message before):
/// the index map equals the one chosen from the same pixels saved as a lossless PNG.
#[test]
fn select_takes_a_jpeg_texture() {
    let dir = tempfile::tempdir().unwrap();
    let jpg = photos().join("rgb_progressive.jpg");
    let decoded = read_raster(&jpg, BandSelection::One(1)).unwrap();
    let png = dir.path().join("decoded.png");
    mottle::io::raster::png_write::write_png_gray8(
        &png,
        decoded.width(),
        decoded.height(),
        u8s(&decoded),
    )
    .unwrap();
    let family = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/spectra/earthlib/bare_sand.csv");
    let run = |texture: &Path, out: &str| {
        let idx = dir.path().join(format!("{out}_idx.png"));
        let o = Command::new(env!("CARGO_BIN_EXE_mottle"))
            .arg("select")
            .arg("--family")
            .arg(&family)
            .arg("--texture")
            .arg(texture)
            .args(["--texture-band", "1", "--bandpass", "0.6:0.7", "-o"])
            .arg(dir.path().join(format!("{out}.bil")))
            .arg("--index-map")
            .arg(&idx)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        read(&idx)
    };
    let from_jpeg = run(&jpg, "jpeg");
    let from_png = run(&png, "png");
    assert_eq!(from_jpeg.samples(), from_png.samples());
    // The texture varies, so the map uses more than one curve.
    let Samples::U16(v) = from_jpeg.samples() else {
        panic!("16-bit index map expected")
    };
    assert!(v.iter().any(|&i| i != v[0]));
}
