//! Building a [`MapSet`] from the scene file's map configurations: read every image, resolve
//! every material name, check every value — all at load time, so a bad map is reported before
//! the first ray with the map's name and the offending value.

use std::path::Path;

use super::chain::{CurveLevelMap, MapSet, MapSetBuilder, MaterialLevelMap};
use super::config::{DcSpec, MapConfig, TextureBandConfig, WavelengthSpec};
use super::curve_map::CurveMap;
use super::lut::{DcLut, LutEntry, Target};
use super::material_map::MaterialMap;
use super::mixture_map::MixtureMap;
use super::registry::MaterialRegistry;
use super::texture_map::TextureMap;
use crate::error::{Error, Result};
use crate::geometry::MaterialId;
use crate::io::raster::{BandSelection, Raster, read_raster};
use crate::project::Sampling;
use crate::select::material_key;
use crate::select::{TextureBand, TextureSelector};
use crate::spectral::parse_wavelength;

/// Load every map of `configs` against `registry`; image paths are relative to `base_dir`.
pub fn load_maps(
    configs: &[MapConfig],
    registry: &MaterialRegistry,
    base_dir: &Path,
) -> Result<MapSet> {
    let mut builder = MapSetBuilder::new(registry);
    for (i, config) in configs.iter().enumerate() {
        let name = config
            .name()
            .map(str::to_string)
            .unwrap_or_else(|| format!("maps[{i}]"));
        let what = format!("{} '{name}'", config.kind());
        load_one(config, &name, &what, registry, base_dir, &mut builder)?;
    }
    builder.build()
}

fn load_one(
    config: &MapConfig,
    name: &str,
    what: &str,
    registry: &MaterialRegistry,
    base: &Path,
    builder: &mut MapSetBuilder,
) -> Result<()> {
    let ctx = |e: Error| in_map(what, e);
    match config {
        MapConfig::Material(c) => {
            let attach = attach_to(&c.attach_to, registry, what)?;
            categorical(c.sampling, what)?;
            let raster = read_image(base, &c.image, c.band, what)?;
            let projector = c.projector.build_on(&raster).map_err(ctx)?;
            let bits = raster.bit_depth().ok_or_else(|| {
                Error::invalid(format!(
                    "{what}: {} holds float samples: a material map needs integer DCs (an 8- \
                     or 16-bit image)",
                    raster.source().display()
                ))
            })?;
            let mut entries = Vec::with_capacity(c.lut.len());
            for e in &c.lut {
                let (low, high) = match e.dc {
                    DcSpec::One(d) => (d, d),
                    DcSpec::Range([a, b]) => (a, b),
                };
                let entry_what = format!("{what}: LUT entry dc = {}", describe(e.dc));
                let dc = |v: i64| {
                    u32::try_from(v).map_err(|_| {
                        Error::invalid(format!(
                            "{entry_what}: DC {v} is outside the {bits}-bit range 0–{} of {}",
                            (1u64 << bits) - 1,
                            raster.source().display()
                        ))
                    })
                };
                let target = match registry.resolve(&e.material, &entry_what)? {
                    None => Target::Hole,
                    Some(m) => Target::Material(m),
                };
                entries.push(LutEntry::range(dc(low)?, dc(high)?, target));
            }
            let lut = DcLut::new(entries, c.unlisted, bits)
                .map_err(|e| in_map(&format!("{what} ({})", raster.source().display()), e))?;
            let map = MaterialMap::new(name, &raster, projector, &lut)?;
            builder.add_material_level(MaterialLevelMap::Material(map), &attach)
        }
        MapConfig::Mixture(c) => {
            let attach = attach_to(&c.attach_to, registry, what)?;
            let raster = read_raster(base.join(&c.image), BandSelection::All).map_err(ctx)?;
            let projector = c.projector.build_on(&raster).map_err(ctx)?;
            let materials = c
                .materials
                .iter()
                .map(|m| registry.require(m, &format!("{what}: materials")))
                .collect::<Result<Vec<_>>>()?;
            let map = MixtureMap::new(name, &raster, projector, c.sampling, materials)?;
            builder.add_material_level(MaterialLevelMap::Mixture(map), &attach)
        }
        MapConfig::Curve(c) => {
            let attach = attach_to(&c.attach_to, registry, what)?;
            categorical(c.sampling, what)?;
            let raster = read_image(base, &c.image, c.band, what)?;
            let projector = c.projector.build_on(&raster).map_err(ctx)?;
            let map = CurveMap::new(name, &raster, projector)?;
            for m in attach {
                builder.add_curve_level(CurveLevelMap::Curve(map.clone()), m)?;
            }
            Ok(())
        }
        MapConfig::Texture(c) => {
            let attach = attach_to(&c.attach_to, registry, what)?;
            categorical(c.sampling, what)?;
            match (c.bands.is_empty(), &c.random) {
                (false, Some(_)) => Err(Error::invalid(format!(
                    "{what}: has both bands and random: choose texture bands, or random mode \
                     without bands"
                ))),
                (true, None) => Err(Error::invalid(format!(
                    "{what}: has no bands: give one or more {{ image, bandpass }} bands, or \
                     random = {{ seed, width, height }}"
                ))),
                (true, Some(r)) => {
                    let limit = u32::MAX as usize;
                    if r.width == 0 || r.height == 0 || r.width > limit || r.height > limit {
                        return Err(Error::invalid(format!(
                            "{what}: random virtual image is {}×{} texels: expected both from 1 \
                             to {limit}",
                            r.width, r.height
                        )));
                    }
                    let projector = c.projector.build(r.width, r.height).map_err(ctx)?;
                    for m in attach {
                        let key = material_key(registry.name(m));
                        let map =
                            TextureMap::random(name, projector, r.seed, key, registry.n_curves(m));
                        builder.add_curve_level(CurveLevelMap::Texture(map), m)?;
                    }
                    Ok(())
                }
                (false, None) => {
                    let bands = c
                        .bands
                        .iter()
                        .map(|b| texture_band(base, b, what))
                        .collect::<Result<Vec<_>>>()?;
                    let projector = c.projector.build_on(&bands[0].raster).map_err(ctx)?;
                    for m in attach {
                        let family = registry.family(m).ok_or_else(|| {
                            Error::invalid(format!(
                                "{what}: material '{}' was registered without its curve family, \
                                 which an image-driven texture map needs",
                                registry.name(m)
                            ))
                        })?;
                        let selector = TextureSelector::new(family, &bands).map_err(|e| {
                            in_map(&format!("{what} on material '{}'", registry.name(m)), e)
                        })?;
                        let map = TextureMap::from_selector(
                            name,
                            projector,
                            selector,
                            family.n_curves(),
                        )?;
                        builder.add_curve_level(CurveLevelMap::Texture(map), m)?;
                    }
                    Ok(())
                }
            }
        }
    }
}

/// Prefix an error with the map it belongs to (file errors become value errors: the map is
/// what the user has to fix).
fn in_map(what: &str, e: Error) -> Error {
    Error::invalid(format!("{what}: {e}"))
}

fn describe(dc: DcSpec) -> String {
    match dc {
        DcSpec::One(d) => d.to_string(),
        DcSpec::Range([a, b]) => format!("[{a}, {b}]"),
    }
}

fn attach_to(names: &[String], registry: &MaterialRegistry, what: &str) -> Result<Vec<MaterialId>> {
    if names.is_empty() {
        return Err(Error::invalid(format!(
            "{what}: attach_to is empty: list the materials the map applies to"
        )));
    }
    let mut ids = Vec::with_capacity(names.len());
    for n in names {
        let id = registry.require(n, &format!("{what}: attach_to"))?;
        if ids.contains(&id) {
            return Err(Error::invalid(format!(
                "{what}: attach_to lists material '{n}' twice"
            )));
        }
        ids.push(id);
    }
    Ok(ids)
}

fn categorical(s: Sampling, what: &str) -> Result<()> {
    match s {
        Sampling::Nearest => Ok(()),
        Sampling::Bilinear => Err(Error::invalid(format!(
            "{what}: sampling = \"bilinear\" is not allowed: its values are labels or indices, \
             which are read at the nearest texel (bilinear is for mixture maps)"
        ))),
    }
}

/// Read one band of a map image: `band` (1-based) or the only one.
fn read_image(base: &Path, image: &Path, band: Option<usize>, what: &str) -> Result<Raster> {
    let raster = read_raster(base.join(image), BandSelection::All).map_err(|e| in_map(what, e))?;
    match band {
        Some(k) => raster
            .select_bands(BandSelection::One(k))
            .map_err(|e| in_map(what, e)),
        None if raster.bands() == 1 => Ok(raster),
        None => Err(Error::invalid(format!(
            "{what}: {} has {} bands: this map reads one, so set band = k (1-based)",
            raster.source().display(),
            raster.bands()
        ))),
    }
}

fn texture_band(base: &Path, b: &TextureBandConfig, what: &str) -> Result<TextureBand> {
    let raster = read_image(base, &b.image, b.band, what)?;
    let wl = |w: &WavelengthSpec| match w {
        WavelengthSpec::Micrometres(v) if v.is_finite() && *v > 0.0 => Ok(*v),
        WavelengthSpec::Micrometres(v) => Err(Error::invalid(format!(
            "{what}: bandpass edge {v}: expected a positive wavelength in µm"
        ))),
        WavelengthSpec::Text(t) => parse_wavelength(t).map_err(|e| in_map(what, e)),
    };
    Ok(TextureBand {
        bandpass: (wl(&b.bandpass[0])?, wl(&b.bandpass[1])?),
        raster,
    })
}
