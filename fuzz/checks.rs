//! What every fuzz target checks, one function per target, shared by the fuzz targets
//! (`fuzz_targets/*.rs`) and the main crate's `tests/fuzz_regressions.rs`, which replays the
//! crashers found and the committed corpora through the very same code on every `cargo test`.
//!
//! Each function feeds one input to a parser's byte-level entry point and panics only when mottle
//! misbehaves: a panic inside mottle, or a broken invariant asserted here. It returns the error
//! message when the input is refused (`None` when it is accepted or not applicable, e.g. not
//! UTF-8 for a text format whose reader refuses that before parsing).
//!
//! Two-file formats take one input split at its first NUL byte: ENVI `header NUL data`, USGS
//! `record NUL wavelengths` (without a NUL the record is its own wavelength file).

// Each fuzz target uses one function of this file.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use mottle::io::curves::csv::parse_csv;
use mottle::io::curves::ems::{format_ems, parse_ems};
use mottle::io::curves::usgs::parse_usgs;
use mottle::io::envi::{EnviHeader, read_envi_image, read_envi_raster, read_sli};
use mottle::io::raster::{pgm, png, tiff};

fn message<T>(r: mottle::Result<T>) -> Option<String> {
    r.err().map(|e| e.to_string())
}

fn split_at_nul(data: &[u8]) -> Option<(&[u8], &[u8])> {
    data.iter()
        .position(|&b| b == 0)
        .map(|i| (&data[..i], &data[i + 1..]))
}

/// CSV curve files, then the percent check every reader applies.
pub fn curves_csv(data: &[u8]) -> Option<String> {
    let text = std::str::from_utf8(data).ok()?;
    let file = match parse_csv(text, Path::new("fuzz.csv")) {
        Ok(f) => f,
        Err(e) => return Some(e.to_string()),
    };
    message(file.family.apply_scale(None, "fuzz.csv"))
}

/// USGS splib07 ASCII: `record NUL wavelengths`.
pub fn curves_usgs(data: &[u8]) -> Option<String> {
    let (record, wavelengths) = split_at_nul(data).unwrap_or((data, data));
    let record = std::str::from_utf8(record).ok()?;
    let wavelengths = std::str::from_utf8(wavelengths).ok()?;
    message(parse_usgs(
        record,
        Path::new("fuzz_record.txt"),
        wavelengths,
        Path::new("fuzz_Wavelengths.txt"),
    ))
}

/// DIRSIG `.ems`. A family read must survive the writer bit for bit: `format_ems` then
/// `parse_ems` gives the same grid and values (the exact-decimal promise of `ems.rs`).
pub fn curves_ems(data: &[u8]) -> Option<String> {
    let text = std::str::from_utf8(data).ok()?;
    let path = Path::new("fuzz.ems");
    let file = match parse_ems(text, path) {
        Ok(f) => f,
        Err(e) => return Some(e.to_string()),
    };
    let back = parse_ems(&format_ems(&file.family), path).expect("a written .ems reads back");
    assert_eq!(back.family.wavelengths(), file.family.wavelengths());
    for (a, b) in back.family.values().iter().zip(file.family.values()) {
        assert!(
            a.to_bits() == b.to_bits() || (*a == 0.0 && *b == 0.0),
            "{b} came back as {a}"
        );
    }
    None
}

/// ENVI headers (decoded lossily, as `EnviHeader::read` does). A header accepted must survive the
/// writer: `to_text` then `parse` keeps the layout and the spectral lists (names may have `,{}`
/// replaced, so only their count is compared).
pub fn envi_header(data: &[u8]) -> Option<String> {
    let text = String::from_utf8_lossy(data);
    let path = Path::new("fuzz.hdr");
    let h = match EnviHeader::parse(&text, path) {
        Ok(h) => h,
        Err(e) => return Some(e.to_string()),
    };
    let _ = h.data_bytes();
    let _ = h.wavelengths_um();
    let back = EnviHeader::parse(&h.to_text(), path).expect("a written header reads back");
    assert_eq!(
        (back.samples, back.lines, back.bands, back.header_offset),
        (h.samples, h.lines, h.bands, h.header_offset)
    );
    assert_eq!(
        (back.data_type, back.interleave, back.byte_order),
        (h.data_type, h.interleave, h.byte_order)
    );
    assert_eq!(back.file_type, h.file_type);
    assert_eq!(back.wavelength_units, h.wavelength_units);
    assert_eq!(back.wavelength, h.wavelength);
    assert_eq!(back.fwhm, h.fwhm);
    let count = |v: &Option<Vec<String>>| v.as_ref().map(Vec::len);
    assert_eq!(count(&back.band_names), count(&h.band_names));
    assert_eq!(count(&back.spectra_names), count(&h.spectra_names));
    None
}

/// Write `header NUL data` as `fuzz.hdr` + `fuzz.<ext>` in one temporary folder per process (in
/// /dev/shm when there is one); the ENVI readers take paths. Returns (header, data) paths.
pub fn write_envi_pair(data: &[u8], ext: &str) -> (PathBuf, PathBuf) {
    static DIR: OnceLock<tempfile::TempDir> = OnceLock::new();
    let dir = DIR.get_or_init(|| {
        let shm = Path::new("/dev/shm");
        if shm.is_dir() {
            tempfile::tempdir_in(shm)
        } else {
            tempfile::tempdir()
        }
        .expect("temporary folder")
    });
    let (header, body) = split_at_nul(data).unwrap_or((data, &[]));
    let hdr = dir.path().join("fuzz.hdr");
    let dat = dir.path().join(format!("fuzz.{ext}"));
    std::fs::write(&hdr, header).expect("write header");
    std::fs::write(&dat, body).expect("write data");
    (hdr, dat)
}

/// ENVI spectral libraries: `header NUL data` → `read_sli`.
pub fn envi_sli(data: &[u8]) -> Option<String> {
    let (_, sli) = write_envi_pair(data, "sli");
    message(read_sli(&sli))
}

/// ENVI images: `header NUL data`, read both ways. When both readers accept the file they agree
/// on every value (`read_envi_image`: BIP f32; `read_envi_raster`: band-sequential native
/// samples, which alone refuses non-finite floats).
pub fn envi_image(data: &[u8]) -> Option<String> {
    let (hdr, img) = write_envi_pair(data, "img");
    let image = read_envi_image(&hdr);
    let raster = read_envi_raster(&img);
    match (image, raster) {
        (Ok(image), Ok(raster)) => {
            let h = &image.header;
            assert_eq!(
                (raster.width(), raster.height(), raster.bands()),
                (h.samples, h.lines, h.bands)
            );
            for l in 0..h.lines {
                for x in 0..h.samples {
                    for (k, &v) in image.pixel(l, x).iter().enumerate() {
                        let r = raster.value(k, x, l) as f32;
                        assert_eq!(r, v, "line {l} sample {x} band {k}");
                    }
                }
            }
            None
        }
        (Err(e), _) | (_, Err(e)) => Some(e.to_string()),
    }
}

/// PGM rasters.
pub fn raster_pgm(data: &[u8]) -> Option<String> {
    message(pgm::parse_pgm(data, Path::new("fuzz.pgm")))
}

/// PNG rasters.
pub fn raster_png(data: &[u8]) -> Option<String> {
    message(png::parse_png(data, Path::new("fuzz.png")))
}

/// TIFF rasters.
pub fn raster_tiff(data: &[u8]) -> Option<String> {
    message(tiff::parse_tiff(data, Path::new("fuzz.tif")))
}
