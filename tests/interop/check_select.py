#!/usr/bin/env python3
"""Interop check of `mottle select` cubes: Spectral Python and GDAL (through rasterio) must open
them as they are, see the wavelengths and band names, and every pixel's spectrum must equal its
chosen curve (from the 16-bit PNG index map) in float32.

Usage (from the repository root):
    python3 -m venv /tmp/venv-interop && /tmp/venv-interop/bin/pip install numpy spectral rasterio
    cargo build --release
    /tmp/venv-interop/bin/python tests/interop/check_select.py [path/to/mottle]

Exits 0 and prints one line per checked cube; any mismatch raises.
"""

import os
import subprocess
import sys
import tempfile

import warnings

import numpy as np
import rasterio
import spectral

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MOTTLE = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "target", "release", "mottle")
FAMILY = os.path.join(ROOT, "data", "spectra", "earthlib", "bare_soil_santa_barbara.csv")
TEXTURE = os.path.join(ROOT, "data", "textures", "aerial_landsat7_bahamas_gray.png")


def read_family(path):
    with open(path) as f:
        rows = [l.strip().split(",") for l in f if l.strip() and not l.startswith("#")]
    data = np.array(rows[1:], dtype=np.float64)
    return data[:, 0], data[:, 1:].T  # wavelengths (µm), curves × bands


def main():
    warnings.filterwarnings("ignore", category=rasterio.errors.NotGeoreferencedWarning)
    wl, curves = read_family(FAMILY)
    with tempfile.TemporaryDirectory() as tmp:
        for il in ("bil", "bsq", "bip"):
            cube = os.path.join(tmp, f"soil.{il}")
            idx_png = os.path.join(tmp, f"soil_{il}_idx.png")
            subprocess.run(
                [MOTTLE, "select", "-q", "--family", FAMILY, "--texture", TEXTURE,
                 "--bandpass", "0.6:0.7", "-o", cube, "--index-map", idx_png],
                check=True,
            )
            hdr = os.path.join(tmp, "soil.hdr")
            with rasterio.open(idx_png) as ds:
                idx = ds.read(1).astype(np.int64)
            expected = curves[idx].astype(np.float32)  # lines × samples × bands

            # Spectral Python: reads the header, maps the data, knows the wavelengths.
            img = spectral.open_image(hdr)
            assert img.shape == expected.shape, (img.shape, expected.shape)
            assert img.interleave == {"bil": spectral.BIL, "bsq": spectral.BSQ, "bip": spectral.BIP}[il]
            assert np.allclose(img.bands.centers, wl, rtol=0, atol=1e-12), "SPy wavelengths"
            assert img.bands.band_unit.lower().startswith("micro"), img.bands.band_unit
            spy = np.asarray(img.load())
            assert spy.dtype == np.float32
            assert np.array_equal(spy, expected), "SPy pixel spectra differ from the chosen curves"

            # GDAL's ENVI driver: bands × lines × samples, wavelengths in the band metadata.
            with rasterio.open(cube) as ds:
                assert ds.driver == "ENVI", ds.driver
                assert (ds.count, ds.height, ds.width) == (len(wl), *idx.shape)
                assert ds.dtypes[0] == "float32"
                gdal = ds.read()
                md = ds.tags(1)
                names = [ds.descriptions[k] for k in range(ds.count)]
            assert np.array_equal(np.moveaxis(gdal, 0, -1), expected), "GDAL pixels differ"
            assert abs(float(md.get("wavelength", "nan")) - wl[0]) < 1e-12, md
            # GDAL shows the band name with the wavelength appended: "0.4 um (0.4 Micrometers)".
            assert names[0].startswith(f"{wl[0]:g} um"), names[:3]
            print(f"{il}: {expected.shape[1]}x{expected.shape[0]}x{expected.shape[2]} OK in "
                  f"Spectral Python {spectral.__version__} and GDAL {rasterio.__gdal_version__}")


if __name__ == "__main__":
    main()
