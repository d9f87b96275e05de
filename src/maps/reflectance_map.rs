//! `type = "reflectance"`: a hyperspectral reflectance image whose every texel *is* the
//! material's reflectance curve there (docs/theory.md eq. 36) — its configuration, its loading
//! and its evaluation.
//!
//! ```toml
//! [[map]]
//! type = "reflectance"
//! attach_to = ["terrain"]
//! image = "images/site_reflectance.hdr"   # ENVI, with `wavelength` in its header
//! projector = { type = "drape", georeferenced = true }
//! sampling = "bilinear"                   # or "nearest" (the default)
//! ```
//!
//! The spectra are resampled to the sensor's bands once, when the scene is loaded, like any
//! curve, and kept as one band-interleaved (BIP) array: a hit reads its texel's spectrum in
//! place, one row of that array.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::chain::MapSetBuilder;
use super::kind::{
    LoadContext, MapKind, SpectrumLevel, SpectrumQuantity, TexelWeights, map_kind_common,
};
use super::load::{attach_to, in_map};
use crate::error::{Error, Result};
use crate::io::envi::{EnviHeader, locate_envi_files};
use crate::io::raster::{BandSelection, Raster, RasterKind, Samples, read_raster};
use crate::project::{Projector, ProjectorConfig, Sampling};
use crate::spectral::Wavelengths;
use crate::trace::Hit;

/// `type = "reflectance"`: an ENVI image of reflectance spectra.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReflectanceMapConfig {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    pub attach_to: Vec<String>,
    /// An ENVI image (header or data file) whose header lists `wavelength`.
    pub image: PathBuf,
    pub projector: ProjectorConfig,
    /// `nearest` (default) or `bilinear` (the four texel spectra around the point, blended).
    #[serde(default)]
    pub sampling: Sampling,
}

impl MapKind for ReflectanceMapConfig {
    map_kind_common!("reflectance map", image);

    fn load(&self, cx: &LoadContext<'_>, builder: &mut MapSetBuilder) -> Result<()> {
        let (map, attach) = self.build(cx, SpectrumQuantity::Reflectance)?;
        builder.add_spectrum_level(map, &attach)
    }
}

impl ReflectanceMapConfig {
    /// The map of texels holding `quantity` and the materials it attaches to: the image read
    /// with its wavelengths (its `reflectance scale factor` applied to reflectance only).
    pub(super) fn build(
        &self,
        cx: &LoadContext<'_>,
        quantity: SpectrumQuantity,
    ) -> Result<(ReflectanceMap, Vec<crate::geometry::MaterialId>)> {
        let attach = attach_to(&self.attach_to, cx)?;
        let path = cx.base_dir.join(&self.image);
        let mut spectra = SpectralImage::read(&path).map_err(|e| in_map(cx.what, e))?;
        if quantity != SpectrumQuantity::Reflectance {
            spectra.scale_factor = 1.0;
        }
        let projector = self
            .projector
            .build_on(&spectra.raster)
            .map_err(|e| in_map(cx.what, e))?;
        let map = ReflectanceMap::new(cx.name, spectra, projector, self.sampling)
            .map_err(|e| in_map(cx.what, e))?;
        Ok((map.holding(quantity), attach))
    }
}

/// A spectral image as read: its samples, its wavelengths and how to scale and mask its values.
#[derive(Debug)]
pub struct SpectralImage {
    pub raster: Raster,
    pub wavelengths: Wavelengths,
    /// The header's `reflectance scale factor` (values are divided by it), else 1.
    pub scale_factor: f64,
    /// The header's `data ignore value`: texels holding it in any band carry no spectrum.
    pub ignore: Option<f64>,
}

impl SpectralImage {
    /// Read an ENVI image with its wavelengths; an image of another format, or one whose header
    /// has no `wavelength`, is refused (a texel's values mean nothing without them).
    pub fn read(path: &Path) -> Result<SpectralImage> {
        if RasterKind::of(path)? != RasterKind::Envi {
            return Err(Error::invalid(format!(
                "{} has no band wavelengths: a spectrum image map needs an ENVI image whose \
                 header lists `wavelength` (and `wavelength units`)",
                path.display()
            )));
        }
        let (header_path, _) = locate_envi_files(path)?;
        let header = EnviHeader::read(&header_path)?;
        let Some(um) = header
            .wavelengths_um()
            .map_err(|e| e.context(header_path.display()))?
        else {
            return Err(Error::invalid(format!(
                "{}: the header has no `wavelength` list: a spectrum image map needs the \
                 wavelength of every band (one per band, with `wavelength units`)",
                header_path.display()
            )));
        };
        let wavelengths = Wavelengths::new(um).map_err(|e| e.context(header_path.display()))?;
        let scale_factor = match header
            .extra
            .iter()
            .find(|(k, _)| k == "reflectance scale factor")
        {
            None => 1.0,
            Some((_, v)) => match v.trim().parse::<f64>() {
                Ok(f) if f.is_finite() && f > 0.0 => f,
                _ => {
                    return Err(Error::parse(
                        &header_path,
                        None,
                        format!("reflectance scale factor = {v}: expected a number > 0"),
                    ));
                }
            },
        };
        let raster = read_raster(path, BandSelection::All)?;
        Ok(SpectralImage {
            raster,
            wavelengths,
            scale_factor,
            ignore: header.data_ignore_value,
        })
    }
}

/// A reflectance image map: per texel a spectrum, band-interleaved.
#[derive(Debug, Clone)]
pub struct ReflectanceMap {
    name: String,
    projector: Projector,
    sampling: Sampling,
    wavelengths: Wavelengths,
    /// Values per texel (the image's bands, then the sensor's once resampled).
    n_bands: usize,
    /// `spectra[t·n_bands .. (t+1)·n_bands]` is the spectrum of texel t (row-major).
    spectra: Vec<f32>,
    /// Per texel, whether it carries a spectrum (`None`: all do).
    valid: Option<Vec<bool>>,
    /// What the texels hold.
    quantity: SpectrumQuantity,
}

impl ReflectanceMap {
    /// The map of `image`, scaled by its reflectance scale factor, its ignored texels masked.
    pub fn new(
        name: &str,
        image: SpectralImage,
        projector: Projector,
        sampling: Sampling,
    ) -> Result<Self> {
        let r = &image.raster;
        let (w, h, b) = (r.width(), r.height(), r.bands());
        if b != image.wavelengths.len() {
            return Err(Error::invalid(format!(
                "{} has {b} bands but {} wavelengths",
                r.source().display(),
                image.wavelengths.len()
            )));
        }
        let texels = w * h;
        if texels > u32::MAX as usize {
            return Err(Error::invalid(format!(
                "{} has {texels} texels: at most {} are supported",
                r.source().display(),
                u32::MAX
            )));
        }
        let value = |i: usize| -> f64 {
            match r.samples() {
                Samples::U8(v) => v[i] as f64,
                Samples::U16(v) => v[i] as f64,
                Samples::F32(v) => v[i] as f64,
            }
        };
        // Band-sequential in, band-interleaved out.
        let mut spectra = vec![0f32; texels * b];
        let mut valid = image.ignore.map(|_| vec![true; texels]);
        for k in 0..b {
            for t in 0..texels {
                let v = value(k * texels + t);
                if let (Some(ignore), Some(valid)) = (image.ignore, valid.as_mut())
                    && v == ignore
                {
                    valid[t] = false;
                }
                spectra[t * b + k] = (v / image.scale_factor) as f32;
            }
        }
        if valid.as_ref().is_some_and(|v| v.iter().all(|ok| !ok)) {
            return Err(Error::invalid(format!(
                "{}: every texel holds the data ignore value {}: the image carries no spectrum",
                r.source().display(),
                image.ignore.unwrap_or_default()
            )));
        }
        Ok(ReflectanceMap {
            name: name.to_string(),
            projector,
            sampling,
            wavelengths: image.wavelengths,
            n_bands: b,
            spectra,
            valid,
            quantity: SpectrumQuantity::Reflectance,
        })
    }

    /// The same map, its texels holding `quantity`.
    pub fn holding(self, quantity: SpectrumQuantity) -> Self {
        ReflectanceMap { quantity, ..self }
    }

    #[inline]
    fn is_valid(&self, texel: usize) -> bool {
        self.valid.as_ref().is_none_or(|v| v[texel])
    }
}

impl SpectrumLevel for ReflectanceMap {
    fn name(&self) -> &str {
        &self.name
    }
    fn label(&self) -> &'static str {
        match self.quantity {
            SpectrumQuantity::Reflectance => "reflectance map",
            SpectrumQuantity::Radiance => "radiance map",
        }
    }
    fn projector(&self) -> &Projector {
        &self.projector
    }
    fn quantity(&self) -> SpectrumQuantity {
        self.quantity
    }

    /// The texel that contains the hit, or the four around it with their bilinear weights
    /// (eq. 22; zero weights and ignored texels left out, the rest renormalised when the
    /// evaluation is finished). `None` off the image under `none` or where every texel is
    /// ignored: the material's own curve applies there.
    #[inline]
    fn texels_at(&self, hit: &Hit) -> Option<TexelWeights> {
        let frame = self.projector.frame();
        match self.sampling {
            Sampling::Nearest => {
                let t = frame.index(self.projector.nearest(hit)?);
                self.is_valid(t).then(|| TexelWeights::one(t as u32))
            }
            Sampling::Bilinear => {
                let b = self.projector.bilinear(hit)?;
                let mut out = TexelWeights::one(0);
                out.len = 0;
                for (texel, w) in b.texels.iter().zip(b.weights) {
                    let t = frame.index(*texel);
                    if w > 0.0 && self.is_valid(t) {
                        out.texels[out.len] = t as u32;
                        out.weights[out.len] = w;
                        out.len += 1;
                    }
                }
                (out.len > 0).then_some(out)
            }
        }
    }

    fn max_texels(&self) -> usize {
        match self.sampling {
            Sampling::Nearest => 1,
            Sampling::Bilinear => 4,
        }
    }

    fn wavelengths(&self) -> &Wavelengths {
        &self.wavelengths
    }

    /// Band b of texel t becomes Σⱼ wⱼ·s_t[j] over the band's (j, wⱼ) (docs/theory.md eq. 26
    /// for a Gaussian sensor, linear interpolation without FWHM): texel after texel, into a new
    /// array of the sensor's band count.
    fn resample(&mut self, centres: &Wavelengths, bands: &[Vec<(usize, f64)>]) {
        let texels = self.spectra.len() / self.n_bands.max(1);
        let mut out = Vec::with_capacity(texels * bands.len());
        for s in self.spectra.chunks_exact(self.n_bands) {
            out.extend(
                bands
                    .iter()
                    .map(|band| band.iter().map(|&(j, w)| w * s[j] as f64).sum::<f64>() as f32),
            );
        }
        self.spectra = out;
        self.n_bands = bands.len();
        self.wavelengths = centres.clone();
    }

    #[inline]
    fn spectrum(&self, texel: u32) -> &[f32] {
        let start = texel as usize * self.n_bands;
        &self.spectra[start..start + self.n_bands]
    }
}
