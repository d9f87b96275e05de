#!/usr/bin/env python3
"""numpy baseline for `mottle expand`: the same job end to end.

Reads the first N curves of a mottle CSV (wavelength column + one column per curve), computes the
mean and the 1/(N-1) covariance, draws COUNT curves with numpy's
`Generator.multivariate_normal(mean, cov)` (its default SVD factorisation of the B×B covariance;
`check_valid="ignore"` because a rank-deficient covariance is expected), sets negatives to zero
and writes them in mottle's CSV layout (a header row, one row per wavelength, one column per
curve) with `np.savetxt(fmt="%.7f")` — the 7 decimals `mottle expand` writes by default — and
fsyncs the file as mottle does. With an OUT ending in `.f32` the curves are written instead as
float32, curve after curve, with `ndarray.tofile` (the binary peer of an ENVI `.sli`). Prints one
JSON line with the stage times in seconds.

usage: expand_numpy.py IN.csv OUT.csv|OUT.f32 [--curves N] [--count M] [--seed S] [--fmt %.7f]
"""
import argparse
import json
import os
import time

import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("input")
    ap.add_argument("output")
    ap.add_argument("--curves", type=int, default=None, help="use the first N curves")
    ap.add_argument("--count", type=int, default=10000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--fmt", default="%.7f", help="np.savetxt number format")
    a = ap.parse_args()

    t0 = time.perf_counter()
    with open(a.input) as f:
        header = f.readline().strip().split(",")
    n = len(header) - 1 if a.curves is None else a.curves
    data = np.loadtxt(a.input, delimiter=",", skiprows=1, usecols=range(n + 1), comments="#")
    wl, x = data[:, 0], data[:, 1:].T  # x: N × B
    t1 = time.perf_counter()

    mean = x.mean(axis=0)
    cov = np.cov(x, rowvar=False, ddof=1)
    rng = np.random.default_rng(a.seed)
    y = rng.multivariate_normal(mean, cov, size=a.count, check_valid="ignore")
    np.maximum(y, 0.0, out=y)
    t2 = time.perf_counter()

    if a.output.endswith(".f32"):
        y.astype(np.float32).tofile(a.output)
    else:
        names = ",".join(f"synthetic_{i + 1:05d}" for i in range(a.count))
        table = np.column_stack([wl, y.T])
        np.savetxt(a.output, table, delimiter=",", fmt=a.fmt, header="wavelength_um," + names,
                   comments="")
    with open(a.output, "rb+") as f:
        os.fsync(f.fileno())
    t3 = time.perf_counter()

    print(json.dumps({"curves_in": int(x.shape[0]), "bands": int(x.shape[1]), "count": a.count,
                      "read_s": t1 - t0, "compute_s": t2 - t1, "write_s": t3 - t2,
                      "total_s": t3 - t0}))


if __name__ == "__main__":
    main()
