#!/usr/bin/env python3
"""numpy peer of `mottle select`, and the input generator of bench/select_peers.sh.

  prepare: tile a real texture to a large 8-bit PNG, and expand real spectra into a family of M
           curves on a B-band grid by the SPEC §2 recipe (thin SVD of the centred data,
           z_j ~ N(0, lambda_j), negatives set to 0), written as a CSV mottle reads.
  select:  the same job as `mottle select --family F --texture T --bandpass A:B -o CUBE.bil`:
           bandpass means, population z-scores, the nearest curve per DC (ties to the lowest
           index), then the float32 BIL cube. `--mode whole` builds the whole cube in memory
           with one fancy index (the straightforward numpy way, `family[idx]` then `tofile`);
           `--mode rows` streams blocks of rows (bounded memory), the best numpy can do.

Both write little-endian float32 identical to mottle's cube when the choices agree.
"""

import argparse
import sys

import numpy as np
from PIL import Image


def read_family(path):
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#")]
    names = lines[0].strip().split(",")[1:]
    data = np.array([[float(v) for v in l.strip().split(",")] for l in lines[1:] if l.strip()])
    wl = data[:, 0]
    if wl.min() > 100:  # nm
        wl = wl / 1000.0
    return wl, names, data[:, 1:].T.copy()  # curves x bands


def prepare(a):
    tex = np.asarray(Image.open(a.texture).convert("L"))
    big = np.tile(tex, (a.tile, a.tile))
    Image.fromarray(big).save(a.out_texture)
    wl, _, x = read_family(a.spectra)
    grid = np.linspace(a.lo, a.hi, a.bands)
    x = np.array([np.interp(grid, wl, c) for c in x])
    n = x.shape[0]
    m = x.mean(axis=0)
    _, s, vt = np.linalg.svd(x - m, full_matrices=False)
    lam = s**2 / (n - 1)
    rng = np.random.default_rng(a.seed)
    z = rng.standard_normal((a.curves, len(lam))) * np.sqrt(lam)
    fam = np.maximum(z @ vt + m, 0.0)
    with open(a.out_family, "w") as f:
        f.write("wavelength_um," + ",".join(f"c{i:03d}" for i in range(a.curves)) + "\n")
        for k, w in enumerate(grid):
            f.write(repr(float(w)) + "," + ",".join(repr(float(v)) for v in fam[:, k]) + "\n")
    print(f"{a.out_texture}: {big.shape[1]}x{big.shape[0]}; {a.out_family}: {a.curves} curves x {a.bands} bands")


def choose(fam, wl, tex, lo, hi):
    inside = (wl >= lo) & (wl <= hi)
    means = fam[:, inside].mean(axis=1)
    cz = (means - means.mean()) / means.std() if means.std() > 0 else np.zeros_like(means)
    t = tex.astype(np.float64)
    mu, sd = t.mean(), t.std()
    levels = 65536 if tex.dtype == np.uint16 else 256
    dc = np.arange(levels, dtype=np.float64)
    zdc = (dc - mu) / sd if sd > 0 else np.zeros_like(dc)
    lut = np.argmin((cz[None, :] - zdc[:, None]) ** 2, axis=1)  # first minimum = lowest index
    return lut[tex]


def select(a):
    wl, _, fam = read_family(a.family)
    tex = np.asarray(Image.open(a.texture))
    lo, hi = (float(v) for v in a.bandpass.split(":"))
    idx = choose(fam, wl, tex, lo, hi)
    fam_t = np.ascontiguousarray(fam.T.astype("<f4"))  # bands x curves
    bands = np.arange(fam_t.shape[0])[None, :, None]
    if a.mode == "whole":
        # out[y, k, x] = family[idx[y, x], k]: BIL, the whole cube at once.
        fam_t[bands, idx[:, None, :]].tofile(a.output)
    else:
        with open(a.output, "wb") as f:
            for y in range(0, idx.shape[0], a.rows):
                fam_t[bands, idx[y : y + a.rows, None, :]].tofile(f)
    if a.index_out:
        np.save(a.index_out, idx.astype(np.uint16))


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="cmd", required=True)
    q = sub.add_parser("prepare")
    q.add_argument("--texture", required=True)
    q.add_argument("--tile", type=int, default=4)
    q.add_argument("--spectra", required=True)
    q.add_argument("--bands", type=int, default=224)
    q.add_argument("--lo", type=float, default=0.4)
    q.add_argument("--hi", type=float, default=2.5)
    q.add_argument("--curves", type=int, default=100)
    q.add_argument("--seed", type=int, default=1)
    q.add_argument("--out-texture", required=True)
    q.add_argument("--out-family", required=True)
    s = sub.add_parser("select")
    s.add_argument("--family", required=True)
    s.add_argument("--texture", required=True)
    s.add_argument("--bandpass", required=True)
    s.add_argument("-o", "--output", required=True)
    s.add_argument("--mode", choices=["whole", "rows"], default="whole")
    s.add_argument("--rows", type=int, default=8)
    s.add_argument("--index-out")
    a = p.parse_args()
    prepare(a) if a.cmd == "prepare" else select(a)


if __name__ == "__main__":
    sys.exit(main())
