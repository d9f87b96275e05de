//! Curve families in Python: `mottle.Curves`, `read_curves`, `expand` and `stats` — the
//! library's readers, writers, expansion (docs/theory.md §2) and quality report (§7), as
//! `mottle convert`, `mottle expand` and `mottle stats` use them.

use std::path::{Path, PathBuf};

use numpy::ndarray::{ArrayView1, ArrayView2};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyString, PyTuple};

use mottle::io::curves::numerals::round_to_decimals;
use mottle::io::curves::{
    ReadOptions, WriteOptions, onto_first_grid, read_curve_set, read_curves as read_curve_file,
    writable_format,
};
use mottle::spectral::{CurveFamily, Wavelengths};
use mottle::stats::{Clip, DEFAULT_SEED, Expansion, ExpansionOptions, Model, QualityReport};

use crate::{UsageError, to_py};

/// N named curves on one wavelength grid (µm), reflectance fractions. Immutable: `values` and
/// `wavelengths` are read-only numpy views of the Rust buffers (no copy).
#[pyclass(module = "mottle", frozen)]
pub struct Curves {
    pub family: CurveFamily,
    /// The files the curves came from (as given), none for curves made from arrays: what the
    /// provenance of an expansion names.
    sources: Vec<String>,
    /// The metadata line a write stores (the CSV `#` comment, the SLI `description`, the
    /// `.ems` sidecar): an expansion's provenance.
    description: Option<String>,
    /// Remarks the reader made (bands dropped, units converted, files resampled).
    notes: Vec<String>,
}

impl Curves {
    pub fn wrap(family: CurveFamily, sources: Vec<String>, description: Option<String>) -> Self {
        Curves {
            family,
            sources,
            description,
            notes: Vec::new(),
        }
    }

    /// The name messages and reports give these curves.
    pub fn name(&self) -> String {
        match self.sources.is_empty() {
            true => "<curves>".into(),
            false => self.sources.join(", "),
        }
    }
}

/// An array-like as a float64 numpy array of real numbers; anything else (strings, complex,
/// objects) is a `UsageError` naming `what`.
/// A `Curves` or curve file(s) as a family and the name messages give it.
pub fn family_arg(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    scale: Option<f64>,
    what: &str,
) -> PyResult<(CurveFamily, String)> {
    let (family, sources) = family_sources(py, x, scale, what)?;
    let name = match sources.is_empty() {
        true => "<curves>".to_string(),
        false => sources.join(", "),
    };
    Ok((family, name))
}

fn real_array<'py>(x: &Bound<'py, PyAny>, what: &str) -> PyResult<Bound<'py, PyAny>> {
    let np = x.py().import("numpy")?;
    let a = np
        .call_method1("asarray", (x,))
        .map_err(|e| UsageError::new_err(format!("{what}: not an array of numbers ({e})")))?;
    let dtype = a.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        return Err(UsageError::new_err(format!(
            "{what}: dtype {}: expected real numbers (float or integer)",
            dtype.str()?
        )));
    }
    np.call_method1("ascontiguousarray", (a, "float64"))
}

#[pymethods]
impl Curves {
    /// Curves from arrays: `wavelengths` (B, µm, strictly increasing), `values` (N × B, or B
    /// for one curve; reflectance fractions), `names` (N, default `curve_1` …). Values that
    /// look like percent (max > 1.5) are refused unless a `scale` (0.01) converts them.
    #[new]
    #[pyo3(signature = (wavelengths, values, names = None, scale = None, description = None))]
    fn new(
        wavelengths: &Bound<'_, PyAny>,
        values: &Bound<'_, PyAny>,
        names: Option<Vec<String>>,
        scale: Option<f64>,
        description: Option<String>,
    ) -> PyResult<Curves> {
        let wl = real_array(wavelengths, "wavelengths")?;
        let wl = wl.cast::<PyArray1<f64>>().map_err(|_| {
            UsageError::new_err(format!(
                "wavelengths: a {}-D array: expected one dimension (B)",
                wl.getattr("ndim")
                    .and_then(|n| n.extract::<usize>())
                    .unwrap_or(0)
            ))
        })?;
        let wl = Wavelengths::new(wl.to_vec()?).map_err(|e| to_py(e.context("wavelengths")))?;
        let v = real_array(values, "values")?;
        let ndim: usize = v.getattr("ndim")?.extract()?;
        let (n, b, data) = match ndim {
            1 => {
                let a = v.cast::<PyArray1<f64>>()?;
                (1, a.len(), a.to_vec()?)
            }
            2 => {
                let a = v.cast::<PyArray2<f64>>()?;
                let [n, b] = [a.shape()[0], a.shape()[1]];
                (n, b, a.to_vec()?)
            }
            d => {
                return Err(UsageError::new_err(format!(
                    "values: a {d}-D array: expected curves × bands (2-D) or one curve (1-D)"
                )));
            }
        };
        if b != wl.len() {
            return Err(UsageError::new_err(format!(
                "values: {n} curves × {b} bands, but there are {} wavelengths: expected one \
                 value per wavelength",
                wl.len()
            )));
        }
        let names = match names {
            Some(names) if names.len() != n => {
                return Err(UsageError::new_err(format!(
                    "names: {} names for {n} curves: expected one per curve",
                    names.len()
                )));
            }
            Some(names) => names,
            None => (1..=n).map(|i| format!("curve_{i}")).collect(),
        };
        let family = CurveFamily::new(wl, names, data)
            .and_then(|f| f.apply_scale(scale, "values"))
            .map_err(to_py)?;
        Ok(Curves::wrap(family, Vec::new(), description))
    }

    /// Band centres, µm: a read-only view of the Rust buffer.
    #[getter]
    fn wavelengths<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let view = ArrayView1::from(slf.get().family.wavelengths().as_slice());
        // SAFETY: the family is immutable (a frozen class) and the array keeps `slf` alive.
        let a = unsafe { PyArray1::borrow_from_array(&view, slf.clone().into_any()) };
        read_only(a)
    }

    /// Values, curves × bands (float64): a read-only view of the Rust buffer, no copy.
    #[getter]
    fn values<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let f = &slf.get().family;
        let view = ArrayView2::from_shape((f.n_curves(), f.n_bands()), f.values())
            .expect("a family holds N × B values");
        // SAFETY: as for `wavelengths`.
        let a = unsafe { PyArray2::borrow_from_array(&view, slf.clone().into_any()) };
        read_only(a)
    }

    #[getter]
    fn names(&self) -> Vec<String> {
        self.family.names().to_vec()
    }
    #[getter]
    fn n_curves(&self) -> usize {
        self.family.n_curves()
    }
    #[getter]
    fn n_bands(&self) -> usize {
        self.family.n_bands()
    }
    #[getter]
    fn sources(&self) -> Vec<String> {
        self.sources.clone()
    }
    #[getter]
    fn description(&self) -> Option<String> {
        self.description.clone()
    }
    #[getter]
    fn notes(&self) -> Vec<String> {
        self.notes.clone()
    }

    fn __len__(&self) -> usize {
        self.family.n_curves()
    }

    /// Write in the format the extension names (`.csv`, `.sli` with its `.hdr`, `.ems`),
    /// atomically, with `description` as the file's metadata (an `.ems` holds numbers only:
    /// its description goes into `NAME.ems.provenance.txt`, as `mottle expand` writes it).
    #[pyo3(signature = (path, description = None))]
    fn write(&self, py: Python<'_>, path: PathBuf, description: Option<String>) -> PyResult<()> {
        let description = description.or_else(|| self.description.clone());
        py.detach(|| write_family(&path, &self.family, description))
            .map_err(to_py)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let c = slf.get();
        let np = py.import("numpy")?;
        let args = (
            np.call_method1("array", (Curves::wavelengths(slf)?,))?,
            np.call_method1("array", (Curves::values(slf)?,))?,
            c.names(),
            None::<f64>,
            c.description.clone(),
        );
        PyTuple::new(
            py,
            [
                py.get_type::<Curves>().into_any(),
                args.into_pyobject(py)?.into_any(),
            ],
        )
    }

    fn __repr__(&self) -> String {
        let wl = self.family.wavelengths();
        format!(
            "mottle.Curves({} curves × {} bands, {}–{} µm{})",
            self.family.n_curves(),
            self.family.n_bands(),
            wl.first(),
            wl.last(),
            match self.sources.is_empty() {
                true => String::new(),
                false => format!(", from {}", self.name()),
            }
        )
    }
}

fn read_only<'py, A>(a: Bound<'py, A>) -> PyResult<Bound<'py, A>> {
    a.as_any().getattr("flags")?.setattr("writeable", false)?;
    Ok(a)
}

/// `write_curves`, and the `.ems` provenance sidecar `mottle expand` writes beside it.
fn write_family(
    path: &Path,
    family: &CurveFamily,
    description: Option<String>,
) -> mottle::Result<()> {
    let format = writable_format(path)?;
    mottle::io::curves::write_curves(
        path,
        family,
        &WriteOptions {
            description: description.clone(),
        },
    )?;
    if let (mottle::io::curves::CurveFormat::Ems, Some(d)) = (format, description) {
        let sidecar = mottle::stats::provenance_sidecar(path);
        mottle::io::atomic::write_atomic(&sidecar, format!("{d}\n").as_bytes())?;
    }
    Ok(())
}

/// One path or a sequence of paths (str or os.PathLike), or None for anything else.
fn paths_arg(x: &Bound<'_, PyAny>) -> Option<Vec<PathBuf>> {
    if x.is_instance_of::<PyString>() {
        return x.extract::<PathBuf>().ok().map(|p| vec![p]);
    }
    if let Ok(p) = x.extract::<PathBuf>() {
        return Some(vec![p]);
    }
    if x.is_instance_of::<PyList>() || x.is_instance_of::<PyTuple>() {
        return x.extract::<Vec<PathBuf>>().ok().filter(|v| !v.is_empty());
    }
    None
}

/// Read curve files of one class (as `mottle expand` and `mottle convert` read their inputs):
/// several files are joined on the first file's grid, within the range they all cover.
#[pyfunction]
#[pyo3(signature = (path, scale = None, wavelengths = None))]
pub fn read_curves(
    py: Python<'_>,
    path: &Bound<'_, PyAny>,
    scale: Option<f64>,
    wavelengths: Option<PathBuf>,
) -> PyResult<Curves> {
    let paths = paths_arg(path).ok_or_else(|| {
        UsageError::new_err("read_curves: expected a path or a list of paths (str or os.PathLike)")
    })?;
    let opts = ReadOptions { scale, wavelengths };
    let file = py
        .detach(|| match paths.as_slice() {
            [one] => read_curve_file(one, &opts),
            many => read_curve_set(many, &opts),
        })
        .map_err(to_py)?;
    warn_notes(py, &file.notes)?;
    Ok(Curves {
        family: file.family,
        sources: paths.iter().map(|p| p.display().to_string()).collect(),
        description: None,
        notes: file.notes,
    })
}

/// Remarks the CLI prints on stderr, as Python warnings.
fn warn_notes(py: Python<'_>, notes: &[String]) -> PyResult<()> {
    let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
    for n in notes {
        PyErr::warn(py, &category, &std::ffi::CString::new(n.as_str())?, 1)?;
    }
    Ok(())
}

/// A `Curves` or curve file(s) as a family and the files it came from (none for arrays).
pub fn family_sources(
    py: Python<'_>,
    x: &Bound<'_, PyAny>,
    scale: Option<f64>,
    what: &str,
) -> PyResult<(CurveFamily, Vec<String>)> {
    if let Ok(c) = x.cast::<Curves>() {
        let c = c.get();
        let family = match scale {
            Some(_) => c
                .family
                .clone()
                .apply_scale(scale, &c.name())
                .map_err(to_py)?,
            None => c.family.clone(),
        };
        return Ok((family, c.sources.clone()));
    }
    if paths_arg(x).is_some() {
        let c = read_curves(py, x, scale, None)?;
        return Ok((c.family, c.sources));
    }
    Err(UsageError::new_err(format!(
        "{what}: a {} is not curves: expected a mottle.Curves or a curve file's path",
        x.get_type().name()?
    )))
}

/// Expand measured curves of one class into `count` synthetic curves with their mean vector
/// and covariance (docs/theory.md §2, eqs. 1–7): the family `mottle expand` writes for the same
/// inputs, count, seed, clip, model and decimals, value for value.
#[pyfunction]
#[pyo3(signature = (curves, count, seed = DEFAULT_SEED, clip = "zero", model = "gaussian",
                    decimals = Some(7), scale = None))]
#[allow(clippy::too_many_arguments)]
pub fn expand(
    py: Python<'_>,
    curves: &Bound<'_, PyAny>,
    count: usize,
    seed: u64,
    clip: &str,
    model: &str,
    decimals: Option<u32>,
    scale: Option<f64>,
) -> PyResult<Curves> {
    if count == 0 {
        return Err(UsageError::new_err(
            "count 0: expected at least 1 synthetic curve",
        ));
    }
    if let Some(d) = decimals
        && !(1..=15).contains(&d)
    {
        return Err(UsageError::new_err(format!(
            "decimals {d}: expected 1 to 15 (or None for full precision)"
        )));
    }
    // `clip="lognormal"` is the log-normal model (positive draws need no clipping).
    let (clip, model) = match clip.trim().to_ascii_lowercase().as_str() {
        "lognormal" | "log-normal" => (Clip::Zero, Model::LogNormal),
        _ => (
            Clip::parse(clip).map_err(to_py)?,
            Model::parse(model).map_err(to_py)?,
        ),
    };
    let (measured, sources) = family_sources(py, curves, scale, "curves")?;
    let sources = match sources.is_empty() {
        true => vec!["<curves>".to_string()],
        false => sources,
    };
    let (family, description) = py
        .detach(|| -> mottle::Result<(CurveFamily, String)> {
            let expansion = Expansion::with_options(
                &measured,
                &ExpansionOptions {
                    model,
                    ..Default::default()
                },
            )
            .map_err(|e| e.context(sources.join(" + ")))?;
            let mut values = expansion.allocate(count)?;
            expansion.draw_into(0, seed, clip, &mut values, &|block| {
                if let Some(d) = decimals {
                    block.iter_mut().for_each(|v| *v = round_to_decimals(*v, d));
                }
            })?;
            let description = mottle::stats::provenance_line(
                &sources.join(", "),
                count,
                measured.n_curves(),
                &expansion,
                clip,
                seed,
                decimals,
            );
            let family = CurveFamily::new(
                expansion.wavelengths().clone(),
                Expansion::curve_names(count),
                values,
            )?;
            Ok((family, description))
        })
        .map_err(to_py)?;
    Ok(Curves::wrap(family, Vec::new(), Some(description)))
}

/// The quality report of docs/theory.md §7 as a dict, the numbers of `mottle stats --json`:
/// `against` (curves or files of the measured class) are resampled onto the family's grid.
#[pyfunction]
#[pyo3(signature = (family, against = None, scale = None))]
pub fn stats<'py>(
    py: Python<'py>,
    family: &Bound<'py, PyAny>,
    against: Option<&Bound<'py, PyAny>>,
    scale: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let (fam, name) = family_arg(py, family, scale, "family")?;
    let mut pieces = vec![(PathBuf::from(name), fam)];
    if let Some(against) = against {
        // One Curves or path, or a list of them.
        let items: Vec<Bound<'py, PyAny>> =
            if against.is_instance_of::<PyList>() || against.is_instance_of::<PyTuple>() {
                against.try_iter()?.collect::<PyResult<_>>()?
            } else {
                vec![against.clone()]
            };
        for (i, x) in items.iter().enumerate() {
            let (f, n) = family_arg(py, x, scale, &format!("against[{i}]"))?;
            pieces.push((PathBuf::from(n), f));
        }
    }
    let json = py
        .detach(|| -> mottle::Result<(String, Vec<String>)> {
            let mut notes = Vec::new();
            let mut on_grid = onto_first_grid(pieces, &mut notes)?;
            let family = on_grid.remove(0);
            let measured = match on_grid.len() {
                0 => None,
                _ => {
                    let first = on_grid.remove(0);
                    Some(on_grid.into_iter().try_fold(first, |a, f| a.concat(f))?)
                }
            };
            let report = QualityReport::of(&family, measured.as_ref())?;
            let json = serde_json::to_string(&report)
                .map_err(|e| mottle::Error::invalid(format!("report: {e}")))?;
            Ok((json, notes))
        })
        .map_err(to_py)?;
    warn_notes(py, &json.1)?;
    py.import("json")?.call_method1("loads", (json.0,))
}
