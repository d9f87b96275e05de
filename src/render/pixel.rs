//! One pixel: the mean over its rays of the hit's (weighted) curve, the sunlit version of it,
//! its ground truth (each material's share of its rays, its share in shadow) and the labels of
//! its centre ray — everything a function of (seed, pixel, sample) only.

use glam::DVec3;

use super::curve_sums::CurveSums;
use super::materials::ShadingMaterials;
use super::surface::{SurfaceHit, Surfaces};
use crate::maps::Evaluation;
use crate::scene::{Camera, Illumination, Scene};
use crate::trace::{Hit, Ray};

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
    /// At-sensor radiance, W m⁻² sr⁻¹ µm⁻¹, when the scene has `[radiometry]`.
    pub radiance: Option<&'r [f32]>,
    /// Each material's share of the pixel's rays (scene order), then the share that hit
    /// nothing, when the abundance truth is on (`PixelLayout::abundance` values, sum 1).
    pub abundance: Option<&'r [f32]>,
    /// The share of the pixel's hits that the sun does not reach (one value; `nodata` where no
    /// ray hit), when the scene has a sun and the shadow truth is on.
    pub shadow: Option<&'r [f32]>,
    /// The mean surface temperature (K) of the pixel's hits (one value; `nodata` where no ray
    /// hit or a hit's material has none), with radiance, temperatures and the truth on.
    pub temperature: Option<&'r [f32]>,
    pub labels: &'r PixelLabels,
}

/// [`Pixel`], being filled by the shader.
#[derive(Debug)]
pub struct PixelMut<'r> {
    pub reflectance: &'r mut [f32],
    pub shaded: Option<&'r mut [f32]>,
    pub radiance: Option<&'r mut [f32]>,
    pub abundance: Option<&'r mut [f32]>,
    pub shadow: Option<&'r mut [f32]>,
    pub temperature: Option<&'r mut [f32]>,
    pub labels: &'r mut PixelLabels,
}

/// The whole-number values of a pixel: its centre ray's labels and its ray counts. Stored in
/// the record's last slots as `u32` bit patterns (`bytemuck`: same size and alignment).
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
    /// Object index + 1 of the centre ray (0: none) — the value of `object-id.img`.
    pub object: u32,
}

/// Record slots of the labels.
const LABEL_SLOTS: usize = std::mem::size_of::<PixelLabels>() / std::mem::size_of::<f32>();

/// The shape of the per-pixel record: how many bands its spectra have and which parts it
/// carries. The record is the reflectance bands, the shaded bands when there is a sun, the
/// radiance bands with `[radiometry]`, the abundance values and the shadow value when those truths are on, then the [`PixelLabels`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelLayout {
    pub n_bands: usize,
    pub shaded: bool,
    /// Whether the record carries radiance bands.
    pub radiance: bool,
    /// Abundance values: one per material and `none`, or 0 without the abundance truth.
    pub abundance: usize,
    /// Whether the record carries the shadow fraction.
    pub shadow: bool,
    /// Whether the record carries the temperature truth.
    pub temperature: bool,
}

impl PixelLayout {
    /// The layout of `scene`'s pixels: its sensor's bands, shaded bands when it has a sun, and
    /// the truths its `[truth]` section keeps (the shadow one only with a sun).
    pub fn for_scene(scene: &Scene) -> Self {
        let sun = scene.illumination.is_some();
        PixelLayout {
            n_bands: scene.sensor.n_bands(),
            shaded: sun,
            radiance: scene.radiometry.is_some(),
            abundance: if scene.truth.abundance {
                scene.materials.len() + 1
            } else {
                0
            },
            shadow: sun && scene.truth.shadow,
            temperature: scene.radiometry.is_some()
                && scene.truth.temperature
                && (scene.materials.iter().any(|m| m.temperature.is_some())
                    || scene.shading.maps.has_temperature_maps()),
        }
    }

    /// This layout with only the parts that `wanted` products read (`None`: every product
    /// the scene has, the whole layout): the shaded bands for `shaded` and for `preview` (the
    /// picture of the shaded cube when there is a sun), the radiance bands for `radiance`, the
    /// truths for their own products. The reflectance and the labels stay (every record has
    /// them), so a render writing fewer products computes less and the values it writes are
    /// the same bytes (each part's sums do not depend on the others).
    pub fn for_products(self, wanted: Option<&[&str]>) -> Self {
        let Some(wanted) = wanted else {
            return self;
        };
        let has = |name: &str| wanted.contains(&name);
        PixelLayout {
            n_bands: self.n_bands,
            shaded: self.shaded && (has("shaded") || has("preview")),
            radiance: self.radiance && has("radiance"),
            abundance: if has("abundance") { self.abundance } else { 0 },
            shadow: self.shadow && has("shadow"),
            temperature: self.temperature && has("temperature"),
        }
    }

    /// Whether a pixel needs the sun's shadow rays: for its shaded or radiance bands or its
    /// shadow truth.
    pub fn needs_sun(&self) -> bool {
        self.shaded || self.radiance || self.shadow
    }

    /// Length of one record, in `f32` slots.
    pub fn values_per_pixel(&self) -> usize {
        self.n_bands * (1 + self.shaded as usize + self.radiance as usize)
            + self.abundance
            + self.shadow as usize
            + self.temperature as usize
            + LABEL_SLOTS
    }

    /// The parts of one `record` (of [`values_per_pixel`](Self::values_per_pixel) slots).
    #[inline]
    pub fn pixel<'r>(&self, record: &'r [f32]) -> Pixel<'r> {
        let (reflectance, rest) = record.split_at(self.n_bands);
        let (shaded, rest) = optional_part(rest, self.shaded, self.n_bands);
        let (radiance, rest) = optional_part(rest, self.radiance, self.n_bands);
        let (abundance, rest) = optional_part(rest, self.abundance > 0, self.abundance);
        let (shadow, rest) = optional_part(rest, self.shadow, 1);
        let (temperature, rest) = optional_part(rest, self.temperature, 1);
        let labels: &[f32; LABEL_SLOTS] = rest.try_into().expect("a whole pixel record");
        Pixel {
            reflectance,
            shaded,
            radiance,
            abundance,
            shadow,
            temperature,
            labels: bytemuck::cast_ref(labels),
        }
    }

    /// The parts of one `record`, to fill.
    #[inline]
    pub fn pixel_mut<'r>(&self, record: &'r mut [f32]) -> PixelMut<'r> {
        let (reflectance, rest) = record.split_at_mut(self.n_bands);
        let (shaded, rest) = optional_part_mut(rest, self.shaded, self.n_bands);
        let (radiance, rest) = optional_part_mut(rest, self.radiance, self.n_bands);
        let (abundance, rest) = optional_part_mut(rest, self.abundance > 0, self.abundance);
        let (shadow, rest) = optional_part_mut(rest, self.shadow, 1);
        let (temperature, rest) = optional_part_mut(rest, self.temperature, 1);
        let labels: &mut [f32; LABEL_SLOTS] = rest.try_into().expect("a whole pixel record");
        PixelMut {
            reflectance,
            shaded,
            radiance,
            abundance,
            shadow,
            temperature,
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

/// The first `len` slots of `rest` when `present`, and what follows.
#[inline]
fn optional_part(rest: &[f32], present: bool, len: usize) -> (Option<&[f32]>, &[f32]) {
    if present {
        let (part, rest) = rest.split_at(len);
        (Some(part), rest)
    } else {
        (None, rest)
    }
}

/// [`optional_part`], to fill.
#[inline]
fn optional_part_mut(
    rest: &mut [f32],
    present: bool,
    len: usize,
) -> (Option<&mut [f32]>, &mut [f32]) {
    if present {
        let (part, rest) = rest.split_at_mut(len);
        (Some(part), rest)
    } else {
        (None, rest)
    }
}

/// Rays of a pixel traced together before their hits are shaded: four packets, whose hits
/// and evaluations (about 330 bytes a ray) stay in the L1 cache until they are summed.
const BATCH: usize = 32;

/// Per-worker scratch space.
#[derive(Default)]
pub struct PixelScratch {
    rays: Vec<Ray>,
    /// The rays' closest surfaces (holes passed through) and what the maps make of each (an
    /// empty evaluation where a ray hits nothing), kept apart so no hit record is copied.
    hits: Vec<Option<Hit>>,
    evaluations: Vec<Evaluation>,
    /// The shadow rays of the hits that face the sun, and whether each is blocked.
    shadow_rays: Vec<Ray>,
    blocked: Vec<bool>,
    /// The weights of the curves the pixel's rays have seen, summed before their spectra.
    curve_sums: CurveSums,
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
    ///
    /// The truth, over all N rays of the pixel: abundance of material m = (1/N) Σ over the rays
    /// that hit of the weights wₖ of m's contributions (holes are passed through, so a ray
    /// counts as what it hit behind them), abundance of `none` = (rays that hit nothing) / N;
    /// shadow = (hits the sun does not reach: shadow ray blocked or surface turned away) / n.
    ///
    /// Radiance (docs/theory.md eq. 43) = (1/n) Σ over the hits of Σₖ wₖ·(cos θᵢ·visible·Dₖ +
    /// Kₖ), plus the path radiance P; without a sun the direct term is 0. Temperature truth =
    /// (1/n) Σ over the hits of Σₖ wₖ·Tₖ (a material's temperature map where it applies, else
    /// the material's temperature).
    pub fn shade(&self, scratch: &mut PixelScratch, col: u32, row: u32, out: &mut [f32]) {
        out.fill(0.0);
        let PixelMut {
            reflectance,
            mut shaded,
            mut radiance,
            mut abundance,
            shadow,
            mut temperature,
            labels,
        } = self.layout.pixel_mut(out);
        self.camera.pixel_rays(col, row, &mut scratch.rays);
        let to_sun = (self.layout.needs_sun())
            .then(|| self.illumination.map(|i| i.sun_direction()))
            .flatten();
        let PixelScratch {
            rays,
            hits: plain,
            evaluations,
            shadow_rays: sun_rays,
            blocked,
            curve_sums,
        } = scratch;
        let sky = self.illumination.map_or(0.0, |i| i.sky_fraction as f32);
        let mut hits = 0u32;
        let mut shadow_rays = 0u32;
        let mut in_shadow = 0u32;
        let mut first: Option<SurfaceHit> = None;
        // The weight of the hits' contributions that are radiance-image texels.
        let mut bypass = 0f32;
        // The centre ray (for the labels) goes last, traced with the pixel's rays in a spare
        // lane of their last packet; a pixel of one ray is its own centre.
        let n = rays.len();
        let mut centre: Option<SurfaceHit> = None;
        if n > 1 {
            rays.push(self.camera.ray_through(col as f64 + 0.5, row as f64 + 0.5));
        }
        // The pixel's rays are traced together, a batch at a time (packets: the same hits as
        // one by one), then the shadow rays of the batch's hits that face the sun, together
        // too; the hits are then summed in the rays' order, as one by one.
        for (b, batch) in rays.chunks(BATCH).enumerate() {
            self.surfaces.closest_each(batch, plain, evaluations);
            if b * BATCH + batch.len() > n {
                let evaluation = evaluations.pop().expect("an evaluation a ray");
                centre = plain
                    .pop()
                    .flatten()
                    .map(|hit| SurfaceHit { hit, evaluation });
            }
            if let Some(to_sun) = to_sun {
                // Room for a shadow ray a hit from the first pixel on, so that a pixel whose
                // hits all face away allocates nothing later (tests/maps_no_alloc.rs).
                sun_rays.clear();
                sun_rays.reserve(batch.len());
                blocked.clear();
                blocked.reserve(batch.len());
                sun_rays.extend(
                    plain
                        .iter()
                        .flatten()
                        .filter(|hit| faces(hit, to_sun))
                        .map(|hit| self.surfaces.tracer.shadow_ray(hit, to_sun)),
                );
                self.surfaces.shadowed_each(sun_rays, blocked);
            }
            let mut blocked = blocked.iter();
            for (s, (hit, evaluation)) in plain.iter().zip(evaluations.iter()).enumerate() {
                let Some(hit) = hit else {
                    if let Some(a) = abundance.as_deref_mut() {
                        *a.last_mut().expect("a `none` value") += 1.0;
                    }
                    continue;
                };
                if b == 0 && s == 0 {
                    first = Some(SurfaceHit {
                        hit: *hit,
                        evaluation: *evaluation,
                    });
                }
                hits += 1;
                if let Some(a) = abundance.as_deref_mut() {
                    for c in evaluation.contributions() {
                        a[c.material.index()] += c.weight;
                    }
                }
                if let Some([t]) = temperature.as_deref_mut() {
                    // NaN (a material without temperature) makes the pixel nodata below.
                    for c in evaluation.contributions() {
                        *t += c.weight * self.surfaces.shading.temperature(c, hit);
                    }
                }
                let (mut direct, mut factor) = (0.0, sky);
                if let Some(to_sun) = to_sun {
                    let visible = faces(hit, to_sun).then(|| {
                        shadow_rays += 1;
                        !*blocked
                            .next()
                            .expect("a shadow ray for each hit facing the sun")
                    });
                    direct = self.sun_factor(hit, evaluation, to_sun, visible);
                    in_shadow += u32::from(direct == 0.0);
                    factor = direct + sky;
                }
                bypass += self.surfaces.shading.accumulate(
                    evaluation,
                    hit,
                    factor,
                    direct,
                    curve_sums,
                    reflectance,
                    shaded.as_deref_mut(),
                    radiance.as_deref_mut(),
                );
            }
        }
        self.surfaces.shading.sum_curves(
            curve_sums,
            reflectance,
            shaded.as_deref_mut(),
            radiance.as_deref_mut(),
        );
        // Where a radiance image gave part of the pixel, its reflectance is unknown: nodata.
        let reflectances = std::iter::once(reflectance).chain(shaded);
        let spectra = reflectances
            .map(|s| (s, bypass > 0.0))
            .chain(radiance.as_deref_mut().map(|s| (s, false)));
        for (spectrum, unknown) in spectra {
            if hits == 0 || unknown {
                spectrum.fill(self.nodata);
            } else {
                let inv = 1.0 / hits as f32;
                spectrum.iter_mut().for_each(|v| *v *= inv);
            }
        }
        if let (Some(l), Some(path), true) =
            (radiance, &self.surfaces.shading.path_radiance, hits > 0)
        {
            if bypass == 0.0 {
                l.iter_mut().zip(path).for_each(|(v, &p)| *v += p);
            } else {
                // The radiance images' share already holds its path radiance (eq. 46).
                let share = (1.0 - bypass / hits as f32).max(0.0);
                l.iter_mut().zip(path).for_each(|(v, &p)| *v += share * p);
            }
        }
        // Divided (not multiplied by 1/N), so that k rays of one material give k/N correctly
        // rounded: exactly 1 for a pixel all of whose rays hit it.
        if let Some(a) = abundance {
            let n = n as f32;
            a.iter_mut().for_each(|v| *v /= n);
        }
        if let Some([t]) = temperature {
            *t = if hits == 0 || t.is_nan() {
                self.nodata
            } else {
                *t / hits as f32
            };
        }
        if let Some([s]) = shadow {
            *s = if hits == 0 {
                self.nodata
            } else {
                in_shadow as f32 / hits as f32
            };
        }
        // The centre ray: the first ray itself when a pixel has one ray (it is the centre).
        if n == 1 {
            centre = first;
        }
        let (material, curve) = match centre.and_then(|c| dominant(&c)) {
            Some((m, c)) => (m as u32 + 1, c.min(NO_CURVE as u32 - 1)),
            None => (0, NO_CURVE as u32),
        };
        *labels = PixelLabels {
            material,
            curve,
            hits,
            shadow_rays,
            object: centre.map_or(0, |c| c.hit.object + 1),
        };
    }

    /// cos θᵢ · visible for one hit (0: the hit is in shadow). `visible` is the verdict of
    /// the hit's shadow ray, which leaves the geometric surface; none is traced (`None`) when
    /// the sun is behind the face the camera sees ([`faces`]). cos θᵢ is taken with the shading
    /// normal, which a bump or normal map tilts (docs/theory.md eq. 34–35).
    #[inline]
    fn sun_factor(
        &self,
        hit: &Hit,
        evaluation: &Evaluation,
        to_sun: DVec3,
        visible: Option<bool>,
    ) -> f32 {
        if visible != Some(true) {
            return 0.0;
        }
        let normal = self.surfaces.shading.maps.shading_normal(hit, evaluation);
        normal.dot(to_sun).max(0.0) as f32
    }
}

/// Whether the sun (unit vector `to_sun`) shines on the face of `hit` that the camera sees:
/// only then is a shadow ray traced.
#[inline]
fn faces(hit: &Hit, to_sun: DVec3) -> bool {
    hit.normal.dot(to_sun) > 0.0
}

/// (material slot, curve) of the largest contribution (the first of equal ones).
fn dominant(s: &SurfaceHit) -> Option<(usize, u32)> {
    let c = s.evaluation.largest()?;
    Some((c.material.index(), c.curve))
}
