//! Rendering a window of the image — a rectangle `(col, row, width, height)` of the camera's
//! pixels — and where its strips of pixel records go ([`PixelSink`]): the output files
//! ([`Outputs`](super::Outputs)) or arrays in memory ([`RenderArrays`]).
//!
//! A pixel depends on (seed, pixel, sample) only, so a window's pixels are exactly the same part
//! of the full image: windows rendered in any order, in any process, put together give the full
//! render bit for bit. That is what tiled renders (`mottle render --window`, the Python
//! package's Dask tiles) rest on.

use super::materials::ShadingMaterials;
use super::pixel::{PixelLayout, PixelScratch, PixelShader};
use super::stop::StopFlag;
use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::trace::{StripTimes, TileOrder, render_strips, thread_pool};

/// A rectangle of the image, in pixels: columns `col..col + width`, rows `row..row + height`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Window {
    pub col: u32,
    pub row: u32,
    pub width: u32,
    pub height: u32,
}

impl Window {
    /// The whole `width` × `height` image.
    pub fn full(width: u32, height: u32) -> Window {
        Window {
            col: 0,
            row: 0,
            width,
            height,
        }
    }

    /// Parse `COL,ROW,WIDTH,HEIGHT` (the CLI's `--window`).
    pub fn parse(text: &str) -> Result<Window> {
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        let numbers: Option<Vec<u32>> = parts.iter().map(|p| p.parse().ok()).collect();
        match numbers.as_deref() {
            Some(&[col, row, width, height]) => Ok(Window {
                col,
                row,
                width,
                height,
            }),
            _ => Err(Error::usage(format!(
                "window '{text}': expected COL,ROW,WIDTH,HEIGHT as four whole numbers ≥ 0, such as 0,0,256,256"
            ))),
        }
    }

    /// This window if it is not empty and lies inside a `width` × `height` image.
    pub fn inside(self, width: u32, height: u32) -> Result<Window> {
        let shown = format!(
            "window {},{},{},{} (col,row,width,height)",
            self.col, self.row, self.width, self.height
        );
        if self.width == 0 || self.height == 0 {
            return Err(Error::usage(format!(
                "{shown} is empty: expected a width and height of at least 1"
            )));
        }
        let right = self.col as u64 + self.width as u64;
        let bottom = self.row as u64 + self.height as u64;
        if right > width as u64 || bottom > height as u64 {
            return Err(Error::usage(format!(
                "{shown} reaches column {right} and row {bottom}, outside the {width}×{height} image: expected col + width ≤ {width} and row + height ≤ {height}"
            )));
        }
        Ok(self)
    }

    /// Number of pixels.
    pub fn pixels(&self) -> usize {
        self.width as usize * self.height as usize
    }
}

/// Where the renderer's strips go: `rows` whole rows of the window, each pixel a record of
/// [`PixelLayout::values_per_pixel`] values (read with [`PixelLayout::pixel`]), top to bottom.
pub trait PixelSink {
    fn write_strip(&mut self, rows: usize, values: &[f32]) -> Result<()>;
}

/// Trace and shade `window` of `scene` on `pool` into records of `layout` (the scene's
/// [`PixelLayout::for_scene`], or a part of it: [`PixelLayout::for_products`]), handing its
/// strips in order to `sink`; `progress(rows_done, rows)` after each. `stop` is checked at every
/// pixel and strip.
#[allow(clippy::too_many_arguments)]
pub fn shade_window(
    scene: &Scene,
    shading: &ShadingMaterials,
    layout: PixelLayout,
    pool: &rayon::ThreadPool,
    window: Window,
    stop: &StopFlag,
    sink: &mut (dyn PixelSink + Send),
    progress: &mut dyn FnMut(u32, u32),
) -> Result<StripTimes> {
    let mut shader = PixelShader::for_scene(scene, shading);
    shader.layout = layout;
    let vpp = layout.values_per_pixel();
    let (w, h) = (window.width, window.height);
    render_strips(
        pool,
        w,
        h,
        vpp,
        TileOrder::for_image(w, vpp, 4),
        PixelScratch::default,
        |scratch, col, row, px| {
            // One relaxed load a pixel (a pixel takes microseconds): a stop is seen within
            // the pixels already in flight, however large the tiles and strips.
            stop.check()?;
            shader.shade(scratch, window.col + col, window.row + row, px);
            Ok(())
        },
        |first_row, rows, values| {
            // On the pool: the products encode their parts of the strip on its workers.
            pool.install(|| sink.write_strip(rows as usize, values))?;
            progress(first_row + rows, h);
            stop.check()
        },
    )
}

/// A rendered window in memory, row-major (row, column, band): the same values as the output
/// files of `mottle render` over that window (see `docs/render.md` for each product), before
/// the sensor stage (PSF, noise and quantisation apply to the files only: `radiance` here is
/// the file `radiance-ideal` when the scene has a sensor stage).
#[derive(Debug, Clone, PartialEq)]
pub struct RenderArrays {
    pub window: Window,
    pub n_bands: usize,
    /// Reflectance, height × width × bands (the `reflectance` cube).
    pub reflectance: Vec<f32>,
    /// Shaded reflectance factor, height × width × bands, when the scene has a sun.
    pub shaded: Option<Vec<f32>>,
    /// At-sensor radiance (W m⁻² sr⁻¹ µm⁻¹), height × width × bands, with `[radiometry]`.
    pub radiance: Option<Vec<f32>>,
    /// Abundance truth, height × width × (materials + 1): each material's share of the pixel's
    /// rays in scene order, then the share that hit nothing; with `[truth] abundance`.
    pub abundance: Option<Vec<f32>>,
    /// Shadow truth: the share of the pixel's hits the sun does not reach (`nodata` where none
    /// hit), with a sun and `[truth] shadow`.
    pub shadow: Option<Vec<f32>>,
    /// Temperature truth (K): the mean surface temperature of the pixel's hits, with
    /// `[radiometry]`, a material temperature and `[truth] temperature`.
    pub temperature: Option<Vec<f32>>,
    /// Object of the centre ray: its index + 1 in the scene's `[[object]]` list, 0 = none (the
    /// values of `object-id.img`), with `[truth] object_id`.
    pub object_id: Option<Vec<u32>>,
    /// Curve of the centre ray's material ([`NO_CURVE`](super::NO_CURVE) where none).
    pub curve_index: Vec<u16>,
    /// 1 where at least one ray hit a surface.
    pub mask: Vec<u8>,
    /// Material of the centre ray: slot + 1 in the scene's material list, 0 = none (the values
    /// of `material.png`).
    pub material: Vec<u16>,
    /// Number of the pixel's rays that hit a surface.
    pub hits: Vec<u32>,
    layout: PixelLayout,
}

impl RenderArrays {
    /// Names of the arrays a render of `scene` gives, in the order of the fields above.
    pub fn products_of(scene: &Scene) -> Vec<&'static str> {
        let l = PixelLayout::for_scene(scene);
        let optional = [
            ("shaded", l.shaded),
            ("radiance", l.radiance),
            ("abundance", l.abundance > 0),
            ("shadow", l.shadow),
            ("temperature", l.temperature),
            ("object_id", scene.truth.object_id),
        ];
        std::iter::once("reflectance")
            .chain(optional.into_iter().filter(|(_, on)| *on).map(|(n, _)| n))
            .chain(["curve_index", "mask", "material", "hits"])
            .collect()
    }

    /// Values a pixel of `abundance` has: the scene's materials and `none` (0 without it).
    pub fn abundance_classes(&self) -> usize {
        self.layout.abundance
    }

    fn new(layout: PixelLayout, window: Window, object_id: bool) -> RenderArrays {
        let (px, n) = (window.pixels(), layout.n_bands);
        let cube = |on: bool, bands: usize| on.then(|| Vec::with_capacity(px * bands));
        RenderArrays {
            window,
            n_bands: n,
            reflectance: Vec::with_capacity(px * n),
            shaded: cube(layout.shaded, n),
            radiance: cube(layout.radiance, n),
            abundance: cube(layout.abundance > 0, layout.abundance),
            shadow: cube(layout.shadow, 1),
            temperature: cube(layout.temperature, 1),
            object_id: object_id.then(|| Vec::with_capacity(px)),
            curve_index: Vec::with_capacity(px),
            mask: Vec::with_capacity(px),
            material: Vec::with_capacity(px),
            hits: Vec::with_capacity(px),
            layout,
        }
    }
}

impl PixelSink for RenderArrays {
    fn write_strip(&mut self, _rows: usize, values: &[f32]) -> Result<()> {
        /// Append a pixel's part to its array, when the render keeps both.
        fn push(array: &mut Option<Vec<f32>>, part: Option<&[f32]>) {
            if let (Some(a), Some(v)) = (array.as_mut(), part) {
                a.extend_from_slice(v);
            }
        }
        for p in self.layout.pixels(values) {
            self.reflectance.extend_from_slice(p.reflectance);
            push(&mut self.shaded, p.shaded);
            push(&mut self.radiance, p.radiance);
            push(&mut self.abundance, p.abundance);
            push(&mut self.shadow, p.shadow);
            push(&mut self.temperature, p.temperature);
            let l = p.labels;
            if let Some(ids) = self.object_id.as_mut() {
                ids.push(l.object);
            }
            self.curve_index.push(l.curve as u16);
            self.mask.push(u8::from(l.hits > 0));
            self.material.push(l.material as u16);
            self.hits.push(l.hits);
        }
        Ok(())
    }
}

/// Render `window` of `scene` (the whole image when `None`) into memory on `threads` worker
/// threads (`None` = the scene's `[render] threads`).
pub fn render_window(
    scene: &Scene,
    window: Option<Window>,
    threads: Option<usize>,
    stop: &StopFlag,
) -> Result<RenderArrays> {
    let shading = ShadingMaterials::prepare(scene);
    render_window_prepared(scene, &shading, window, threads, None, stop)
}

/// [`render_window`] with the materials already prepared: a caller that renders many windows
/// of one scene (tiles on a Dask worker) expands the families and loads the maps once.
/// `products` (names of [`RenderArrays::products_of`]; `None` = all) limits the optional
/// arrays to those named, and the work to what they need ([`PixelLayout::for_products`]: no
/// shaded bands, radiance or shadow rays that nobody asked for); the arrays kept are the same
/// values either way.
pub fn render_window_prepared(
    scene: &Scene,
    shading: &ShadingMaterials,
    window: Option<Window>,
    threads: Option<usize>,
    products: Option<&[&str]>,
    stop: &StopFlag,
) -> Result<RenderArrays> {
    let camera = &scene.camera;
    let window = window
        .unwrap_or(Window::full(camera.width(), camera.height()))
        .inside(camera.width(), camera.height())?;
    stop.check()?;
    let pool = thread_pool(threads.unwrap_or(scene.render.threads))?;
    let layout = PixelLayout::for_scene(scene).for_products(products);
    let object_id = scene.truth.object_id && products.is_none_or(|p| p.contains(&"object_id"));
    let mut arrays = RenderArrays::new(layout, window, object_id);
    shade_window(
        scene,
        shading,
        layout,
        &pool,
        window,
        stop,
        &mut arrays,
        &mut |_, _| {},
    )?;
    Ok(arrays)
}

/// The files are the other sink.
impl PixelSink for super::Outputs {
    fn write_strip(&mut self, rows: usize, values: &[f32]) -> Result<()> {
        super::Outputs::write_strip(self, rows, values)
    }
}
