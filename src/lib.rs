//! # mottle
//!
//! Spatially varying spectral properties for synthetic remote-sensing scenes. The modules follow
//! the pipeline (`docs/theory.md` states the mathematics, with numbered equations) and form
//! layers that only point down: a module imports from the modules listed before it, never from
//! one after it (`tests/it/layers.rs` checks every `crate::` path in `src/`). Lowest first:
//!
//! 1. [`error`] — the one error type;
//! 2. [`spectral`] — wavelength grids and curve families (docs/theory.md §1);
//! 3. [`io`] — curve files, ENVI cubes and libraries, map rasters (docs/formats-*.md);
//! 4. [`stats`] — expanding a few measured curves into a family (docs/theory.md §2) and its
//!    quality (§7);
//! 5. [`select`] — choosing one curve per pixel from a texture image (docs/theory.md §3);
//! 6. [`geometry`] — meshes (OBJ, plane, heightfield), transforms, the scene's world-space
//!    triangles and their bounds, [`MaterialId`](geometry::MaterialId);
//! 7. [`trace`] — the BVH, ray queries and the one hit record ([`trace::Hit`]) everything above
//!    reads;
//! 8. [`project`] — turning a ray hit into a texel (docs/theory.md §4);
//! 9. [`maps`] — material, texture, mixture and curve maps (docs/theory.md §5);
//! 10. [`scene`] — the scene file and its loading into geometry, tracer, materials and maps;
//! 11. [`import`] — other simulators' inputs (DIRSIG) turned into scene files;
//! 12. [`render`] — the hyperspectral cube and its companions;
//! 13. [`plot`] — figures of curve families (PNG);
//! 14. [`view`] — a local web page to look at a rendered folder (`mottle view`).
//!
//! The command line (`src/cli/`, the binary) sits on top and uses the library only through
//! `mottle::`.

pub mod error;
pub mod geometry;
pub mod import;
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
