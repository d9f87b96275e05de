//! Bad ENVI input: each error names the file and the offending value, and nothing huge is
//! allocated before the declared size is checked against the data file.

use std::path::Path;

use mottle::Error;
use mottle::io::envi::{
    CubeWriter, DataType, EnviHeader, Interleave, read_envi_image, read_envi_raster, read_sli,
};
use mottle::io::raster::{BandSelection, read_raster};

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const GOOD: &str = "ENVI\nsamples = 2\nlines = 2\nbands = 1\ndata type = 4\ninterleave = bsq\n";

#[test]
fn missing_required_key_is_named_with_the_file() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "x.img", "12345678");
    let hdr = write(
        dir.path(),
        "x.hdr",
        "ENVI\nsamples = 2\nbands = 1\ndata type = 4\n",
    );
    let e = read_envi_image(&hdr).unwrap_err().to_string();
    assert!(
        e.contains("x.hdr") && e.contains("'lines'") && e.contains("missing"),
        "{e}"
    );
}

#[test]
fn unknown_data_type_names_line_and_value() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "x.img", "12345678");
    let hdr = write(
        dir.path(),
        "x.hdr",
        &GOOD.replace("data type = 4", "data type = 6"),
    );
    let e = read_envi_image(&hdr).unwrap_err();
    assert!(matches!(e, Error::Parse { line: Some(5), .. }), "{e:?}");
    let e = e.to_string();
    assert!(
        e.contains("x.hdr:5") && e.contains("data type = 6") && e.contains("1, 2, 4, 5 or 12"),
        "{e}"
    );
}

#[test]
fn header_claiming_a_terabyte_fails_fast_naming_both_sizes() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("huge.bil");
    std::fs::write(&data, [0u8; 16]).unwrap();
    write(
        dir.path(),
        "huge.hdr",
        "ENVI\nsamples = 1000000\nlines = 1000000\nbands = 1\ndata type = 4\ninterleave = bil\n",
    );
    // 10¹² f32 samples: allocating first would abort the test process; checking first reports.
    for r in [
        read_envi_image(&data).map(|_| ()),
        read_envi_raster(&data).map(|_| ()),
    ] {
        let e = r.unwrap_err().to_string();
        assert!(e.contains("huge.hdr") && e.contains("huge.bil"), "{e}");
        assert!(
            e.contains("4000000000000 bytes") && e.contains("has 16 bytes"),
            "{e}"
        );
    }
    // Products overflowing 64 bits are caught too.
    write(
        dir.path(),
        "huge.hdr",
        "ENVI\nsamples = 18446744073709551615\nlines = 3\nbands = 1\ndata type = 4\n",
    );
    let e = read_envi_image(&data).unwrap_err().to_string();
    assert!(e.contains("overflows"), "{e}");
}

#[test]
fn data_file_one_byte_short_or_long_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let hdr = write(
        dir.path(),
        "x.hdr",
        &GOOD.replace("bands = 1", "bands = 1\nheader offset = 4"),
    );
    for len in [19usize, 21] {
        std::fs::write(dir.path().join("x.img"), vec![0u8; len]).unwrap();
        let e = read_envi_image(&hdr).unwrap_err().to_string();
        assert!(
            e.contains("4-byte header offset = 20 bytes")
                && e.contains(&format!("has {len} bytes")),
            "{e}"
        );
    }
    std::fs::write(dir.path().join("x.img"), vec![0u8; 20]).unwrap();
    assert_eq!(read_envi_image(&hdr).unwrap().data, [0.0; 4]);
}

#[test]
fn zero_dimensions_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "z.img", "");
    let hdr = write(dir.path(), "z.hdr", &GOOD.replace("lines = 2", "lines = 0"));
    let e = read_envi_image(&hdr).unwrap_err().to_string();
    assert!(e.contains("z.hdr") && e.contains("0 lines"), "{e}");
}

#[test]
fn unreadable_and_unpaired_paths_say_what_was_tried() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.bil");
    let e = read_envi_image(&missing).unwrap_err();
    assert!(
        matches!(e, Error::Io { .. }) && e.to_string().contains("nope.bil"),
        "{e}"
    );

    // Data without a header: both conventional header names are listed.
    let data = write(dir.path(), "lonely.bsq", "1234");
    let e = read_envi_image(&data).unwrap_err().to_string();
    assert!(
        e.contains("lonely.hdr") && e.contains("lonely.bsq.hdr"),
        "{e}"
    );

    // Header without data: the candidates are listed.
    let hdr = write(dir.path(), "orphan.hdr", GOOD);
    let e = read_envi_image(&hdr).unwrap_err().to_string();
    assert!(
        e.contains("orphan.hdr") && e.contains("orphan.bil") && e.contains("orphan.img"),
        "{e}"
    );

    // A header that is not ENVI at all.
    write(dir.path(), "junk.img", "12345678");
    let hdr = write(dir.path(), "junk.hdr", "samples = 2\n");
    let e = read_envi_image(&hdr).unwrap_err().to_string();
    assert!(e.contains("junk.hdr:1") && e.contains("'ENVI'"), "{e}");
}

#[test]
fn a_header_named_after_the_data_file_is_found() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("cube.dat"), 7.5f32.to_le_bytes().repeat(4)).unwrap();
    write(dir.path(), "cube.dat.hdr", GOOD);
    assert_eq!(
        read_envi_image(&dir.path().join("cube.dat")).unwrap().data,
        [7.5; 4]
    );
    assert_eq!(
        read_envi_image(&dir.path().join("cube.dat.hdr"))
            .unwrap()
            .data,
        [7.5; 4]
    );
}

#[test]
fn multi_band_envi_where_one_band_is_required() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("three.bil");
    let mut w =
        CubeWriter::create(&p, EnviHeader::new(2, 1, 3, DataType::U8, Interleave::Bil)).unwrap();
    w.write_lines(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]).unwrap();
    w.finish().unwrap();
    let e = read_raster(&p, BandSelection::Single)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("three.bil") && e.contains("3 bands") && e.contains("choose one"),
        "{e}"
    );
    assert_eq!(
        read_raster(&p, BandSelection::One(3))
            .unwrap()
            .value(0, 1, 0),
        6.0
    );
}

#[test]
fn nan_in_a_float_map_names_the_pixel() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("n.bsq");
    let mut w =
        CubeWriter::create(&p, EnviHeader::new(2, 2, 1, DataType::F32, Interleave::Bsq)).unwrap();
    w.write_lines(&[0.0, 1.0, f32::NAN, 3.0]).unwrap();
    w.finish().unwrap();
    let e = read_envi_raster(&p).unwrap_err().to_string();
    assert!(
        e.contains("n.bsq") && e.contains("col 0, row 1") && e.contains("NaN"),
        "{e}"
    );
}

fn sli_header(extra: &str) -> String {
    format!(
        "ENVI\nsamples = 2\nlines = 1\nbands = 1\nfile type = ENVI Spectral Library\ndata type = 4\n\
         wavelength units = Micrometers\nwavelength = {{0.5, 0.6}}\n{extra}"
    )
}

#[test]
fn spectral_library_errors_name_the_header_and_value() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("l.sli");
    std::fs::write(&data, [0u8; 8]).unwrap();
    let cases: Vec<(String, &[&str])> = vec![
        (
            sli_header("")
                .replace("ENVI Spectral Library", "ENVI Standard")
                .replace("wavelength = {0.5, 0.6}\n", ""),
            &["file type = ENVI Standard", "Spectral Library"],
        ),
        (
            sli_header("").replace("bands = 1", "bands = 2"),
            &["'bands = 2'", "1 band"],
        ),
        (
            sli_header("").replace("data type = 4", "data type = 12"),
            &["'data type = 12'", "4 (f32) or 5 (f64)"],
        ),
        (
            sli_header("").replace("wavelength = {0.5, 0.6}\n", ""),
            &["no 'wavelength'"],
        ),
        (
            sli_header("")
                .replace("wavelength units = Micrometers\n", "")
                .replace("0.5, 0.6", "50, 500"),
            &["50 to 500", "declare the unit"],
        ),
        (
            sli_header("").replace("0.5, 0.6", "0.6, 0.5"),
            &["wavelength #2", "strictly increasing"],
        ),
        (
            sli_header("")
                .replace("samples = 2", "samples = 3")
                .replace("0.5, 0.6", "0.5, 0.6, 0.7"),
            &["= 12 bytes", "has 8 bytes"],
        ),
        (
            sli_header("spectra names = {a, b}\n"),
            &["'spectra names' has 2 names", "declares 1"],
        ),
        (
            sli_header("reflectance scale factor = 0\n"),
            &["reflectance scale factor = 0"],
        ),
    ];
    for (text, wanted) in cases {
        write(dir.path(), "l.hdr", &text);
        let e = read_sli(&data).unwrap_err().to_string();
        assert!(e.contains("l.hdr"), "no file name in: {e}");
        for w in wanted {
            assert!(e.contains(w), "'{w}' missing in: {e}");
        }
    }
    // A NaN in the data names the curve and the data file.
    write(dir.path(), "l.hdr", &sli_header("spectra names = {bad}\n"));
    std::fs::write(
        &data,
        [0.5f32, f32::NAN]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect::<Vec<u8>>(),
    )
    .unwrap();
    let e = read_sli(&data).unwrap_err().to_string();
    assert!(
        e.contains("l.sli") && e.contains("'bad'") && e.contains("0.6"),
        "{e}"
    );
}

#[test]
fn sli_writer_refuses_hdr_data_name_and_leaves_nothing() {
    use mottle::spectral::{CurveFamily, Wavelengths};
    let dir = tempfile::tempdir().unwrap();
    let fam = CurveFamily::new(
        Wavelengths::new(vec![0.5]).unwrap(),
        vec!["a".into()],
        vec![0.5],
    )
    .unwrap();
    let e = mottle::io::envi::write_sli(&dir.path().join("x.hdr"), &fam, None).unwrap_err();
    assert!(
        matches!(e, Error::Usage(_)) && e.to_string().contains("x.hdr"),
        "{e}"
    );
    let big = CurveFamily::new(
        Wavelengths::new(vec![0.5]).unwrap(),
        vec!["big".into()],
        vec![1e300],
    )
    .unwrap();
    let e = mottle::io::envi::write_sli(&dir.path().join("b.sli"), &big, None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("'big'") && e.contains("float32"), "{e}");
    let missing = dir.path().join("no/such/dir/x.sli");
    assert!(
        mottle::io::envi::write_sli(&missing, &fam, None)
            .unwrap_err()
            .to_string()
            .contains("does not exist")
    );
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
}
