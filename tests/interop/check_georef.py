"""A georeferenced scene made by GDAL (rasterio), rendered by mottle, read back by GDAL and SPy.

    python check_georef.py MOTTLE_BINARY

rasterio writes a float32 DEM (PixelIsArea) and a uint8 material map as GeoTIFFs in UTM zone 11N
(EPSG:32611); the scene places both with `georeferenced = true`; mottle renders them under a
north-up orthographic camera whose grid coincides with the map's texels. Checks: every ENVI output
opens in rasterio with crs EPSG:32611 and the camera's transform; the material labels reproduce
the map texel for texel; Spectral Python reads the same `map info`. Exits non-zero on a mismatch.
"""

import json
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np
import rasterio
import spectral
from rasterio.transform import from_origin

X0, Y0 = 356_000.0, 3_985_000.0  # upper-left corner, metres
EPSG = 32611


def main() -> None:
    mottle = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        # DEM: 60 × 40 samples of 3 m.
        rows, cols = np.mgrid[0:40, 0:60]
        dem = (800.0 + 0.3 * cols + 0.2 * rows + 2.0 * np.sin(cols / 7.0)).astype("float32")
        with rasterio.open(
            d / "dem.tif", "w", driver="GTiff", width=60, height=40, count=1, dtype="float32",
            crs=f"EPSG:{EPSG}", transform=from_origin(X0, Y0, 3.0, 3.0),
        ) as f:
            f.write(dem, 1)
        # Labels: 1.5 m texels over the same area, three classes in blocks.
        r, c = np.mgrid[0:80, 0:120]
        labels = np.choose(((c // 9) + (r // 7)) % 3, [10, 20, 30]).astype("uint8")
        with rasterio.open(
            d / "labels.tif", "w", driver="GTiff", width=120, height=80, count=1, dtype="uint8",
            crs=f"EPSG:{EPSG}", transform=from_origin(X0, Y0, 1.5, 1.5),
        ) as f:
            f.write(labels, 1)
        wl = np.round(np.arange(0.40, 0.901, 0.05), 4)
        for name, level in [("grass", 0.1), ("soil", 0.25), ("rock", 0.4)]:
            rows_ = "\n".join(f"{w},{level + 0.1 * (w - 0.4):.6f}" for w in wl)
            (d / f"{name}.csv").write_text(f"wavelength,{name}\n{rows_}\n")
        # Camera: map columns 4..104, rows 3..73 (inside the DEM's sample centres).
        c0, r0, w, h = 4, 3, 100, 70
        cx, cy = X0 + 1.5 * (c0 + w / 2), Y0 - 1.5 * (r0 + h / 2)
        (d / "scene.toml").write_text(f"""
[sensor]
start = 0.40
stop = 0.90
step = 0.05

[camera]
kind = "orthographic"
centre = [{cx}, {cy}]
gsd = 1.5
width = {w}
height = {h}

[render]
rays_per_pixel = 1

[[material]]
name = "ground"
curves = "rock.csv"
maps = ["labels"]

[[material]]
name = "grass"
curves = "grass.csv"

[[material]]
name = "soil"
curves = "soil.csv"

[[material]]
name = "rock"
curves = "rock.csv"

[[map]]
name = "labels"
type = "material"
image = "labels.tif"
projector = {{ type = "drape", georeferenced = true }}
lut = [
  {{ dc = 10, material = "grass" }},
  {{ dc = 20, material = "soil" }},
  {{ dc = 30, material = "rock" }},
]

[[object]]
kind = "heightfield"
dem = "dem.tif"
georeferenced = true
material = "ground"
""")
        subprocess.run([mottle, "-q", "render", str(d / "scene.toml"), "-o", str(d / "out")],
                       check=True)
        out = d / "out"
        expect = from_origin(X0 + 1.5 * c0, Y0 - 1.5 * r0, 1.5, 1.5)
        for name in ["reflectance.bil", "curve-index.img", "mask.img"]:
            with rasterio.open(out / name) as f:
                assert f.crs is not None and f.crs.to_epsg() == EPSG, (name, f.crs)
                assert f.transform.almost_equals(expect, precision=1e-9), (name, f.transform)
                assert (f.width, f.height) == (w, h)
        # Labels texel for texel: material.png holds slot + 1 (ground 1, grass 2, soil 3, rock 4).
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", rasterio.errors.NotGeoreferencedWarning)
            with rasterio.open(out / "material.png") as f:
                mat = f.read(1)
        slot = {10: 2, 20: 3, 30: 4}
        want = np.vectorize(slot.get)(labels[r0:r0 + h, c0:c0 + w])
        bad = int((mat != want).sum())
        assert bad == 0, f"{bad} pixels differ from the map"
        # Spectral Python reads the same registration.
        img = spectral.open_image(str(out / "reflectance.hdr"))
        info = img.metadata["map info"]
        assert info[0] == "UTM" and float(info[3]) == X0 + 1.5 * c0, info
        print(json.dumps({"georef": "ok", "crs": EPSG, "pixels": w * h}))


if __name__ == "__main__":
    main()
