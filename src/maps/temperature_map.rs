//! `type = "temperature"`: an image of surface temperatures that overrides the material's
//! `temperature` where it covers (docs/theory.md eq. 45) — its configuration, its loading and its
//! evaluation. It feeds the thermal emission ε·B(λ, T) of the radiance (eq. 40) and the
//! `temperature` truth.
//!
//! ```toml
//! [[map]]
//! type = "temperature"
//! attach_to = ["asphalt"]
//! image = "maps/asphalt_temperature.tif"  # 16-bit: T = gain·DC + offset
//! units = "C"                             # or "K" (the default)
//! gain = 0.01
//! offset = -20.0
//! projector = { type = "drape", insert = [0.0, 0.0], gsd = 0.5 }
//! ```

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::chain::MapSetBuilder;
use super::kind::{LoadContext, MapKind, TemperatureLevel, map_kind_common};
use super::load::{attach_to, in_map, read_image};
use crate::error::{Error, Result};
use crate::io::raster::{Raster, Samples};
use crate::project::{Projector, ProjectorConfig, Sampling};
use crate::trace::Hit;

/// 0 °C in kelvin.
const ZERO_CELSIUS: f64 = 273.15;

/// The unit of a temperature map's values (after gain and offset).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum TemperatureUnits {
    /// Kelvin.
    #[default]
    #[serde(rename = "K")]
    Kelvin,
    /// Degrees Celsius.
    #[serde(rename = "C")]
    Celsius,
}

fn one() -> f64 {
    1.0
}

/// `type = "temperature"`: T = `gain`·DC + `offset` in `units` on the map's grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TemperatureMapConfig {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    pub attach_to: Vec<String>,
    /// A one-band image (8/16-bit with gain and offset, or float), or `band = k` of a
    /// multi-band one.
    pub image: PathBuf,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band: Option<usize>,
    pub projector: ProjectorConfig,
    /// `"K"` (default) or `"C"`: the unit of gain·DC + offset.
    #[serde(default)]
    pub units: TemperatureUnits,
    #[serde(default = "one")]
    pub gain: f64,
    #[serde(default)]
    pub offset: f64,
    /// `nearest` (default) or `bilinear` (the temperatures of the four texels around the
    /// point, blended).
    #[serde(default)]
    pub sampling: Sampling,
}

impl MapKind for TemperatureMapConfig {
    map_kind_common!("temperature map", image);

    fn load(&self, cx: &LoadContext<'_>, builder: &mut MapSetBuilder) -> Result<()> {
        let attach = attach_to(&self.attach_to, cx)?;
        for (key, v) in [("gain", self.gain), ("offset", self.offset)] {
            if !v.is_finite() {
                return Err(Error::invalid(format!(
                    "{}: {key} = {v}: expected a finite number",
                    cx.what
                )));
            }
        }
        let raster = read_image(&self.image, self.band, cx)?;
        let projector = self
            .projector
            .build_on(&raster)
            .map_err(|e| in_map(cx.what, e))?;
        let map = TemperatureMap::new(cx.name, &raster, self, projector)
            .map_err(|e| in_map(cx.what, e))?;
        builder.add_temperature_level(map, &attach)
    }
}

/// A temperature map: per texel the temperature in kelvin.
#[derive(Debug, Clone)]
pub struct TemperatureMap {
    name: String,
    projector: Projector,
    sampling: Sampling,
    /// Per texel (row-major), K.
    kelvin: Vec<f32>,
    /// The lowest and highest texel temperature, K.
    range: (f64, f64),
}

impl TemperatureMap {
    /// The temperatures of the one-band `raster`: eq. 45, every texel checked to be a finite
    /// temperature above 0 K.
    pub fn new(
        name: &str,
        raster: &Raster,
        config: &TemperatureMapConfig,
        projector: Projector,
    ) -> Result<Self> {
        let dc = |i: usize| -> f64 {
            match raster.samples() {
                Samples::U8(v) => v[i] as f64,
                Samples::U16(v) => v[i] as f64,
                Samples::F32(v) => v[i] as f64,
            }
        };
        let width = raster.width();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut kelvin = Vec::with_capacity(width * raster.height());
        for i in 0..width * raster.height() {
            let value = config.gain * dc(i) + config.offset;
            let k = match config.units {
                TemperatureUnits::Kelvin => value,
                TemperatureUnits::Celsius => value + ZERO_CELSIUS,
            };
            if !(k.is_finite() && k > 0.0) {
                let unit = match config.units {
                    TemperatureUnits::Kelvin => "K",
                    TemperatureUnits::Celsius => "°C",
                };
                return Err(Error::invalid(format!(
                    "{}: texel (col {}, row {}) has DC {} → {} {unit} ({k} K) with gain = {} \
                     and offset = {}: expected a finite temperature above 0 K",
                    raster.source().display(),
                    i % width,
                    i / width,
                    dc(i),
                    value,
                    config.gain,
                    config.offset,
                )));
            }
            lo = lo.min(k);
            hi = hi.max(k);
            kelvin.push(k as f32);
        }
        Ok(TemperatureMap {
            name: name.to_string(),
            projector,
            sampling: config.sampling,
            kelvin,
            range: (lo, hi),
        })
    }
}

impl TemperatureLevel for TemperatureMap {
    fn name(&self) -> &str {
        &self.name
    }
    fn label(&self) -> &'static str {
        "temperature map"
    }
    fn projector(&self) -> &Projector {
        &self.projector
    }
    fn range(&self) -> (f64, f64) {
        self.range
    }

    /// The temperature of the texel that contains the hit, or the bilinear blend of the four
    /// around it (eq. 22); `None` off the image under `none`.
    #[inline]
    fn temperature_at(&self, hit: &Hit) -> Option<f32> {
        let frame = self.projector.frame();
        match self.sampling {
            Sampling::Nearest => Some(self.kelvin[frame.index(self.projector.nearest(hit)?)]),
            Sampling::Bilinear => {
                let b = self.projector.bilinear(hit)?;
                let t: f64 = b
                    .texels
                    .iter()
                    .zip(b.weights)
                    .map(|(texel, w)| w * self.kelvin[frame.index(*texel)] as f64)
                    .sum();
                Some(t as f32)
            }
        }
    }
}
