//! At-sensor radiance (docs/theory.md §9, docs/radiometry.md): the Sun, the atmosphere, the
//! materials' temperatures, and — once per family, at load — every curve's band-integrated
//! radiance terms, so that a ray adds a few multiply-adds per band.
//!
//! For a Lambertian surface of reflectance ρ and emissivity ε = 1 − ρ at temperature T
//! (docs/theory.md eq. 40),
//!
//! L(λ) = τ_v·[ρ/π·(E_sun·τ_s·cos θ·visible + E_sky) + ρ·L_down + ε·B(λ, T)] + L_path.
//!
//! L is affine in `cos θ·visible`, the only factor that changes from ray to ray for a given
//! curve, so a band b of the sensor (response g_b, eq. 26) sees
//!
//! L_b = cos θ·visible · D_b + K_b + P_b,
//!
//! D_b = ∫ g_b τ_v τ_s E_sun ρ/π, K_b = ∫ g_b τ_v (ρ E_sky/π + ρ L_down + (1 − ρ) B(λ, T)),
//! P_b = ∫ g_b L_path (eq. 43). The integrands are formed on the union of the curve's, the
//! solar table's and the atmosphere table's wavelengths (each input linear between its own
//! points, so every product is exact at the union's points) and integrated by eq. 26 on that
//! union grid; a band without FWHM takes the products at its centre. Planck's law is evaluated
//! at every union point for the material's own temperature, so emission is exact too.

mod atmosphere;
mod solar;
mod sun_distance;
mod table;

pub use atmosphere::Atmosphere;
pub use solar::SolarSource;
pub use sun_distance::earth_sun_distance;
pub use table::Tabulated;

use std::f64::consts::PI;
use std::path::PathBuf;

use super::sensor::{Sensor, gaussian_weights};
use crate::error::Result;
use crate::spectral::{CurveFamily, Wavelengths, planck_radiance};

/// `[radiometry]`, loaded: the solar irradiance at the scene's Earth–Sun distance and the
/// atmosphere, both checked to cover the sensor's bands.
#[derive(Debug, Clone, PartialEq)]
pub struct Radiometry {
    pub solar_source: SolarSource,
    /// Earth–Sun distance, AU.
    pub earth_sun_distance: f64,
    /// E_sun: the solar spectrum at 1 AU divided by d² (eq. 42), W m⁻² µm⁻¹.
    pub solar: Tabulated,
    /// `None`: the top of the atmosphere (τ_s = τ_v = 1, no sky, no path radiance).
    pub atmosphere: Option<Atmosphere>,
    /// The atmosphere table's file, when there is one.
    pub atmosphere_file: Option<PathBuf>,
}

impl Radiometry {
    /// The solar spectrum of `solar` scaled to `earth_sun_distance` (AU), with `atmosphere`
    /// (its file and table); each table must cover the range the `sensor`'s bands need.
    pub fn new(
        solar: SolarSource,
        earth_sun_distance: f64,
        atmosphere: Option<(PathBuf, Atmosphere)>,
        sensor: &Sensor,
    ) -> Result<Radiometry> {
        let mut spectrum = solar.read()?;
        let needed = sensor.required_range();
        table::check_covers(
            &format!("solar spectrum {}", solar.describe()),
            &spectrum.grid,
            needed,
        )?;
        if let Some((path, a)) = &atmosphere {
            table::check_covers(
                &format!("atmosphere table {}", path.display()),
                &a.sun_transmittance.grid,
                needed,
            )?;
        }
        let inverse_square = 1.0 / (earth_sun_distance * earth_sun_distance);
        spectrum
            .values
            .iter_mut()
            .for_each(|v| *v *= inverse_square);
        let (atmosphere_file, atmosphere) = atmosphere.unzip();
        Ok(Radiometry {
            solar_source: solar,
            earth_sun_distance,
            solar: spectrum,
            atmosphere,
            atmosphere_file,
        })
    }

    /// The grids the products are formed on besides a curve's own: the solar table's and the
    /// atmosphere table's.
    fn grids(&self) -> Vec<&Wavelengths> {
        let mut g = vec![&self.solar.grid];
        if let Some(a) = &self.atmosphere {
            g.push(&a.sun_transmittance.grid);
        }
        g
    }

    /// P_b of eq. 43 for every band: the path radiance as the sensor sees it (0 without an
    /// atmosphere).
    pub fn path_radiance(&self, sensor: &Sensor) -> Result<Vec<f64>> {
        let Some(a) = &self.atmosphere else {
            return Ok(vec![0.0; sensor.n_bands()]);
        };
        let bands = BandIntegrator::new(sensor, &self.grids())?;
        let p: Vec<f64> = bands
            .nodes()
            .iter()
            .map(|&x| a.path_radiance.at(x))
            .collect();
        Ok((0..sensor.n_bands())
            .map(|b| bands.integrate(b, &p))
            .collect())
    }

    /// Per wavelength of `nodes`: a = τ_v τ_s E_sun / π, c = τ_v (E_sky/π + L_down) and
    /// e = τ_v B(λ, T) (0 without a temperature), the factors of eq. 43's integrands.
    fn node_terms(
        &self,
        nodes: &[f64],
        temperature: Option<f64>,
    ) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let atm = self.atmosphere.as_ref();
        let at = |t: Option<&Tabulated>, x: f64, none: f64| t.map_or(none, |t| t.at(x));
        let mut a = Vec::with_capacity(nodes.len());
        let mut c = Vec::with_capacity(nodes.len());
        let mut e = Vec::with_capacity(nodes.len());
        for &x in nodes {
            let tau_v = at(atm.map(|a| &a.view_transmittance), x, 1.0);
            let tau_s = at(atm.map(|a| &a.sun_transmittance), x, 1.0);
            let sky = at(atm.map(|a| &a.sky_irradiance), x, 0.0);
            let down = at(atm.map(|a| &a.downwelling), x, 0.0);
            a.push(tau_v * tau_s * self.solar.at(x) / PI);
            c.push(tau_v * (sky / PI + down));
            e.push(temperature.map_or(0.0, |t| tau_v * planck_radiance(x, t)));
        }
        (a, c, e)
    }

    /// D_b and K_b of eq. 43 for every curve of `family` (at its own resolution) and band of
    /// `sensor`, with emission at `temperature` (K; `None`: no emission).
    pub fn curve_terms(
        &self,
        sensor: &Sensor,
        family: &CurveFamily,
        temperature: Option<f64>,
    ) -> Result<RadianceTerms> {
        let mut grids = self.grids();
        grids.push(family.wavelengths());
        let bands = BandIntegrator::new(sensor, &grids)?;
        let (a, c, e) = self.node_terms(bands.nodes(), temperature);
        // Per band and weight wⱼ: D = Σ wⱼaⱼ·ρⱼ, K = Σ wⱼeⱼ + Σ wⱼ(cⱼ − eⱼ)·ρⱼ.
        let n_bands = sensor.n_bands();
        let mut direct_w = Vec::with_capacity(n_bands);
        let mut base_w = Vec::with_capacity(n_bands);
        let mut base_0 = Vec::with_capacity(n_bands);
        for b in 0..n_bands {
            let w = &bands.weights[b];
            direct_w.push(w.iter().map(|&(j, wj)| (j, wj * a[j])).collect::<Vec<_>>());
            base_w.push(
                w.iter()
                    .map(|&(j, wj)| (j, wj * (c[j] - e[j])))
                    .collect::<Vec<_>>(),
            );
            base_0.push(w.iter().map(|&(j, wj)| wj * e[j]).sum::<f64>());
        }
        let rho_on_nodes = family.resample(&bands.nodes)?;
        let mut terms = RadianceTerms {
            bands: self.band_terms(sensor, temperature)?,
            n_bands,
            direct: Vec::with_capacity(family.n_curves() * n_bands),
            base: Vec::with_capacity(family.n_curves() * n_bands),
        };
        for i in 0..family.n_curves() {
            let rho = rho_on_nodes.curve(i);
            let dot = |w: &[(usize, f64)]| w.iter().map(|&(j, wj)| wj * rho[j]).sum::<f64>();
            for b in 0..n_bands {
                terms.direct.push(dot(&direct_w[b]));
                terms.base.push(base_0[b] + dot(&base_w[b]));
            }
        }
        Ok(terms)
    }
    /// The terms of eq. 43 for a reflectance known only on the sensor's bands (a reflectance
    /// image's texel, resampled at load): per band b, with aⱼ, cⱼ, eⱼ as in
    /// [`curve_terms`](Self::curve_terms) on the union of the solar and atmosphere grids,
    /// A_b = Σ wⱼaⱼ, C_b = Σ wⱼcⱼ and E_b = Σ wⱼeⱼ at `temperature` (K; `None`: 0), so that a
    /// band value ρ_b has D_b = ρ_b·A_b and K_b = E_b + ρ_b·(C_b − E_b) (eq. 44): eq. 43 for a
    /// ρ constant across each band's response.
    pub fn band_terms(&self, sensor: &Sensor, temperature: Option<f64>) -> Result<BandTerms> {
        let bands = BandIntegrator::new(sensor, &self.grids())?;
        let (a, c, e) = self.node_terms(bands.nodes(), temperature);
        let n = sensor.n_bands();
        Ok(BandTerms {
            direct: (0..n).map(|b| bands.integrate(b, &a)).collect(),
            reflected: (0..n).map(|b| bands.integrate(b, &c)).collect(),
            emission: (0..n).map(|b| bands.integrate(b, &e)).collect(),
        })
    }
    /// E_b(T) of eq. 44 for every band, tabulated over `lo..=hi` K for the temperatures a
    /// temperature map gives at a hit (eq. 45): see [`EmissionTable`].
    pub fn emission_table(&self, sensor: &Sensor, lo: f64, hi: f64) -> Result<EmissionTable> {
        let bands = BandIntegrator::new(sensor, &self.grids())?;
        let n_bands = sensor.n_bands();
        let steps = ((hi - lo) / EmissionTable::STEP).ceil();
        let n = (steps as usize + 1).clamp(2, EmissionTable::MAX_ROWS);
        let step = ((hi - lo) / (n - 1) as f64).max(f64::MIN_POSITIVE);
        let tau_v: Vec<f64> = bands
            .nodes()
            .iter()
            .map(|&x| {
                self.atmosphere
                    .as_ref()
                    .map_or(1.0, |a| a.view_transmittance.at(x))
            })
            .collect();
        let mut values = Vec::with_capacity(n * n_bands);
        for r in 0..n {
            let t = lo + step * r as f64;
            let e: Vec<f64> = bands
                .nodes()
                .iter()
                .zip(&tau_v)
                .map(|(&x, tv)| tv * planck_radiance(x, t))
                .collect();
            values.extend((0..n_bands).map(|b| bands.integrate(b, &e) as f32));
        }
        Ok(EmissionTable {
            lo,
            step,
            rows: n,
            n_bands,
            values,
        })
    }
}

/// E_b(T) = ∫ g_b τ_v B(λ, T) of eq. 44 for every band, on a grid of temperatures
/// `lo + k·step` (at most [`MAX_ROWS`](Self::MAX_ROWS) rows, steps of at most
/// [`STEP`](Self::STEP) K when that fits), linear between rows (eq. 45): what a ray needs for an
/// emission at the temperature a map gives, without Planck's law per hit. The relative error
/// of the linear step is about step²/8·(c₂/λT²)², below 10⁻⁷ in the thermal infrared at 300 K
/// with 0.01 K steps.
#[derive(Debug, Clone, PartialEq)]
pub struct EmissionTable {
    pub lo: f64,
    pub step: f64,
    pub rows: usize,
    pub n_bands: usize,
    /// Row after row, `n_bands` values each, W m⁻² sr⁻¹ µm⁻¹.
    pub values: Vec<f32>,
}

impl EmissionTable {
    /// The finest step, K.
    pub const STEP: f64 = 0.01;
    /// The most rows (4096 × 200 bands = 3.3 MB).
    pub const MAX_ROWS: usize = 4096;

    /// The two rows around `t` (K, clamped to the table) and the weight of the upper one.
    #[inline]
    pub fn rows_at(&self, t: f32) -> (&[f32], &[f32], f32) {
        let x = ((t as f64 - self.lo) / self.step).clamp(0.0, (self.rows - 1) as f64);
        let r = (x as usize).min(self.rows - 2);
        let n = self.n_bands;
        (
            &self.values[r * n..(r + 1) * n],
            &self.values[(r + 1) * n..(r + 2) * n],
            (x - r as f64) as f32,
        )
    }
}

/// The per-band terms of eq. 44 (see [`Radiometry::band_terms`]), W m⁻² sr⁻¹ µm⁻¹.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BandTerms {
    /// A_b: the direct sun's radiance per unit reflectance and unit cos θ·visible.
    pub direct: Vec<f64>,
    /// C_b: sky and downwelling radiance per unit reflectance.
    pub reflected: Vec<f64>,
    /// E_b: the emission of a blackbody at the material's temperature (0 without one).
    pub emission: Vec<f64>,
}

/// D_b and K_b of eq. 43, curve after curve (`n_curves × n_bands`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RadianceTerms {
    pub n_bands: usize,
    /// D: the radiance of the direct sun per unit cos θ·visible, W m⁻² sr⁻¹ µm⁻¹.
    pub direct: Vec<f64>,
    /// K: sky, downwelling and emission, W m⁻² sr⁻¹ µm⁻¹ (path radiance not included).
    pub base: Vec<f64>,
    /// The terms of a reflectance given on the sensor's bands (a reflectance image's texels) at
    /// the material's temperature (eq. 44).
    pub bands: BandTerms,
}

/// The union grid of several spectra over the range the sensor needs, and each band's
/// weights on it (eq. 26, or the band centre without FWHM).
struct BandIntegrator {
    nodes: Wavelengths,
    weights: Vec<Vec<(usize, f64)>>,
}

impl BandIntegrator {
    /// Every point of `grids` strictly inside the sensor's range, that range's ends, and —
    /// for bands without FWHM — the band centres (where those bands sample).
    fn new(sensor: &Sensor, grids: &[&Wavelengths]) -> Result<BandIntegrator> {
        let (lo, hi) = sensor.required_range();
        let centres = sensor.wavelengths().as_slice();
        let mut v = vec![lo, hi];
        for g in grids {
            v.extend(g.as_slice().iter().filter(|&&x| x > lo && x < hi));
        }
        if sensor.fwhm().is_none() {
            v.extend_from_slice(centres);
        }
        v.sort_by(f64::total_cmp);
        v.dedup_by(|b, a| (*b - *a).abs() <= 1e-12 * a.abs().max(1.0));
        let nodes = Wavelengths::new(v)?;
        let weights = match sensor.fwhm() {
            Some(f) => centres
                .iter()
                .zip(f)
                .map(|(&c, &f)| gaussian_weights(&nodes, c, f))
                .collect::<Result<_>>()?,
            None => centres
                .iter()
                .map(|&c| {
                    let g = nodes.as_slice();
                    let j = g.partition_point(|&x| x < c).min(g.len() - 1);
                    let j = if j > 0 && (g[j - 1] - c).abs() < (g[j] - c).abs() {
                        j - 1
                    } else {
                        j
                    };
                    vec![(j, 1.0)]
                })
                .collect(),
        };
        Ok(BandIntegrator { nodes, weights })
    }

    fn nodes(&self) -> &[f64] {
        self.nodes.as_slice()
    }

    /// Band `b` of a spectrum given at the nodes.
    fn integrate(&self, b: usize, values: &[f64]) -> f64 {
        self.weights[b].iter().map(|&(j, w)| w * values[j]).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn flat_family(grid: Vec<f64>, rho: f64) -> CurveFamily {
        let n = grid.len();
        CurveFamily::new(
            Wavelengths::new(grid).unwrap(),
            vec!["flat".into()],
            vec![rho; n],
        )
        .unwrap()
    }

    #[test]
    fn a_blackbody_gives_plancks_radiance_and_a_white_lambertian_e_over_pi() {
        let sensor = Sensor::gaussian(Wavelengths::new(vec![10.0]).unwrap(), vec![0.001]).unwrap();
        // A user solar file reaching 12 µm (E-490 does).
        let r = Radiometry::new(SolarSource::E490, 1.0, None, &sensor).unwrap();
        let black = flat_family(vec![9.0, 11.0], 0.0);
        let t = r.curve_terms(&sensor, &black, Some(300.0)).unwrap();
        assert!((t.base[0] / 9.9248 - 1.0).abs() < 1e-3, "{}", t.base[0]);
        assert_eq!(t.direct[0], 0.0);
        // ρ = 1 at 0.55 µm, no FWHM: D = E_sun(0.55)/π exactly, no emission (ε = 0).
        let sensor = Sensor::linear(Wavelengths::new(vec![0.55]).unwrap());
        let r = Radiometry::new(SolarSource::E490, 2.0, None, &sensor).unwrap();
        let white = flat_family(vec![0.4, 0.7], 1.0);
        let t = r.curve_terms(&sensor, &white, Some(300.0)).unwrap();
        let e = SolarSource::E490.read().unwrap().at(0.55);
        assert!((t.direct[0] - e / 4.0 / PI).abs() < 1e-12 * e);
        assert_eq!(t.base[0], 0.0);
    }
}
