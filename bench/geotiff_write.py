"""Writing a render's cube as ENVI, GeoTIFF and COG with mottle, against GDAL writing the same
array as a tiled DEFLATE GeoTIFF.

    python bench/geotiff_write.py MOTTLE_BINARY SCENE.toml [ROUNDS]

Every round renders SCENE (only the reflectance cube: `--products reflectance`) with `--format
envi`, `geotiff` and `cog` into /dev/shm, and has rasterio (GDAL) write the ENVI cube — read into
memory first, not timed — as GTiff, TILED 256 × 256, COMPRESS=DEFLATE, INTERLEAVE=BAND, at ZLEVEL
1 (mottle's level) and 6 (GDAL's default), NUM_THREADS=ALL_CPUS; the runs are interleaved. mottle's
time is report.json's `write` (the writer's wall time around each strip and the end-of-render
files; tracing excluded). Prints the medians and the load average.
"""

import json
import os
import shutil
import statistics
import subprocess
import sys
import time

import numpy as np
import rasterio

mottle, scene = sys.argv[1], sys.argv[2]
rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 3
shm = "/dev/shm/mottle-geotiff-bench"
times = {}


def record(name, seconds, path):
    times.setdefault(name, []).append((seconds, os.path.getsize(path)))


def render(fmt):
    out = f"{shm}/{fmt}"
    shutil.rmtree(out, ignore_errors=True)
    subprocess.run([mottle, "-q", "render", scene, "-o", out, "--format", fmt,
                    "--products", "reflectance"], check=True)
    report = json.load(open(f"{out}/report.json"))
    name = "reflectance.bil" if fmt == "envi" else "reflectance.tif"
    record(f"mottle {fmt}", report["timings_s"]["write"], f"{out}/{name}")
    return out


os.makedirs(shm, exist_ok=True)
for r in range(rounds):
    envi = render("envi")
    with rasterio.open(f"{envi}/reflectance.bil") as src:
        profile, data = src.profile, src.read()
    for fmt in ("geotiff", "cog"):
        render(fmt)
    for level in (1, 6):
        path = f"{shm}/gdal-{level}.tif"
        p = dict(profile, driver="GTiff", tiled=True, blockxsize=256, blockysize=256,
                 compress="deflate", zlevel=level, interleave="band", num_threads="all_cpus")
        t0 = time.perf_counter()
        with rasterio.open(path, "w", **p) as dst:
            dst.write(data)
        record(f"GDAL zlevel {level}", time.perf_counter() - t0, path)
    del data

raw = profile["width"] * profile["height"] * profile["count"] * 4
print(f"{profile['width']}×{profile['height']}×{profile['count']} float32 ({raw / 1e6:.0f} MB), "
      f"{rounds} rounds, GDAL {rasterio.__gdal_version__}, load average {os.getloadavg()}")
for name, runs in times.items():
    secs = [s for s, _ in runs]
    size = runs[-1][1]
    print(f"{name:16s} median {statistics.median(secs):7.2f} s  (runs {', '.join(f'{s:.2f}' for s in secs)})"
          f"  {size / 1e6:7.1f} MB  {raw / size:4.2f}:1")
shutil.rmtree(shm, ignore_errors=True)
