//! USGS splib07 ASCII: input = record text, a NUL byte, wavelength-file text (no NUL: the
//! wavelength file is the record itself). Both must be UTF-8, as the reader requires.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (record, wavelengths) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, data),
    };
    let (Ok(record), Ok(wavelengths)) = (std::str::from_utf8(record), std::str::from_utf8(wavelengths))
    else {
        return;
    };
    let _ = mottle::io::curves::usgs::parse_usgs(
        record,
        Path::new("fuzz_record.txt"),
        wavelengths,
        Path::new("fuzz_Wavelengths.txt"),
    );
});
