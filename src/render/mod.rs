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
//! 4. [`Outputs`] — the files, streamed strip by strip: every [`Product`] of the table
//!    [`PRODUCTS`] (one file each under `products/`); [`material_png`] and [`preview`] for the
//!    two pictures;
//! 5. [`render_scene`] — the whole render and its [`RenderReport`]; [`StopFlag`] stops it
//!    cleanly (the CLI sets it from SIGINT/SIGTERM);
//! 6. [`Window`] and [`render_window`] — a part of the image, into files or into memory
//!    ([`RenderArrays`]); both are [`PixelSink`]s of [`shade_window`]; [`mosaic`] puts the
//!    files of window renders together.
//!
//! User documentation: `docs/render.md`.

mod curve_sums;
pub mod material_png;
mod materials;
mod mosaic;
mod noise;
pub mod normals;
mod outputs;
mod pixel;
pub mod preview;
mod product;
mod products;
mod psf;
mod renderer;
mod report;
mod stop;
mod surface;
mod window;

pub use materials::{ShadingMaterial, ShadingMaterials};
pub use mosaic::{MosaicReport, mosaic};
pub use noise::SensorNoise;
pub use outputs::{Outputs, Tally};
pub use pixel::{NO_CURVE, Pixel, PixelLabels, PixelLayout, PixelMut, PixelScratch, PixelShader};
pub use product::{Commit, OutputFile, OutputSpec, Product, ProductKind, Strip};
pub use products::{
    ABUNDANCE, CURVE_INDEX, DN_NODATA, LEGEND, MASK, MATERIAL_PNG, NONE_BAND, OBJECT_ID, OBJECTS,
    ObjectEntry, PREVIEW, PRODUCTS, RADIANCE, RADIANCE_IDEAL, RADIANCE_UNITS, REFLECTANCE,
    REFLECTANCE_IDEAL, REPORT, SHADED, SHADED_IDEAL, SHADOW, TEMPERATURE, all_outputs,
    data_file_name, envi_data_files, product_names, products_help, wanted_products,
};
pub use psf::PsfStream;
pub use renderer::{
    RenderOptions, check_output_dir, prepare_output_dir, refuse_existing, remove_stale_temps,
    render_scene,
};
pub use report::{
    MaterialSummary, PixelSummary, RadiometrySummary, RaySummary, RenderReport, SunSummary, Timings,
};
pub use stop::{CommitState, StopFlag, signal_name};
pub use surface::{SurfaceHit, Surfaces};
pub use window::{
    PixelSink, RenderArrays, Window, render_window, render_window_prepared, shade_window,
};
