"""Regenerate the two derived rasters of the embedded demo (numpy + Pillow).

- data/maps/demo_dem.png: 129 x 129 16-bit DEM derived from
  data/textures/aerial_landsat7_bahamas_gray.png (CC0): the gray image resampled to 129 x 129
  (bilinear), smoothed by three 9 x 9 box blurs, then DC = round(blurred gray * 100). With
  height_scale = 0.0012 that is 0.12 m per gray level: dark water low, bright land up to ~25 m.
- data/maps/demo_net.png: 96 x 96 8-bit grid: DC 255 (net strands, 3 px wide every 12 px) and
  DC 0 elsewhere (holes: the scene maps DC 0 to the `null` material).

Run from the repository root: python3 demo/make_demo_data.py
"""
import numpy as np
from PIL import Image

gray = Image.open("data/textures/aerial_landsat7_bahamas_gray.png").convert("L")
small = np.asarray(gray.resize((129, 129), Image.BILINEAR), dtype=np.float64)


def box(a, r):
    p = np.pad(a, r, mode="edge")
    c = np.cumsum(np.cumsum(p, 0), 1)
    c = np.pad(c, ((1, 0), (1, 0)))
    k = 2 * r + 1
    return (c[k:, k:] - c[:-k, k:] - c[k:, :-k] + c[:-k, :-k]) / (k * k)


for _ in range(3):
    small = box(small, 4)
dem = np.round(small * 100).astype(np.uint16)
Image.fromarray(dem).save("data/maps/demo_dem.png")

net = np.zeros((96, 96), dtype=np.uint8)
for k in range(0, 96, 12):
    net[k : k + 3, :] = 255
    net[:, k : k + 3] = 255
Image.fromarray(net).save("data/maps/demo_net.png")
print("dem", dem.min(), dem.max(), "net strands", (net > 0).mean())
