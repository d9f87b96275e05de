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

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::chain::MapSetBuilder;
use super::kind::{
    LoadContext, MapKind, SpectrumLevel, SpectrumQuantity, TexelWeights, map_kind_common,
};
use super::load::{attach_to, in_map};
use super::reflectance_map::{ReflectanceMap, SpectralImage};
use crate::error::Result;
use crate::project::{Projector, ProjectorConfig, Sampling};
use crate::spectral::Wavelengths;
use crate::trace::Hit;

/// `type = "radiance"`: an ENVI image of at-sensor radiance spectra.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RadianceMapConfig {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    pub attach_to: Vec<String>,
    /// An ENVI image (header or data file) whose header lists `wavelength`; values in
    /// W m⁻² sr⁻¹ µm⁻¹.
    pub image: PathBuf,
    pub projector: ProjectorConfig,
    /// `nearest` (default) or `bilinear` (the four texel spectra around the point, blended).
    #[serde(default)]
    pub sampling: Sampling,
}

impl MapKind for RadianceMapConfig {
    map_kind_common!("radiance map", image);

    fn load(&self, cx: &LoadContext<'_>, builder: &mut MapSetBuilder) -> Result<()> {
        let attach = attach_to(&self.attach_to, cx)?;
        let path = cx.base_dir.join(&self.image);
        let mut spectra = SpectralImage::read(&path).map_err(|e| in_map(cx.what, e))?;
        // Radiance is taken as stored: a `reflectance scale factor` is not about it.
        spectra.scale_factor = 1.0;
        let projector = self
            .projector
            .build_on(&spectra.raster)
            .map_err(|e| in_map(cx.what, e))?;
        let map = ReflectanceMap::new(cx.name, spectra, projector, self.sampling)
            .map_err(|e| in_map(cx.what, e))?
            .holding(SpectrumQuantity::Radiance);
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
