//! The optional sun of `[illumination]`.

use glam::DVec3;

use crate::error::{Error, Result};

/// A sun at (zenith, azimuth) and the share of irradiance that comes from the sky.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Illumination {
    /// Degrees from the vertical, 0 ≤ zenith < 90.
    pub sun_zenith: f64,
    /// Degrees clockwise from north (+y) towards east (+x).
    pub sun_azimuth: f64,
    /// Fraction of the irradiance from the sky, 0..1: a shadowed point keeps this much.
    pub sky_fraction: f64,
}

impl Illumination {
    pub fn new(sun_zenith: f64, sun_azimuth: f64, sky_fraction: f64) -> Result<Illumination> {
        if !(sun_zenith.is_finite() && (0.0..90.0).contains(&sun_zenith)) {
            return Err(Error::invalid(format!(
                "sun_zenith = {sun_zenith}: expected degrees from the vertical, 0 ≤ zenith < 90 (the sun above the horizon)"
            )));
        }
        if !sun_azimuth.is_finite() {
            return Err(Error::invalid(format!(
                "sun_azimuth = {sun_azimuth}: expected degrees"
            )));
        }
        if !(sky_fraction.is_finite() && (0.0..=1.0).contains(&sky_fraction)) {
            return Err(Error::invalid(format!(
                "sky_fraction = {sky_fraction}: expected a fraction 0 ≤ f ≤ 1"
            )));
        }
        Ok(Illumination {
            sun_zenith,
            sun_azimuth,
            sky_fraction,
        })
    }

    /// Unit vector from the ground towards the sun:
    /// `(sin θz · sin φ, sin θz · cos φ, cos θz)` with θz the zenith and φ the azimuth.
    pub fn sun_direction(&self) -> DVec3 {
        let (sz, cz) = self.sun_zenith.to_radians().sin_cos();
        let (sa, ca) = self.sun_azimuth.to_radians().sin_cos();
        DVec3::new(sz * sa, sz * ca, cz)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sun_direction_follows_compass_azimuth() {
        let east = Illumination::new(90.0 - 1e-9, 90.0, 0.0)
            .unwrap()
            .sun_direction();
        assert!((east - DVec3::X).length() < 1e-6, "{east}");
        let overhead = Illumination::new(0.0, 123.0, 0.0).unwrap().sun_direction();
        assert!((overhead - DVec3::Z).length() < 1e-12);
        let d = Illumination::new(60.0, 180.0, 0.0).unwrap().sun_direction();
        assert!(
            (d - DVec3::new(0.0, -(3f64.sqrt()) / 2.0, 0.5)).length() < 1e-12,
            "{d}"
        );
        assert!(Illumination::new(90.0, 0.0, 0.2).is_err());
        assert!(Illumination::new(30.0, 0.0, 1.5).is_err());
    }
}
