#!/usr/bin/env python3
"""Population (not sampling) moment errors of the ways to keep synthetic curves non-negative,
for one measured class — the reference figures behind docs/expansion.md ("Beyond clipping").

For the measured mean m and covariance S (1/(N-1)) of the class:

* Gaussian clipped at zero: the exact per-band mean E[max(X, 0)] = m·Phi(m/s) + s·phi(m/s);
  its covariance from DRAWS draws (chunks of 20 000);
* rejection ("redraw curves with a negative value"): the fraction of curves rejected and the
  moment errors of the accepted ones among DRAWS draws;
* moment-matched log-normal (mottle --model lognormal): exact moments of exp(N(mu, S_L)) with
  S_L = ln(1 + S/(m m^T)), mu = ln m - diag(S_L)/2, negative eigenvalues of S_L set to zero.

usage: expand_clip_bias.py CLASS.csv [--draws 200000] [--seed 2]
"""
import argparse
import math

import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("input")
    ap.add_argument("--draws", type=int, default=200_000)
    ap.add_argument("--seed", type=int, default=2)
    a = ap.parse_args()
    d = np.loadtxt(a.input, delimiter=",", skiprows=1, comments="#")
    x = d[:, 1:].T
    m, S = x.mean(0), np.cov(x, rowvar=False)
    sd = np.sqrt(np.diag(S))
    fro = lambda A: np.linalg.norm(A - S) / np.linalg.norm(S)
    print(f"{a.input}: {x.shape[0]} curves x {x.shape[1]} bands; "
          f"{int((m >= 4 * sd).sum())} bands with mean >= 4 sigma")

    z = m / sd
    phi = np.exp(-z * z / 2) / math.sqrt(2 * math.pi)
    Phi = 0.5 * (1 + np.vectorize(math.erf)(z / math.sqrt(2)))
    bias = m * Phi + sd * phi - m
    print(f"clip, exact mean bias: max {np.abs(bias).max():.3e} ({(np.abs(bias) / sd).max():.4f} sigma),"
          f" rms {np.sqrt((bias ** 2).mean()):.3e}")

    w, E = np.linalg.eigh(S)
    w = np.maximum(w, 0)
    keep = w > 1e-12 * w.max()
    L = E[:, keep] * np.sqrt(w[keep])
    rng = np.random.default_rng(a.seed)
    n_c, s_c, q_c = 0, np.zeros_like(m), np.zeros_like(S)
    n_r, s_r, q_r = 0, np.zeros_like(m), np.zeros_like(S)
    for _ in range(a.draws // 20_000):
        y = m + rng.standard_normal((20_000, keep.sum())) @ L.T
        yc = np.maximum(y, 0)
        n_c, s_c, q_c = n_c + len(yc), s_c + yc.sum(0), q_c + yc.T @ yc
        ok = y[(y >= 0).all(1)]
        n_r, s_r, q_r = n_r + len(ok), s_r + ok.sum(0), q_r + ok.T @ ok
    for name, n, s, q in [("clip", n_c, s_c, q_c), ("reject", n_r, s_r, q_r)]:
        mean = s / n
        cov = (q - n * np.outer(mean, mean)) / (n - 1)
        extra = f", {100 * (1 - n_r / n_c):.1f} % of curves rejected" if name == "reject" else ""
        print(f"{name}, {a.draws} draws: mean error max {np.abs(mean - m).max():.3e}, "
              f"covariance {fro(cov):.4f}{extra}")

    SL = np.log1p(S / np.outer(m, m))
    mu = np.log(m) - np.diag(SL) / 2
    wl, El = np.linalg.eigh(SL)
    k = wl > 1e-12 * wl.max()
    SLp = (El[:, k] * wl[k]) @ El[:, k].T
    Ex = np.exp(mu + np.diag(SLp) / 2)
    Cx = np.outer(Ex, Ex) * np.expm1(SLp)
    print(f"lognormal, exact: mean error max {np.abs(Ex - m).max():.3e} "
          f"({(np.abs(Ex - m) / sd).max():.4f} sigma), covariance {fro(Cx):.4f}; "
          f"log-space rank {int(k.sum())}, negative eigenvalue mass "
          f"{-wl[wl < 0].sum() / wl[wl > 0].sum():.2%}")


if __name__ == "__main__":
    main()
