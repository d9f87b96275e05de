//! Planck's law: the spectral radiance of a blackbody (docs/theory.md eq. 41).

/// Planck constant, J s (SI 2019, exact).
const H: f64 = 6.626_070_15e-34;
/// Speed of light in vacuum, m s⁻¹ (exact).
const C: f64 = 299_792_458.0;
/// Boltzmann constant, J K⁻¹ (SI 2019, exact).
const K: f64 = 1.380_649e-23;

/// Spectral radiance of a blackbody at `kelvin` and `wavelength_um` (µm), in
/// W m⁻² sr⁻¹ µm⁻¹ (docs/theory.md eq. 41):
///
/// B(λ, T) = 2hc² / λ⁵ · 1 / (exp(hc / λkT) − 1),
///
/// evaluated in SI units (λ in m, B per m of wavelength) and divided by 10⁶ for "per µm";
/// `expm1` keeps the long-wavelength end (hc/λkT ≪ 1) exact. B = 0 at T = 0.
#[inline]
pub fn planck_radiance(wavelength_um: f64, kelvin: f64) -> f64 {
    if kelvin <= 0.0 {
        return 0.0;
    }
    let lambda = wavelength_um * 1e-6;
    let x = H * C / (lambda * K * kelvin);
    2.0 * H * C * C / lambda.powi(5) / x.exp_m1() * 1e-6
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn planck_matches_published_values() {
        // 300 K at 10 µm: 9.924 W m⁻² sr⁻¹ µm⁻¹ (e.g. the SpectralCalc blackbody calculator).
        let b = planck_radiance(10.0, 300.0);
        assert!((b - 9.9248).abs() < 1e-3, "{b}");
        // The Sun as a 5778 K blackbody peaks (Wien: 2897.77 µm K / T) at 0.5015 µm.
        let peak = 2_897.771_955 / 5778.0;
        let at = |d: f64| planck_radiance(peak + d, 5778.0);
        assert!(at(0.0) > at(0.001) && at(0.0) > at(-0.001));
        // Stefan–Boltzmann: π ∫ B dλ = σT⁴ (σ = 5.670374419e-8 W m⁻² K⁻⁴), by the trapezoid
        // rule on 0.1–1000 µm in steps of 0.001 µm, at 300 K.
        let (t, mut sum) = (300.0, 0.0);
        let n = 999_900;
        for i in 0..=n {
            let w = if i == 0 || i == n { 0.5 } else { 1.0 };
            sum += w * planck_radiance(0.1 + 0.001 * i as f64, t);
        }
        let exitance = std::f64::consts::PI * sum * 0.001;
        let sigma_t4 = 5.670_374_419e-8 * t.powi(4);
        assert!(
            (exitance / sigma_t4 - 1.0).abs() < 2e-4,
            "{exitance} vs {sigma_t4}"
        );
        assert_eq!(planck_radiance(10.0, 0.0), 0.0);
    }
}
