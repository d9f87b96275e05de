//! `type = "radiance"`: a hyperspectral image of at-sensor radiance whose every texel is the
//! radiance the sensor sees there, bypassing the radiometry (docs/theory.md eq. 46) — its
//! configuration, its loading and its evaluation (that of a reflectance image map, holding
//! another quantity).
//!
//! ```toml
//! [[map]]
//! type = "radiance"
//! attach_to = ["terrain"]
//! image = "images/site_radiance.hdr"   # ENVI, `wavelength` in its header, W m-2 sr-1 um-1
//! projector = { type = "drape", georeferenced = true }
//! ```

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::chain::MapSetBuilder;
use super::kind::{LoadContext, MapKind, SpectrumLevel, SpectrumQuantity, TexelWeights};
use super::reflectance_map::{ReflectanceMap, ReflectanceMapConfig};
use crate::error::Result;
use crate::project::{Projector, ProjectorConfig};
use crate::spectral::Wavelengths;
use crate::trace::Hit;

/// `type = "radiance"`: the keys of a reflectance image map (`image`: an ENVI image whose
/// header lists `wavelength`, values in W m⁻² sr⁻¹ µm⁻¹; `projector`; `sampling`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct RadianceMapConfig(pub ReflectanceMapConfig);

impl MapKind for RadianceMapConfig {
    fn label(&self) -> &'static str {
        "radiance map"
    }
    fn name(&self) -> Option<&str> {
        self.0.name()
    }
    fn attach_to(&self) -> &[String] {
        self.0.attach_to()
    }
    fn projector(&self) -> &ProjectorConfig {
        self.0.projector()
    }
    fn images(&self) -> Vec<&Path> {
        self.0.images()
    }

    fn load(&self, cx: &LoadContext<'_>, builder: &mut MapSetBuilder) -> Result<()> {
        let (map, attach) = self.0.build(cx, SpectrumQuantity::Radiance)?;
        builder.add_spectrum_level(RadianceMap(map), &attach)
    }
}

/// A radiance image map: a spectrum image whose texels are at-sensor radiance.
#[derive(Debug, Clone)]
pub struct RadianceMap(ReflectanceMap);

impl SpectrumLevel for RadianceMap {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn label(&self) -> &'static str {
        self.0.label()
    }
    fn projector(&self) -> &Projector {
        self.0.projector()
    }
    fn quantity(&self) -> SpectrumQuantity {
        self.0.quantity()
    }
    #[inline]
    fn texels_at(&self, hit: &Hit) -> Option<TexelWeights> {
        self.0.texels_at(hit)
    }
    fn max_texels(&self) -> usize {
        self.0.max_texels()
    }
    fn wavelengths(&self) -> &Wavelengths {
        self.0.wavelengths()
    }
    fn resample(&mut self, centres: &Wavelengths, bands: &[Vec<(usize, f64)>]) {
        self.0.resample(centres, bands)
    }
    #[inline]
    fn spectrum(&self, texel: u32) -> &[f32] {
        self.0.spectrum(texel)
    }
}
