//! `mottle.select` and `mottle.select_cube`: one curve of a family for every pixel of a texture
//! (docs/theory.md §3) or at random per texel (eq. 17) — the choice `mottle select` makes, as
//! numpy arrays instead of files.

use std::path::PathBuf;

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyString, PyTuple};

use mottle::io::raster::{BandSelection, Raster, Samples, read_raster};
use mottle::select::{
    MAX_INDEXED_CURVES, TextureBand, TextureSelector, material_key, random_index_map,
};
use mottle::spectral::{CurveFamily, parse_wavelength};

use crate::curves::family_arg;
use crate::{UsageError, to_py};

/// What drives a selection: texture bands with their bandpasses, or the random choice.
enum Driver {
    Textures(Vec<TextureBand>),
    Random {
        width: usize,
        height: usize,
        seed: u64,
        material_id: u64,
    },
}

/// The chosen curve (0-based) of every pixel, row-major, and the map's width and height.
fn choose(family: &CurveFamily, driver: &Driver) -> mottle::Result<(Vec<u32>, usize, usize)> {
    match driver {
        Driver::Textures(bands) => {
            let sel = TextureSelector::new(family, bands)?;
            Ok((sel.index_map().to_vec(), sel.width(), sel.height()))
        }
        Driver::Random {
            width,
            height,
            seed,
            material_id,
        } => {
            let n = u32::try_from(family.n_curves())
                .map_err(|_| mottle::Error::invalid("the family has too many curves"))?;
            let index = random_index_map(*seed, *material_id, *width, *height, n);
            Ok((index, *width, *height))
        }
    }
}

/// A texture's bandpass edge: a number (µm) or a string such as `"650nm"`.
fn edge(x: &Bound<'_, PyAny>, what: &str) -> PyResult<f64> {
    if x.is_instance_of::<PyString>() {
        let s: String = x.extract()?;
        return parse_wavelength(&s).map_err(|e| to_py(e.context(what)));
    }
    x.extract::<f64>().map_err(|_| {
        UsageError::new_err(format!(
            "{what}: a {} is not a wavelength: expected a number (µm) or a string such as '650nm'",
            x.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ))
    })
}

/// A 2-D numpy array as a one-band raster (its samples copied into the raster's own buffer).
fn array_raster(a: &Bound<'_, PyAny>, what: &str) -> PyResult<Raster> {
    let ndim: usize = a.getattr("ndim")?.extract()?;
    let shape: Vec<usize> = a.getattr("shape")?.extract()?;
    if ndim != 2 {
        return Err(UsageError::new_err(format!(
            "{what}: a {ndim}-D array of shape {shape:?}: expected a 2-D texture (rows × columns); \
             choose one channel of a multi-channel image, e.g. img[..., 0]"
        )));
    }
    let dtype: String = a.getattr("dtype")?.str()?.extract()?;
    let np = a.py().import("numpy")?;
    let contiguous = |dt: &str| np.call_method1("ascontiguousarray", (a, dt));
    let samples = match dtype.as_str() {
        "uint8" => Samples::U8(contiguous("uint8")?.cast::<PyArray2<u8>>()?.to_vec()?),
        "uint16" => Samples::U16(contiguous("uint16")?.cast::<PyArray2<u16>>()?.to_vec()?),
        // Float textures are float32 in every reader; float64 arrays are read as float32.
        "float32" | "float64" => {
            Samples::F32(contiguous("float32")?.cast::<PyArray2<f32>>()?.to_vec()?)
        }
        other => {
            return Err(UsageError::new_err(format!(
                "{what}: dtype {other}: expected uint8, uint16 or float32 (float64 is read as \
                 float32), the sample types of texture files; convert with .astype(...)"
            )));
        }
    };
    Raster::new(shape[1], shape[0], 1, samples, what).map_err(to_py)
}

/// `textures` as texture bands: each item `(image, (lo, hi))` or `(image, (lo, hi), band)`,
/// the image a 2-D array or a raster file's path, `band` the 1-based band of a multi-band file.
fn texture_bands(textures: &Bound<'_, PyAny>) -> PyResult<Vec<TextureBand>> {
    let mut bands = Vec::new();
    for (i, item) in textures.try_iter()?.enumerate() {
        let item = item?;
        let what = format!("textures[{i}]");
        let shape_error = || {
            UsageError::new_err(format!(
                "{what}: expected (image, (lo, hi)) or (image, (lo, hi), band): a 2-D array or \
                 a raster file, and the bandpass (µm) it was taken in"
            ))
        };
        let t = item.cast::<PyTuple>().map_err(|_| shape_error())?;
        if !(2..=3).contains(&t.len()) {
            return Err(shape_error());
        }
        let (image, bandpass) = (t.get_item(0)?, t.get_item(1)?);
        let bp: Vec<Bound<'_, PyAny>> = bandpass
            .try_iter()
            .and_then(|it| it.collect::<PyResult<_>>())
            .map_err(|_| shape_error())?;
        let [lo, hi] = bp.as_slice() else {
            return Err(shape_error());
        };
        let (lo, hi) = (edge(lo, &what)?, edge(hi, &what)?);
        if !lo.is_finite() || !hi.is_finite() || lo <= 0.0 {
            return Err(UsageError::new_err(format!(
                "{what}: bandpass ({lo}, {hi}): expected two finite positive wavelengths (µm)"
            )));
        }
        if lo >= hi {
            return Err(UsageError::new_err(format!(
                "{what}: bandpass ({lo}, {hi}): the lower edge ({lo} µm) must be below the upper \
                 edge ({hi} µm)"
            )));
        }
        let band: Option<usize> = match t.len() {
            3 => Some(t.get_item(2)?.extract().map_err(|_| shape_error())?),
            _ => None,
        };
        let raster = if image.hasattr("__array_interface__")? {
            if band.is_some() {
                return Err(UsageError::new_err(format!(
                    "{what}: a band is chosen from a multi-band file; give an array's band as a \
                     2-D array instead"
                )));
            }
            array_raster(&image, &what)?
        } else {
            let path: PathBuf = image.extract().map_err(|_| shape_error())?;
            let sel = band.map_or(BandSelection::Single, BandSelection::One);
            image
                .py()
                .detach(|| read_raster(&path, sel))
                .map_err(to_py)?
        };
        bands.push(TextureBand {
            raster,
            bandpass: (lo, hi),
        });
    }
    Ok(bands)
}

/// The driver from `select`'s arguments.
fn driver(
    textures: Option<&Bound<'_, PyAny>>,
    size: Option<(usize, usize)>,
    seed: u64,
    material: Option<&Bound<'_, PyAny>>,
) -> PyResult<Driver> {
    match (textures, size) {
        (Some(_), Some(_)) => Err(UsageError::new_err(
            "give textures or size (the random choice), not both",
        )),
        (Some(t), None) => {
            if material.is_some() || seed != 0 {
                return Err(UsageError::new_err(
                    "seed and material belong to the random choice (size=...); a texture \
                     choice has none",
                ));
            }
            let bands = texture_bands(t)?;
            if bands.is_empty() {
                return Err(UsageError::new_err(
                    "textures is empty: expected at least one (image, (lo, hi))",
                ));
            }
            Ok(Driver::Textures(bands))
        }
        (None, Some((width, height))) => {
            const MAX_PIXELS: usize = 1 << 30;
            if width == 0 || height == 0 || width.checked_mul(height).is_none_or(|n| n > MAX_PIXELS)
            {
                return Err(UsageError::new_err(format!(
                    "size ({width}, {height}): expected two positive pixel counts of at most \
                     {MAX_PIXELS} pixels in all"
                )));
            }
            let material_id = match material {
                None => 0,
                Some(m) if m.is_instance_of::<PyString>() => material_key(&m.extract::<String>()?),
                Some(m) => m.extract::<u64>().map_err(|_| {
                    UsageError::new_err(
                        "material: expected a material name (str) or a material id (int ≥ 0)",
                    )
                })?,
            };
            Ok(Driver::Random {
                width,
                height,
                seed,
                material_id,
            })
        }
        (None, None) => Err(UsageError::new_err(
            "nothing drives the choice: give textures=[(image, (lo, hi)), ...] (one per texture \
             band), or size=(width, height) for the random choice",
        )),
    }
}

/// The family and index map of a `select` or `select_cube` call (GIL released while choosing).
fn run(
    py: Python<'_>,
    family: &Bound<'_, PyAny>,
    textures: Option<&Bound<'_, PyAny>>,
    size: Option<(usize, usize)>,
    seed: u64,
    material: Option<&Bound<'_, PyAny>>,
    scale: Option<f64>,
) -> PyResult<(CurveFamily, Vec<u32>, usize, usize)> {
    let (family, _) = family_arg(py, family, scale, "family")?;
    let driver = driver(textures, size, seed, material)?;
    let (index, w, h) = py.detach(|| choose(&family, &driver)).map_err(to_py)?;
    Ok((family, index, w, h))
}

/// The chosen curve (0-based) of every pixel, rows × columns: uint16 for families of up to
/// 65 536 curves (the values of `mottle select --index-map`), uint32 beyond.
#[pyfunction]
#[pyo3(signature = (family, textures = None, *, size = None, seed = 0, material = None,
                    scale = None))]
pub fn select<'py>(
    py: Python<'py>,
    family: &Bound<'py, PyAny>,
    textures: Option<&Bound<'py, PyAny>>,
    size: Option<(usize, usize)>,
    seed: u64,
    material: Option<&Bound<'py, PyAny>>,
    scale: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let (family, index, w, h) = run(py, family, textures, size, seed, material, scale)?;
    Ok(if family.n_curves() <= MAX_INDEXED_CURVES {
        let small: Vec<u16> = index.iter().map(|&i| i as u16).collect();
        plane(py, h, w, small)
    } else {
        plane(py, h, w, index)
    })
}

fn plane<T: numpy::Element>(py: Python<'_>, h: usize, w: usize, v: Vec<T>) -> Bound<'_, PyAny> {
    Array2::from_shape_vec((h, w), v)
        .expect("an index map has h × w values")
        .into_pyarray(py)
        .into_any()
}

/// The selection's cube, rows × columns × bands float32: every pixel's spectrum is its chosen
/// curve (the values of `mottle select`'s cube, which is BIL on disk: `cube.transpose(0, 2, 1)`
/// is the file's order).
#[pyfunction]
#[pyo3(signature = (family, textures = None, *, size = None, seed = 0, material = None,
                    scale = None))]
pub fn select_cube<'py>(
    py: Python<'py>,
    family: &Bound<'py, PyAny>,
    textures: Option<&Bound<'py, PyAny>>,
    size: Option<(usize, usize)>,
    seed: u64,
    material: Option<&Bound<'py, PyAny>>,
    scale: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let (family, index, w, h) = run(py, family, textures, size, seed, material, scale)?;
    let b = family.n_bands();
    let len = index
        .len()
        .checked_mul(b)
        .ok_or_else(|| UsageError::new_err(format!("a {w}×{h} cube of {b} bands is too large")))?;
    let mut cube: Vec<f32> = Vec::new();
    cube.try_reserve_exact(len).map_err(|_| {
        to_py(mottle::Error::invalid(format!(
            "a {w}×{h} cube of {b} bands ({} GB of float32) does not fit in memory",
            len as f64 * 4e-9
        )))
    })?;
    py.detach(|| {
        // The family as f32 once, then one copy of a curve per pixel (the cube writer's
        // values: `v as f32` of the chosen curve).
        let table: Vec<f32> = family.values().iter().map(|&v| v as f32).collect();
        for &i in &index {
            cube.extend_from_slice(&table[i as usize * b..(i as usize + 1) * b]);
        }
    });
    let cube = Array3::from_shape_vec((h, w, b), cube).expect("a cube has h × w × b values");
    let a = cube.into_pyarray(py);
    debug_assert!(a.is_c_contiguous());
    Ok(a.into_any())
}
