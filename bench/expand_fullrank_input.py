#!/usr/bin/env python3
"""Build the full-rank benchmark input for `mottle expand`: 500 curves × 224 bands.

Recipe (deterministic, seed 7): the 31 USGS marsh-canopy curves of the repository
(data/spectra/usgs_splib07/vegetation_marsh_canopy.csv) are linearly resampled onto 224 evenly
spaced bands over 0.40–2.40 µm (an AVIRIS-like grid); 500 curves are drawn from a normal
distribution with their mean and covariance, and independent N(0, 0.003²) "instrument noise" is
added to every value so that the covariance has full rank (a rank-30 class would otherwise stay
rank 30). Negative values are set to zero.

usage: expand_fullrank_input.py MARSH.csv OUT.csv
"""
import sys

import numpy as np


def main():
    src, out = sys.argv[1], sys.argv[2]
    d = np.loadtxt(src, delimiter=",", skiprows=1, comments="#")
    wl, x = d[:, 0], d[:, 1:].T
    grid = np.linspace(0.40, 2.40, 224)
    xr = np.array([np.interp(grid, wl, c) for c in x])
    rng = np.random.default_rng(7)
    y = rng.multivariate_normal(xr.mean(0), np.cov(xr, rowvar=False), size=500,
                                method="eigh", check_valid="ignore")
    y += rng.normal(0.0, 0.003, size=y.shape)
    np.maximum(y, 0.0, out=y)
    names = ",".join(f"c{i + 1:03d}" for i in range(500))
    np.savetxt(out, np.column_stack([grid, y.T]), delimiter=",", fmt="%.7f",
               header="wavelength_um," + names, comments="")


if __name__ == "__main__":
    main()
