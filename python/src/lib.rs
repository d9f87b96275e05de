//! `mottle._mottle`: the native half of the `mottle` Python package (user documentation:
//! docs/python.md). It is a thin layer over the library: scenes are loaded, overridden and
//! rendered by the same code as `mottle render`, and the rendered arrays are the library's own
//! `Vec` buffers handed to numpy without a copy (`IntoPyArray`).

use std::path::{Path, PathBuf};
use std::sync::mpsc::RecvTimeoutError;
use std::time::Duration;

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1};
use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyKeyboardInterrupt, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

mod curves;
mod select;

use mottle::render::{RenderArrays, ShadingMaterials, StopFlag, Window, render_window_prepared};
use mottle::scene::{Override, apply_overrides};

create_exception!(
    _mottle,
    MottleError,
    PyException,
    "Any error mottle reports."
);
create_exception!(
    _mottle,
    ParseError,
    MottleError,
    "A file's (or scene text's) content is not what its format requires."
);
create_exception!(
    _mottle,
    InvalidValueError,
    MottleError,
    "A value is out of its allowed range."
);
create_exception!(
    _mottle,
    UsageError,
    MottleError,
    "A call with wrong arguments (the CLI's exit code 2)."
);
create_exception!(
    _mottle,
    FileError,
    MottleError,
    "The operating system refused an operation on a file."
);

/// mottle's error as the matching `MottleError` subclass, with mottle's own message.
pub(crate) fn to_py(e: mottle::Error) -> PyErr {
    let msg = e.to_string();
    match e {
        mottle::Error::Parse { .. } => ParseError::new_err(msg),
        mottle::Error::Invalid(_) => InvalidValueError::new_err(msg),
        mottle::Error::Usage(_) => UsageError::new_err(msg),
        mottle::Error::Io { .. } => FileError::new_err(msg),
        mottle::Error::Interrupted { .. } => PyKeyboardInterrupt::new_err(msg),
    }
}

/// A loaded scene. It keeps its TOML text and base folder: that pair is what is pickled (to
/// Dask workers, for example) and what `replace` edits, never the native object.
#[pyclass(module = "mottle", frozen)]
struct Scene {
    text: String,
    /// The name messages give the scene (its file, or `BASE_DIR/<scene text>`).
    name: PathBuf,
    base_dir: PathBuf,
    inner: mottle::scene::Scene,
    /// The materials as `f32` curves for shading (the families were expanded and the maps
    /// loaded by `Scene::load`), made by the first render and kept: the windows of one scene
    /// (Dask tiles) share them.
    shading: std::sync::OnceLock<ShadingMaterials>,
}

/// `path` made absolute against the current folder (so a scene keeps its inputs when it is
/// sent to a process with another current folder).
fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf())
}

impl Scene {
    fn build(text: String, name: PathBuf, base_dir: PathBuf) -> PyResult<Scene> {
        let inner = mottle::scene::Scene::from_text(&text, &name).map_err(to_py)?;
        Ok(Scene {
            text,
            name,
            base_dir,
            inner,
            shading: std::sync::OnceLock::new(),
        })
    }
}

#[pymethods]
impl Scene {
    /// Read and load a scene file.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Scene> {
        let path = absolute(&path);
        let text =
            std::fs::read_to_string(&path).map_err(|e| to_py(mottle::Error::io(&path, e)))?;
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        Scene::build(text, path, base)
    }

    /// Load scene text; relative paths resolve against `base_dir`.
    #[staticmethod]
    #[pyo3(signature = (text, base_dir = PathBuf::from(".")))]
    fn from_toml(text: String, base_dir: PathBuf) -> PyResult<Scene> {
        let base = absolute(&base_dir);
        let name = base.join(mottle::scene::SCENE_TEXT_NAME);
        Scene::build(text, name, base)
    }

    /// Load a scene given as a dict of its TOML tables (as `to_dict` returns it).
    #[staticmethod]
    #[pyo3(signature = (d, base_dir = PathBuf::from(".")))]
    fn from_dict(d: &Bound<'_, PyDict>, base_dir: PathBuf) -> PyResult<Scene> {
        let table = match to_toml(d.as_any(), "scene")? {
            toml::Value::Table(t) => t,
            _ => unreachable!("a dict converts to a table"),
        };
        let text =
            toml::to_string(&table).map_err(|e| UsageError::new_err(format!("scene dict: {e}")))?;
        Scene::from_toml(text, base_dir)
    }

    /// Internal: rebuild a pickled scene from its text, name and base folder.
    #[staticmethod]
    fn _from_parts(text: String, name: PathBuf, base_dir: PathBuf) -> PyResult<Scene> {
        Scene::build(text, name, base_dir)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let s = slf.get();
        let ctor = py.get_type::<Scene>().getattr("_from_parts")?;
        let args = (s.text.clone(), s.name.clone(), s.base_dir.clone());
        PyTuple::new(py, [ctor, args.into_pyobject(py)?.into_any()])
    }

    /// The scene's TOML text (after any `replace`).
    #[getter]
    fn toml(&self) -> &str {
        &self.text
    }

    /// The folder relative paths resolve against.
    #[getter]
    fn base_dir(&self) -> &Path {
        &self.base_dir
    }

    /// The scene's tables as a dict (TOML types: int, float, bool, str, list, dict).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let table: toml::Table = toml::from_str(&self.text).map_err(|e| {
            ParseError::new_err(format!("{}: {}", self.name.display(), e.message()))
        })?;
        from_toml(py, &toml::Value::Table(table))
    }

    /// A new scene with values changed by dotted path, checked like the file's own values:
    /// `scene.replace({"render.seed": 7})` or `scene.replace(render__seed=7)` (`__` stands for
    /// a dot); `object.1.translate` indexes the second `[[object]]`.
    #[pyo3(signature = (changes = None, **kwargs))]
    fn replace(
        &self,
        changes: Option<&Bound<'_, PyDict>>,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Scene> {
        let mut overrides = Vec::new();
        for (dict, dunder) in [(changes, false), (kwargs, true)] {
            let Some(dict) = dict else { continue };
            for (k, v) in dict.iter() {
                let key: String = k.extract().map_err(|_| {
                    PyTypeError::new_err("replace: keys must be dotted paths (str)")
                })?;
                let path = if dunder { key.replace("__", ".") } else { key };
                let value = to_toml(&v, &path)?;
                let value: toml_edit::Value = toml_value_text(&value)
                    .parse()
                    .map_err(|_| UsageError::new_err(format!("{path}: not a TOML value")))?;
                overrides.push(Override {
                    path,
                    value: value.decorated(" ", ""),
                });
            }
        }
        let text = apply_overrides(&self.text, &self.name, &overrides).map_err(to_py)?;
        Scene::build(text, self.name.clone(), self.base_dir.clone())
    }

    /// Image width and height in pixels.
    #[getter]
    fn width(&self) -> u32 {
        self.inner.camera.width()
    }
    #[getter]
    fn height(&self) -> u32 {
        self.inner.camera.height()
    }
    /// Band centres, micrometres.
    #[getter]
    fn wavelengths<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.inner
            .sensor
            .wavelengths()
            .as_slice()
            .to_vec()
            .into_pyarray(py)
    }
    /// Band FWHMs, micrometres (None when the sensor gives none).
    #[getter]
    fn fwhm<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.inner
            .sensor
            .fwhm()
            .map(|f| f.to_vec().into_pyarray(py))
    }
    /// Material names in file order (`material` value k is `materials[k - 1]`).
    #[getter]
    fn materials(&self) -> Vec<String> {
        self.inner
            .materials
            .iter()
            .map(|m| m.name.clone())
            .collect()
    }
    #[getter]
    fn seed(&self) -> u64 {
        self.inner.render.seed
    }
    #[getter]
    fn rays_per_pixel(&self) -> u32 {
        self.inner.camera.rays_per_pixel()
    }
    /// The arrays `render` gives for this scene, in order (`reflectance`, then `shaded`,
    /// `radiance` and the truths the scene has, then the labels).
    #[getter]
    fn products(&self) -> Vec<&'static str> {
        RenderArrays::products_of(&self.inner)
    }

    #[getter]
    fn nodata(&self) -> f64 {
        self.inner.render.nodata
    }
    /// Sun zenith, azimuth (degrees) and sky fraction, or None without `[illumination]`.
    #[getter]
    fn sun(&self) -> Option<(f64, f64, f64)> {
        self.inner
            .illumination
            .map(|i| (i.sun_zenith, i.sun_azimuth, i.sky_fraction))
    }
    /// Every file the scene read (resolved paths).
    #[getter]
    fn inputs(&self) -> Vec<PathBuf> {
        self.inner.inputs.clone()
    }
    /// Things the user should know that did not stop the load.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner.warnings.clone()
    }
    /// Orthographic cameras: (x of each column centre, y of each row centre) in world units
    /// when the image axes are the world's (no rotation; a tilted camera's grid lies on its
    /// plane z = `grid_height`); otherwise None.
    fn pixel_grid(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        let cam = &self.inner.camera;
        match cam.projection() {
            mottle::scene::Projection::Orthographic {
                centre,
                gsd,
                col_axis,
                row_axis,
                ..
            } if col_axis.y == 0.0 && row_axis.x == 0.0 => {
                let (w, h) = (cam.width() as f64, cam.height() as f64);
                let xs = (0..cam.width())
                    .map(|c| centre.x + (c as f64 + 0.5 - w / 2.0) * gsd.x * col_axis.x)
                    .collect();
                let ys = (0..cam.height())
                    .map(|r| centre.y + (r as f64 + 0.5 - h / 2.0) * gsd.y * row_axis.y)
                    .collect();
                Some((xs, ys))
            }
            _ => None,
        }
    }

    /// Render the scene (or `window=(col, row, width, height)` of it) into numpy arrays:
    /// `reflectance` (H × W × B float32), `shaded` (with a sun), `radiance` (with
    /// `[radiometry]`, before the sensor stage), the truths `abundance` (H × W × (materials +
    /// 1)), `shadow`, `temperature` (H × W float32) and `object_id` (uint32, 0 = none) that
    /// the scene keeps, `curve_index` (uint16), `mask` (uint8), `material` (uint16, 0 = none),
    /// `hits` (uint32) — `Scene.products` lists them. `products` keeps only the named ones,
    /// and the render computes only what they need (no shadow rays for reflectance alone).
    /// The GIL is released while rendering; Ctrl-C raises KeyboardInterrupt.
    #[pyo3(signature = (window = None, products = None, threads = None))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        window: Option<(u32, u32, u32, u32)>,
        products: Option<Vec<String>>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let available = RenderArrays::products_of(&self.inner);
        if let Some(unknown) = products
            .iter()
            .flatten()
            .find(|p| !available.contains(&p.as_str()))
        {
            return Err(UsageError::new_err(format!(
                "products: no product '{unknown}' for this scene: expected some of {}",
                available.join(", ")
            )));
        }
        let window = window.map(|(col, row, width, height)| Window {
            col,
            row,
            width,
            height,
        });
        let shading = match self.shading.get() {
            Some(s) => s,
            None => {
                let prepared = py.detach(|| ShadingMaterials::prepare(&self.inner));
                let _ = self.shading.set(prepared);
                self.shading.get().expect("just set")
            }
        };
        let names: Option<Vec<&str>> = products
            .as_ref()
            .map(|p| p.iter().map(String::as_str).collect());
        let arrays =
            render_interruptibly(py, &self.inner, shading, window, threads, names.as_deref())?;
        let wanted = |name: &str| {
            products
                .as_ref()
                .is_none_or(|p| p.iter().any(|q| q == name))
        };
        arrays_to_dict(py, arrays, &wanted)
    }

    /// Render (or `window` of it) into an `xarray.Dataset`: `wavelength` and `fwhm` band
    /// coordinates, `row`/`col` pixel indices, `x`/`y` world coordinates for an unrotated
    /// orthographic camera, the scene's description as attributes.
    #[pyo3(signature = (window = None, products = None, threads = None))]
    fn to_xarray<'py>(
        slf: &Bound<'py, Self>,
        window: Option<(u32, u32, u32, u32)>,
        products: Option<Vec<String>>,
        threads: Option<usize>,
    ) -> PyResult<Bound<'py, PyAny>> {
        slf.py()
            .import("mottle._xarray")?
            .call_method1("scene_to_xarray", (slf, window, products, threads))
    }

    /// Internal (`mottle.dask.to_envi`): the ENVI headers `mottle render` writes for this
    /// scene, `{data file name: header text}`. They are taken from a render of the top-left
    /// pixel into `scratch_dir` (the library's own headers: wavelengths, FWHM, nodata, map
    /// registration) with the image's size put back; the window starts at (0, 0), so a map
    /// registration's origin is already the whole image's.
    fn _envi_headers(
        &self,
        py: Python<'_>,
        scratch_dir: PathBuf,
    ) -> PyResult<Vec<(String, String)>> {
        let psf = self.inner.sensor_stage.psf.as_ref().map_or((1, 1), |p| {
            (
                (p.width() as u32).min(self.width()),
                (p.height() as u32).min(self.height()),
            )
        });
        let options = mottle::render::RenderOptions {
            out_dir: scratch_dir.clone(),
            threads: Some(1),
            load_seconds: 0.0,
            force: true,
            allow_empty: true,
            stop: StopFlag::new(),
            // The top-left pixel, or as many as the sensor's PSF spans (a window narrower
            // than its PSF is refused).
            window: Some(Window {
                col: 0,
                row: 0,
                width: psf.0,
                height: psf.1,
            }),
            // The headers are ENVI's, whatever the scene's `[output]` format.
            format: Some(mottle::io::cube_format::CubeFormat::Envi),
            products: None,
        };
        let (w, h) = (self.width() as usize, self.height() as usize);
        py.detach(|| -> mottle::Result<Vec<(String, String)>> {
            mottle::render::render_scene(&self.inner, &options, &mut |_, _| {})?;
            let mut headers = Vec::new();
            for name in mottle::render::envi_data_files() {
                let data = scratch_dir.join(name);
                if !data.is_file() {
                    continue;
                }
                let mut header =
                    mottle::io::envi::EnviHeader::read(&mottle::io::envi::header_path_for(&data))?;
                header.samples = w;
                header.lines = h;
                headers.push((name.to_string(), header.to_text()));
            }
            Ok(headers)
        })
        .map_err(to_py)
    }

    fn __repr__(&self) -> String {
        format!(
            "mottle.Scene({}, {}×{} pixels × {} bands, {} materials)",
            self.name.display(),
            self.width(),
            self.height(),
            self.inner.sensor.n_bands(),
            self.inner.materials.len()
        )
    }
}

/// Render on a worker thread with the GIL released; the calling thread waits for its result
/// at most 50 ms at a time and in between lets Python's signal handlers run, and a
/// KeyboardInterrupt sets the render's stop flag (the renderer checks it at every pixel), so
/// the interrupt arrives well within a second. The result is taken the moment it is ready (a
/// channel, not a sleep): a small window — a Dask tile — costs no polling delay.
fn render_interruptibly(
    py: Python<'_>,
    scene: &mottle::scene::Scene,
    shading: &ShadingMaterials,
    window: Option<Window>,
    threads: Option<usize>,
    products: Option<&[&str]>,
) -> PyResult<RenderArrays> {
    let stop = StopFlag::new();
    let mut interrupt: Option<PyErr> = None;
    let result = py.detach(|| {
        std::thread::scope(|s| {
            let (done, result) = std::sync::mpsc::channel();
            let stop = &stop;
            s.spawn(move || {
                let _ = done.send(render_window_prepared(
                    scene, shading, window, threads, products, stop,
                ));
            });
            loop {
                match result.recv_timeout(Duration::from_millis(50)) {
                    Ok(r) => break r,
                    Err(RecvTimeoutError::Timeout) => {
                        if interrupt.is_none()
                            && let Err(e) = Python::attach(|py| py.check_signals())
                        {
                            stop.request(2);
                            interrupt = Some(e);
                        }
                    }
                    Err(RecvTimeoutError::Disconnected) => {
                        panic!("the render thread stopped without a result")
                    }
                }
            }
        })
    });
    if let Some(e) = interrupt {
        return Err(e);
    }
    result.map_err(to_py)
}

fn arrays_to_dict<'py>(
    py: Python<'py>,
    a: RenderArrays,
    wanted: &dyn Fn(&str) -> bool,
) -> PyResult<Bound<'py, PyDict>> {
    let (h, w, b) = (a.window.height as usize, a.window.width as usize, a.n_bands);
    let classes = a.abundance_classes();
    let d = PyDict::new(py);
    let cube = |v: Vec<f32>, bands: usize| {
        Array3::from_shape_vec((h, w, bands), v)
            .expect("a window's cube has h × w × b values")
            .into_pyarray(py)
    };
    fn plane<T: numpy::Element>(py: Python<'_>, h: usize, w: usize, v: Vec<T>) -> Bound<'_, PyAny> {
        Array2::from_shape_vec((h, w), v)
            .expect("a window's plane has h × w values")
            .into_pyarray(py)
            .into_any()
    }
    if wanted("reflectance") {
        d.set_item("reflectance", cube(a.reflectance, b))?;
    }
    for (name, values, bands) in [
        ("shaded", a.shaded, b),
        ("radiance", a.radiance, b),
        ("abundance", a.abundance, classes),
    ] {
        if let Some(v) = values
            && wanted(name)
        {
            d.set_item(name, cube(v, bands))?;
        }
    }
    for (name, values) in [("shadow", a.shadow), ("temperature", a.temperature)] {
        if let Some(v) = values
            && wanted(name)
        {
            d.set_item(name, plane(py, h, w, v))?;
        }
    }
    if let Some(v) = a.object_id
        && wanted("object_id")
    {
        d.set_item("object_id", plane(py, h, w, v))?;
    }
    if wanted("curve_index") {
        d.set_item("curve_index", plane(py, h, w, a.curve_index))?;
    }
    if wanted("mask") {
        d.set_item("mask", plane(py, h, w, a.mask))?;
    }
    if wanted("material") {
        d.set_item("material", plane(py, h, w, a.material))?;
    }
    if wanted("hits") {
        d.set_item("hits", plane(py, h, w, a.hits))?;
    }
    Ok(d)
}

/// A Python value as a TOML value (`what` names it in messages).
fn to_toml(v: &Bound<'_, PyAny>, what: &str) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract().map_err(|_| {
            UsageError::new_err(format!("{what}: integer out of the 64-bit range"))
        })?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            let k: String = k
                .extract()
                .map_err(|_| UsageError::new_err(format!("{what}: keys must be str")))?;
            let inner = format!("{what}.{k}");
            t.insert(k, to_toml(&x, &inner)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if let Ok(path) = v.extract::<PathBuf>()
        && !v.is_instance_of::<PyList>()
        && !v.is_instance_of::<PyTuple>()
    {
        return Ok(toml::Value::String(path.display().to_string()));
    }
    // Lists, tuples and numpy arrays: anything iterable.
    if let Ok(items) = v.try_iter() {
        let mut out = Vec::new();
        for (i, x) in items.enumerate() {
            out.push(to_toml(&x?, &format!("{what}[{i}]"))?);
        }
        return Ok(toml::Value::Array(out));
    }
    // numpy scalars and other numbers.
    if let Ok(x) = v.extract::<i64>() {
        return Ok(toml::Value::Integer(x));
    }
    if let Ok(x) = v.extract::<f64>() {
        return Ok(toml::Value::Float(x));
    }
    Err(UsageError::new_err(format!(
        "{what}: a {} has no TOML form: expected bool, int, float, str, list or dict",
        v.get_type().name()?
    )))
}

/// The text of one TOML value (for `toml_edit` to parse).
fn toml_value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::Table(t) => {
            let items: Vec<String> = t
                .iter()
                .map(|(k, x)| {
                    format!(
                        "{} = {}",
                        toml_edit::Key::new(k).display_repr(),
                        toml_value_text(x)
                    )
                })
                .collect();
            format!("{{ {} }}", items.join(", "))
        }
        toml::Value::Array(a) => {
            let items: Vec<String> = a.iter().map(toml_value_text).collect();
            format!("[{}]", items.join(", "))
        }
        other => other.to_string(),
    }
}

/// A TOML value as a Python value.
fn from_toml<'py>(py: Python<'py>, v: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match v {
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => f.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        toml::Value::Array(a) => {
            let items: PyResult<Vec<_>> = a.iter().map(|x| from_toml(py, x)).collect();
            PyList::new(py, items?)?.into_any()
        }
        toml::Value::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, from_toml(py, x)?)?;
            }
            d.into_any()
        }
    })
}

#[pymodule]
fn _mottle(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<Scene>()?;
    m.add_class::<curves::Curves>()?;
    m.add_function(wrap_pyfunction!(curves::read_curves, m)?)?;
    m.add_function(wrap_pyfunction!(curves::expand, m)?)?;
    m.add_function(wrap_pyfunction!(curves::stats, m)?)?;
    m.add_function(wrap_pyfunction!(select::select, m)?)?;
    m.add_function(wrap_pyfunction!(select::select_cube, m)?)?;
    m.add("MottleError", py.get_type::<MottleError>())?;
    m.add("ParseError", py.get_type::<ParseError>())?;
    m.add("InvalidValueError", py.get_type::<InvalidValueError>())?;
    m.add("UsageError", py.get_type::<UsageError>())?;
    m.add("FileError", py.get_type::<FileError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
