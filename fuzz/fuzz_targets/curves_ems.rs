//! DIRSIG `.ems` files (both layouts): `parse_ems` on any UTF-8 text. A family it returns must
//! survive the writer: `format_ems` then `parse_ems` gives the same values bit for bit (the
//! exact-decimal promise of the module docs).
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;
use mottle::io::curves::ems::{format_ems, parse_ems};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new("fuzz.ems");
    if let Ok(file) = parse_ems(text, path) {
        let back = parse_ems(&format_ems(&file.family), path).expect("written .ems reads back");
        assert_eq!(back.family.wavelengths(), file.family.wavelengths());
        let same = back
            .family
            .values()
            .iter()
            .zip(file.family.values())
            .all(|(a, b)| a.to_bits() == b.to_bits() || (*a == 0.0 && *b == 0.0));
        assert!(same, "values changed through format_ems");
    }
});
