//! A render product: one kind of output (a cube, a label image, a picture), with the files it
//! writes, what it is made of (which values of each [`Pixel`] it reads, in how many bands of
//! which type), its header and its writer. Every product is one file under
//! `src/render/products/` and one line of the table [`PRODUCTS`](super::products::PRODUCTS);
//! [`Outputs`](super::Outputs) opens them, hands each strip of pixels to every one and stages
//! their files in commit order.

use std::path::Path;

use super::outputs::Tally;
use super::pixel::{Pixel, PixelLayout};
use super::products::ObjectEntry;
use crate::error::Result;
use crate::io::atomic::Staged;
use crate::io::georef::Georef;
use crate::scene::{OutputSettings, Sensor, SensorStage, TruthConfig};

/// When a file is renamed onto its final name, relative to the others of the render: every
/// product's data first, then the headers (a header never points at missing data), then the
/// pictures and legends; `report.json` comes last of all (the caller's).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Commit {
    Data,
    Header,
    Picture,
}

/// One file a product writes, by its name inside the output folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OutputFile {
    pub name: &'static str,
    pub commit: Commit,
}

impl OutputFile {
    pub const fn data(name: &'static str) -> OutputFile {
        OutputFile {
            name,
            commit: Commit::Data,
        }
    }
    pub const fn header(name: &'static str) -> OutputFile {
        OutputFile {
            name,
            commit: Commit::Header,
        }
    }
    pub const fn picture(name: &'static str) -> OutputFile {
        OutputFile {
            name,
            commit: Commit::Picture,
        }
    }
}

/// What every render product declares: its name, its files, one line of help, and how it opens
/// for a render.
#[derive(Clone, Copy)]
pub struct ProductKind {
    /// The product's name (`reflectance`, `curve-index`, …).
    pub name: &'static str,
    /// Every file it may write.
    pub files: &'static [OutputFile],
    /// What it holds, for `--help`, messages and the docs.
    pub help: &'static str,
    /// Open the product's files for a render; `None` when the scene has no such product (a
    /// shaded cube without a sun).
    pub open: OpenProduct,
}

/// How a [`ProductKind`] opens: its files for `spec`'s render, or `None` when the scene has no
/// such product.
pub type OpenProduct = fn(&OutputSpec<'_>) -> Result<Option<Box<dyn Product>>>;

impl std::fmt::Debug for ProductKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ProductKind")
            .field("name", &self.name)
            .field("files", &self.files)
            .finish_non_exhaustive()
    }
}

/// What the products of one render are made for.
#[derive(Debug, Clone, Copy)]
pub struct OutputSpec<'a> {
    /// The output folder (it exists).
    pub dir: &'a Path,
    /// The per-pixel record the products read.
    pub layout: PixelLayout,
    pub sensor: &'a Sensor,
    /// Image size in pixels (the window's, for a window render).
    pub width: usize,
    pub height: usize,
    pub rays_per_pixel: u32,
    /// The spectra's value where no ray hit.
    pub nodata: f64,
    /// The scene's materials, in its file's order.
    pub material_names: &'a [String],
    /// Which products, in which format, data type and interleave (`[output]`, `--format`,
    /// `--products`).
    pub output: &'a OutputSettings,
    /// The scene's objects, in its file's order (for the object-id legend).
    pub objects: &'a [ObjectEntry],
    /// Which truth products the scene's `[truth]` section keeps.
    pub truth: TruthConfig,
    /// What the sensor does to the cubes that take it (PSF, noise, quantisation).
    pub sensor_stage: &'a SensorStage,
    /// The image's top-left pixel in the camera's image (a window's `col`, `row`), which
    /// keys the noise draws.
    pub origin: (u32, u32),
}

/// `rows` whole rows of pixel records, top to bottom, as a product reads them.
#[derive(Debug, Clone, Copy)]
pub struct Strip<'a> {
    pub rows: usize,
    pub layout: PixelLayout,
    pub records: &'a [f32],
}

impl<'a> Strip<'a> {
    /// The strip's pixels, row-major.
    pub fn pixels(&self) -> impl ExactSizeIterator<Item = Pixel<'a>> {
        self.layout.pixels(self.records)
    }
}

/// One open product of a render (`Send`: the strips are handed over on the render's pool).
pub trait Product: Send {
    /// Take the next strip of pixels (streamed products write it; end-of-render products keep
    /// what they need of it). `scratch` is the buffer for the strip's encoded bytes, shared
    /// by all products, so that memory holds one encoded copy of a strip however many cubes
    /// there are.
    fn write_strip(&mut self, strip: &Strip<'_>, scratch: &mut Vec<u8>) -> Result<()>;

    /// Register the product on the map grid `georef` (ENVI and GeoTIFF products; pictures have
    /// none).
    fn set_georef(&mut self, _georef: &Georef) {}

    /// After the last strip: process and write what the product still holds back (the last
    /// rows of a PSF's ring).
    fn end_strips(&mut self, _scratch: &mut Vec<u8>) -> Result<()> {
        Ok(())
    }

    /// CPU seconds the render's workers spent on this product's sensor stage (noise and
    /// quantisation, summed over the threads); 0 for a product without one.
    fn sensor_cpu_seconds(&self) -> f64 {
        0.0
    }

    /// Complete every file under its temporary name; `tally` is what all the strips added up
    /// to. Each file comes with its commit phase.
    fn finish(self: Box<Self>, tally: &Tally) -> Result<Vec<(Commit, Staged)>>;
}
