//! Rendering a scene into hyperspectral cubes and the companion outputs (`mottle render`).
//!
//! Read in this order:
//!
//! 1. [`ShadingMaterials`] — every material's family (expanded, on the sensor bands, as the
//!    scene loaded it) as `f32` curves to sum, and the scene's loaded property maps;
//! 2. [`Surfaces`] — what a ray sees: the closest surface that is not a hole, its map
//!    evaluation, and whether the sun reaches it;
//! 3. [`PixelShader`] — one pixel: the mean of its rays' weighted curves, the sunlit version,
//!    the centre ray's labels;
//! 4. [`Outputs`] — the files, streamed strip by strip; [`material_png`] and [`preview`] for
//!    the two pictures;
//! 5. [`render_scene`] — the whole render and its [`RenderReport`]; [`StopFlag`] stops it
//!    cleanly (the CLI sets it from SIGINT/SIGTERM);
//! 6. [`Window`] and [`render_window`] — a part of the image, into files or into memory
//!    ([`RenderArrays`]); both are [`PixelSink`]s of [`shade_window`]; [`mosaic`] puts the
//!    files of window renders together.
//!
//! User documentation: `docs/render.md`.

pub mod material_png;
mod materials;
mod mosaic;
mod outputs;
mod pixel;
pub mod preview;
mod renderer;
mod report;
mod stop;
mod surface;
mod window;

pub use materials::{MAX_CURVES, ShadingMaterial, ShadingMaterials};
pub use mosaic::{MOSAIC_CUBES, MosaicReport, mosaic};
pub use outputs::{
    ALL_OUTPUTS, CURVE_INDEX, LEGEND, MASK, MATERIAL_PNG, Outputs, PREVIEW, REFLECTANCE, REPORT,
    SHADED, Tally,
};
pub use pixel::{NO_CURVE, PixelLayout, PixelScratch, PixelShader};
pub use renderer::{
    RenderOptions, check_output_dir, prepare_output_dir, refuse_existing, remove_stale_temps,
    render_scene,
};
pub use report::{MaterialSummary, PixelSummary, RaySummary, RenderReport, SunSummary, Timings};
pub use stop::{CommitState, StopFlag, signal_name};
pub use surface::{SurfaceHit, Surfaces};
pub use window::{
    PixelSink, RenderArrays, Window, render_window, render_window_prepared, shade_window,
};
