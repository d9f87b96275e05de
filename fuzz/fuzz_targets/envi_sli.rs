//! ENVI spectral libraries: input = header text, a NUL byte, data bytes; written as `fuzz.hdr` +
//! `fuzz.sli` in a temporary folder (the reader takes paths: it locates the pair and checks the
//! data file's size before reading it), then `read_sli`.
#![no_main]

use libfuzzer_sys::fuzz_target;

mod pair;

fuzz_target!(|data: &[u8]| {
    let (_hdr, sli) = pair::write_pair(data, "sli");
    let _ = mottle::io::envi::read_sli(&sli);
});
