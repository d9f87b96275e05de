//! Bad raster input: truncated PGM and TIFF, impossible declared sizes, unknown formats and
//! unreadable paths give one message naming the file; nothing panics.

use std::fs::File;
use std::path::Path;

use mottle::Error;
use mottle::io::raster::{BandSelection, read_raster};
use tiff::encoder::{TiffEncoder, colortype};
use tiff::tags::Tag;

fn gray_tiff(path: &Path, w: u32, h: u32) {
    let v: Vec<u8> = (0..w * h).map(|i| (i % 251) as u8).collect();
    TiffEncoder::new(File::create(path).unwrap())
        .unwrap()
        .write_image::<colortype::Gray8>(w, h, &v)
        .unwrap();
}

#[test]
fn truncated_pgm_binary_and_ascii() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("cut.pgm");
    let mut bytes = b"P5\n64 64\n255\n".to_vec();
    bytes.extend(vec![7u8; 64 * 64 - 100]);
    std::fs::write(&p, &bytes).unwrap();
    let e = read_raster(&p, BandSelection::Single)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("cut.pgm")
            && e.contains("truncated")
            && e.contains("4096 bytes")
            && e.contains("3996"),
        "{e}"
    );

    // 16-bit needs two bytes per sample.
    std::fs::write(&p, [b"P5 2 2 65535\n".as_slice(), &[0u8; 6]].concat()).unwrap();
    let e = read_raster(&p, BandSelection::Single)
        .unwrap_err()
        .to_string();
    assert!(e.contains("8 bytes") && e.contains("has 6"), "{e}");

    std::fs::write(&p, "P2\n3 3\n255\n10 20 30\n40 50 60\n70 80\n").unwrap();
    let e = read_raster(&p, BandSelection::Single)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("cut.pgm") && e.contains("found only 8 of 9"),
        "{e}"
    );

    // A header claiming 10¹² pixels in a tiny file fails before allocating.
    std::fs::write(&p, "P2\n1000000 1000000\n255\n1 2 3\n").unwrap();
    let e = read_raster(&p, BandSelection::Single)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("truncated") && e.contains("1000000000000 values"),
        "{e}"
    );
}

#[test]
fn malformed_pgm_headers_name_line_and_value() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.pgm");
    for (text, line, wanted) in [
        ("P6\n1 1\n255\n", "bad.pgm:1", "P2 (ASCII) or P5"),
        ("P2\n# c\nten 1\n255\n0\n", "bad.pgm:3", "width 'ten'"),
        ("P2\n1 1\n70000\n0\n", "bad.pgm:3", "maxval 70000"),
        (
            "P2\n1 1\n255\n-4\n",
            "bad.pgm:4",
            "'-4' is not a pixel value",
        ),
        ("P2\n0 4\n255\n", "bad.pgm:3", "0×4"),
        ("P5\n2 1", "bad.pgm:2", "header ends before the maxval"),
    ] {
        std::fs::write(&p, text).unwrap();
        let e = read_raster(&p, BandSelection::Single)
            .unwrap_err()
            .to_string();
        assert!(e.contains(line) && e.contains(wanted), "{text:?}: {e}");
    }
    std::fs::write(&p, [b"P5 2 1 100\n".as_slice(), &[50u8, 101]].concat()).unwrap();
    let e = read_raster(&p, BandSelection::Single)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("col 1, row 0") && e.contains("101") && e.contains("maxval 100"),
        "{e}"
    );
}

#[test]
fn truncated_tiff_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("full.tif");
    gray_tiff(&full, 200, 150);
    let bytes = std::fs::read(&full).unwrap();
    // The encoder writes the image data first and the directory last; cutting anywhere must fail
    // cleanly (no panic), naming the file.
    for cut in [4, 16, bytes.len() / 3, bytes.len() / 2, bytes.len() - 10] {
        let p = dir.path().join(format!("cut{cut}.tif"));
        std::fs::write(&p, &bytes[..cut]).unwrap();
        let e = read_raster(&p, BandSelection::Single)
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("cut{cut}.tif")), "{e}");
    }
    // Data cut after a valid directory: the directory is kept, a strip is lost.
    let p = dir.path().join("strip.tif");
    let mut enc = TiffEncoder::new(File::create(&p).unwrap()).unwrap();
    let mut d = enc.image_directory().unwrap();
    d.write_tag(Tag::ImageWidth, 100u32).unwrap();
    d.write_tag(Tag::ImageLength, 100u32).unwrap();
    d.write_tag(Tag::BitsPerSample, 8u16).unwrap();
    d.write_tag(Tag::SamplesPerPixel, 1u16).unwrap();
    d.write_tag(Tag::PhotometricInterpretation, 1u16).unwrap();
    d.write_tag(Tag::RowsPerStrip, 100u32).unwrap();
    d.write_tag(Tag::StripOffsets, 1_000_000u32).unwrap();
    d.write_tag(Tag::StripByteCounts, 10_000u32).unwrap();
    d.finish().unwrap();
    drop(enc);
    let e = read_raster(&p, BandSelection::Single)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("strip.tif") && e.contains("strip 0 of 1") && e.contains("truncated"),
        "{e}"
    );
}

#[test]
fn tiff_declaring_more_pixels_than_the_file_holds_fails_before_allocating() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("liar.tif");
    let mut enc = TiffEncoder::new(File::create(&p).unwrap()).unwrap();
    let mut d = enc.image_directory().unwrap();
    let off = d.write_data(&[0u8; 16][..]).unwrap() as u32;
    d.write_tag(Tag::ImageWidth, 1u32 << 20).unwrap();
    d.write_tag(Tag::ImageLength, 1u32 << 20).unwrap();
    d.write_tag(Tag::BitsPerSample, 8u16).unwrap();
    d.write_tag(Tag::SamplesPerPixel, 1u16).unwrap();
    d.write_tag(Tag::PhotometricInterpretation, 1u16).unwrap();
    d.write_tag(Tag::RowsPerStrip, 1u32 << 20).unwrap();
    d.write_tag(Tag::StripOffsets, off).unwrap();
    d.write_tag(Tag::StripByteCounts, 16u32).unwrap();
    d.finish().unwrap();
    drop(enc);
    let e = read_raster(&p, BandSelection::Single)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("liar.tif")
            && e.contains("1099511627776 bytes")
            && e.contains("the file has only"),
        "{e}"
    );
}

#[test]
fn unsupported_tiff_sample_type_is_explained() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("u32.tif");
    TiffEncoder::new(File::create(&p).unwrap())
        .unwrap()
        .write_image::<colortype::Gray32>(2, 2, &[1, 2, 3, 4])
        .unwrap();
    let e = read_raster(&p, BandSelection::Single)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("u32.tif") && e.contains("32 bits") && e.contains("8- or 16-bit unsigned"),
        "{e}"
    );
}

#[test]
fn unreadable_paths_and_non_images() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["missing.png", "missing.pgm", "missing.tif", "missing.bil"] {
        let p = dir.path().join(name);
        let e = read_raster(&p, BandSelection::Single).unwrap_err();
        assert!(matches!(e, Error::Io { .. }), "{name}: {e:?}");
        assert!(e.to_string().contains(name), "{e}");
    }
    let p = dir.path().join("text.tif");
    std::fs::write(&p, "this is not a tiff").unwrap();
    let e = read_raster(&p, BandSelection::Single)
        .unwrap_err()
        .to_string();
    assert!(e.contains("text.tif") && e.contains("TIFF"), "{e}");
    // A directory is not a file.
    let e = read_raster(dir.path().join("."), BandSelection::Single)
        .unwrap_err()
        .to_string();
    assert!(!e.is_empty());
}
