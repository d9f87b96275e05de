#!/usr/bin/env bash
# Peer benchmark of `mottle select`: a 2048×2048 8-bit texture (the real grass.png
# tiled 4×4) and a 100-curve × 224-band family (expanded from the real USGS brick spectra) to a
# float32 BIL cube of 3.76 GB, written under /dev/shm and deleted after each run, so the disk is
# not what is measured. Compared with:
#   numpy whole  — bench/select_numpy.py: the same selection, then the whole cube in memory with
#                  one fancy index (family[idx]) and tofile;
#   numpy rows   — the same, streamed 8 rows at a time (bounded memory);
#   dd           — a plain sequential write of the same size to the same place.
# mottle_rayon1 is mottle with RAYON_NUM_THREADS=1 (one gathering thread besides the writer).
# Each is run REPS times (default 3); the table gives the fastest wall time, its CPU time and the
# largest peak RSS (from /usr/bin/time). The cubes of mottle and numpy are compared by CRC
# (cksum) and size: they must be identical.
#
# Usage: bench/select_peers.sh            (PYTHON=/path/to/python with numpy + pillow, REPS=3,
#                                          WORK=/dev/shm/mottle-select-bench)
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
WORK=${WORK:-/dev/shm/mottle-select-bench}
REPS=${REPS:-3}
PY=${PYTHON:-/tmp/venv-select/bin/python}
MOTTLE=$ROOT/target/release/mottle

if ! "$PY" -c "import numpy, PIL" 2>/dev/null; then
    python3 -m venv /tmp/venv-select
    /tmp/venv-select/bin/pip install -q numpy pillow
    PY=/tmp/venv-select/bin/python
fi
(cd "$ROOT" && cargo build --release -q)
mkdir -p "$WORK"
trap 'rm -f "$WORK"/*.bil "$WORK"/*.hdr "$WORK"/dd.bin' EXIT

avail_kb=$(df -k --output=avail "$WORK" | tail -1)
if (( avail_kb < 8 * 1024 * 1024 )); then
    echo "need 8 GB free in $WORK (the cube, and numpy's copy in memory), have $((avail_kb / 1024)) MB" >&2
    exit 1
fi

TEX=$WORK/grass2048.png
FAM=$WORK/brick100x224.csv
[[ -f $TEX && -f $FAM ]] || "$PY" "$ROOT/bench/select_numpy.py" prepare \
    --texture "$ROOT/data/textures/grass.png" --tile 4 \
    --spectra "$ROOT/data/spectra/usgs_splib07/brick.csv" --bands 224 --curves 100 --seed 1 \
    --out-texture "$TEX" --out-family "$FAM"
BYTES=$((2048 * 2048 * 224 * 4))
LOAD0=$(cut -d' ' -f1-3 /proc/loadavg)

# run NAME OUTPUT CMD...: time CMD REPS times; keep the best wall time.
declare -A WALL CPU RSS SUM
run() {
    local name=$1 out=$2
    shift 2
    local best=999999 cpu=0 rss=0
    for ((i = 0; i < REPS; i++)); do
        /usr/bin/time -f "%e %U %S %M" -o "$WORK/time.txt" "$@" >/dev/null 2>"$WORK/err.txt" \
            || { cat "$WORK/err.txt" >&2; exit 1; }
        read -r e u s m <"$WORK/time.txt"
        if ((i == 0)); then SUM[$name]=$(cksum <"$out"); fi
        rm -f "$out"
        if (($(echo "$e < $best" | bc))); then best=$e; cpu=$(echo "$u + $s" | bc); fi
        ((m > rss)) && rss=$m
    done
    WALL[$name]=$best CPU[$name]=$cpu RSS[$name]=$rss
}

run mottle "$WORK/m.bil" "$MOTTLE" select -q --family "$FAM" --texture "$TEX" --bandpass 0.6:0.7 -o "$WORK/m.bil"
run mottle_rayon1 "$WORK/m.bil" env RAYON_NUM_THREADS=1 "$MOTTLE" select -q --family "$FAM" --texture "$TEX" --bandpass 0.6:0.7 -o "$WORK/m.bil"
run dd "$WORK/dd.bin" dd if=/dev/zero of="$WORK/dd.bin" bs=4M count=$((BYTES / 4194304)) conv=fsync
run numpy_rows "$WORK/n.bil" "$PY" "$ROOT/bench/select_numpy.py" select --mode rows --family "$FAM" --texture "$TEX" --bandpass 0.6:0.7 -o "$WORK/n.bil"
run numpy_whole "$WORK/n.bil" "$PY" "$ROOT/bench/select_numpy.py" select --mode whole --family "$FAM" --texture "$TEX" --bandpass 0.6:0.7 -o "$WORK/n.bil"

echo "select benchmark: 2048x2048 8-bit texture, 100 curves x 224 bands, float32 BIL, $BYTES bytes to $WORK"
echo "machine: $(nproc) cores, load average at the start: $LOAD0, at the end: $(cut -d' ' -f1-3 /proc/loadavg)"
printf '%-16s %10s %10s %12s %10s\n' run "wall (s)" "cpu (s)" "peak RSS MB" "GB/s"
for n in mottle mottle_rayon1 dd numpy_rows numpy_whole; do
    printf '%-16s %10s %10s %12d %10.2f\n' "$n" "${WALL[$n]}" "${CPU[$n]}" $((RSS[$n] / 1024)) \
        "$(echo "$BYTES / ${WALL[$n]} / 1000000000" | bc -l)"
done
SAME=NO
[[ ${SUM[mottle]} == "${SUM[numpy_whole]}" && ${SUM[mottle]} == "${SUM[numpy_rows]}" \
    && ${SUM[mottle]} == "${SUM[mottle_rayon1]}" ]] && SAME=yes
echo "cksum: mottle ${SUM[mottle]}, numpy ${SUM[numpy_whole]}"
printf 'numpy whole / mottle: %.2fx; numpy rows / mottle: %.2fx; mottle / dd: %.2fx; ' \
    "$(echo "${WALL[numpy_whole]} / ${WALL[mottle]}" | bc -l)" \
    "$(echo "${WALL[numpy_rows]} / ${WALL[mottle]}" | bc -l)" \
    "$(echo "${WALL[mottle]} / ${WALL[dd]}" | bc -l)"
echo \
     "cubes identical (mottle 1 and 2 threads, numpy whole and rows): $SAME"
