#!/bin/sh
# The terrain target of docs/render.md ("A tilted orthographic camera"): mottle's whole trace
# and shade of the 2 M-triangle terrain (benches/render.rs's scene: the DEM with a material map
# and two texture maps over real spectra, 1024² pixels, 4 rays a pixel, here on one band and
# one thread), as report.json gives it (`trace_and_shade_cpu`), against Embree 3's closest hits
# alone on the same triangles and the same camera rays (bench/embree/trace_embree.c on the rays
# benches/trace.rs exports), nadir and 30° off nadir (the orthographic camera tilted, seen from
# the south, its grid on z = 30 m). The jobs run interleaved — Embree, then mottle, for one view,
# then the next — RUNS times; the script prints every run and the medians. Needs Embree 3
# (Debian's libembree-dev) and about 400 MB in $DIR.
#
# Usage: sh bench/terrain_render.sh [RUNS=5] [DIR=/dev/shm]
set -eu
RUNS=${1:-5}
DIR=${2:-/dev/shm}
cd "$(dirname "$0")/.."
cargo build --release -q
cargo bench --bench trace --no-run -q
cc -O2 -o "$DIR/trace_embree" bench/embree/trace_embree.c -lembree3 -lpthread -lm
MOTTLE_RENDER_BENCH_DIR="$DIR/terrain-render" MOTTLE_RENDER_BENCH_SCENE_ONLY=1 \
    cargo bench --bench render -q
MOTTLE_TRACE_VIEW=nadir MOTTLE_TRACE_EXPORT="$DIR/terrain-nadir.bin" cargo bench --bench trace -q
MOTTLE_TRACE_VIEW=tilted MOTTLE_TRACE_EXPORT="$DIR/terrain-tilted.bin" cargo bench --bench trace -q
LOG="$DIR/terrain-render.tsv"
: > "$LOG"
for run in $(seq "$RUNS"); do
    for view in nadir tilted; do
        case $view in
            nadir) set -- ;;
            tilted) set -- --set camera.zenith=30 --set camera.azimuth=180 --set camera.grid_height=30 ;;
        esac
        embree=$("$DIR/trace_embree" "$DIR/terrain-$view.bin" 1 1 | sed -n 's/^trace.*cpu \([0-9.]*\) s.*/\1/p')
        rm -rf "$DIR/terrain-render/out"
        target/release/mottle render "$DIR/terrain-render/scene.toml" -o "$DIR/terrain-render/out" \
            --quiet --threads 1 --set sensor.start=0.55 --set sensor.stop=0.555 "$@"
        mottle=$(python3 -c "import json,sys; t=json.load(open(sys.argv[1]))['timings_s']; print(t['trace_and_shade_cpu'], t['trace_and_shade'], t['bvh_build'], t['total'])" \
            "$DIR/terrain-render/out/report.json")
        echo "$run $view $embree $mottle" | tee -a "$LOG"
    done
done
echo "=== medians (Embree's closest-hit CPU; mottle's trace + shade CPU and wall, its build of the grids and the total; Embree / mottle); $(uptime)"
python3 - "$LOG" <<'EOF'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
for view in ("nadir", "tilted"):
    r = [x for x in rows if x[1] == view]
    e, m, w, b, total = (statistics.median(float(x[i]) for x in r) for i in (2, 3, 4, 5, 6))
    print(f"{view}: embree {e:.3f} s, mottle {m:.3f} s (wall {w:.3f} s; build {b:.3f} s, "
          f"total {total:.3f} s), embree/mottle {e / m:.2f}")
EOF
rm -rf "$DIR/terrain-render" "$DIR/terrain-nadir.bin" "$DIR/terrain-tilted.bin" "$DIR/trace_embree" "$LOG"
