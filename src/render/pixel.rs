//! One pixel: the mean over its rays of the hit's (weighted) curve, the sunlit version of it,
//! and the labels of its centre ray — everything a function of (seed, pixel, sample) only.

use glam::DVec3;

use super::materials::ShadingMaterials;
use super::surface::{SurfaceHit, Surfaces};
use crate::scene::{Camera, Illumination, Scene};
use crate::trace::Ray;

/// `curve-index` value where the centre ray hit nothing.
pub const NO_CURVE: u16 = u16::MAX;

/// What the renderer computes for one pixel, as the products read it: the spectra (`f32`
/// per sensor band) and the labels of its rays. One pixel is one record of `f32` slots (so that
/// one tiled traversal, [`render_strips`](crate::trace::render_strips), carries everything);
/// [`PixelLayout::pixel`] and [`PixelLayout::pixel_mut`] are the only code that knows where in
/// the record each part sits.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pixel<'r> {
    /// Mean over the rays that hit of their weighted curves (`nodata` where none hit).
    pub reflectance: &'r [f32],
    /// The shaded reflectance factor, when the scene has a sun.
    pub shaded: Option<&'r [f32]>,
    pub labels: &'r PixelLabels,
}

/// [`Pixel`], being filled by the shader.
#[derive(Debug)]
pub struct PixelMut<'r> {
    pub reflectance: &'r mut [f32],
    pub shaded: Option<&'r mut [f32]>,
    pub labels: &'r mut PixelLabels,
}

/// The whole-number values of a pixel: its centre ray's labels and its ray counts. Stored in
/// the record's last four slots as `u32` bit patterns (`bytemuck`: same size and alignment).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PixelLabels {
    /// Material slot + 1 of the centre ray (0: none) — the value of `material.png`.
    pub material: u32,
    /// Curve index of the centre ray ([`NO_CURVE`]: none).
    pub curve: u32,
    /// Number of the pixel's rays that hit a surface.
    pub hits: u32,
    /// Number of shadow rays the pixel traced.
    pub shadow_rays: u32,
}

/// Record slots of the labels.
const LABEL_SLOTS: usize = std::mem::size_of::<PixelLabels>() / std::mem::size_of::<f32>();

/// The shape of the per-pixel record: how many bands its spectra have and which spectra it
/// carries. The record is the reflectance bands, the shaded bands when there is a sun, then
/// the [`PixelLabels`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelLayout {
    pub n_bands: usize,
    pub shaded: bool,
}

impl PixelLayout {
    /// The layout of `scene`'s pixels: its sensor's bands, shaded bands when it has a sun.
    pub fn for_scene(scene: &Scene) -> Self {
        PixelLayout {
            n_bands: scene.sensor.n_bands(),
            shaded: scene.illumination.is_some(),
        }
    }

    /// Length of one record, in `f32` slots.
    pub fn values_per_pixel(&self) -> usize {
        self.n_bands * (1 + self.shaded as usize) + LABEL_SLOTS
    }

    /// The parts of one `record` (of [`values_per_pixel`](Self::values_per_pixel) slots).
    #[inline]
    pub fn pixel<'r>(&self, record: &'r [f32]) -> Pixel<'r> {
        let (reflectance, rest) = record.split_at(self.n_bands);
        let (shaded, rest) = if self.shaded {
            let (s, rest) = rest.split_at(self.n_bands);
            (Some(s), rest)
        } else {
            (None, rest)
        };
        let labels: &[f32; LABEL_SLOTS] = rest.try_into().expect("a whole pixel record");
        Pixel {
            reflectance,
            shaded,
            labels: bytemuck::cast_ref(labels),
        }
    }

    /// The parts of one `record`, to fill.
    #[inline]
    pub fn pixel_mut<'r>(&self, record: &'r mut [f32]) -> PixelMut<'r> {
        let (reflectance, rest) = record.split_at_mut(self.n_bands);
        let (shaded, rest) = if self.shaded {
            let (s, rest) = rest.split_at_mut(self.n_bands);
            (Some(s), rest)
        } else {
            (None, rest)
        };
        let labels: &mut [f32; LABEL_SLOTS] = rest.try_into().expect("a whole pixel record");
        PixelMut {
            reflectance,
            shaded,
            labels: bytemuck::cast_mut(labels),
        }
    }

    /// The pixels of a strip of whole records, in order.
    pub fn pixels<'r>(&self, records: &'r [f32]) -> impl ExactSizeIterator<Item = Pixel<'r>> {
        let layout = *self;
        records
            .chunks_exact(self.values_per_pixel())
            .map(move |r| layout.pixel(r))
    }
}

/// Per-worker scratch space.
#[derive(Default)]
pub struct PixelScratch {
    rays: Vec<Ray>,
}

/// Shades pixels.
pub struct PixelShader<'a> {
    pub surfaces: Surfaces<'a>,
    pub camera: &'a Camera,
    pub illumination: Option<Illumination>,
    pub layout: PixelLayout,
    pub nodata: f32,
}

impl<'a> PixelShader<'a> {
    /// The shader of `scene`'s camera, sun and surfaces (with its prepared `shading`).
    pub fn for_scene(scene: &'a Scene, shading: &'a ShadingMaterials) -> Self {
        PixelShader {
            surfaces: Surfaces {
                tracer: &scene.tracer,
                shading,
            },
            camera: &scene.camera,
            illumination: scene.illumination,
            layout: PixelLayout::for_scene(scene),
            nodata: scene.render.nodata as f32,
        }
    }

    /// Fill the record `out` (`layout.values_per_pixel()` slots, see [`PixelLayout`]) for
    /// pixel (`col`, `row`).
    ///
    /// Reflectance = (1/n) Σ over the n rays that hit of Σₖ wₖ·curveₖ (the map evaluation's
    /// weighted curves). With a sun at unit vector s and sky fraction f, each ray's term is also
    /// multiplied by `cos θᵢ · visible + f`, cos θᵢ = max(0, n·s) with n the normal facing the
    /// camera and `visible` the shadow ray's verdict, for the shaded reflectance factor. A pixel
    /// no ray of which hits anything is `nodata` in every band.
    pub fn shade(&self, scratch: &mut PixelScratch, col: u32, row: u32, out: &mut [f32]) {
        out.fill(0.0);
        let PixelMut {
            reflectance,
            mut shaded,
            labels,
        } = self.layout.pixel_mut(out);
        self.camera.pixel_rays(col, row, &mut scratch.rays);
        let to_sun = self.illumination.map(|i| i.sun_direction());
        let sky = self.illumination.map_or(0.0, |i| i.sky_fraction as f32);
        let mut hits = 0u32;
        let mut shadow_rays = 0u32;
        let mut first: Option<SurfaceHit> = None;
        for (s, ray) in scratch.rays.iter().enumerate() {
            let Some(surface) = self.surfaces.closest(ray) else {
                continue;
            };
            if s == 0 {
                first = Some(surface);
            }
            hits += 1;
            self.surfaces
                .shading
                .accumulate(&surface.evaluation, 1.0, reflectance);
            if let Some(to_sun) = to_sun {
                let factor = self.sun_factor(&surface, to_sun, &mut shadow_rays) + sky;
                if let Some(shaded) = shaded.as_deref_mut() {
                    self.surfaces
                        .shading
                        .accumulate(&surface.evaluation, factor, shaded);
                }
            }
        }
        for spectrum in std::iter::once(reflectance).chain(shaded) {
            if hits == 0 {
                spectrum.fill(self.nodata);
            } else {
                let inv = 1.0 / hits as f32;
                spectrum.iter_mut().for_each(|v| *v *= inv);
            }
        }
        // The centre ray: the first ray itself when a pixel has one ray (it is the centre).
        let centre = if scratch.rays.len() == 1 {
            first
        } else {
            let ray = self.camera.ray_through(col as f64 + 0.5, row as f64 + 0.5);
            self.surfaces.closest(&ray)
        };
        let (material, curve) = match centre.and_then(|c| dominant(&c)) {
            Some((m, c)) => (m as u32 + 1, c.min(NO_CURVE as u32 - 1)),
            None => (0, NO_CURVE as u32),
        };
        *labels = PixelLabels {
            material,
            curve,
            hits,
            shadow_rays,
        };
    }

    /// cos θᵢ · visible for one hit.
    #[inline]
    fn sun_factor(&self, surface: &SurfaceHit, to_sun: DVec3, shadow_rays: &mut u32) -> f32 {
        let cos = surface.hit.normal.dot(to_sun);
        if cos <= 0.0 {
            return 0.0; // the sun is behind the face the camera sees
        }
        *shadow_rays += 1;
        if self.surfaces.sunlit(&surface.hit, to_sun) {
            cos as f32
        } else {
            0.0
        }
    }
}

/// (material slot, curve) of the largest contribution (the first of equal ones).
fn dominant(s: &SurfaceHit) -> Option<(usize, u32)> {
    let mut best: Option<&crate::maps::Contribution> = None;
    for c in s.evaluation.contributions() {
        if best.is_none_or(|b| c.weight > b.weight) {
            best = Some(c);
        }
    }
    best.map(|c| (c.material.index(), c.curve))
}
