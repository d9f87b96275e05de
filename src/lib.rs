//! # mottle
//!
//! Spatially varying spectral properties for synthetic remote-sensing scenes. The modules follow
//! the pipeline (`docs/theory.md` states the mathematics, with numbered equations):
//!
//! 1. [`spectral`] — wavelength grids and curve families (docs/theory.md §1);
//! 2. [`io`] — curve files, ENVI cubes and libraries, map rasters (docs/formats-*.md);
//! 3. [`stats`] — expanding a few measured curves into a family (docs/theory.md §2) and its
//!    quality (§7);
//! 4. [`select`] — choosing one curve per pixel from a texture image (docs/theory.md §3);
//! 5. [`project`] — turning a ray hit into a texel (docs/theory.md §4);
//! 6. [`maps`] — material, texture, mixture and curve maps (docs/theory.md §5);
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
