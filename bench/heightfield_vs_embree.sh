#!/bin/sh
# The heightfield tracing comparison of docs/render.md ("Heightfields traced on their grid"):
# mottle's grid walk and its BVH against Embree 3 on the same 2 M triangles and the same 4.19 M
# rays, nadir and 30° off nadir, one thread, closest hit, rays per CPU-second. The three run
# interleaved (Embree, grid, BVH for one view, then the next view), each figure the median of
# RUNS runs; the load average is printed before each view. Needs Embree 3 (Debian's
# libembree-dev) and about 300 MB in $DIR.
#
# Usage: sh bench/heightfield_vs_embree.sh [RUNS=3] [DIR=/dev/shm]
set -eu
RUNS=${1:-3}
DIR=${2:-/dev/shm}
cd "$(dirname "$0")/.."
cargo bench --bench trace --no-run
cc -O2 -o "$DIR/trace_embree" bench/embree/trace_embree.c -lembree3 -lpthread -lm
for view in nadir oblique; do
    MOTTLE_TRACE_VIEW=$view MOTTLE_TRACE_EXPORT="$DIR/terrain-$view.bin" cargo bench --bench trace
done
for view in nadir oblique; do
    echo "=== $view; $(uptime)"
    "$DIR/trace_embree" "$DIR/terrain-$view.bin" 1 "$RUNS"
    for mode in grid triangles; do
        MOTTLE_TRACE_VIEW=$view MOTTLE_TRACE_MODE=$mode MOTTLE_TRACE_THREADS=1 \
            MOTTLE_TRACE_RUNS=$RUNS MOTTLE_TRACE_SUMMARY=1 cargo bench --bench trace
    done
done
rm -f "$DIR/terrain-nadir.bin" "$DIR/terrain-oblique.bin" "$DIR/trace_embree"
