//! The materials as the renderer shades them: the scene's families on the sensor bands (expanded
//! and with their maps loaded when the scene was, `scene/shading.rs`) as `f32` copies to sum.

use std::sync::Arc;

use super::curve_sums::CurveSums;
use super::normals::Lanes;
use crate::maps::{Contribution, Evaluation, MapSet, SpectrumLevel, SpectrumQuantity};
use crate::scene::{EmissionTable, Scene};
use crate::spectral::CurveFamily;
use crate::trace::Hit;

/// One material ready to shade.
#[derive(Debug, Clone)]
pub struct ShadingMaterial {
    pub name: String,
    /// The curves the maps choose among (the measured ones, or the expansion of them), on the
    /// sensor bands.
    pub family: Arc<CurveFamily>,
    /// Measured curves before the expansion (equal to the family's size without one).
    pub measured_curves: usize,
    /// `family` as `f32`, curve after curve (`n_curves × n_bands`), what the pixels sum.
    curves_f32: Vec<f32>,
    /// With radiance: D and K of docs/theory.md eq. 43 as `f32`, curve after curve.
    direct_f32: Vec<f32>,
    base_f32: Vec<f32>,
    /// With radiance: the band terms of eq. 44 (A_b, C_b, and E_b at the material's own
    /// temperature, 0 without one), so that a texel spectrum ρ_b of a reflectance image on this
    /// material has D_b = ρ_b·A_b, K_b = ρ_b·C_b + (1 − ρ_b)·E_b.
    band_direct: Vec<f32>,
    band_reflected: Vec<f32>,
    band_emission: Vec<f32>,
}

impl ShadingMaterial {
    /// Curve `i` on the sensor bands.
    #[inline]
    pub fn curve(&self, i: u32, n_bands: usize) -> &[f32] {
        let start = i as usize * n_bands;
        &self.curves_f32[start..start + n_bands]
    }

    /// The radiance terms (D, K) of curve `i` (empty without radiance).
    #[inline]
    fn radiance_terms(&self, i: u32, n_bands: usize) -> (&[f32], &[f32]) {
        let start = i as usize * n_bands;
        (
            &self.direct_f32[start..start + n_bands],
            &self.base_f32[start..start + n_bands],
        )
    }
}

/// Every material of a scene and its maps.
pub struct ShadingMaterials {
    pub materials: Vec<ShadingMaterial>,
    pub maps: Arc<MapSet>,
    /// Whether some material map can cut a hole (a `null` LUT entry): only then do rays need
    /// the hole-aware queries.
    pub has_holes: bool,
    pub n_bands: usize,
    /// Notes for the user (maps that no material uses).
    pub warnings: Vec<String>,
    /// The image files of the maps, resolved against the scene's folder.
    pub map_images: Vec<std::path::PathBuf>,
    /// With radiance: the path radiance of every band (P of docs/theory.md eq. 43).
    pub path_radiance: Option<Vec<f32>>,
    /// Each material's temperature, K (NaN: none), for the temperature truth.
    pub temperatures: Vec<f32>,
    /// With radiance and temperature maps: E_b(T) over the maps' temperatures (eq. 45).
    emission: Option<EmissionTable>,
    /// Per spectrum-level map: whether its texels are at-sensor radiance (a radiance image).
    radiance_images: Vec<bool>,
    /// Which build of [`ShadingMaterials::accumulate`]'s band loops runs (the same bits).
    lanes: Lanes,
}

impl ShadingMaterials {
    /// The scene's materials as `f32` curves on the sensor bands, with its maps. Nothing can
    /// fail here: `Scene::load` expanded the families and loaded the maps.
    pub fn prepare(scene: &Scene) -> ShadingMaterials {
        let shading = &scene.shading;
        let f32s = |v: &[f64]| v.iter().map(|&x| x as f32).collect::<Vec<f32>>();
        let materials = scene
            .materials
            .iter()
            .zip(&shading.families)
            .enumerate()
            .map(|(slot, (m, family))| {
                let terms = shading.radiance.as_ref().map(|r| &r[slot]);
                ShadingMaterial {
                    name: m.name.clone(),
                    measured_curves: m.curves.as_ref().map_or(0, CurveFamily::n_curves),
                    curves_f32: f32s(family.values()),
                    direct_f32: terms.map_or_else(Vec::new, |t| f32s(&t.direct)),
                    base_f32: terms.map_or_else(Vec::new, |t| f32s(&t.base)),
                    band_direct: terms.map_or_else(Vec::new, |t| f32s(&t.bands.direct)),
                    band_reflected: terms.map_or_else(Vec::new, |t| f32s(&t.bands.reflected)),
                    band_emission: terms.map_or_else(Vec::new, |t| f32s(&t.bands.emission)),
                    family: family.clone(),
                }
            })
            .collect();
        ShadingMaterials {
            materials,
            maps: shading.maps.clone(),
            has_holes: shading.has_holes,
            n_bands: scene.sensor.n_bands(),
            warnings: shading.warnings.clone(),
            map_images: shading.map_images.clone(),
            path_radiance: shading.path_radiance.as_deref().map(f32s),
            temperatures: scene
                .materials
                .iter()
                .map(|m| m.temperature.map_or(f32::NAN, |t| t as f32))
                .collect(),
            emission: shading.emission.clone(),
            radiance_images: shading
                .maps
                .spectrum_maps()
                .iter()
                .map(|m| m.quantity() == SpectrumQuantity::Radiance)
                .collect(),
            lanes: Lanes::detect(),
        }
    }

    /// The same materials with the band loops of `lanes` ([`Lanes::detect`] by default), or
    /// `None` where this CPU has not got them. Either gives the same sums to the bit; the
    /// choice is for tests and comparisons.
    pub fn with_lanes(self, lanes: Lanes) -> Option<ShadingMaterials> {
        lanes
            .is_available()
            .then_some(ShadingMaterials { lanes, ..self })
    }

    /// The surface temperature (K) of contribution `c` at `hit`: its material's temperature
    /// map where one applies, else the material's `temperature` (NaN: none).
    #[inline]
    pub fn temperature(&self, c: &Contribution, hit: &Hit) -> f32 {
        self.maps
            .temperature(c.material, hit)
            .unwrap_or(self.temperatures[c.material.index()])
    }

    /// Add the contributions of `evaluation` at `hit` to the pixel's sums, one value per
    /// band (or, for a curve at its material's own temperature, its weights to `sums`, whose
    /// spectra [`ShadingMaterials::sum_curves`] adds at the pixel's end): to `reflectance`
    /// Σₖ wₖ·ρₖ; to `shaded` (with a sun) Σₖ (`factor`·wₖ)·ρₖ; to `radiance` (with
    /// `[radiometry]`) Σₖ wₖ·(`direct`·Dₖ + Kₖ), `direct` = cos θ·visible, without the path
    /// radiance (docs/theory.md eq. 43).
    ///
    /// Each contribution's spectrum ρₖ is resolved once: a curve of its material's family with
    /// the curve's D and K made at load, or the texel spectrum of its reflectance image read in
    /// place, with D and K made here from the band terms (eq. 44). Where the material's
    /// temperature map applies, the emission is that of the map's temperature (eq. 45).
    ///
    /// A texel of a radiance image is added to `radiance` as it is (eq. 46) and to neither
    /// reflectance sum; the weight of such contributions is returned (the pixel's reflectance
    /// has no value where it is > 0, and its path radiance is left out for that share).
    ///
    /// On CPUs with AVX2 the band loops run eight bands a step instead of four (the portable
    /// build's SSE2): the same multiplications and additions in the same order, never fused,
    /// so the sums are the same bits.
    #[inline]
    #[allow(clippy::too_many_arguments)] // the pixel's sums and the hit's lighting, each once
    pub fn accumulate(
        &self,
        evaluation: &Evaluation,
        hit: &Hit,
        factor: f32,
        direct: f32,
        sums: &mut CurveSums,
        reflectance: &mut [f32],
        shaded: Option<&mut [f32]>,
        radiance: Option<&mut [f32]>,
    ) -> f32 {
        #[cfg(target_arch = "x86_64")]
        if self.lanes == Lanes::Avx2 {
            // SAFETY: `Lanes::Avx2` is only set when the CPU has AVX2 (`detect`, `with_lanes`).
            return unsafe {
                self.accumulate_avx2(
                    evaluation,
                    hit,
                    factor,
                    direct,
                    sums,
                    reflectance,
                    shaded,
                    radiance,
                )
            };
        }
        self.accumulate_bands(
            evaluation,
            hit,
            factor,
            direct,
            sums,
            reflectance,
            shaded,
            radiance,
        )
    }

    /// [`ShadingMaterials::accumulate`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    fn accumulate_avx2(
        &self,
        evaluation: &Evaluation,
        hit: &Hit,
        factor: f32,
        direct: f32,
        sums: &mut CurveSums,
        reflectance: &mut [f32],
        shaded: Option<&mut [f32]>,
        radiance: Option<&mut [f32]>,
    ) -> f32 {
        self.accumulate_bands(
            evaluation,
            hit,
            factor,
            direct,
            sums,
            reflectance,
            shaded,
            radiance,
        )
    }

    /// The body of [`ShadingMaterials::accumulate`], inlined into each build of it.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn accumulate_bands(
        &self,
        evaluation: &Evaluation,
        hit: &Hit,
        factor: f32,
        direct: f32,
        sums: &mut CurveSums,
        reflectance: &mut [f32],
        mut shaded: Option<&mut [f32]>,
        mut radiance: Option<&mut [f32]>,
    ) -> f32 {
        let n = self.n_bands;
        let reflectance = &mut reflectance[..n];
        let mut bypass = 0.0;
        for c in evaluation.contributions() {
            let material = &self.materials[c.material.index()];
            let w = c.weight;
            // E_b(T) at the temperature the map gives, if one applies here (eq. 45).
            let mapped = radiance.as_ref().and_then(|_| {
                let table = self.emission.as_ref()?;
                let t = self.maps.temperature(c.material, hit)?;
                Some(table.rows_at(t))
            });
            let Some(image) = c.image_map() else {
                let Some((e0, e1, f)) = mapped else {
                    // A curve at its material's own temperature: its weights join the curve's
                    // (summed over its bands at the pixel's end, `sum_curves`).
                    let (wf, wd) = (factor * w, w * direct);
                    if !sums.add(c.material, c.curve, w, wf, wd) {
                        self.sum_curves_bands(
                            sums,
                            reflectance,
                            shaded.as_deref_mut(),
                            radiance.as_deref_mut(),
                        );
                        sums.add(c.material, c.curve, w, wf, wd);
                    }
                    continue;
                };
                let rho = &material.curve(c.curve, n)[..n];
                add_reflectance(rho, w, factor * w, reflectance, shaded.as_deref_mut());
                let Some(l) = radiance.as_deref_mut() else {
                    continue;
                };
                // K at the map's temperature (docs/theory.md eq. 45, a band-level
                // approximation): the curve's K corrected by (1 − ρ_b)·(E_b(T) −
                // E_b(T_material)), on band means.
                let (l, wd) = (&mut l[..n], w * direct);
                let (d, k) = material.radiance_terms(c.curve, n);
                let (d, k, own) = (&d[..n], &k[..n], &material.band_emission[..n]);
                for i in 0..n {
                    let e = e0[i] + f * (e1[i] - e0[i]);
                    l[i] += wd * d[i] + w * (k[i] + (1.0 - rho[i]) * (e - own[i]));
                }
                continue;
            };
            let rho = &self.maps.spectrum(image, c.curve)[..n];
            if self.radiance_images[image] {
                // At-sensor radiance: the radiance product takes it as it is.
                if let Some(l) = radiance.as_deref_mut() {
                    for (a, &r) in l[..n].iter_mut().zip(rho) {
                        *a += w * r;
                    }
                }
                bypass += w;
                continue;
            }
            add_reflectance(rho, w, factor * w, reflectance, shaded.as_deref_mut());
            let Some(l) = radiance.as_deref_mut() else {
                continue;
            };
            let (l, wd) = (&mut l[..n], w * direct);
            let own = &material.band_emission[..n];
            let a = &material.band_direct[..n];
            let cr = &material.band_reflected[..n];
            for i in 0..n {
                let e = match mapped {
                    Some((e0, e1, f)) => e0[i] + f * (e1[i] - e0[i]),
                    None => own[i],
                };
                l[i] += wd * (rho[i] * a[i]) + w * (rho[i] * cr[i] + (1.0 - rho[i]) * e);
            }
        }
        bypass
    }

    /// Add the spectra of the curves `sums` holds, weighted by their summed weights, to the
    /// pixel's sums (reflectance, sunlit reflectance, radiance `D·w_direct + K·w`), and clear
    /// it: the band passes [`ShadingMaterials::accumulate`] left for the pixel's end
    /// (docs/theory.md eq. 54).
    pub fn sum_curves(
        &self,
        sums: &mut CurveSums,
        reflectance: &mut [f32],
        shaded: Option<&mut [f32]>,
        radiance: Option<&mut [f32]>,
    ) {
        #[cfg(target_arch = "x86_64")]
        if self.lanes == Lanes::Avx2 {
            // SAFETY: `Lanes::Avx2` is only set when the CPU has AVX2 (`detect`, `with_lanes`).
            return unsafe { self.sum_curves_avx2(sums, reflectance, shaded, radiance) };
        }
        self.sum_curves_bands(sums, reflectance, shaded, radiance)
    }

    /// [`ShadingMaterials::sum_curves`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn sum_curves_avx2(
        &self,
        sums: &mut CurveSums,
        reflectance: &mut [f32],
        shaded: Option<&mut [f32]>,
        radiance: Option<&mut [f32]>,
    ) {
        self.sum_curves_bands(sums, reflectance, shaded, radiance)
    }

    /// The body of [`ShadingMaterials::sum_curves`], inlined into each build of it.
    #[inline(always)]
    fn sum_curves_bands(
        &self,
        sums: &mut CurveSums,
        reflectance: &mut [f32],
        mut shaded: Option<&mut [f32]>,
        mut radiance: Option<&mut [f32]>,
    ) {
        let n = self.n_bands;
        for s in sums.held() {
            let material = &self.materials[s.material.index()];
            let rho = &material.curve(s.curve, n)[..n];
            add_reflectance(
                rho,
                s.weight,
                s.shaded,
                &mut reflectance[..n],
                shaded.as_deref_mut(),
            );
            if let Some(l) = radiance.as_deref_mut() {
                let (d, k) = material.radiance_terms(s.curve, n);
                let (l, d, k) = (&mut l[..n], &d[..n], &k[..n]);
                for i in 0..n {
                    l[i] += s.direct * d[i] + s.weight * k[i];
                }
            }
        }
        sums.clear();
    }
}

/// Add `w·ρ` to the reflectance sums and `wf·ρ` (the sunlit weight) to the sunlit ones.
#[inline(always)]
fn add_reflectance(
    rho: &[f32],
    w: f32,
    wf: f32,
    reflectance: &mut [f32],
    shaded: Option<&mut [f32]>,
) {
    for (a, &r) in reflectance.iter_mut().zip(rho) {
        *a += w * r;
    }
    if let Some(s) = shaded {
        for (a, &r) in s[..rho.len()].iter_mut().zip(rho) {
            *a += wf * r;
        }
    }
}
