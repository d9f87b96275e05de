//! Loading a scene file: every section checked, every file read, every material's curves read
//! at their own resolution (and checked to cover the sensor bands), every object in world
//! space, the maps typed and loaded on the expanded families, and only then the BVH built — so
//! that the renderer starts from a scene that is known to be consistent.
//!
//! [`Loader::load`] below is the order; each section has its file in `load/`: `[render]`
//! (`render_settings.rs`), `[sensor]` (`sensor.rs`), `[[map]]` (`maps.rs`), `[[material]]`
//! (`materials.rs`), `[[object]]` (`objects.rs`), `[camera]` (`camera.rs`) and the view check
//! (`view_check.rs`); the families and maps the renderer shades with are built by
//! [`SceneShading`].

mod camera;
mod maps;
mod materials;
mod objects;
mod output;
mod radiometry;
mod render_settings;
mod sensor;
mod view_check;

use std::ops::Range;
use std::path::{Path, PathBuf};

use toml::Spanned;

use super::camera::Camera;
use super::config::{IlluminationConfig, SceneFile, SceneSource, TruthConfig};
use super::illumination::Illumination;
use super::map_frame::MapFrame;
use super::material::{MapEntry, Material};
use super::overrides::{Override, apply_overrides};
use super::radiometry::Radiometry;
use super::sensor::Sensor;
use super::sensor_stage::SensorStage;
use super::shading::SceneShading;
use crate::error::{Error, Result};
use crate::geometry::Geometry;
use crate::io::georef::{Crs, GeoTransform, Georef};
use crate::trace::{Tracer, thread_pool};

pub use output::{OutputSettings, REFLECTANCE_SCALE_FACTOR};
pub use render_settings::RenderSettings;

/// The name [`Scene::from_toml`] gives scene text in messages (inside its base folder).
pub const SCENE_TEXT_NAME: &str = "<scene text>";

/// A loaded scene.
pub struct Scene {
    /// The scene file.
    pub path: PathBuf,
    /// The folder relative paths are resolved against (the scene file's folder).
    pub base_dir: PathBuf,
    pub sensor: Sensor,
    /// What the sensor does to the ideal cubes: PSF, noise, quantisation (`[sensor]`).
    pub sensor_stage: SensorStage,
    /// Camera with the `[render]` sampling applied.
    pub camera: Camera,
    /// Materials in file order; a triangle's material slot indexes this list.
    pub materials: Vec<Material>,
    /// The `[[map]]` entries in file order (typed when a material uses them).
    pub maps: Vec<MapEntry>,
    /// The families on the sensor bands and the loaded maps, what the renderer shades with.
    pub shading: SceneShading,
    /// The geometry and its BVH.
    pub tracer: Tracer,
    pub render: RenderSettings,
    pub illumination: Option<Illumination>,
    /// `[radiometry]`: the Sun and atmosphere of the radiance product, when asked for.
    pub radiometry: Option<Radiometry>,
    /// `[output]`: the products to write, their format, data type and interleave.
    pub output: OutputSettings,
    /// `[truth]`: the ground-truth products to write.
    pub truth: TruthConfig,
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
        let output = self.output(&file)?;
        let sensor = self.sensor(&file.sensor)?;
        let cam = file.camera.get_ref();
        let sensor_stage =
            self.sensor_stage(&file.sensor, &sensor, render.seed, (cam.width, cam.height))?;
        let mut maps = self.maps(&file.maps)?;
        let materials = self.materials(&file.materials, &sensor, &maps, render.seed)?;
        let map_warnings = self.type_maps(&file, &mut maps, &materials)?;
        let geometry = self.geometry(&file.objects, &materials)?;
        let radiometry = self.radiometry(&file, &sensor)?;
        let shading = SceneShading::load(
            self.src.path,
            &self.base_dir,
            &sensor,
            &materials,
            &maps,
            &geometry,
            radiometry.as_ref(),
            map_warnings,
        )?;
        let scene_file = self.src.path.display();
        let pool = thread_pool(render.threads).map_err(|e| e.context(&scene_file))?;
        let mut tracer = pool
            .install(|| Tracer::with_heightfields(geometry, render.heightfields))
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
        // The two families of parallel rays, traced on their own grids: an orthographic
        // camera's, and the shadow rays.
        if render.parallel_grids {
            if let Some(d) = camera.parallel_direction() {
                tracer.add_parallel_rays(d);
            }
            if let Some(i) = &illumination {
                tracer.add_shadow_rays(i.sun_direction());
            }
        }
        Ok(Scene {
            path: self.src.path.to_path_buf(),
            base_dir: self.base_dir,
            sensor,
            sensor_stage,
            camera,
            materials,
            maps,
            shading,
            tracer,
            render,
            illumination,
            radiometry,
            output,
            truth: file.truth,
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

    fn illumination(&self, cfg: &Spanned<IlluminationConfig>) -> Result<Illumination> {
        let c = cfg.get_ref();
        Illumination::new(c.sun_zenith, c.sun_azimuth, c.sky_fraction)
            .map_err(|e| self.at(cfg.span(), e.context("[illumination]")))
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
