#!/usr/bin/env python3
"""Speed and memory of `mottle view` on a large cube, with peers reading the same file.

    bench/view_bench.py MOTTLE DIR [ROUNDS]

DIR holds `reflectance.hdr`/`.bil` (e.g. 2048² × 180 bands made by bench/view_bench.sh). Starts
`MOTTLE view DIR --no-open`, then, interleaved round by round:
- band image: `GET /api/band/K.png` (2 % stretch, PNG encoded) vs. GDAL (rasterio) reading
  band K of the same file and Spectral Python's memmap copying band K (no stretch, no PNG);
- pixel spectrum: `GET /api/pixel?col=C&row=R` (JSON with every product) vs. rasterio reading
  the pixel's spectrum through a 1×1 window and SPy's `read_pixel`;
- time to open: from starting the viewer to its first stdout line and to `/api/info` answered.
Prints medians (ms) and the viewer's memory (VmRSS, RssAnon, RssFile from /proc) after serving.
The machine's load average is printed too: other work on it slows every column alike.
"""
import http.client
import os
import statistics
import subprocess
import sys
import time
import warnings

import numpy as np
import rasterio
import rasterio.errors
import spectral
from rasterio.windows import Window

warnings.filterwarnings("ignore", category=rasterio.errors.NotGeoreferencedWarning)


def rss(pid):
    out = {}
    for line in open(f"/proc/{pid}/status"):
        k, _, v = line.partition(":")
        if k in ("VmRSS", "RssAnon", "RssFile", "VmHWM"):
            out[k] = int(v.split()[0]) / 1024
    return out


def main():
    mottle, folder = sys.argv[1], sys.argv[2]
    rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 15
    hdr = os.path.join(folder, "reflectance.hdr")
    data = os.path.join(folder, "reflectance.bil")
    print(f"load average before: {os.getloadavg()}")
    t0 = time.perf_counter()
    proc = subprocess.Popen([mottle, "view", folder, "--no-open", "-q"], stdout=subprocess.PIPE, text=True)
    url = proc.stdout.readline().strip()
    t_line = time.perf_counter() - t0
    port = int(url.rsplit(":", 1)[1].rstrip("/"))
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=60)

    def get(path):
        conn.request("GET", path, headers={"Host": f"127.0.0.1:{port}"})
        r = conn.getresponse()
        body = r.read()
        assert r.status == 200, (path, r.status, body[:200])
        return body

    get("/api/info")
    t_info = time.perf_counter() - t0
    print(f"open: first stdout line after {t_line * 1e3:.0f} ms, /api/info answered after {t_info * 1e3:.0f} ms")
    print(f"memory after open: {rss(proc.pid)}")

    img = spectral.open_image(hdr)
    mm = img.open_memmap()
    lines, samples, bands = mm.shape
    size_gb = os.path.getsize(data) / 1e9
    print(f"cube: {samples}×{lines}×{bands} float32 BIL, {size_gb:.2f} GB")
    src = rasterio.open(data)
    rng = np.random.default_rng(1)
    t = {k: [] for k in ["band mottle", "band rasterio", "band spy", "pixel mottle", "pixel rasterio", "pixel spy"]}
    png_bytes = []
    for _ in range(rounds):
        k = int(rng.integers(0, bands))
        s = time.perf_counter(); png_bytes.append(len(get(f"/api/band/{k}.png"))); t["band mottle"].append(time.perf_counter() - s)
        s = time.perf_counter(); src.read(k + 1); t["band rasterio"].append(time.perf_counter() - s)
        s = time.perf_counter(); np.array(mm[:, :, k]); t["band spy"].append(time.perf_counter() - s)
        for _ in range(5):
            c, r = int(rng.integers(0, samples)), int(rng.integers(0, lines))
            s = time.perf_counter(); get(f"/api/pixel?col={c}&row={r}"); t["pixel mottle"].append(time.perf_counter() - s)
            s = time.perf_counter(); src.read(window=Window(c, r, 1, 1)); t["pixel rasterio"].append(time.perf_counter() - s)
            s = time.perf_counter(); img.read_pixel(r, c); t["pixel spy"].append(time.perf_counter() - s)
    print(f"{rounds} band images (random bands, PNG {statistics.median(png_bytes) / 1e6:.1f} MB median), "
          f"{5 * rounds} pixels (random), interleaved; medians:")
    for k, v in t.items():
        print(f"  {k:15s} {statistics.median(v) * 1e3:8.2f} ms   (min {min(v) * 1e3:.2f}, max {max(v) * 1e3:.2f})")
    print(f"viewer memory after serving: {rss(proc.pid)}  (MiB; RssFile is page cache of the mapped cube)")
    print(f"load average after: {os.getloadavg()}")
    proc.terminate()
    proc.wait()


if __name__ == "__main__":
    main()
