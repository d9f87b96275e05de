//! Loading a scene file: every section checked, every file read, every material's curves read
//! at their own resolution (and checked to cover the sensor bands), every object in world space and the BVH built — so that the renderer starts
//! from a scene that is known to be consistent.

use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

use glam::{DVec2, DVec3};
use toml::Spanned;

use super::bands::read_bands;
use super::camera::Camera;
use super::config::{
    CameraConfig, CameraKind, IlluminationConfig, MaterialConfig, ObjectConfig, ObjectKindConfig,
    OneOrMany, SceneFile, SceneSource, SensorConfig,
};
use super::illumination::Illumination;
use super::map_frame::MapFrame;
use super::material::{Expansion, MAX_CURVES, MapEntry, Material};
use super::overrides::{Override, apply_overrides};
use super::sensor::Sensor;
use crate::error::{Error, Result};
use crate::geometry::{
    Geometry, HeightfieldGrid, HeightfieldParams, ObjectKind, Transform, heightfield_mesh,
    plane_mesh, read_obj,
};
use crate::io::curves::{ReadOptions, read_curve_set};
use crate::io::georef::{Crs, GeoTransform, Georef};
use crate::io::raster::{BandSelection, Raster, read_raster};
use crate::maps::NULL_MATERIAL;
use crate::spectral::Wavelengths;
use crate::trace::{Tracer, thread_pool};

/// The most bands a `start`/`stop`/`step` range may produce.
const MAX_RANGE_BANDS: usize = 100_000;
/// The most worker threads `[render] threads` may ask for (the loader starts them to build the
/// BVH, so a claim of millions would exhaust the process before any render).
const MAX_THREADS: usize = 1024;
/// The most values (curves × bands of the curve files) an expanded family may have: the
/// renderer draws `expand` curves at the files' own resolution (8 bytes a value) before the
/// sensor samples them, so this bounds what `expand` alone makes it allocate.
const MAX_EXPANDED_VALUES: u64 = 1 << 27;
/// Side of the grid of test rays that checks the camera sees something.
const VIEW_CHECK_GRID: u32 = 32;

/// The name [`Scene::from_toml`] gives scene text in messages (inside its base folder).
pub const SCENE_TEXT_NAME: &str = "<scene text>";

/// `[render]` after loading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderSettings {
    pub rays_per_pixel: u32,
    pub seed: u64,
    /// Worker threads, 0 = one per core.
    pub threads: usize,
    pub nodata: f64,
}

/// A loaded scene.
pub struct Scene {
    /// The scene file.
    pub path: PathBuf,
    /// The folder relative paths are resolved against (the scene file's folder).
    pub base_dir: PathBuf,
    pub sensor: Sensor,
    /// Camera with the `[render]` sampling applied.
    pub camera: Camera,
    /// Materials in file order; a triangle's material slot indexes this list.
    pub materials: Vec<Material>,
    pub maps: Vec<MapEntry>,
    /// The geometry and its BVH.
    pub tracer: Tracer,
    pub render: RenderSettings,
    pub illumination: Option<Illumination>,
    /// The map coordinate system of the scene's world x, y when any input is georeferenced
    /// (see [`MapFrame`]).
    pub crs: Option<Crs>,
    /// Things the user should know that do not stop the render (print them).
    pub warnings: Vec<String>,
    /// Every file the scene's sections named (bands, curves, meshes, DEMs), resolved against
    /// `base_dir`, in the order they were read; map images are listed by the maps' configs.
    pub inputs: Vec<PathBuf>,
}

impl Scene {
    /// Read and load a scene file.
    pub fn load(path: impl AsRef<Path>) -> Result<Scene> {
        let path = path.as_ref();
        let text = crate::io::text::read_text(path)?;
        Scene::from_text(&text, path)
    }

    /// Read a scene file, apply `overrides` (`--set`, see [`apply_overrides`]) and load it.
    pub fn load_with(path: impl AsRef<Path>, overrides: &[Override]) -> Result<Scene> {
        let path = path.as_ref();
        let text = crate::io::text::read_text(path)?;
        Scene::from_text(&apply_overrides(&text, path, overrides)?, path)
    }

    /// Load scene text that has no file of its own (built in memory, or sent to another
    /// process): its relative paths resolve against `base_dir`, and messages name it
    /// `BASE_DIR/<scene text>` with its line numbers.
    pub fn from_toml(text: &str, base_dir: impl AsRef<Path>) -> Result<Scene> {
        Scene::from_text(text, &base_dir.as_ref().join(SCENE_TEXT_NAME))
    }

    /// Load scene text; `path` names it in messages and anchors its relative paths.
    pub fn from_text(text: &str, path: &Path) -> Result<Scene> {
        let src = SceneSource { path, text };
        let file = src.parse()?;
        let base_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Loader {
            src,
            base_dir,
            warnings: Vec::new(),
            inputs: Default::default(),
            frame: Default::default(),
        }
        .load(file)
    }

    /// Where the camera's image lies on the map: the scene's CRS and the north-up grid of an
    /// orthographic camera with `rotation = 0`. `None` when the scene has no CRS or the camera
    /// forms no north-up grid (a warning at load says so).
    pub fn registration(&self) -> Option<Georef> {
        let crs = self.crs?;
        let (origin, pixel_size) = self.camera.north_up_grid()?;
        Some(Georef {
            transform: GeoTransform::new(origin, pixel_size, "camera").ok()?,
            crs,
        })
    }

    /// The material slot of `name`.
    pub fn material_index(&self, name: &str) -> Option<usize> {
        self.materials.iter().position(|m| m.name == name)
    }

    /// The map entry named `name`.
    pub fn map(&self, name: &str) -> Option<&MapEntry> {
        self.maps.iter().find(|m| m.name.as_deref() == Some(name))
    }

    /// A path from the scene file, resolved against its folder.
    pub fn resolve_path(&self, relative: impl AsRef<Path>) -> PathBuf {
        self.base_dir.join(relative)
    }

    pub fn geometry(&self) -> &Geometry {
        self.tracer.geometry()
    }
}

struct Loader<'a> {
    src: SceneSource<'a>,
    base_dir: PathBuf,
    warnings: Vec<String>,
    /// The files `existing` resolved (a cell: it is called from `&self` methods).
    inputs: std::cell::RefCell<Vec<PathBuf>>,
    /// The CRS of the georeferenced inputs seen so far.
    frame: std::cell::RefCell<MapFrame>,
}

impl Loader<'_> {
    fn load(mut self, file: SceneFile) -> Result<Scene> {
        let render = self.render(&file)?;
        let sensor = self.sensor(&file.sensor)?;
        let maps = self.maps(&file.maps)?;
        for (entry, spanned) in maps.iter().zip(&file.maps) {
            self.frame
                .borrow_mut()
                .join_map_table(&entry.table, &self.base_dir)
                .map_err(|e| self.at(spanned.span(), e))?;
        }
        let materials = self.materials(&file.materials, &sensor, &maps, render.seed)?;
        for (e, m) in file.maps.iter().zip(&maps) {
            if let Some(missing) = m
                .attach_to
                .iter()
                .find(|a| !materials.iter().any(|mat| &mat.name == *a))
            {
                return Err(self.src.error_at(
                    e.span(),
                    format!(
                        "[[map]] {}attaches to material '{missing}', which no [[material]] defines (defined: {})",
                        m.name.as_ref().map(|n| format!("'{n}' ")).unwrap_or_default(),
                        list_names(materials.iter().map(|m| m.name.as_str()))
                    ),
                ));
            }
        }
        let geometry = self.geometry(&file.objects, &materials)?;
        let scene_file = self.src.path.display();
        let pool = thread_pool(render.threads).map_err(|e| e.context(&scene_file))?;
        let tracer = pool
            .install(|| Tracer::new(geometry))
            .map_err(|e| e.context(&scene_file))?;
        let mut per_object: Vec<(u32, usize)> = Vec::new();
        for &t in tracer.degenerate_triangles() {
            let o = tracer.geometry().triangles()[t as usize].object;
            match per_object.last_mut() {
                Some((last, n)) if *last == o => *n += 1,
                _ => per_object.push((o, 1)),
            }
        }
        for (o, n) in per_object {
            self.warnings.push(format!(
                "object '{}': {n} triangle(s) of zero area are left out (they cannot be hit)",
                tracer.geometry().objects()[o as usize].name
            ));
        }
        let camera = self
            .camera(&file.camera, &tracer)?
            .with_sampling(render.rays_per_pixel, render.seed)
            .map_err(|e| self.at(file.render.as_ref().map_or(0..0, |r| r.span()), e))?;
        self.check_view(&camera, &tracer);
        if let Some(crs) = self.frame.borrow().crs()
            && camera.north_up_grid().is_none()
        {
            self.warnings.push(format!(
                "{}: the scene is georeferenced ({crs}), but its camera is not a north-up \
                 orthographic one (`rotation = 0`): the outputs carry no map registration",
                self.src.path.display()
            ));
        }
        let illumination = match &file.illumination {
            None => None,
            Some(s) => Some(self.illumination(s)?),
        };
        Ok(Scene {
            path: self.src.path.to_path_buf(),
            base_dir: self.base_dir,
            sensor,
            camera,
            materials,
            maps,
            tracer,
            render,
            illumination,
            crs: self.frame.borrow().crs(),
            warnings: self.warnings,
            inputs: self.inputs.into_inner(),
        })
    }

    /// Turn a value error into one that names the scene file and the line of `span`; errors
    /// that already name another file pass through.
    fn at(&self, span: Range<usize>, e: Error) -> Error {
        match e {
            Error::Invalid(m) | Error::Usage(m) => self.src.error_at(span, m),
            other => other,
        }
    }

    fn line(&self, span: Range<usize>) -> usize {
        self.src.line_of(span.start)
    }

    /// Resolve a path of the scene file and check that it exists.
    fn existing(&self, p: &Spanned<String>, what: &str) -> Result<PathBuf> {
        let resolved = self.base_dir.join(p.get_ref());
        self.inputs.borrow_mut().push(resolved.clone());
        if !resolved.exists() {
            return Err(self.src.error_at(
                p.span(),
                format!(
                    "{what} '{}' not found (looked for {}; paths are relative to the scene file)",
                    p.get_ref(),
                    resolved.display()
                ),
            ));
        }
        Ok(resolved)
    }

    fn render(&self, file: &SceneFile) -> Result<RenderSettings> {
        let c = file
            .render
            .as_ref()
            .map(|r| r.get_ref().clone())
            .unwrap_or_default();
        if c.threads > MAX_THREADS {
            return Err(self.src.error_at(
                file.render.as_ref().map_or(0..0, |r| r.span()),
                format!(
                    "[render] threads = {}: expected 0 (one per core) to {MAX_THREADS}",
                    c.threads
                ),
            ));
        }
        Ok(RenderSettings {
            rays_per_pixel: c.rays_per_pixel,
            seed: c.seed,
            threads: c.threads,
            nodata: c.nodata,
        })
    }

    fn sensor(&self, cfg: &Spanned<SensorConfig>) -> Result<Sensor> {
        let span = cfg.span();
        let c = cfg.get_ref();
        let bad = |msg: String| self.src.error_at(span.clone(), format!("[sensor]: {msg}"));
        let is_range = c.start.is_some() || c.stop.is_some() || c.step.is_some();
        let forms = [is_range, c.wavelengths.is_some(), c.bands.is_some()];
        if forms.iter().filter(|&&f| f).count() != 1 {
            return Err(bad(
                "give exactly one of `start`/`stop`/`step`, `wavelengths` or `bands`".to_string(),
            ));
        }
        let (centres, file_fwhm) = if is_range {
            let (Some(a), Some(b), Some(s)) = (c.start, c.stop, c.step) else {
                return Err(bad(
                    "a range needs all of `start`, `stop` and `step`".to_string()
                ));
            };
            let (a, b, s) = (a.0, b.0, s.0);
            if b <= a {
                return Err(bad(format!("stop {b} µm is not above start {a} µm")));
            }
            let n = ((b - a) / s + 1e-9).floor() as usize + 1;
            if n > MAX_RANGE_BANDS {
                return Err(bad(format!(
                    "{a}–{b} µm in steps of {s} µm makes {n} bands: expected at most {MAX_RANGE_BANDS}"
                )));
            }
            // Rounded to 1e-12 µm so that 0.45 + 8·0.05 reads 0.85, not 0.8500000000000001.
            let wl = (0..n)
                .map(|k| ((a + s * k as f64) * 1e12).round() / 1e12)
                .collect();
            (
                Wavelengths::new(wl).map_err(|e| self.at(span.clone(), e))?,
                None,
            )
        } else if let Some(list) = &c.wavelengths {
            let wl = list.iter().map(|w| w.0).collect();
            (
                Wavelengths::new(wl)
                    .map_err(|e| self.at(span.clone(), e.context("[sensor] wavelengths")))?,
                None,
            )
        } else {
            let p = c.bands.as_ref().expect("one form is given");
            let t = read_bands(&self.existing(p, "band file")?)?;
            (t.centres, t.fwhm)
        };
        let fwhm = match &c.fwhm {
            None => file_fwhm,
            Some(OneOrMany(v)) if v.len() == 1 => Some(vec![v[0].0; centres.len()]),
            Some(OneOrMany(v)) if v.len() == centres.len() => Some(v.iter().map(|w| w.0).collect()),
            Some(OneOrMany(v)) => {
                return Err(bad(format!(
                    "`fwhm` has {} values for {} bands: expected one value, or one per band",
                    v.len(),
                    centres.len()
                )));
            }
        };
        match fwhm {
            None => Ok(Sensor::linear(centres)),
            Some(f) => Sensor::gaussian(centres, f)
                .map_err(|e| self.at(span.clone(), e.context("[sensor]"))),
        }
    }

    fn maps(&self, entries: &[Spanned<toml::Table>]) -> Result<Vec<MapEntry>> {
        let mut maps: Vec<MapEntry> = Vec::with_capacity(entries.len());
        for e in entries {
            let table = e.get_ref();
            let err = |msg: String| self.src.error_at(e.span(), msg);
            let name = match table.get("name") {
                None => None,
                Some(toml::Value::String(s)) if !s.trim().is_empty() => Some(s.trim().to_string()),
                Some(v) => {
                    return Err(err(format!(
                        "[[map]] `name` is {v}: expected a non-empty string"
                    )));
                }
            };
            if let Some(n) = &name
                && let Some(prev) = maps.iter().find(|m| m.name.as_ref() == Some(n))
            {
                return Err(err(format!(
                    "a [[map]] named '{n}' is already defined at line {}",
                    prev.line
                )));
            }
            let attach_to = match table.get("attach_to") {
                None => Vec::new(),
                Some(toml::Value::Array(a)) if a.iter().all(|v| v.is_str()) => a
                    .iter()
                    .filter_map(|v| v.as_str().map(str::to_string))
                    .collect(),
                Some(v) => {
                    return Err(err(format!(
                        "[[map]] `attach_to` is {v}: expected an array of material names"
                    )));
                }
            };
            maps.push(MapEntry {
                name,
                attach_to,
                table: table.clone(),
                line: self.line(e.span()),
            });
        }
        Ok(maps)
    }

    fn materials(
        &self,
        entries: &[Spanned<MaterialConfig>],
        sensor: &Sensor,
        maps: &[MapEntry],
        render_seed: u64,
    ) -> Result<Vec<Material>> {
        let mut out: Vec<Material> = Vec::with_capacity(entries.len());
        for entry in entries {
            let c = entry.get_ref();
            let line = self.line(entry.span());
            let name = c.name.get_ref().trim().to_string();
            let name_err = |msg: String| self.src.error_at(c.name.span(), msg);
            if name.is_empty() {
                return Err(name_err(
                    "a [[material]] needs a non-empty `name`".to_string(),
                ));
            }
            if name == NULL_MATERIAL {
                return Err(name_err(format!(
                    "'{NULL_MATERIAL}' is reserved for holes cut by material maps: choose another name"
                )));
            }
            if let Some(prev) = out.iter().find(|m| m.name == name) {
                return Err(name_err(format!(
                    "a [[material]] named '{name}' is already defined at line {}",
                    prev.line
                )));
            }
            let curves_span = c.curves.as_ref().map_or(entry.span(), |s| s.span());
            let files: &[String] = c.curves.as_ref().map_or(&[], |s| &s.get_ref().0);
            if files.is_empty() && c.curves.is_some() {
                return Err(self.src.error_at(
                    curves_span.clone(),
                    format!("material '{name}': `curves` lists no file"),
                ));
            }
            if c.curves.is_none() && c.scale.is_some() {
                return Err(self.src.error_at(
                    entry.span(),
                    format!("material '{name}': `scale` without `curves`"),
                ));
            }
            let mut sources = Vec::with_capacity(files.len());
            for f in files {
                let spanned = Spanned::new(curves_span.clone(), f.clone());
                sources.push(self.existing(&spanned, &format!("curve file of material '{name}'"))?);
            }
            // The family at its own resolution (files on different grids joined on the first
            // file's grid, as `mottle expand` joins them): expansion and the texture maps work
            // on it; the renderer applies the sensor last, to the curves the maps choose.
            // `None`: no `curves` key, a material that only material maps fill.
            let curves = if sources.is_empty() {
                None
            } else {
                let read = read_curve_set(
                    &sources,
                    &ReadOptions {
                        scale: c.scale,
                        ..Default::default()
                    },
                )?;
                // Its notes (units guessed, grids joined) are the reader's, not the scene's: a
                // render reports what it made, as before.
                let curves = read.family;
                // Every sensor band must be computable from the family: checked now, on the
                // measured curves (few), so that a band outside their range is reported at load.
                sensor.resample(&curves).map_err(|e| {
                    self.at(
                        curves_span.clone(),
                        e.context(format!(
                            "material '{name}': curves {}",
                            list_paths(&sources)
                        )),
                    )
                })?;
                Some(curves)
            };
            let n_measured = curves.as_ref().map_or(0, |f| f.n_curves());
            let n_bands = curves.as_ref().map_or(0, |f| f.n_bands());
            let expand = match c.expand {
                None => None,
                Some(0) => {
                    return Err(self.src.error_at(
                        entry.span(),
                        format!("material '{name}': expand = 0: expected at least 1 curve"),
                    ));
                }
                Some(n) if n_measured < 2 => {
                    return Err(self.src.error_at(
                        entry.span(),
                        format!(
                            "material '{name}': expand = {n} needs at least 2 measured curves, the files give {n_measured}"
                        ),
                    ));
                }
                // Checked before the renderer draws them: `expand` alone sizes that family.
                Some(n) if n as usize > MAX_CURVES => {
                    return Err(self.src.error_at(
                        entry.span(),
                        format!(
                            "material '{name}': expand = {n}: expected at most {MAX_CURVES} curves (the curve-index output is 16-bit)"
                        ),
                    ));
                }
                Some(n) if n as u64 * n_bands as u64 > MAX_EXPANDED_VALUES => {
                    return Err(self.src.error_at(
                        entry.span(),
                        format!(
                            "material '{name}': expand = {n} curves × {} bands of its curve files = {} values: expected at most {MAX_EXPANDED_VALUES} (1 GiB); lower `expand`",
                            n_bands,
                            n as u64 * n_bands as u64
                        ),
                    ));
                }
                Some(n) => Some(Expansion {
                    count: n as usize,
                    seed: c.expand_seed.unwrap_or(render_seed),
                }),
            };
            if c.expand.is_none() && c.expand_seed.is_some() {
                return Err(self.src.error_at(
                    entry.span(),
                    format!("material '{name}': `expand_seed` without `expand`"),
                ));
            }
            let mut map_ids = Vec::with_capacity(c.maps.len());
            for m in &c.maps {
                match maps
                    .iter()
                    .position(|e| e.name.as_ref() == Some(m.get_ref()))
                {
                    Some(i) => map_ids.push(i),
                    None => {
                        return Err(self.src.error_at(
                            m.span(),
                            format!(
                                "material '{name}' uses map '{}', which no [[map]] defines (named maps: {})",
                                m.get_ref(),
                                list_names(maps.iter().filter_map(|e| e.name.as_deref()))
                            ),
                        ));
                    }
                }
            }
            for (i, e) in maps.iter().enumerate() {
                if e.attach_to.contains(&name) && !map_ids.contains(&i) {
                    map_ids.push(i);
                }
            }
            out.push(Material {
                name,
                curves,
                sources,
                expand,
                maps: map_ids,
                line,
            });
        }
        Ok(out)
    }

    fn geometry(
        &mut self,
        objects: &[Spanned<ObjectConfig>],
        materials: &[Material],
    ) -> Result<Geometry> {
        let slots: HashMap<&str, u32> = materials
            .iter()
            .enumerate()
            .map(|(i, m)| (m.name.as_str(), i as u32))
            .collect();
        let defined = || list_names(materials.iter().map(|m| m.name.as_str()));
        let lookup = |name: &str, span: Range<usize>, what: String| -> Result<u32> {
            slots.get(name).copied().ok_or_else(|| {
                let hint = if name == NULL_MATERIAL {
                    format!(" ('{NULL_MATERIAL}' cuts holes only through material maps)")
                } else {
                    String::new()
                };
                self.src.error_at(
                    span,
                    format!("{what} refers to material '{name}', which no [[material]] defines{hint} (defined: {})", defined()),
                )
            })
        };
        let mut geometry = Geometry::new();
        for (k, entry) in objects.iter().enumerate() {
            let c = entry.get_ref();
            let span = entry.span();
            let err = |msg: String| self.src.error_at(span.clone(), msg);
            let kind = match c.kind {
                ObjectKindConfig::Mesh => ObjectKind::Mesh,
                ObjectKindConfig::Plane => ObjectKind::Plane,
                ObjectKindConfig::Heightfield => ObjectKind::Heightfield,
            };
            let kind_name = format!("{kind:?}").to_lowercase();
            let name = c
                .name
                .clone()
                .unwrap_or_else(|| format!("{kind_name} #{}", k + 1));
            let label = format!("object '{name}'");
            check_object_keys(c).map_err(|m| err(format!("{label}: {m}")))?;
            let mut transform = Transform::new(
                c.translate.unwrap_or([0.0; 3]),
                c.rotate.unwrap_or([0.0; 3]),
                match c.scale.as_ref().map(|s| s.0.as_slice()) {
                    None => [1.0; 3],
                    Some([s]) => [*s; 3],
                    Some([x, y, z]) => [*x, *y, *z],
                    Some(v) => {
                        return Err(err(format!(
                            "{label}: `scale` has {} values: expected 1 or 3",
                            v.len()
                        )));
                    }
                },
            )
            .map_err(|e| self.at(span.clone(), e.context(&label)))?;
            // The DEM's sample grid, for the tracer's heightfield intersector.
            let mut grid = None;
            let mesh = match c.kind {
                ObjectKindConfig::Mesh => {
                    let f = c.file.as_ref().ok_or_else(|| {
                        err(format!("{label}: a mesh needs `file` (an OBJ file)"))
                    })?;
                    read_obj(&self.existing(f, "OBJ file")?)?
                }
                ObjectKindConfig::Plane => {
                    let [sx, sy] =
                        pair(c.size.as_ref(), "size").map_err(|m| err(format!("{label}: {m}")))?;
                    plane_mesh(sx, sy).map_err(|e| self.at(span.clone(), e.context(&label)))?
                }
                ObjectKindConfig::Heightfield => {
                    let f = c.dem.as_ref().ok_or_else(|| {
                        err(format!("{label}: a heightfield needs `dem` (a raster)"))
                    })?;
                    let sel = c.band.map_or(BandSelection::Single, BandSelection::One);
                    let dem = read_raster(self.existing(f, "DEM raster")?, sel)?;
                    let cell = if c.georeferenced == Some(true) {
                        let (cell, placed) = self
                            .georeferenced_dem(c, &dem)
                            .map_err(|e| self.at(span.clone(), e.context(&label)))?;
                        transform = placed;
                        cell
                    } else {
                        pair(c.cell_size.as_ref(), "cell_size")
                            .map_err(|m| err(format!("{label}: {m}")))?
                    };
                    let params = HeightfieldParams {
                        cell,
                        height_scale: c.height_scale.unwrap_or(1.0),
                        height_offset: c.height_offset.unwrap_or(0.0),
                        nodata: c.nodata,
                    };
                    let mesh = heightfield_mesh(&dem, &params)
                        .map_err(|e| self.at(span.clone(), e.context(&label)))?;
                    grid = Some(HeightfieldGrid {
                        width: dem.width() as u32,
                        height: dem.height() as u32,
                        cell,
                        transform,
                    });
                    mesh
                }
            };
            let default = match &c.material {
                Some(m) => Some(lookup(m.get_ref(), m.span(), label.clone())?),
                None => None,
            };
            // usemtl names bind through `materials` first, then by equal name.
            let bindings = c.materials.as_ref();
            let mut group_material = Vec::with_capacity(mesh.groups.len());
            for g in &mesh.groups {
                let slot = match bindings.and_then(|b| b.get_ref().get(&g.name)) {
                    Some(target) => lookup(
                        target,
                        bindings.unwrap().span(),
                        format!("{label}: usemtl '{}'", g.name),
                    )?,
                    None => match slots.get(g.name.as_str()) {
                        Some(&s) => s,
                        None => {
                            let obj = c
                                .file
                                .as_ref()
                                .map(|f| self.base_dir.join(f.get_ref()))
                                .unwrap_or_default();
                            return Err(Error::parse(
                                &obj,
                                Some(g.line),
                                format!(
                                    "usemtl '{}' has no material: define a [[material]] named '{}' or bind it in the `materials` table of {label} ({}:{}) (defined: {})",
                                    g.name,
                                    g.name,
                                    self.src.path.display(),
                                    self.line(span.clone()),
                                    defined()
                                ),
                            ));
                        }
                    },
                };
                group_material.push(slot);
            }
            if let Some(b) = bindings {
                for key in b.get_ref().keys() {
                    if !mesh.groups.iter().any(|g| &g.name == key) {
                        self.warnings.push(format!(
                            "{}:{}: {label} binds usemtl '{key}', which its OBJ file never uses",
                            self.src.path.display(),
                            self.line(b.span())
                        ));
                    }
                }
            }
            if mesh.has_ungrouped() && default.is_none() {
                let why = match c.kind {
                    ObjectKindConfig::Mesh => "has faces before any usemtl, so it needs `material`",
                    _ => "needs `material`",
                };
                return Err(err(format!(
                    "{label} {why} (defined materials: {})",
                    defined()
                )));
            }
            let object = geometry
                .add_object(name, kind, &mesh, &transform, &group_material, default)
                .map_err(|e| self.at(span.clone(), e))?;
            if let Some(grid) = grid {
                geometry
                    .attach_grid(object, grid)
                    .map_err(|e| self.at(span.clone(), e))?;
            }
        }
        Ok(geometry)
    }

    /// The cell size and placement of a DEM that places itself (docs/theory.md eq. 31,
    /// docs/scene-format.md "Georeferenced scenes"): sample (col, row) stands for the centre of its texel, so the
    /// lower-left sample — the heightfield's origin — lies at (x₀ + Δx/2, y₀ − (H − ½)·Δy).
    fn georeferenced_dem(&self, c: &ObjectConfig, dem: &Raster) -> Result<([f64; 2], Transform)> {
        for (key, given) in [
            ("cell_size", c.cell_size.is_some()),
            ("translate", c.translate.is_some()),
            ("rotate", c.rotate.is_some()),
            ("scale", c.scale.is_some()),
        ] {
            if given {
                return Err(Error::invalid(format!(
                    "has `georeferenced = true` and `{key}`: a georeferenced DEM places itself \
                     (cell size and position come from {}); remove `{key}`",
                    dem.source().display()
                )));
            }
        }
        let georef = dem.georef()?;
        self.frame.borrow_mut().join(&georef, dem.source())?;
        let t = georef.transform;
        let [x, y] = t.texel_centre(0.0, (dem.height() - 1) as f64);
        let placed = Transform::new([x, y, 0.0], [0.0; 3], [1.0; 3])?;
        Ok((t.pixel_size, placed))
    }

    fn camera(&mut self, cfg: &Spanned<CameraConfig>, tracer: &Tracer) -> Result<Camera> {
        let span = cfg.span();
        let c = cfg.get_ref();
        let err = |msg: String| self.src.error_at(span.clone(), format!("[camera]: {msg}"));
        let ortho_keys = [
            ("centre", c.centre.is_some()),
            ("gsd", c.gsd.is_some()),
            ("rotation", c.rotation.is_some()),
            ("altitude", c.altitude.is_some()),
        ];
        let pinhole_keys = [
            ("position", c.position.is_some()),
            ("look_at", c.look_at.is_some()),
            ("up", c.up.is_some()),
            ("fov", c.fov.is_some()),
        ];
        let (foreign, kind) = match c.kind {
            CameraKind::Orthographic => (pinhole_keys, "orthographic"),
            CameraKind::Pinhole => (ortho_keys, "pinhole"),
        };
        if let Some((key, _)) = foreign.iter().find(|(_, set)| *set) {
            return Err(err(format!("`{key}` does not apply to a {kind} camera")));
        }
        let bounds = tracer.bounds();
        let camera = match c.kind {
            CameraKind::Orthographic => {
                let centre = c.centre.ok_or_else(|| {
                    err("an orthographic camera needs `centre = [x, y]`".to_string())
                })?;
                let gsd = pair(c.gsd.as_ref(), "gsd").map_err(&err)?;
                let top = bounds.max.z;
                let altitude = match c.altitude {
                    Some(a) => {
                        if a < top {
                            self.warnings.push(format!(
                                "{}:{}: [camera] altitude {a} is below the highest surface (z = {top}): surfaces above it are not seen",
                                self.src.path.display(),
                                self.line(span.clone())
                            ));
                        }
                        a
                    }
                    None => top + (0.01 * bounds.extent()).max(1.0),
                };
                Camera::orthographic(
                    DVec2::from_array(centre),
                    DVec2::from_array(gsd),
                    c.rotation.unwrap_or(0.0),
                    altitude,
                    c.width,
                    c.height,
                )
            }
            CameraKind::Pinhole => {
                let need = |v: Option<[f64; 3]>, key: &str| {
                    v.map(DVec3::from_array)
                        .ok_or_else(|| err(format!("a pinhole camera needs `{key} = [x, y, z]`")))
                };
                let fov = c.fov.ok_or_else(|| {
                    err("a pinhole camera needs `fov` (horizontal, degrees)".to_string())
                })?;
                Camera::pinhole(
                    need(c.position, "position")?,
                    need(c.look_at, "look_at")?,
                    c.up.map(DVec3::from_array),
                    fov,
                    c.width,
                    c.height,
                )
            }
        };
        camera.map_err(|e| self.at(span.clone(), e.context("[camera]")))
    }

    /// Warn when a grid of test rays across the image hits nothing.
    fn check_view(&mut self, camera: &Camera, tracer: &Tracer) {
        let (w, h) = (camera.width(), camera.height());
        let (nx, ny) = (w.min(VIEW_CHECK_GRID), h.min(VIEW_CHECK_GRID));
        let coord = |k: u32, n: u32, size: u32| {
            if n == 1 {
                size as f64 / 2.0
            } else {
                0.5 + (size as f64 - 1.0) * k as f64 / (n - 1) as f64
            }
        };
        let any = (0..ny).any(|j| {
            (0..nx).any(|i| {
                tracer
                    .closest_hit(&camera.ray_through(coord(i, nx, w), coord(j, ny, h)))
                    .is_some()
            })
        });
        if !any {
            let b = tracer.bounds();
            self.warnings.push(format!(
                "the camera sees nothing: none of {} test rays across its {w}×{h} image hits a surface \
                 (scene bounds x {}…{}, y {}…{}, z {}…{}); check [camera]",
                nx * ny,
                b.min.x,
                b.max.x,
                b.min.y,
                b.max.y,
                b.min.z,
                b.max.z
            ));
        }
    }

    fn illumination(&self, cfg: &Spanned<IlluminationConfig>) -> Result<Illumination> {
        let c = cfg.get_ref();
        Illumination::new(c.sun_zenith, c.sun_azimuth, c.sky_fraction)
            .map_err(|e| self.at(cfg.span(), e.context("[illumination]")))
    }
}

/// Keys that only some object kinds take.
fn check_object_keys(c: &ObjectConfig) -> std::result::Result<(), String> {
    let only = [
        ("file", c.file.is_some(), ObjectKindConfig::Mesh),
        ("materials", c.materials.is_some(), ObjectKindConfig::Mesh),
        ("size", c.size.is_some(), ObjectKindConfig::Plane),
        ("dem", c.dem.is_some(), ObjectKindConfig::Heightfield),
        ("band", c.band.is_some(), ObjectKindConfig::Heightfield),
        (
            "cell_size",
            c.cell_size.is_some(),
            ObjectKindConfig::Heightfield,
        ),
        (
            "height_scale",
            c.height_scale.is_some(),
            ObjectKindConfig::Heightfield,
        ),
        (
            "height_offset",
            c.height_offset.is_some(),
            ObjectKindConfig::Heightfield,
        ),
        ("nodata", c.nodata.is_some(), ObjectKindConfig::Heightfield),
        (
            "georeferenced",
            c.georeferenced.is_some(),
            ObjectKindConfig::Heightfield,
        ),
    ];
    match only.iter().find(|(_, set, kind)| *set && *kind != c.kind) {
        Some((key, _, kind)) => Err(format!(
            "`{key}` applies to {} objects, not {}",
            format!("{kind:?}").to_lowercase(),
            format!("{:?}", c.kind).to_lowercase()
        )),
        None => Ok(()),
    }
}

/// A length given as one number (both axes) or two.
fn pair(v: Option<&OneOrMany<f64>>, key: &str) -> std::result::Result<[f64; 2], String> {
    match v.map(|v| v.0.as_slice()) {
        None => Err(format!("`{key}` is required")),
        Some([a]) => Ok([*a, *a]),
        Some([a, b]) => Ok([*a, *b]),
        Some(v) => Err(format!("`{key}` has {} values: expected 1 or 2", v.len())),
    }
}

/// Paths for a message, joined with " + ".
fn list_paths(paths: &[PathBuf]) -> String {
    let v: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
    v.join(" + ")
}

fn list_names<'a>(names: impl Iterator<Item = &'a str>) -> String {
    let v: Vec<String> = names.map(|n| format!("'{n}'")).collect();
    if v.is_empty() {
        "none".to_string()
    } else {
        v.join(", ")
    }
}
