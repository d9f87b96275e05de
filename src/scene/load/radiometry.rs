//! `[radiometry]`: the solar spectrum, the Earth–Sun distance (given, or from a date) and the
//! atmosphere (docs/radiometry.md), checked against the sensor's bands.

use super::Loader;
use crate::error::Result;
use crate::scene::config::SceneFile;
use crate::scene::radiometry::{Atmosphere, Radiometry, SolarSource, earth_sun_distance};
use crate::scene::sensor::Sensor;

impl Loader<'_> {
    pub(super) fn radiometry(
        &mut self,
        file: &SceneFile,
        sensor: &Sensor,
    ) -> Result<Option<Radiometry>> {
        let Some(section) = &file.radiometry else {
            if let Some(m) = file
                .materials
                .iter()
                .find(|m| m.get_ref().temperature.is_some())
            {
                self.warnings.push(format!(
                    "{}:{}: material '{}' has a `temperature`, but the scene has no \
                     [radiometry] section: no radiance (and no emission) is rendered",
                    self.src.path.display(),
                    self.line(m.span()),
                    m.get_ref().name.get_ref()
                ));
            }
            return Ok(None);
        };
        let c = section.get_ref();
        let solar = match &c.solar {
            None => SolarSource::E490,
            Some(s) => match s.get_ref().trim() {
                "e490" | "E490" => SolarSource::E490,
                "g173" | "G173" => SolarSource::G173,
                _ => SolarSource::File(self.existing(s, "[radiometry] solar spectrum")?),
            },
        };
        let distance = match (&c.earth_sun_distance, &c.date) {
            (Some(d), Some(_)) => {
                return Err(self.src.error_at(
                    d.span(),
                    "[radiometry]: both `earth_sun_distance` and `date`: give one of the two",
                ));
            }
            (Some(d), None) => {
                let v = *d.get_ref();
                if !(v.is_finite() && v > 0.0) {
                    return Err(self.src.error_at(
                        d.span(),
                        format!(
                            "[radiometry] earth_sun_distance = {v}: expected a positive distance in AU (about 0.983–1.017 for the Earth)"
                        ),
                    ));
                }
                v
            }
            (None, Some(date)) => earth_sun_distance(date.get_ref())
                .map_err(|e| self.at(date.span(), e.context("[radiometry]")))?,
            (None, None) => 1.0,
        };
        let atmosphere = match &c.atmosphere {
            Some(a) if a.get_ref().trim() != "none" => {
                let path = self.existing(a, "[radiometry] atmosphere table")?;
                let table = Atmosphere::read(&path)?;
                Some((path, table))
            }
            _ => None,
        };
        Radiometry::new(solar, distance, atmosphere, sensor)
            .map(Some)
            .map_err(|e| self.at(section.span(), e.context("[radiometry]")))
    }
}
