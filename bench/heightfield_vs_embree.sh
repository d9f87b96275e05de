#!/bin/sh
# The heightfield tracing comparison of docs/render.md ("Heightfields traced on their grid"):
# mottle's grid walk and its BVH (and, for the orthographic views, the parallel-ray grid of the
# camera's direction) against Embree 3 on the same 2 M triangles and the same 4.19 M rays: nadir,
# 30° off nadir by a pinhole (`oblique`) and by the orthographic camera tilted (`tilted`), one
# thread, closest hit, rays per CPU-second; then the BVH path of meshes the same way (a
# 1 M-triangle mesh, `MOTTLE_TRACE_SCENE=mesh`, seen by the pinhole). They run interleaved (Embree, then mottle's modes for
# one view, then the next view), each figure the median of RUNS runs; the load average is
# printed before each view. Needs Embree 3 (Debian's libembree-dev) and about 550 MB in $DIR.
#
# Usage: sh bench/heightfield_vs_embree.sh [RUNS=3] [DIR=/dev/shm]
set -eu
RUNS=${1:-3}
DIR=${2:-/dev/shm}
cd "$(dirname "$0")/.."
cargo bench --bench trace --no-run
cc -O2 -o "$DIR/trace_embree" bench/embree/trace_embree.c -lembree3 -lpthread -lm
for view in nadir oblique tilted; do
    MOTTLE_TRACE_VIEW=$view MOTTLE_TRACE_EXPORT="$DIR/terrain-$view.bin" cargo bench --bench trace
done
for view in nadir oblique tilted; do
    echo "=== $view; $(uptime)"
    "$DIR/trace_embree" "$DIR/terrain-$view.bin" 1 "$RUNS"
    modes="grid triangles"
    [ "$view" = oblique ] || modes="parallel $modes"
    for mode in $modes; do
        MOTTLE_TRACE_VIEW=$view MOTTLE_TRACE_MODE=$mode MOTTLE_TRACE_THREADS=1 \
            MOTTLE_TRACE_RUNS=$RUNS MOTTLE_TRACE_SUMMARY=1 cargo bench --bench trace
    done
done
MOTTLE_TRACE_SCENE=mesh MOTTLE_TRACE_EXPORT="$DIR/mesh.bin" cargo bench --bench trace
echo "=== mesh; $(uptime)"
"$DIR/trace_embree" "$DIR/mesh.bin" 1 "$RUNS"
MOTTLE_TRACE_SCENE=mesh MOTTLE_TRACE_MODE=triangles MOTTLE_TRACE_THREADS=1 \
    MOTTLE_TRACE_RUNS=$RUNS MOTTLE_TRACE_SUMMARY=1 cargo bench --bench trace
rm -f "$DIR/mesh.bin" "$DIR/terrain-nadir.bin" "$DIR/terrain-oblique.bin" "$DIR/terrain-tilted.bin" "$DIR/trace_embree"
