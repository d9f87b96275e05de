//! ENVI images: input = header text, a NUL byte, data bytes; written as `fuzz.hdr` + `fuzz.img`
//! in a temporary folder, then read both ways. When both readers accept the file they must agree
//! on every value (`read_envi_image` gives BIP f32, `read_envi_raster` band-sequential native
//! samples; the raster reader alone refuses non-finite floats).
#![no_main]

use libfuzzer_sys::fuzz_target;
use mottle::io::envi::{read_envi_image, read_envi_raster};

mod pair;

fuzz_target!(|data: &[u8]| {
    let (hdr, img) = pair::write_pair(data, "img");
    let image = read_envi_image(&hdr);
    let raster = read_envi_raster(&img);
    if let (Ok(image), Ok(raster)) = (image, raster) {
        let h = &image.header;
        assert_eq!(
            (raster.width(), raster.height(), raster.bands()),
            (h.samples, h.lines, h.bands)
        );
        for l in 0..h.lines {
            for x in 0..h.samples {
                for (k, &v) in image.pixel(l, x).iter().enumerate() {
                    assert_eq!(raster.value(k, x, l) as f32, v, "line {l} sample {x} band {k}");
                }
            }
        }
    }
});
