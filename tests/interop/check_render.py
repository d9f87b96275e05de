#!/usr/bin/env python3
"""Interop check of a rendered scene folder (`mottle demo -o DIR` or `mottle render … -o DIR`).

Opens every cube the renderer writes with Spectral Python and with GDAL (through rasterio), as a
user would, and checks that both read the same numbers and that the outputs agree with each other:

- reflectance / shaded: shape, float32, wavelengths (µm, strictly increasing, equal to the
  header's and to report.json's range), `data ignore value` = GDAL nodata, SPy array == GDAL array;
- mask: 0 exactly where every band of the reflectance cube is the ignore value, 1 elsewhere, and
  valid reflectance is finite and within [0, 1.5];
- shaded ≤ (1 + sky_fraction) · reflectance per pixel and band (a ray's shaded value is
  ρ·(cos θ·visible + sky), the pixel value the mean over its rays), where both are valid;
- curve-index (uint16): 65535 exactly where the centre ray hit nothing (material.png value 0);
- material.png (read by GDAL's PNG driver): value counts equal the `pixels` of materials.json;
- preview.png: 3 bands of the cube's size;
- abundance (truth, when written): float32, band names = report.json's materials + `none`,
  SPy array == GDAL array, every pixel's bands sum to 1, `none` is 1 exactly where mask is 0.

usage: check_render.py DIR     (exit 0 when every check passes; prints one line a check)
"""
import json
import sys
import warnings
from pathlib import Path

import numpy as np
import rasterio
import rasterio.errors
import spectral

failures = []
# A perspective render has no map info; GDAL's warning about that is expected.
warnings.filterwarnings("ignore", category=rasterio.errors.NotGeoreferencedWarning)


def check(ok, what):
    print(("ok    " if ok else "FAIL  ") + what)
    if not ok:
        failures.append(what)


def open_cube(hdr, data):
    """The cube as (lines, samples, bands) from SPy and from GDAL, with the SPy image object."""
    img = spectral.open_image(str(hdr))
    spy = np.asarray(img.load(), dtype=np.float64)
    with rasterio.open(data) as ds:
        gdal = np.moveaxis(ds.read().astype(np.float64), 0, -1)
        nodata = ds.nodata
        dtypes = set(ds.dtypes)
    return img, spy, gdal, nodata, dtypes


def check_abundance(out, report, mask):
    """abundance.hdr/.bil read by SPy and GDAL: one band per material and `none`, sums of 1."""
    img, spy, gdal, _, dtypes = open_cube(out / "abundance.hdr", out / "abundance.bil")
    names = [m["name"] for m in report["materials"]] + ["none"]
    check(img.metadata.get("band names") == names,
          f"abundance: band names {img.metadata.get('band names')} == materials + none")
    check(spy.shape == (report["height"], report["width"], len(names)),
          f"abundance: SPy shape {spy.shape}")
    check(dtypes == {"float32"} and np.array_equal(spy, gdal),
          "abundance: GDAL reads float32, identical to SPy")
    sums = spy.sum(axis=2)
    check(bool(np.all(np.abs(sums - 1.0) < 1e-5)),
          f"abundance: bands sum to 1 (range {sums.min():.7f}–{sums.max():.7f})")
    check(np.array_equal(spy[:, :, -1] == 1.0, mask == 0),
          "abundance: none = 1 exactly where no ray hit (mask 0)")


def main(out):
    report = json.loads((out / "report.json").read_text())
    w, h, b = report["width"], report["height"], report["bands"]
    lo, hi = report["wavelength_range_um"]

    cubes = {}
    for name in ("reflectance", "shaded"):
        hdr, data = out / f"{name}.hdr", out / f"{name}.bil"
        if name == "shaded" and not hdr.exists():
            continue
        img, spy, gdal, nodata, dtypes = open_cube(hdr, data)
        meta = img.metadata
        wl = np.array([float(x) for x in meta["wavelength"]])
        check(spy.shape == (h, w, b), f"{name}: SPy shape {spy.shape} == ({h}, {w}, {b})")
        check(gdal.shape == spy.shape, f"{name}: GDAL shape {gdal.shape} == SPy's")
        check(dtypes == {"float32"}, f"{name}: GDAL reads float32 ({dtypes})")
        check(meta.get("wavelength units", "").lower() in ("micrometers", "um", "µm"),
              f"{name}: wavelength units {meta.get('wavelength units')!r}")
        check(len(wl) == b and bool(np.all(np.diff(wl) > 0)),
              f"{name}: {len(wl)} wavelengths, strictly increasing")
        check(abs(wl[0] - lo) < 1e-9 and abs(wl[-1] - hi) < 1e-9,
              f"{name}: wavelengths {wl[0]}–{wl[-1]} µm equal report.json's {lo}–{hi}")
        ignore = float(meta["data ignore value"])
        check(nodata == ignore, f"{name}: GDAL nodata {nodata} == data ignore value {ignore}")
        check(np.array_equal(spy, gdal), f"{name}: SPy and GDAL read identical values")
        cubes[name] = (spy, ignore)

    refl, ignore = cubes["reflectance"]
    with rasterio.open(out / "mask.img") as ds:
        mask = ds.read(1)
    spy_mask = np.asarray(spectral.open_image(str(out / "mask.hdr")).load())[:, :, 0]
    check(np.array_equal(mask, spy_mask), "mask: SPy and GDAL agree")
    nodata_px = np.all(refl == ignore, axis=2)
    check(np.array_equal(mask == 0, nodata_px),
          f"mask: 0 exactly on the {int(nodata_px.sum())} pixels whose every band is nodata")
    valid = refl[mask == 1]
    check(bool(np.all(np.isfinite(valid)) and valid.min() >= 0.0 and valid.max() <= 1.5),
          f"reflectance: valid values finite in [0, 1.5] (min {valid.min():.4f}, "
          f"max {valid.max():.4f})")

    if "shaded" in cubes:
        shaded, _ = cubes["shaded"]
        sky = report["sun"]["sky_fraction"]
        both = (mask == 1)
        s, r = shaded[both], refl[both]
        check(bool(np.all(s <= (1.0 + sky) * r + 1e-5)),
              f"shaded <= (1 + sky {sky}) · reflectance on every valid pixel and band")
        check(bool(np.all(s >= 0.0)), "shaded: valid values non-negative")

    with rasterio.open(out / "curve-index.img") as ds:
        index = ds.read(1)
        check(ds.dtypes[0] == "uint16" and ds.nodata == 65535,
              f"curve-index: uint16 with nodata 65535 ({ds.dtypes[0]}, {ds.nodata})")
    with rasterio.open(out / "material.png") as ds:
        material = ds.read(1)
    check(np.array_equal(index == 65535, material == 0),
          "curve-index: 65535 exactly where the centre ray hit nothing (material 0)")

    legend = json.loads((out / "materials.json").read_text())["materials"]
    counts = np.bincount(material.ravel(), minlength=256)
    check(all(int(counts[m["value"]]) == m["pixels"] for m in legend),
          f"material.png: value counts equal materials.json ({len(legend)} entries)")
    check(int(counts.sum()) == w * h and sum(m["pixels"] for m in legend) == w * h,
          "materials.json: pixel counts sum to the image size")

    with rasterio.open(out / "preview.png") as ds:
        check(ds.count == 3 and ds.width == w and ds.height == h,
              f"preview.png: {ds.count} bands, {ds.width} × {ds.height}")

    if (out / "abundance.hdr").exists():
        check_abundance(out, report, mask)

    print(f"{len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(Path(sys.argv[1])))
