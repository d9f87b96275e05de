"""Randomised detection chips with their truth, rendered in parallel on Dask.

Each chip is the scene `chips.toml` with, drawn from one seeded generator: the render seed, the
ground (grass over 60 expanded marsh-canopy spectra, or gravel over 60 expanded sand spectra),
the target's position and heading, and the sun (zenith 20–60°, any azimuth). One chip is one
Dask task; the scene travels to the workers as its TOML text (`Scene.replace` edits it by dotted
path). Truth per chip: the target's world position and heading, its pixel mask (centre rays that
hit the target), the sun, and the ground. Output: `chip-NNN.npz` (reflectance, shaded, mask,
target mask) and `truth.json` in OUT, and `chips.png`, a figure of the first few chips.

    python examples/python/make_chips.py --count 50 --out chips            # a LocalCluster
    python examples/python/make_chips.py --count 4 --size 32 --out /tmp/c  # what CI runs
    python examples/python/make_chips.py --scheduler tcp://host:8786 ...   # an existing cluster
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

import mottle

HERE = Path(__file__).resolve().parent
GROUNDS = {
    "grass": ("../../data/spectra/usgs_splib07/vegetation_marsh_canopy.csv", "grass"),
    "gravel": ("../../data/spectra/earthlib/bare_sand.csv", "gravel"),
}


def draw_chips(count: int, size: int, seed: int) -> list[dict]:
    """The random choices of every chip (a numpy generator seeded once: the same list each run)."""
    rng = np.random.default_rng(seed)
    half = size * 0.5 / 2  # half the chip's ground extent at 0.5 m GSD
    chips = []
    for i in range(count):
        margin = 2.5
        chips.append(
            {
                "chip": i,
                "render_seed": int(rng.integers(1, 2**31)),
                "ground": str(rng.choice(list(GROUNDS))),
                "target_xy": [float(v) for v in rng.uniform(-half + margin, half - margin, 2)],
                "target_heading_deg": float(rng.uniform(0, 180)),
                "sun_zenith_deg": float(rng.uniform(20, 60)),
                "sun_azimuth_deg": float(rng.uniform(0, 360)),
            }
        )
    return chips


def chip_scene(base: mottle.Scene, c: dict, size: int) -> mottle.Scene:
    curves, texture = GROUNDS[c["ground"]]
    x, y = c["target_xy"]
    return base.replace(
        {
            "camera.width": size,
            "camera.height": size,
            "render.seed": c["render_seed"],
            "material.0.curves": curves,
            "material.0.maps": [texture],
            "object.1.translate": [x, y, 0.4],
            "object.1.rotate": [0.0, 0.0, c["target_heading_deg"]],
            "illumination.sun_zenith": c["sun_zenith_deg"],
            "illumination.sun_azimuth": c["sun_azimuth_deg"],
        }
    )


def render_chip(base: mottle.Scene, c: dict, size: int, out: str) -> dict:
    """One task (on a worker): vary the scene, render it, save the arrays, return the truth."""
    scene = chip_scene(base, c, size)
    r = scene.render(threads=1)
    target = r["material"] == scene.materials.index("target") + 1
    rows, cols = np.nonzero(target)
    np.savez_compressed(
        Path(out) / f"chip-{c['chip']:03d}.npz",
        reflectance=r["reflectance"],
        shaded=r["shaded"],
        mask=r["mask"],
        target=target.astype(np.uint8),
        wavelength=scene.wavelengths,
    )
    return {
        **c,
        "target_pixels": int(target.sum()),
        "target_bbox_rows_cols": [int(rows.min()), int(rows.max()), int(cols.min()), int(cols.max())]
        if rows.size
        else None,
    }


def plot(out: Path, truths: list[dict], scene: mottle.Scene, n: int = 6) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    wl = scene.wavelengths
    rgb_bands = [int(np.argmin(abs(wl - w))) for w in (0.65, 0.55, 0.47)]
    shown = truths[:n]
    fig, axes = plt.subplots(2, len(shown), figsize=(2.6 * len(shown), 5.4), squeeze=False)
    for k, t in enumerate(shown):
        d = np.load(out / f"chip-{t['chip']:03d}.npz")
        rgb = d["shaded"][..., rgb_bands]
        lo, hi = np.percentile(rgb, [2, 98])
        axes[0, k].imshow(np.clip((rgb - lo) / (hi - lo + 1e-9), 0, 1))
        axes[0, k].contour(d["target"], levels=[0.5], colors="red", linewidths=0.8)
        axes[0, k].set_title(f"chip {t['chip']}: {t['ground']}\nsun {t['sun_zenith_deg']:.0f}°", fontsize=8)
        axes[0, k].axis("off")
        inside = d["target"] == 1
        axes[1, k].plot(wl, d["shaded"][~inside & (d["mask"] == 1)].mean(axis=0), label="ground")
        if inside.any():
            axes[1, k].plot(wl, d["shaded"][inside].mean(axis=0), label="target")
        axes[1, k].set_xlabel("wavelength (µm)", fontsize=8)
        axes[1, k].tick_params(labelsize=7)
    axes[1, 0].set_ylabel("shaded reflectance factor", fontsize=8)
    axes[1, 0].legend(fontsize=7)
    fig.tight_layout()
    path = out / "chips.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=50, help="number of chips (default 50)")
    ap.add_argument("--size", type=int, default=64, help="chip side in pixels (default 64)")
    ap.add_argument("--seed", type=int, default=1995, help="seed of the random choices")
    ap.add_argument("--out", type=Path, default=Path("chips"), help="output folder")
    ap.add_argument("--workers", type=int, default=2, help="LocalCluster worker processes")
    ap.add_argument("--scheduler", help="address of an existing Dask scheduler instead")
    args = ap.parse_args(argv)

    import dask
    from dask.distributed import Client, LocalCluster

    args.out.mkdir(parents=True, exist_ok=True)
    base = mottle.Scene.load(HERE / "chips.toml")
    chips = draw_chips(args.count, args.size, args.seed)
    cluster = None
    if args.scheduler:
        client = Client(args.scheduler)
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, dashboard_address=None)
        client = Client(cluster)
    start = time.perf_counter()
    try:
        base_task = dask.delayed(base)  # sent once (as its TOML text), shared by every task
        tasks = [
            dask.delayed(render_chip)(base_task, c, args.size, str(args.out.resolve()))
            for c in chips
        ]
        truths = list(dask.compute(*tasks))
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    seconds = time.perf_counter() - start
    (args.out / "truth.json").write_text(json.dumps(truths, indent=1) + "\n")
    figure = plot(args.out, truths, base)
    print(f"{len(truths)} chips of {args.size}×{args.size} pixels in {seconds:.1f} s -> {args.out}; figure {figure}")


if __name__ == "__main__":
    main()
