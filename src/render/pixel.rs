//! One pixel: the mean over its rays of the hit's (weighted) curve, the sunlit version of it,
//! and the labels of its centre ray — everything a function of (seed, pixel, sample) only.

use glam::DVec3;

use super::materials::ShadingMaterials;
use super::surface::{SurfaceHit, Surfaces};
use crate::scene::{Camera, Illumination, Scene};
use crate::trace::Ray;

/// `curve-index` value where the centre ray hit nothing.
pub const NO_CURVE: u16 = u16::MAX;

/// Where the values of one pixel sit in the renderer's per-pixel record (all `f32`, so that one
/// tiled traversal carries everything): the reflectance bands, the shaded bands when there is a
/// sun, then four labels stored as exact small integers.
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

    pub fn values_per_pixel(&self) -> usize {
        self.n_bands * (1 + self.shaded as usize) + 4
    }
    /// Offset of the shaded bands.
    pub fn shaded_at(&self) -> usize {
        self.n_bands
    }
    /// Material slot + 1 of the centre ray (0: none).
    pub fn material_at(&self) -> usize {
        self.values_per_pixel() - 4
    }
    /// Curve index of the centre ray ([`NO_CURVE`]: none).
    pub fn curve_at(&self) -> usize {
        self.values_per_pixel() - 3
    }
    /// Number of the pixel's rays that hit a surface.
    pub fn hits_at(&self) -> usize {
        self.values_per_pixel() - 2
    }
    /// Number of shadow rays the pixel traced.
    pub fn shadow_rays_at(&self) -> usize {
        self.values_per_pixel() - 1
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

    /// Fill `out` (`layout.values_per_pixel()` values) for pixel (`col`, `row`).
    ///
    /// Reflectance = (1/n) Σ over the n rays that hit of Σₖ wₖ·curveₖ (the map evaluation's
    /// weighted curves). With a sun at unit vector s and sky fraction f, each ray's term is also
    /// multiplied by `cos θᵢ · visible + f`, cos θᵢ = max(0, n·s) with n the normal facing the
    /// camera and `visible` the shadow ray's verdict, for the shaded reflectance factor. A pixel
    /// no ray of which hits anything is `nodata` in every band.
    pub fn shade(&self, scratch: &mut PixelScratch, col: u32, row: u32, out: &mut [f32]) {
        let n = self.layout.n_bands;
        out.fill(0.0);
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
            let (refl, rest) = out.split_at_mut(n);
            self.surfaces
                .shading
                .accumulate(&surface.evaluation, 1.0, refl);
            if let Some(to_sun) = to_sun {
                let factor = self.sun_factor(&surface, to_sun, &mut shadow_rays) + sky;
                self.surfaces
                    .shading
                    .accumulate(&surface.evaluation, factor, &mut rest[..n]);
            }
        }
        let bands = n * (1 + self.layout.shaded as usize);
        if hits == 0 {
            out[..bands].fill(self.nodata);
        } else {
            let inv = 1.0 / hits as f32;
            out[..bands].iter_mut().for_each(|v| *v *= inv);
        }
        // The centre ray: the first ray itself when a pixel has one ray (it is the centre).
        let centre = if scratch.rays.len() == 1 {
            first
        } else {
            let ray = self.camera.ray_through(col as f64 + 0.5, row as f64 + 0.5);
            self.surfaces.closest(&ray)
        };
        let (material, curve) = match centre.and_then(|c| dominant(&c)) {
            Some((m, c)) => ((m + 1) as f32, c.min(NO_CURVE as u32 - 1) as f32),
            None => (0.0, NO_CURVE as f32),
        };
        out[self.layout.material_at()] = material;
        out[self.layout.curve_at()] = curve;
        out[self.layout.hits_at()] = hits as f32;
        out[self.layout.shadow_rays_at()] = shadow_rays as f32;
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
