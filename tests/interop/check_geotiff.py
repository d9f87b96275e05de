"""GeoTIFF and COG outputs of `mottle render` and `mottle select`, read back by GDAL (rasterio).

    python check_geotiff.py MOTTLE_BINARY

A georeferenced scene (a GeoTIFF DEM in UTM zone 33S, EPSG:32733, written by rasterio and placed
with `georeferenced = true`; a sun, so the shaded cube exists) is rendered three times: ENVI,
`--format geotiff` and `--format cog`, 300 × 270 pixels so that the 256-pixel tiles have partial
edge tiles. Checks, for every cube and label image:
  * the GeoTIFF holds the same values as the ENVI file, with its dtype, nodata, crs and transform;
  * it is tiled, DEFLATE-compressed and band-interleaved, band descriptions and wavelengths read
    back through the GDAL_METADATA tag;
  * the COG passes `rio cogeo validate` (rio-cogeo) with no errors, and its tile offsets increase
    in the order of the TileOffsets table, each band's tiles after the directory.
Then `mottle select --random` writes the same cube as ENVI, GeoTIFF and COG: same values.
Also `[output]` in the scene: products = ["reflectance"], data_type = "uint16" (scale 1/10000).
Exits non-zero on any mismatch.
"""

import json
import os
import struct
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np
import rasterio
from rasterio.transform import from_origin

X0, Y0 = 500_000.0, 7_000_000.0
EPSG = 32733
ROOT = Path(__file__).resolve().parents[2]
FAMILY = ROOT / "data" / "spectra" / "earthlib" / "bare_soil_santa_barbara.csv"
CUBES = {"reflectance": "reflectance.bil", "shaded": "shaded.bil",
         "curve-index": "curve-index.img", "mask": "mask.img"}


def scene(d: Path, output: str = "") -> Path:
    rows, cols = np.mgrid[0:120, 0:140]
    dem = (50.0 + 0.2 * cols + 3.0 * np.sin(rows / 9.0)).astype("float32")
    with rasterio.open(d / "dem.tif", "w", driver="GTiff", width=140, height=120, count=1,
                       dtype="float32", crs=f"EPSG:{EPSG}",
                       transform=from_origin(X0, Y0, 2.5, 2.5)) as f:
        f.write(dem, 1)
    wl = np.round(np.arange(0.40, 2.401, 0.1), 4)
    text = "\n".join(f"{w},{0.05 + 0.2 * w:.6f},{0.3 - 0.05 * w:.6f}" for w in wl)
    (d / "two.csv").write_text(f"wavelength,a,b\n{text}\n")
    path = d / "scene.toml"
    path.write_text(f"""
[sensor]
start = 0.40
stop = 2.40
step = 0.1

[camera]
kind = "orthographic"
centre = [{X0 + 175.0}, {Y0 - 150.0}]
gsd = 1.0
width = 300
height = 270

[render]
rays_per_pixel = 4

[illumination]
sun_zenith = 40
sun_azimuth = 135

[[material]]
name = "ground"
curves = "two.csv"

[[object]]
kind = "heightfield"
dem = "dem.tif"
georeferenced = true
material = "ground"
{output}
""")
    return path


def render(mottle: str, scene_path: Path, out: Path, *extra: str) -> None:
    subprocess.run([mottle, "-q", "render", str(scene_path), "-o", str(out), *extra], check=True)


def tile_offsets_in_order(path: Path) -> None:
    """The COG's tiles lie after its directory, in the order of the TileOffsets table."""
    with rasterio.open(path) as f:
        first = int(f.get_tag_item("IFD_OFFSET", "TIFF", bidx=1) or 0)
        offsets = []
        for b in range(1, f.count + 1):
            for j in range((f.height + 255) // 256):
                for i in range((f.width + 255) // 256):
                    offsets.append(int(f.get_tag_item(f"BLOCK_OFFSET_{i}_{j}", "TIFF", bidx=b)))
    assert first in (8, 16), f"{path.name}: the IFD is at {first}, not right after the header"
    assert offsets[0] > first and all(a < b for a, b in zip(offsets, offsets[1:])), \
        f"{path.name}: tile offsets are not increasing in table order"


def cog_validate(path: Path) -> None:
    from rio_cogeo.cogeo import cog_validate as validate
    ok, errors, warnings = validate(str(path), strict=False)
    assert ok and not errors, f"{path.name}: not a valid COG: {errors}"
    for w in warnings:  # no overviews is a warning above 512 pixels; say so, do not fail
        print(f"  rio cogeo validate {path.name}: warning: {w}")


def compare(envi_dir: Path, tif_dir: Path, expect, names=CUBES) -> None:
    for product, envi_name in names.items():
        with rasterio.open(envi_dir / envi_name) as e, rasterio.open(tif_dir / f"{product}.tif") as t:
            assert t.driver == "GTiff", t.driver
            assert t.profile["tiled"] and t.profile["compress"] == "deflate", t.profile
            assert t.profile.get("interleave") == "band", t.profile
            assert (t.count, t.height, t.width, t.dtypes) == (e.count, e.height, e.width, e.dtypes)
            assert t.nodata == e.nodata, (product, t.nodata, e.nodata)
            assert t.crs is not None and t.crs.to_epsg() == EPSG, (product, t.crs)
            assert t.transform.almost_equals(expect, precision=1e-9), (product, t.transform)
            assert np.array_equal(t.read(), e.read()), f"{product}: values differ from ENVI"
            if e.count > 1:
                assert t.descriptions[0] == "0.4 um", t.descriptions[:2]
                assert abs(float(t.tags(1)["wavelength"]) - 0.4) < 1e-12, t.tags(1)
        print(f"  {tif_dir.name}/{product}.tif = {envi_dir.name}/{envi_name}")


def main() -> None:
    mottle = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        d = Path(tmp)
        s = scene(d)
        for fmt in ("envi", "geotiff", "cog"):
            render(mottle, s, d / fmt, "--format", fmt)
        expect = from_origin(X0 + 25.0, Y0 - 15.0, 1.0, 1.0)
        compare(d / "envi", d / "geotiff", expect)
        compare(d / "envi", d / "cog", expect)
        for product in CUBES:
            cog_validate(d / "cog" / f"{product}.tif")
            tile_offsets_in_order(d / "cog" / f"{product}.tif")
        assert not list((d / "geotiff").glob("*.hdr")), "a GeoTIFF render wrote ENVI headers"

        # [output]: one product, uint16 reflectance × 10000, with the scale in both formats.
        s16 = scene(d, '\n[output]\nproducts = ["reflectance"]\ndata_type = "uint16"\n')
        render(mottle, s16, d / "u16-envi")
        render(mottle, s16, d / "u16-cog", "--format", "cog")
        files = sorted(p.name for p in (d / "u16-cog").iterdir())
        assert files == ["reflectance.tif", "report.json"], files
        compare(d / "u16-envi", d / "u16-cog", expect, {"reflectance": "reflectance.bil"})
        with rasterio.open(d / "u16-cog" / "reflectance.tif") as t, \
                rasterio.open(d / "envi" / "reflectance.bil") as f32:
            assert t.dtypes[0] == "uint16" and t.nodata == 65535, (t.dtypes, t.nodata)
            assert abs(t.scales[0] - 1e-4) < 1e-15, t.scales[:2]
            q, r = t.read().astype(np.float64), f32.read().astype(np.float64)
            hit = r != -9999
            assert np.all(q[~hit] == 65535)
            assert np.max(np.abs(q[hit] * t.scales[0] - r[hit])) <= 0.5e-4 + 1e-7, "uint16 scale"
        cog_validate(d / "u16-cog" / "reflectance.tif")

        # mottle select: the same random selection as ENVI, GeoTIFF and COG.
        sel = [mottle, "-q", "select", "--family", str(FAMILY), "--random", "--size", "333x290",
               "--seed", "5"]
        subprocess.run(sel + ["-o", str(d / "sel.bil")], check=True)
        subprocess.run(sel + ["-o", str(d / "sel.tif")], check=True)
        subprocess.run(sel + ["-o", str(d / "sel-cog.tif"), "--format", "cog"], check=True)
        with rasterio.open(d / "sel.bil") as e:
            want = e.read()
        for name in ("sel.tif", "sel-cog.tif"):
            with rasterio.open(d / name) as t:
                assert t.profile["tiled"] and t.profile.get("interleave") == "band", t.profile
                assert np.array_equal(t.read(), want), f"{name}: values differ from ENVI"
        cog_validate(d / "sel-cog.tif")
        tile_offsets_in_order(d / "sel-cog.tif")
        print(json.dumps({"geotiff": "ok", "crs": EPSG, "gdal": rasterio.__gdal_version__}))


if __name__ == "__main__":
    main()
