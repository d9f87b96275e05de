//! The scene file as written: serde structs for every TOML section (documented key by key in
//! `docs/scene-format.md`). Unknown keys are errors (`deny_unknown_fields`); values whose
//! meaning is checked later keep their position (`Spanned`) so that message can name the line.
//!
//! `[[map]]` entries are read here as TOML tables (their keys belong to the property maps,
//! `crate::maps`) together with the position of every key in them ([`MapKeySpans`]); the loader
//! turns them into typed map configurations (`scene/map_tables.rs`).

use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

use serde::Deserialize;
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use toml::Spanned;

use crate::error::{Error, Result};
use crate::spectral::parse_wavelength;

/// The whole scene file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    pub sensor: Spanned<SensorConfig>,
    pub camera: Spanned<CameraConfig>,
    #[serde(default, rename = "material")]
    pub materials: Vec<Spanned<MaterialConfig>>,
    /// `[[map]]` (or `[[maps]]`, the spelling of docs/maps.md) entries.
    #[serde(default, rename = "map", alias = "maps")]
    pub maps: Vec<Spanned<toml::Table>>,
    /// The parser's position of every key of each `[[map]]` table (same order as `maps`).
    #[serde(skip)]
    pub map_keys: Vec<MapKeySpans>,
    #[serde(default, rename = "object")]
    pub objects: Vec<Spanned<ObjectConfig>>,
    #[serde(default)]
    pub render: Option<Spanned<RenderConfig>>,
    #[serde(default)]
    pub illumination: Option<Spanned<IlluminationConfig>>,
    #[serde(default)]
    pub output: Option<Spanned<OutputConfig>>,
    #[serde(default)]
    pub truth: TruthConfig,
    /// `[radiometry]`: its presence turns the radiance product on.
    #[serde(default)]
    pub radiometry: Option<Spanned<RadiometryConfig>>,
}

/// `[sensor]`: the output bands. Exactly one of `start`/`stop`/`step`, `wavelengths` or `bands`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorConfig {
    pub start: Option<Wavelength>,
    pub stop: Option<Wavelength>,
    pub step: Option<Wavelength>,
    pub wavelengths: Option<Vec<Wavelength>>,
    /// A band file (CSV or ENVI header), relative to the scene file.
    pub bands: Option<Spanned<String>>,
    /// One FWHM for every band, or one per band (µm or with a unit suffix).
    pub fwhm: Option<OneOrMany<Wavelength>>,
    /// The sensor's point spread function (off when absent).
    pub psf: Option<Spanned<PsfConfig>>,
    /// The sensor's noise (off when absent), drawn with `noise_seed`.
    pub noise: Option<Spanned<NoiseConfig>>,
    pub noise_seed: Option<u64>,
    /// Digital numbers DN = round(gain·value + offset) (off when absent).
    #[serde(alias = "quantize")]
    pub quantise: Option<Spanned<QuantiseConfig>>,
}

/// `[sensor] psf = { fwhm = 1.5 }` (pixels, Gaussian) or `{ kernel = "psf.png" }`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PsfConfig {
    pub fwhm: Option<f64>,
    pub kernel: Option<Spanned<String>>,
}

/// `[sensor] noise = { nedl = 0.05 }`, `{ snr = 200 }` or `{ table = "noise.csv" }`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseConfig {
    pub nedl: Option<f64>,
    pub snr: Option<f64>,
    pub table: Option<Spanned<String>>,
}

/// `[sensor] quantise = { gain = 10000, offset = 0 }`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct QuantiseConfig {
    pub gain: f64,
    #[serde(default)]
    pub offset: f64,
}

/// `[camera]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraConfig {
    pub kind: CameraKind,
    pub width: u32,
    pub height: u32,
    // Orthographic.
    #[serde(alias = "center")]
    pub centre: Option<[f64; 2]>,
    pub gsd: Option<OneOrMany<f64>>,
    pub rotation: Option<f64>,
    pub altitude: Option<f64>,
    /// Off-nadir view: angle from nadir and azimuth towards the sensor (degrees), and the
    /// height of the plane that carries the pixel grid.
    pub zenith: Option<f64>,
    pub azimuth: Option<f64>,
    pub grid_height: Option<f64>,
    // Pinhole.
    pub position: Option<[f64; 3]>,
    pub look_at: Option<[f64; 3]>,
    pub up: Option<[f64; 3]>,
    pub fov: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CameraKind {
    Orthographic,
    Pinhole,
}

/// `[[material]]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MaterialConfig {
    pub name: Spanned<String>,
    /// One curve file or a list of them (their curves are joined). None: a material that only
    /// material maps fill (a DIRSIG parent material that a material map re-maps).
    #[serde(default)]
    pub curves: Option<Spanned<OneOrMany<String>>>,
    /// Reflectance scale factor (0.01 for percent files).
    pub scale: Option<f64>,
    /// Expand the curves into this many (docs/theory.md §2) before rendering.
    pub expand: Option<u32>,
    /// Seed of the expansion (default: `[render] seed`).
    pub expand_seed: Option<u64>,
    /// Names of `[[map]]` entries attached to this material, applied in order.
    #[serde(default)]
    pub maps: Vec<Spanned<String>>,
    /// Surface temperature for thermal emission (kelvin, or a string `"27C"`, `"300K"`).
    pub temperature: Option<Temperature>,
}

/// `[[object]]`: one keyed struct for all kinds; the loader checks which keys a kind allows.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObjectConfig {
    pub kind: ObjectKindConfig,
    pub name: Option<String>,
    pub material: Option<Spanned<String>>,
    // Mesh.
    pub file: Option<Spanned<String>>,
    pub materials: Option<Spanned<BTreeMap<String, String>>>,
    // Plane.
    pub size: Option<OneOrMany<f64>>,
    // Heightfield.
    pub dem: Option<Spanned<String>>,
    pub band: Option<usize>,
    pub cell_size: Option<OneOrMany<f64>>,
    pub height_scale: Option<f64>,
    pub height_offset: Option<f64>,
    pub nodata: Option<f64>,
    /// Place the DEM by its own map registration (GeoTIFF geokeys or ENVI `map info`): cell size
    /// and position come from the file; `cell_size`, `translate`, `rotate`, `scale` are errors.
    pub georeferenced: Option<bool>,
    // Placement.
    pub translate: Option<[f64; 3]>,
    pub rotate: Option<[f64; 3]>,
    pub scale: Option<OneOrMany<f64>>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ObjectKindConfig {
    Mesh,
    Plane,
    Heightfield,
}

/// `[render]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderConfig {
    #[serde(default = "default_rays_per_pixel")]
    pub rays_per_pixel: u32,
    #[serde(default)]
    pub seed: u64,
    /// Worker threads, 0 = one per core.
    #[serde(default)]
    pub threads: usize,
    /// Value written where no ray of a pixel hits a surface.
    #[serde(default = "default_nodata")]
    pub nodata: f64,
    /// How heightfields are intersected; a speed choice only (the same bytes either way).
    #[serde(default)]
    pub heightfields: HeightfieldMode,
    /// Whether an orthographic camera's rays and the shadow rays are traced on parallel-ray
    /// grids (`Tracer::add_parallel_rays`); a speed choice only (the same bytes either way).
    #[serde(default = "default_true")]
    pub parallel_rays: bool,
}

/// `[render] heightfields`: triangles in the BVH like a mesh's, or a walk of the DEM grid
/// through its min–max pyramid, or (the default) the grid when the render traces every ray on
/// parallel-ray grids and the triangles otherwise. All give the same hits bit for bit
/// (docs/render.md, "Heightfields traced on their grid"); the grid is faster for steep rays
/// and stores no triangles, the BVH for oblique ones.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum HeightfieldMode {
    #[default]
    Auto,
    Triangles,
    Grid,
}

impl Default for RenderConfig {
    fn default() -> Self {
        RenderConfig {
            rays_per_pixel: default_rays_per_pixel(),
            seed: 0,
            threads: 0,
            nodata: default_nodata(),
            heightfields: HeightfieldMode::default(),
            parallel_rays: true,
        }
    }
}

fn default_true() -> bool {
    true
}

fn default_rays_per_pixel() -> u32 {
    4
}
fn default_nodata() -> f64 {
    -9999.0
}

/// `[output]`: which products a render writes and how (docs/scene-format.md).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputConfig {
    /// Product names (`reflectance`, `mask`, …); `None` = every product the scene has.
    pub products: Option<Spanned<Vec<String>>>,
    /// `float32` or `uint16` for the cubes on the sensor's bands.
    pub data_type: Option<Spanned<String>>,
    /// `bil`, `bsq` or `bip` for the ENVI cubes of several bands.
    pub interleave: Option<Spanned<String>>,
    /// `envi`, `geotiff` or `cog`.
    pub format: Option<Spanned<String>>,
}

/// `[illumination]`: an optional sun.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IlluminationConfig {
    /// Degrees from the vertical.
    pub sun_zenith: f64,
    /// Degrees clockwise from north (+y) towards east (+x).
    pub sun_azimuth: f64,
    /// Fraction of the irradiance that comes from the sky (reaches shadows), 0..1.
    #[serde(default = "default_sky_fraction")]
    pub sky_fraction: f64,
}

fn default_sky_fraction() -> f64 {
    0.2
}

/// `[radiometry]`: at-sensor radiance (docs/radiometry.md).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RadiometryConfig {
    /// `"e490"` (default), `"g173"` or a file (relative to the scene file).
    pub solar: Option<Spanned<String>>,
    /// Earth–Sun distance, AU (default 1); not with `date`.
    pub earth_sun_distance: Option<Spanned<f64>>,
    /// `YYYY-MM-DD`, for the Earth–Sun distance; not with `earth_sun_distance`.
    pub date: Option<Spanned<String>>,
    /// `"none"` (default) or a table file (relative to the scene file).
    pub atmosphere: Option<Spanned<String>>,
}

/// A temperature in kelvin: a number (K), or a string with a unit, `"300K"`, `"27C"`,
/// `"27 °C"`. Finite and above absolute zero.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Temperature(pub f64);

impl Temperature {
    /// Parse `"300"`, `"300K"`, `"27C"`, `"27 °C"` as kelvin.
    pub fn parse(text: &str) -> std::result::Result<Temperature, String> {
        let t = text.trim();
        let (number, offset) = if let Some(n) = t.strip_suffix("°C").or(t.strip_suffix('C')) {
            (n, 273.15)
        } else if let Some(n) = t.strip_suffix('K') {
            (n, 0.0)
        } else {
            (t, 0.0)
        };
        let v: f64 = number.trim().parse().map_err(|_| {
            format!("temperature \"{text}\": expected kelvin (300.0) or a string such as \"300K\" or \"27C\"")
        })?;
        Temperature::kelvin(v + offset).map_err(|e| format!("temperature \"{text}\": {e}"))
    }

    /// Check a value in kelvin.
    pub fn kelvin(k: f64) -> std::result::Result<Temperature, String> {
        if k.is_finite() && k > 0.0 {
            Ok(Temperature(k))
        } else {
            Err(format!("{k} K: expected a finite temperature above 0 K"))
        }
    }
}

impl<'de> Deserialize<'de> for Temperature {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Temperature;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a temperature: kelvin, or a string such as \"27C\"")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<Temperature, E> {
                Temperature::kelvin(v).map_err(|e| E::custom(format!("temperature = {e}")))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<Temperature, E> {
                self.visit_f64(v as f64)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<Temperature, E> {
                self.visit_f64(v as f64)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<Temperature, E> {
                Temperature::parse(v).map_err(E::custom)
            }
        }
        d.deserialize_any(V)
    }
}

/// `[truth]`: which ground-truth products a render writes beside the cube (all by default;
/// `docs/render.md`, "Truth").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TruthConfig {
    /// `abundance.hdr/.bil`: each material's share of the pixel's rays.
    pub abundance: bool,
    /// `object-id.hdr/.img` and `objects.json`: the object of each pixel's centre ray.
    pub object_id: bool,
    /// `shadow.hdr/.img` (scenes with a sun): the share of the pixel's hits in shadow.
    pub shadow: bool,
    /// `temperature.hdr/.img` (scenes with `[radiometry]` and material temperatures or
    /// temperature maps): the pixel's mean surface temperature, K.
    pub temperature: bool,
}

impl Default for TruthConfig {
    fn default() -> Self {
        TruthConfig {
            abundance: true,
            object_id: true,
            shadow: true,
            temperature: true,
        }
    }
}

/// A wavelength: a number in µm, or a string with a unit suffix (`"550nm"`, `"0.55um"`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wavelength(pub f64);

impl<'de> Deserialize<'de> for Wavelength {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl Visitor<'_> for V {
            type Value = Wavelength;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a wavelength: a number of µm, or a string such as \"550nm\"")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<Wavelength, E> {
                if v.is_finite() && v > 0.0 {
                    Ok(Wavelength(v))
                } else {
                    Err(E::custom(format!(
                        "wavelength {v}: expected a positive number of µm"
                    )))
                }
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<Wavelength, E> {
                self.visit_f64(v as f64)
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<Wavelength, E> {
                self.visit_f64(v as f64)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<Wavelength, E> {
                parse_wavelength(v)
                    .map(Wavelength)
                    .map_err(|e| E::custom(e.to_string()))
            }
        }
        d.deserialize_any(V)
    }
}

/// One value or an array of them (`gsd = 0.5` or `gsd = [0.5, 0.6]`).
#[derive(Debug, Clone, PartialEq)]
pub struct OneOrMany<T>(pub Vec<T>);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for OneOrMany<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V<T>(std::marker::PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = OneOrMany<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a value or an array of values")
            }
            fn visit_seq<A: SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<Self::Value, A::Error> {
                let mut v = Vec::new();
                while let Some(x) = seq.next_element()? {
                    v.push(x);
                }
                Ok(OneOrMany(v))
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<Self::Value, E> {
                T::deserialize(de::value::F64Deserializer::new(v)).map(|x| OneOrMany(vec![x]))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<Self::Value, E> {
                T::deserialize(de::value::I64Deserializer::new(v)).map(|x| OneOrMany(vec![x]))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<Self::Value, E> {
                T::deserialize(de::value::U64Deserializer::new(v)).map(|x| OneOrMany(vec![x]))
            }
            fn visit_str<E: de::Error>(self, v: &str) -> std::result::Result<Self::Value, E> {
                T::deserialize(de::value::StrDeserializer::new(v)).map(|x| OneOrMany(vec![x]))
            }
        }
        d.deserialize_any(V(std::marker::PhantomData))
    }
}

/// The scene text with its path, to turn byte offsets into line numbers.
#[derive(Debug, Clone)]
pub struct SceneSource<'a> {
    pub path: &'a Path,
    pub text: &'a str,
}

impl SceneSource<'_> {
    /// 1-based line of byte offset `at`.
    pub fn line_of(&self, at: usize) -> usize {
        let at = at.min(self.text.len());
        self.text.as_bytes()[..at]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1
    }

    /// A parse error at the start of `span` (a `Spanned` value's position).
    pub fn error_at(&self, span: std::ops::Range<usize>, msg: impl Into<String>) -> Error {
        Error::parse(self.path, Some(self.line_of(span.start)), msg)
    }

    /// Parse the whole file; a syntax error, a wrong type or an unknown key names its line.
    /// The `[[map]]` tables keep the positions of their keys (see [`MapKeySpans`]).
    pub fn parse(&self) -> Result<SceneFile> {
        let error = |e: toml::de::Error| {
            let line = e.span().map(|s| self.line_of(s.start));
            Error::parse(self.path, line, e.message().trim_end().to_string())
        };
        let document = toml::de::DeTable::parse(self.text).map_err(error)?;
        let map_keys = ["map", "maps"]
            .iter()
            .filter_map(|k| document.get_ref().get(*k))
            .filter_map(|v| v.get_ref().as_array())
            .flat_map(|tables| tables.iter().map(MapKeySpans::of))
            .collect();
        let mut file =
            SceneFile::deserialize(toml::de::Deserializer::from(document)).map_err(error)?;
        file.map_keys = map_keys;
        Ok(file)
    }
}

/// Every key of one `[[map]]` table, nested ones included (`projector = { gsd = … }`, the
/// tables of `lut` and `bands`), with the byte range the parser found it at, in file order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MapKeySpans {
    keys: Vec<(String, std::ops::Range<usize>)>,
}

impl MapKeySpans {
    fn of(table: &Spanned<toml::de::DeValue<'_>>) -> MapKeySpans {
        fn walk(v: &toml::de::DeValue<'_>, keys: &mut Vec<(String, std::ops::Range<usize>)>) {
            if let Some(t) = v.as_table() {
                for (k, v) in t.iter() {
                    keys.push((k.get_ref().to_string(), k.span()));
                    walk(v.get_ref(), keys);
                }
            } else if let Some(a) = v.as_array() {
                for v in a.iter() {
                    walk(v.get_ref(), keys);
                }
            }
        }
        let mut keys = Vec::new();
        walk(table.get_ref(), &mut keys);
        keys.sort_by_key(|(_, span)| span.start);
        MapKeySpans { keys }
    }

    /// Where `key` first occurs as a key of the table (at any depth).
    pub fn first(&self, key: &str) -> Option<std::ops::Range<usize>> {
        self.keys
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, span)| span.clone())
    }
}
