//! ENVI headers: `EnviHeader::parse` on any text (the reader decodes bytes lossily, as here).
//! A header it accepts must survive the writer: `to_text` then `parse` succeeds and keeps the
//! layout and the spectral lists (names may have `,{}` replaced, so only their count is kept).
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use mottle::io::envi::EnviHeader;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let path = Path::new("fuzz.hdr");
    let Ok(h) = EnviHeader::parse(&text, path) else {
        return;
    };
    let _ = h.data_bytes();
    let _ = h.wavelengths_um();
    let back = EnviHeader::parse(&h.to_text(), path).expect("written header reads back");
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
});
