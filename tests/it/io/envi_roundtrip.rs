//! Round trips: `CubeWriter` (BSQ/BIL/BIP × data types 1, 2, 4, 5, 12) → the readers give back
//! every value exactly, for random shapes; SLI write → read is the identity (names, wavelengths,
//! values to f32 precision), on random and on real spectra.

use std::path::Path;

use mottle::io::curves::{ReadOptions, read_curves};
use mottle::io::envi::{
    CubeWriter, DataType, EnviHeader, EnviLineReader, Interleave, read_envi_image,
    read_envi_raster, read_sli, write_sli,
};
use mottle::io::raster::Samples;
use mottle::spectral::{CurveFamily, Wavelengths};
use proptest::prelude::*;

const TYPES: [DataType; 5] = [
    DataType::U8,
    DataType::I16,
    DataType::F32,
    DataType::F64,
    DataType::U16,
];
const INTERLEAVES: [Interleave; 3] = [Interleave::Bsq, Interleave::Bil, Interleave::Bip];

/// A value representable exactly in `dt`, drawn from a raw 32-bit word.
fn value_for(dt: DataType, word: u32) -> f32 {
    match dt {
        DataType::U8 => (word % 256) as f32,
        DataType::I16 => (word % 65536) as f32 - 32768.0,
        DataType::U16 => (word % 65536) as f32,
        // Any finite f32, including subnormals and negative zero's neighbours.
        DataType::F32 | DataType::F64 => {
            let v = f32::from_bits(word);
            if v.is_finite() {
                v
            } else {
                (word >> 9) as f32 * 1e-3
            }
        }
    }
}

fn write_cube(path: &Path, h: EnviHeader, bip: &[f32], block_lines: &[usize]) {
    let per_line = h.samples * h.bands;
    let lines = h.lines;
    let mut w = CubeWriter::create(path, h).unwrap();
    let mut done = 0;
    let mut k = 0;
    while done < lines {
        let n = block_lines[k % block_lines.len()].clamp(1, lines - done);
        w.write_lines(&bip[done * per_line..(done + n) * per_line])
            .unwrap();
        done += n;
        k += 1;
    }
    w.finish().unwrap();
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn cube_writer_then_reader_is_exact(
        s in 1usize..7, l in 1usize..7, b in 1usize..6,
        ti in 0usize..5, ii in 0usize..3,
        words in proptest::collection::vec(any::<u32>(), 6 * 6 * 5),
        blocks in proptest::collection::vec(1usize..4, 1..4),
        read_block in 1usize..4,
    ) {
        let (dt, il) = (TYPES[ti], INTERLEAVES[ii]);
        let bip: Vec<f32> = words[..s * l * b].iter().map(|&w| value_for(dt, w)).collect();
        let dir = tempfile::tempdir().unwrap();
        let data = dir.path().join(format!("c.{}", il.name()));
        write_cube(&data, EnviHeader::new(s, l, b, dt, il), &bip, &blocks);

        // Whole image, from the data path and from the header path.
        let img = read_envi_image(&data).unwrap();
        prop_assert_eq!((img.header.samples, img.header.lines, img.header.bands), (s, l, b));
        prop_assert_eq!(img.header.data_type, dt);
        prop_assert_eq!(img.header.interleave, il);
        let same_bits = |a: &[f32], c: &[f32]| a.iter().zip(c).all(|(x, y)| x.to_bits() == y.to_bits());
        prop_assert!(same_bits(&img.data, &bip), "image values differ");
        let via_hdr = read_envi_image(&dir.path().join("c.hdr")).unwrap();
        prop_assert!(same_bits(&via_hdr.data, &bip));

        // Streaming, a few lines at a time.
        let mut r = EnviLineReader::open(&data).unwrap();
        let mut streamed = Vec::new();
        let mut buf = vec![0f32; read_block * s * b];
        loop {
            let n = r.read_lines(&mut buf).unwrap();
            if n == 0 { break; }
            streamed.extend_from_slice(&buf[..n * s * b]);
        }
        prop_assert!(same_bits(&streamed, &bip), "streamed values differ");
        prop_assert_eq!(r.lines_read(), l);

        // As a raster: native type, band-sequential.
        let raster = read_envi_raster(&data).unwrap();
        prop_assert_eq!((raster.width(), raster.height(), raster.bands()), (s, l, b));
        for line in 0..l {
            for x in 0..s {
                for k in 0..b {
                    let want = bip[(line * s + x) * b + k];
                    prop_assert_eq!(raster.value(k, x, line), want as f64);
                }
            }
        }
        let native_ok = matches!(
            (dt, raster.samples()),
            (DataType::U8, Samples::U8(_)) | (DataType::U16, Samples::U16(_))
                | (DataType::I16 | DataType::F32 | DataType::F64, Samples::F32(_))
        );
        prop_assert!(native_ok, "{:?} read as {:?}", dt, raster.bit_depth());
    }

    #[test]
    fn sli_write_then_read_is_identity(
        n in 1usize..6, bands in 1usize..40,
        start in 0.3f64..1.0, steps in proptest::collection::vec(1e-4f64..0.05, 40),
        vals in proptest::collection::vec(0.0f64..1.0, 6 * 40),
    ) {
        let mut wl = vec![start];
        for st in &steps[..bands - 1] { wl.push(wl.last().unwrap() + st); }
        let names: Vec<String> = (0..n).map(|i| format!("curve {i} (field #{i})")).collect();
        let fam = CurveFamily::new(Wavelengths::new(wl.clone()).unwrap(), names.clone(), vals[..n * bands].to_vec()).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("lib.sli");
        write_sli(&p, &fam, Some("proptest")).unwrap();
        let back = read_sli(&p).unwrap();
        prop_assert_eq!(back.names(), &names[..]);
        // Wavelengths are written in shortest round-trip form: exact.
        prop_assert_eq!(back.wavelengths().as_slice(), &wl[..]);
        for (a, c) in back.values().iter().zip(fam.values()) {
            prop_assert_eq!(*a, (*c as f32) as f64);
        }
    }
}

#[test]
fn real_asphalt_spectra_survive_an_sli_round_trip() {
    let csv = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/spectra/earthlib/built_asphalt.csv");
    let fam = read_curves(&csv, &ReadOptions::default()).unwrap().family;
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("asphalt.sli");
    write_sli(&p, &fam, Some("earthlib built_asphalt")).unwrap();
    // No temporary files are left behind; exactly the data and its header.
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["asphalt.hdr", "asphalt.sli"]);
    assert_eq!(
        std::fs::metadata(&p).unwrap().len() as usize,
        fam.n_curves() * fam.n_bands() * 4
    );
    // Read through the generic curve reader (dispatch by extension).
    let back = read_curves(&p, &ReadOptions::default()).unwrap().family;
    assert_eq!(back.names(), fam.names());
    assert_eq!(back.wavelengths(), fam.wavelengths());
    let worst = back
        .values()
        .iter()
        .zip(fam.values())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    // f32 keeps 24 bits: relative error ≤ 2⁻²⁴ of values ≤ 1.
    assert!(worst <= 6e-8, "worst difference {worst}");
}

/// A library written by another tool: f64 big endian, nanometres, `name.sli.hdr`, no names.
#[test]
fn foreign_sli_f64_big_endian_nm_with_sli_hdr() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("lib.sli");
    std::fs::write(
        dir.path().join("lib.sli.hdr"),
        "ENVI\ndescription = {from elsewhere}\nsamples = 3\nlines = 2\nbands = 1\nheader offset = 0\n\
         file type = ENVI Spectral Library\ndata type = 5\ninterleave = bsq\nbyte order = 1\n\
         wavelength units = Nanometers\nwavelength = {400, 500.5, 600}\n",
    )
    .unwrap();
    let vals = [0.1f64, 0.2, 0.3, 0.123456789012345, 0.5, 0.6];
    std::fs::write(
        &data,
        vals.iter()
            .flat_map(|v| v.to_be_bytes())
            .collect::<Vec<u8>>(),
    )
    .unwrap();
    let f = read_sli(&data).unwrap();
    // nm → µm goes through spectral's ×1e-3 factor, so allow its last-bit rounding.
    for (a, b) in f.wavelengths().as_slice().iter().zip([0.4, 0.5005, 0.6]) {
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }
    assert_eq!(f.names(), ["spectrum 1", "spectrum 2"]);
    // f64 stays f64.
    assert_eq!(f.values(), &vals);
}

/// Without `wavelength units`, values all > 100 are nm (docs/theory.md §1); a scale factor divides.
#[test]
fn sli_unit_rule_and_reflectance_scale_factor() {
    let dir = tempfile::tempdir().unwrap();
    let data = dir.path().join("s.sli");
    std::fs::write(
        dir.path().join("s.hdr"),
        "ENVI\nsamples = 2\nlines = 1\nbands = 1\nfile type = ENVI Spectral Library\ndata type = 4\n\
         reflectance scale factor = 10000\nwavelength = {450, 550}\nspectra names = {grass}\n",
    )
    .unwrap();
    std::fs::write(
        &data,
        [2500f32, 5000.0]
            .iter()
            .flat_map(|v| v.to_le_bytes())
            .collect::<Vec<u8>>(),
    )
    .unwrap();
    let f = read_sli(&data).unwrap();
    assert_eq!(f.wavelengths().as_slice(), &[0.45, 0.55]);
    assert_eq!(f.curve(0), &[0.25, 0.5]);
    assert_eq!(f.names(), ["grass"]);
}

/// Percent libraries are refused by the curve reader unless scaled (docs/theory.md §1).
#[test]
fn percent_sli_needs_scale() {
    let wl = Wavelengths::new(vec![0.5, 0.6]).unwrap();
    let fam = CurveFamily::new(wl, vec!["p".into()], vec![40.0, 60.0]).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("pct.sli");
    write_sli(&p, &fam, None).unwrap();
    let e = read_curves(&p, &ReadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("pct.sli") && e.contains("percent"), "{e}");
    let ok = read_curves(
        &p,
        &ReadOptions {
            scale: Some(0.01),
            ..Default::default()
        },
    )
    .unwrap()
    .family;
    assert!((ok.curve(0)[1] - 0.6).abs() < 1e-7);
}

/// The header keeps the spectral metadata a cube carries (read back with the image).
#[test]
fn image_header_metadata_survives() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("m.bil");
    let mut h = EnviHeader::new(2, 1, 3, DataType::F32, Interleave::Bil);
    h.wavelength_units = Some(mottle::spectral::WavelengthUnit::Micrometers);
    h.wavelength = Some(vec![0.45, 0.55, 0.65]);
    h.fwhm = Some(vec![0.01, 0.02, 0.03]);
    h.band_names = Some(vec!["blue".into(), "green".into(), "red".into()]);
    let mut w = CubeWriter::create(&p, h.clone()).unwrap();
    w.write_lines(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]).unwrap();
    w.finish().unwrap();
    let img = read_envi_image(&p).unwrap();
    assert_eq!(img.header, h);
    assert_eq!(img.pixel(0, 1), &[4.0, 5.0, 6.0]);
    assert_eq!(
        img.header.wavelengths_um().unwrap().unwrap(),
        vec![0.45, 0.55, 0.65]
    );
}
