"""Plot a few pixels' spectra of a `mottle demo` render (docs/img/spectra.png).

Usage: python3 demo/plot_demo_spectra.py DEMO_OUT_DIR docs/img/spectra.png
Needs numpy, Pillow and matplotlib. Reads reflectance.hdr/.bil (ENVI float32 BIL), material.png
and materials.json; plots the spectrum of the first pixel (scanning from the image centre)
of each material seen.
"""
import json
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from PIL import Image

out, dest = sys.argv[1], sys.argv[2]
hdr = open(f"{out}/reflectance.hdr").read()
get = lambda k: int(re.search(rf"^{k}\s*=\s*(\d+)", hdr, re.M).group(1))
s, l, b = get("samples"), get("lines"), get("bands")
wl = np.array([float(x) for x in re.search(r"wavelength\s*=\s*\{([^}]*)\}", hdr).group(1).split(",")])
cube = np.fromfile(f"{out}/reflectance.bil", dtype="<f4").reshape(l, b, s)
labels = np.asarray(Image.open(f"{out}/material.png"))
legend = {e["value"]: e for e in json.load(open(f"{out}/materials.json"))["materials"]}
order = np.argsort(np.hypot(*np.meshgrid(np.arange(s) - s / 2, np.arange(l) - l / 2)).ravel())
fig, ax = plt.subplots(figsize=(7, 3.6), dpi=100)
for value, e in legend.items():
    if value == 0 or e["pixels"] == 0:
        continue
    hits = [i for i in order if labels.flat[i] == value]
    if not hits:
        continue
    r, c = divmod(hits[len(hits) // 3], s)
    ax.plot(wl, cube[r, :, c], color=np.array(e["colour"]) / 255, label=f"{e['name']} ({c}, {r})")
ax.set_xlabel("wavelength (µm)")
ax.set_ylabel("reflectance")
ax.set_title("mottle demo: one pixel of each material")
ax.legend(fontsize=7, ncol=2)
ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(dest)
