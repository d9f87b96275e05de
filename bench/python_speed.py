"""Speed of the Python package against the CLI, and of Dask tiles against one process.

    python bench/python_speed.py [--runs 5] [--mottle target/release/mottle]

Interleaved in one run, medians reported:
1. `mottle render demo/demo.toml` (the process, load + render + files in /dev/shm) against
   `Scene.load` + `scene.render()` in this process (load + render into numpy);
2. `mottle.dask.render(scene, chunks)` computed on a LocalCluster of 2 worker processes (1
   thread each) against `scene.render(threads=2)` in this process, for tiles of 128² to 512²;
3. `mottle.dask.to_envi` (tiles written by region into the ENVI files) against the CLI writing
   the same files;
4. per-tile scheduling overhead: 256 tiles of 2 × 2 pixels (of a 32 × 32 image at 1 ray a pixel,
   so rendering is negligible), wall time per tile.
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DEMO = REPO / "demo" / "demo.toml"


def timed(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def task_seconds(stream, prefix):
    """Seconds the tasks whose key starts with ``prefix`` spent computing (all workers)."""
    total = 0.0
    for t in stream:
        key = t["key"][0] if isinstance(t["key"], tuple) else t["key"]
        if str(key).startswith(prefix):
            total += sum(ss["stop"] - ss["start"] for ss in t["startstops"] if ss["action"] == "compute")
    return total


ZERO_COPY = """
import resource, sys, mottle
def rss():  # resident now, MiB
    return int(open("/proc/self/statm").read().split()[1]) * resource.getpagesize() / 2**20
scene = mottle.Scene.load(sys.argv[1])
scene.render(window=(0, 0, 1, 1))  # the shading prepared, as a second render finds it
before = rss()
out = scene.render(threads=2)
after = rss()
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(before, after, peak, sum(a.nbytes for a in out.values()) / 2**20)
"""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--mottle", default=str(REPO / "target" / "release" / "mottle"))
    args = ap.parse_args()

    import mottle
    import mottle.dask
    from dask.distributed import Client, LocalCluster, get_task_stream

    out = Path(tempfile.mkdtemp(dir="/dev/shm" if os.path.isdir("/dev/shm") else None))
    cli = lambda: subprocess.run(  # noqa: E731
        [args.mottle, "render", str(DEMO), "-o", str(out / "cli"), "--force", "--quiet", "--threads", "2"],
        check=True,
    )
    py = lambda: mottle.Scene.load(DEMO).render(threads=2)  # noqa: E731
    times = {"cli": [], "python": []}
    for _ in range(args.runs):
        times["cli"].append(timed(cli))
        times["python"].append(timed(py))
    m = {k: statistics.median(v) for k, v in times.items()}
    print(f"demo, load + render: CLI {m['cli']:.3f} s, Python {m['python']:.3f} s, ratio {m['python'] / m['cli']:.3f}")

    before, after, peak, arrays = map(float, subprocess.run(
        [sys.executable, "-c", ZERO_COPY, str(DEMO)], check=True, capture_output=True, text=True
    ).stdout.split())
    print(
        f"memory: render() returned {arrays:.0f} MiB of arrays; resident {before:.0f} MiB before, "
        f"{after:.0f} MiB after (+{after - before:.0f}); peak of the process {peak:.0f} MiB "
        f"(a copy of the arrays would need {before + 2 * arrays:.0f})"
    )

    scene = mottle.Scene.load(DEMO)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, Client(cluster) as client:
        # Warm the workers (their scene cache) once, as a long-running cluster would be.
        mottle.dask.render(scene, chunks=(512, 512)).compute()
        for chunk in (128, 256, 512):
            single, dist = [], []
            busy = []
            for _ in range(args.runs):
                single.append(timed(lambda: scene.render(threads=2)))
                with get_task_stream() as ts:
                    dist.append(timed(lambda: mottle.dask.render(scene, chunks=(chunk, chunk)).compute()))
                busy.append(task_seconds(ts.data, "mottle-tile"))
            s, d = statistics.median(single), statistics.median(dist)
            tiles = (-(-512 // chunk)) ** 2
            b = statistics.median(busy)
            print(
                f"demo on Dask, {tiles} tiles of {chunk}²: {d:.3f} s against one process {s:.3f} s, "
                f"ratio {d / s:.3f}; tile tasks busy {b:.3f} s in all ({b / 2:.3f} s a worker)"
            )
        # The ENVI files of `mottle render` written by region from the workers (no cube travels
        # to the client) against the CLI writing the same files with 2 threads.
        envi, cli_files = [], []
        for _ in range(args.runs):
            cli_files.append(timed(cli))
            envi.append(timed(lambda: mottle.dask.to_envi(scene, out / "envi", chunks=(256, 256), force=True)))
        e, c = statistics.median(envi), statistics.median(cli_files)
        print(f"demo ENVI files: mottle.dask.to_envi (4 tiles of 256²) {e:.3f} s against the CLI {c:.3f} s, ratio {e / c:.3f}")
        tiny = scene.replace({"camera.width": 32, "camera.height": 32, "render.rays_per_pixel": 1})
        mottle.dask.render(tiny, chunks=(32, 32)).compute()
        walls = [timed(lambda: mottle.dask.render(tiny, chunks=(2, 2)).compute()) for _ in range(args.runs)]
        w = statistics.median(walls)
        print(f"scheduling overhead: 256 tiny tiles in {w:.3f} s, {1e3 * w / 256:.2f} ms a tile (2 workers)")
    print("load average:", os.getloadavg())


if __name__ == "__main__":
    sys.exit(main())
