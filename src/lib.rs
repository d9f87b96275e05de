//! # mottle
//!
//! Spatially varying spectral properties for synthetic remote-sensing scenes. The modules follow
//! the pipeline (see `SPEC.md` in the shared folder for the mathematics):
//!
//! 1. [`spectral`] — wavelength grids and curve families (SPEC §1);
//! 2. [`io`] — curve files, ENVI cubes and libraries, map rasters (SPEC §7);
//! 3. [`stats`] — expanding a few measured curves into a family (SPEC §2) and its quality (§6);
//! 4. [`select`] — choosing one curve per pixel from a texture image (SPEC §3);
//! 5. [`project`] — turning a ray hit into a texel (SPEC §4);
//! 6. [`maps`] — material, texture, mixture and curve maps (SPEC §5);
//! 7. [`scene`] and [`trace`] — the scene file, geometry and ray tracing;
//! 8. [`render`] — the hyperspectral cube and its companions;
//! 9. [`plot`] — figures of curve families (PNG);
//! 10. [`view`] — a local web page to look at a rendered folder (`mottle view`).

pub mod error;
pub mod io;
pub mod maps;
pub mod plot;
pub mod project;
pub mod render;
pub mod scene;
pub mod select;
pub mod spectral;
pub mod stats;
pub mod trace;
pub mod view;

pub use error::{Error, Result};
