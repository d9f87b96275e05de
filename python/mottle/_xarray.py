"""Rendered arrays as an ``xarray.Dataset`` with the scene's coordinates and attributes."""

from __future__ import annotations

from typing import Any, Mapping, Optional, Sequence, Tuple

import numpy as np

Window = Tuple[int, int, int, int]

# The cube products carry a band axis, the abundance truth a class axis (the scene's materials,
# then "none"); the others are one value a pixel.
CUBES = ("reflectance", "shaded", "radiance")
CLASSES = ("abundance",)

DESCRIPTIONS = {
    "reflectance": "reflectance (mean over each pixel's rays)",
    "shaded": "shaded reflectance factor rho*(cos(i)*visible + sky_fraction)",
    "curve_index": "curve of the centre ray's material family (0-based), 65535 where none",
    "mask": "1 where at least one ray of the pixel hit a surface, 0 = nodata",
    "material": "material of the centre ray: k = attrs['materials'][k - 1], 0 = none",
    "hits": "number of the pixel's rays that hit a surface",
    "radiance": "at-sensor radiance, W m-2 sr-1 um-1 (before the sensor's PSF, noise and quantisation)",
    "abundance": "share of the pixel's rays on each material (class coordinate), 'none' = no hit; sums to 1",
    "shadow": "share of the pixel's hits the sun does not reach, nodata where none hit",
    "temperature": "mean surface temperature (K) of the pixel's hits, nodata where none or unknown",
    "object_id": "object of the centre ray: index + 1 in the scene's [[object]] list, 0 = none",
}

#: Products whose values are spectra or shares with a `nodata` value where no ray hit.
WITH_NODATA = ("reflectance", "shaded", "radiance", "shadow", "temperature")


def scene_attrs(scene: Any) -> dict:
    """The scene's description, as the attributes of its datasets (the keys of report.json)."""
    attrs = {
        "width": scene.width,
        "height": scene.height,
        "bands": len(scene.wavelengths),
        "rays_per_pixel": scene.rays_per_pixel,
        "seed": scene.seed,
        "nodata": scene.nodata,
        "materials": list(scene.materials),
        "wavelength_units": "micrometers",
        "scene_toml": scene.toml,
    }
    if scene.sun is not None:
        attrs["sun_zenith_deg"], attrs["sun_azimuth_deg"], attrs["sky_fraction"] = scene.sun
    return attrs


def coords(scene: Any, window: Window) -> dict:
    """``wavelength`` (and ``fwhm``), ``row``/``col`` pixel indices, ``x``/``y`` when known."""
    col, row, width, height = window
    c: dict = {
        "wavelength": ("band", np.asarray(scene.wavelengths)),
        "row": ("y", np.arange(row, row + height)),
        "col": ("x", np.arange(col, col + width)),
    }
    if scene.fwhm is not None:
        c["fwhm"] = ("band", np.asarray(scene.fwhm))
    grid = scene.pixel_grid()
    if grid is not None:
        xs, ys = grid
        c["x"] = ("x", np.asarray(xs)[col : col + width])
        c["y"] = ("y", np.asarray(ys)[row : row + height])
    return c


def dataset(scene: Any, arrays: Mapping[str, Any], window: Window):
    """An ``xarray.Dataset`` of rendered ``arrays`` (numpy or dask) over ``window``."""
    import xarray as xr

    data_vars = {}
    for name, a in arrays.items():
        dims = ("y", "x", "band") if name in CUBES else ("y", "x", "class") if name in CLASSES else ("y", "x")
        attrs = {"description": DESCRIPTIONS.get(name, name)}
        if name in WITH_NODATA:
            attrs["nodata"] = scene.nodata
        if name == "radiance":
            attrs["units"] = "W m-2 sr-1 um-1"
        data_vars[name] = (dims, a, attrs)
    c = coords(scene, window)
    if any(name in CLASSES for name in arrays):
        c["class"] = ("class", np.asarray(list(scene.materials) + ["none"]))
    return xr.Dataset(data_vars, coords=c, attrs=scene_attrs(scene))


def scene_to_xarray(
    scene: Any,
    window: Optional[Window] = None,
    products: Optional[Sequence[str]] = None,
    threads: Optional[int] = None,
):
    """Render ``scene`` (or ``window`` of it) in this process into an ``xarray.Dataset``."""
    w = window if window is not None else (0, 0, scene.width, scene.height)
    arrays = scene.render(window=window, products=products, threads=threads)
    return dataset(scene, arrays, tuple(w))
