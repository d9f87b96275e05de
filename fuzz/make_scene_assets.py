#!/usr/bin/env python3
"""The asset folder of the scene_toml fuzz target, cut from the repository's real files.

    python3 fuzz/make_scene_assets.py     # writes fuzz/scene_assets/ (committed)

The target loads every fuzzed scene file as if it were fuzz/scene_assets/fuzz.toml, so the
relative paths of the seed scenes (and of what the fuzzer makes of them) resolve to these few
small files. Each is a small cut of a real one, to keep every load fast:

- sand.csv, marsh.csv: every 10th row and the first 3 curves of the earthlib bare sand and the
  USGS marsh canopy spectra (0.40-2.39 um / 0.35-2.50 um);
- water.ems: the DIRSIG muddy water file, old wavenumber layout, every 20th row;
- classes.png: a 16x16 crop of the Bahamas classification (DC 0/85/170/255);
- grass.png, gravel.png: 16x16 crops of the texture photos;
- dem.png: an 8x8 crop of the Landsat aerial image (8-bit, a stand-in DEM);
- net.png: the demo's 96x96 net mask, as it is;
- pole.obj: the demo's pole (no vt); globe.obj: the faces of the real UV sphere among its first
  60 vertices, with their vt (UV-mapped).
- mix.png: an RGB 16x16 image whose channels are the crops of three texture photos (a mixture
  map's abundances); index.png: an 8x8 image of DCs 0-2 (a curve map).
- bands.csv: five band centres and FWHM (a [sensor] band file).
"""

import os
import shutil

from make_seeds import ROOT, png, read_png_gray8

OUT = os.path.join(ROOT, "fuzz", "scene_assets")


def cut_csv(src, dst, every=10, curves=3):
    with open(os.path.join(ROOT, src)) as f:
        rows = [l.rstrip("\n").split(",") for l in f if not l.startswith("#")]
    keep = [rows[0]] + rows[1::every]
    if keep[-1] is not rows[-1]:
        keep.append(rows[-1])  # the full wavelength range
    with open(os.path.join(OUT, dst), "w") as f:
        for r in keep:
            f.write(",".join(r[: curves + 1]) + "\n")


def cut_ems(src, dst, every=20):
    with open(os.path.join(ROOT, src)) as f:
        lines = [l.strip() for l in f]
    weights = lines[1:92]
    rows = [l for l in lines[93:] if len(l.split()) == 2]
    with open(os.path.join(OUT, dst), "w") as f:
        f.write("1\n" + "\n".join(weights) + "\n0\n" + "\n".join(rows[::every]) + "\n")


def crop_png(src, dst, size):
    w, h, rows = read_png_gray8(os.path.join(ROOT, src))
    y0, x0 = h // 3, w // 3
    crop = [bytes(rows[y0 + r][x0 : x0 + size]) for r in range(size)]
    with open(os.path.join(OUT, dst), "wb") as f:
        f.write(png(size, size, 0, 8, crop))


def crop(src, size):
    w, h, rows = read_png_gray8(os.path.join(ROOT, src))
    y0, x0 = h // 3, w // 3
    return [rows[y0 + r][x0 : x0 + size] for r in range(size)]


def mix_png(dst, size=16):
    chans = [crop(f"data/textures/{n}.png", size) for n in ("grass", "gravel", "brick")]
    rows = [bytes(c[r][x] for x in range(size) for c in chans) for r in range(size)]
    with open(os.path.join(OUT, dst), "wb") as f:
        f.write(png(size, size, 2, 8, rows))


def index_png(dst, size=8):
    rows = [bytes((x + y) % 3 for x in range(size)) for y in range(size)]
    with open(os.path.join(OUT, dst), "wb") as f:
        f.write(png(size, size, 0, 8, rows))


def cut_globe(dst, n=60):
    v, vt, faces = [], [], []
    with open(os.path.join(ROOT, "data/meshes/globe_uv_sphere.obj")) as f:
        for l in f:
            t = l.split()
            if t and t[0] == "v":
                v.append(l)
            elif t and t[0] == "vt":
                vt.append(l)
            elif t and t[0] == "f":
                idx = [int(c.split("/")[0]) for c in t[1:]]
                if max(idx) <= n:
                    faces.append(l)
    with open(os.path.join(OUT, dst), "w") as f:
        f.write("# the first %d vertices of data/meshes/globe_uv_sphere.obj and their faces\n" % n)
        f.writelines(v[:n] + vt[:n] + faces)


def main():
    os.makedirs(OUT, exist_ok=True)
    cut_csv("data/spectra/earthlib/bare_sand.csv", "sand.csv")
    cut_csv("data/spectra/usgs_splib07/vegetation_marsh_canopy.csv", "marsh.csv")
    cut_ems("data/dirsig/muddy_water.ems", "water.ems")
    crop_png("data/maps/bahamas_classes.png", "classes.png", 16)
    crop_png("data/textures/grass.png", "grass.png", 16)
    crop_png("data/textures/gravel.png", "gravel.png", 16)
    crop_png("data/textures/aerial_landsat7_bahamas_gray.png", "dem.png", 8)
    shutil.copy(os.path.join(ROOT, "data/maps/demo_net.png"), os.path.join(OUT, "net.png"))
    shutil.copy(os.path.join(ROOT, "demo/pole.obj"), os.path.join(OUT, "pole.obj"))
    cut_globe("globe.obj")
    mix_png("mix.png")
    index_png("index.png")
    with open(os.path.join(OUT, "bands.csv"), "w") as f:
        f.write("wavelength_um,fwhm_um\n0.45,0.02\n0.55,0.02\n0.65,0.02\n0.85,0.03\n1.65,0.05\n")
    for name in sorted(os.listdir(OUT)):
        print(name, os.path.getsize(os.path.join(OUT, name)))


if __name__ == "__main__":
    main()
