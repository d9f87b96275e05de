//! The font used for plot text: a subset of DejaVu Sans (see `assets/fonts/LICENSE-DejaVu.txt`)
//! compiled into the binary and registered with plotters' `ab_glyph` backend as `sans-serif`.
//! plotters' default `ttf` backend would need fontconfig and freetype on every machine instead.

use std::sync::OnceLock;

use crate::error::{Error, Result};

/// The TrueType file (≈ 20 kB: printable ASCII, ° ± ² µ · × λ μ σ Σ – — − …).
pub static DEJAVU_SANS_SUBSET: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-subset.ttf");

/// Register the bundled font as plotters' `sans-serif` family (once per process).
pub fn ensure_registered() -> Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(
            "sans-serif",
            plotters::style::FontStyle::Normal,
            DEJAVU_SANS_SUBSET,
        )
        .is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(Error::invalid("the bundled plot font could not be loaded"))
    }
}
