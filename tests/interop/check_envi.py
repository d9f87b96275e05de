#!/usr/bin/env python3
"""Open mottle's ENVI fixtures with independent readers and compare them with expected.json.

    check_envi.py OUTDIR

OUTDIR is what `cargo run --release --example interop_fixtures -- OUTDIR` wrote. Every cube is
opened with Spectral Python (`spectral.envi.open`, header only, so its own data-file discovery is
tested too) and with GDAL through rasterio (`rasterio.open` on the data file, so GDAL finds the
header); shape, data type, wavelengths, fwhm, band names and every value are compared. The
spectral library is opened with Spectral Python (GDAL's ENVI driver refuses `ENVI Spectral
Library` files by design) and its names, wavelengths and values are compared with the CSV the
library was made from. Any mismatch is printed and the script exits with status 1.
"""

import csv
import json
import os
import sys
import warnings

import numpy as np
import rasterio
import spectral
from rasterio.errors import NotGeoreferencedWarning

warnings.simplefilter("ignore", NotGeoreferencedWarning)

failures = []
checks = 0


def check(cond, what):
    global checks
    checks += 1
    if not cond:
        failures.append(what)
        print(f"FAIL: {what}", flush=True)


def close(a, b, tol):
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return a.shape == b.shape and bool(np.all(np.abs(a - b) <= tol))


def worst(a, b):
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    return float(np.max(np.abs(a - b))) if a.shape == b.shape else float("inf")


def check_cube(out, c, tol):
    name = c["data"]
    hdr = os.path.join(out, c["header"])
    data = os.path.join(out, c["data"])
    shape = (c["lines"], c["samples"], c["bands"])
    expected = np.array(c["values"], dtype=np.float64)  # [line][sample][band]

    # Spectral Python
    img = spectral.envi.open(hdr)
    check(os.path.basename(img.filename) == name, f"{name}: spectral found data file {img.filename}")
    check(tuple(img.shape) == shape, f"{name}: spectral shape {img.shape} != {shape}")
    check(np.dtype(img.dtype) == np.dtype(c["dtype"]), f"{name}: spectral dtype {img.dtype} != {c['dtype']}")
    check(close(img.bands.centers, c["wavelength"], 1e-12), f"{name}: spectral wavelengths {img.bands.centers}")
    check(close(img.bands.bandwidths, c["fwhm"], 1e-12), f"{name}: spectral fwhm {img.bands.bandwidths}")
    check(img.bands.band_unit == c["wavelength_units"], f"{name}: spectral unit {img.bands.band_unit}")
    check(img.metadata.get("band names") == c["band_names"], f"{name}: spectral band names {img.metadata.get('band names')}")
    arr = np.asarray(img.load())
    check(close(arr, expected, tol), f"{name}: spectral values differ (worst {worst(arr, expected)})")
    # One pixel and one band through spectral's other access paths.
    check(close(img.read_pixel(3, 5), expected[3, 5], tol), f"{name}: spectral read_pixel(3, 5)")
    check(close(img.read_band(2), expected[:, :, 2], tol), f"{name}: spectral read_band(2)")

    # GDAL via rasterio
    with rasterio.open(data) as ds:
        check(ds.driver == "ENVI", f"{name}: GDAL driver {ds.driver}")
        check((ds.height, ds.width, ds.count) == shape, f"{name}: GDAL shape {(ds.height, ds.width, ds.count)} != {shape}")
        check(all(np.dtype(t) == np.dtype(c["dtype"]) for t in ds.dtypes), f"{name}: GDAL dtypes {ds.dtypes}")
        a = ds.read().transpose(1, 2, 0)  # (bands, rows, cols) -> [line][sample][band]
        check(close(a, expected, tol), f"{name}: GDAL values differ (worst {worst(a, expected)})")
        for k, (bn, wl) in enumerate(zip(c["band_names"], c["wavelength"]), start=1):
            desc = ds.descriptions[k - 1] or ""
            # GDAL describes a band as "name (wavelength units)".
            check(desc.split(" (")[0] == bn, f"{name}: GDAL band {k} description '{desc}' does not start with '{bn}'")
            tags = ds.tags(k)
            check(abs(float(tags.get("wavelength", "nan")) - wl) < 1e-9, f"{name}: GDAL band {k} wavelength {tags.get('wavelength')} != {wl}")
            check(tags.get("wavelength_units") == c["wavelength_units"], f"{name}: GDAL band {k} units {tags.get('wavelength_units')}")
        envi = ds.tags(ns="ENVI")
        fwhm = [float(v) for v in envi.get("fwhm", "{}").strip("{}").split(",") if v.strip()]
        check(close(fwhm, c["fwhm"], 1e-12), f"{name}: GDAL ENVI-domain fwhm {envi.get('fwhm')}")


def check_sli(out, s, tol):
    hdr = os.path.join(out, s["header"])
    with open(os.path.join(out, s["values_csv"]), newline="") as f:
        rows = list(csv.reader(f))
    names = rows[0][1:]
    wl = np.array([float(r[0]) for r in rows[1:]])
    values = np.array([[float(v) for v in r[1:]] for r in rows[1:]]).T  # [spectrum][band]
    check(names == s["names"], "sli: names in the expected CSV and JSON disagree")

    lib = spectral.envi.open(hdr)
    check(isinstance(lib, spectral.io.envi.SpectralLibrary), f"sli: spectral opened a {type(lib).__name__}")
    check(list(lib.names) == names, f"sli: spectral names {lib.names[:3]}... != {names[:3]}...")
    check(close(lib.bands.centers, wl, 1e-12), "sli: spectral wavelengths differ")
    check(lib.bands.band_unit == s["wavelength_units"], f"sli: spectral unit {lib.bands.band_unit}")
    check(lib.spectra.shape == values.shape, f"sli: spectral shape {lib.spectra.shape} != {values.shape}")
    check(close(lib.spectra, values, tol), f"sli: spectral values differ (worst {worst(lib.spectra, values)})")
    check(np.dtype(lib.spectra.dtype) == np.float32, f"sli: dtype {lib.spectra.dtype}")


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    out = sys.argv[1]
    with open(os.path.join(out, "expected.json")) as f:
        exp = json.load(f)
    tol = exp["tolerance"]
    for c in exp["cubes"]:
        try:
            check_cube(out, c, tol)
        except Exception as e:  # a reader refusing the file is a failure, not a crash
            check(False, f"{c['data']}: {type(e).__name__}: {e}")
    try:
        check_sli(out, exp["sli"], tol)
    except Exception as e:
        check(False, f"sli: {type(e).__name__}: {e}")
    print(
        f"spectral {spectral.__version__}, rasterio {rasterio.__version__} (GDAL {rasterio.__gdal_version__}): "
        f"{len(exp['cubes'])} cubes + 1 library, {checks} checks, {len(failures)} failed"
    )
    if failures:
        print("INTEROP CHECK FAILED:", file=sys.stderr)
        for f in failures:
            print(f"  - {f}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
