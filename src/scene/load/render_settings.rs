//! `[render]`: rays per pixel, seed, worker threads and the no-data value.

use super::Loader;
use crate::error::Result;
use crate::scene::SceneFile;
use crate::scene::config::{CameraKind, HeightfieldMode};
use crate::trace::HeightfieldTracing;

/// The most worker threads `[render] threads` may ask for (the loader starts them to build the
/// BVH, so a claim of millions would exhaust the process before any render).
const MAX_THREADS: usize = 1024;

impl Loader<'_> {
    pub(super) fn render(&self, file: &SceneFile) -> Result<RenderSettings> {
        let c = file
            .render
            .as_ref()
            .map(|r| r.get_ref().clone())
            .unwrap_or_default();
        if c.threads > MAX_THREADS {
            return Err(self.src.error_at(
                file.render.as_ref().map_or(0..0, |r| r.span()),
                format!(
                    "[render] threads = {}: expected 0 (one per core) to {MAX_THREADS}",
                    c.threads
                ),
            ));
        }
        Ok(RenderSettings {
            rays_per_pixel: c.rays_per_pixel,
            seed: c.seed,
            threads: c.threads,
            nodata: c.nodata,
            heightfields: match c.heightfields {
                // An orthographic camera's rays (its centre rays too) and the shadow rays all
                // go on parallel-ray grids: no ray of the render reaches the BVH, so the
                // heightfields' triangles need not be sorted into it (the grid builds in a
                // tenth of the time and a hundredth of the memory, and answers any other query
                // with the same hits).
                HeightfieldMode::Auto
                    if c.parallel_rays
                        && file.camera.get_ref().kind == CameraKind::Orthographic =>
                {
                    HeightfieldTracing::Grid
                }
                HeightfieldMode::Auto | HeightfieldMode::Triangles => HeightfieldTracing::Triangles,
                HeightfieldMode::Grid => HeightfieldTracing::Grid,
            },
            parallel_grids: c.parallel_rays,
        })
    }
}

/// `[render]` after loading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderSettings {
    pub rays_per_pixel: u32,
    pub seed: u64,
    /// Worker threads, 0 = one per core.
    pub threads: usize,
    pub nodata: f64,
    /// How the tracer intersects heightfields (`[render] heightfields`).
    pub heightfields: HeightfieldTracing,
    /// Whether parallel ray families get their own grids (`[render] parallel_rays`).
    pub parallel_grids: bool,
}
