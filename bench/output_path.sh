#!/usr/bin/env bash
# The render's output path against the medium: the demo scene (`mottle demo`) rendered at 512²
# and at 2048² (4 rays/px, sun, 199 bands: reflectance, shaded and radiance cubes of float32 and
# the label and truth images; 10.2 GB at 2048²) to /dev/shm, each run followed by a `dd` of the
# same number of bytes to the same place, and, for the noise, the demo with
# `[sensor] noise = { nedl = 0.01 }` (its sensed cubes and their ideal twins). Every run's
# outputs are deleted before the next, so /dev/shm needs one render's bytes free.
#
# Reported per case (medians of REPS runs, interleaved render / dd / render / dd …): the
# report's trace-and-shade wall and worker CPU time, its write time (the time the render spent
# in the products after shading: encoding and writing, and the final files), the total wall
# time and peak RSS (`/usr/bin/time -v`), the bytes, the dd time and total / dd; with `uptime`
# before and after. BASE=/path/to/an/older/mottle runs that binary too, interleaved, for a
# before / after comparison on the same load.
#
# The medium's own state matters: on a virtual machine that hands freed memory back to its host
# (free page reporting), a page of /dev/shm costs several times more the first time after its
# memory went back than when it was freed a moment ago (a `dd` of 10 GB: 6 s right after
# another, 11 s after 3 s idle, 21–27 s after 10–30 s). So each timed job (render or dd) is
# preceded, untimed, by writing and deleting a file of the job's size (WARM=0 leaves that out):
# both start from the same state.
#
# Usage: bench/output_path.sh     (REPS=3, WORK=/dev/shm/mottle-output-bench, SIZES="512 2048",
#                                  KEEP_LOG=FILE keeps the runs' table,
#                                  BASE=, NOISE=1, WARM=1)
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
WORK=${WORK:-/dev/shm/mottle-output-bench}
REPS=${REPS:-3}
SIZES=${SIZES:-512 2048}
NOISE=${NOISE:-1}
WARM=${WARM:-1}
MOTTLE=$ROOT/target/release/mottle
(cd "$ROOT" && cargo build --release -q)
rm -rf "$WORK"
mkdir -p "$WORK"
trap '[ -z "${KEEP_LOG:-}" ] || cp "$LOG" "$KEEP_LOG"; rm -rf "$WORK"' EXIT
"$MOTTLE" demo -o "$WORK/demo" --quiet
SCENE=$WORK/demo/scene/demo.toml
LOG=$WORK/runs.tsv
: > "$LOG"

binaries="new=$MOTTLE"
if [[ -n "${BASE:-}" ]]; then binaries="base=$BASE $binaries"; fi

# warm BYTES: write and delete a file of BYTES bytes in $WORK (untimed; see above).
warm() {
    if [[ "$WARM" == 1 ]]; then
        dd if=/dev/zero of="$WORK/warm.bin" bs=8M count=$(( ($1 + 8388607) / 8388608 )) status=none
        rm -f "$WORK/warm.bin"
    fi
}

# The bytes of a render of each size, from its previous run (before the first: 2450 a pixel,
# about what the demo's products take).
declare -A BYTES

# run NAME BINARY CASE SIZE ARGS…: one render, its figures appended to $LOG, then a dd of its
# bytes (figures appended too); everything deleted.
run() {
    local name=$1 bin=$2 case=$3 size=$4
    shift 4
    local out=$WORK/out
    rm -rf "$out"
    warm "${BYTES[$case-$size]:-$(( size * size * 2450 ))}"
    /usr/bin/time -v "$bin" render "$SCENE" -o "$out" --quiet --force \
        --set camera.width="$size" --set camera.height="$size" "$@" 2> "$WORK/time.txt"
    local bytes rss
    bytes=$(du -sb "$out" | cut -f1)
    BYTES[$case-$size]=$bytes
    rss=$(awk -F': ' '/Maximum resident/ {print $2}' "$WORK/time.txt")
    python3 - "$out/report.json" "$name" "$case" "$size" "$bytes" "$rss" >> "$LOG" <<'EOF'
import json, sys
r = json.load(open(sys.argv[1]))["timings_s"]
print("\t".join(sys.argv[2:5] + ["render", sys.argv[5], sys.argv[6],
      f"{r['trace_and_shade']:.3f}", f"{r['trace_and_shade_cpu']:.3f}",
      f"{r['write']:.3f}", f"{r['total']:.3f}"]))
EOF
    rm -rf "$out"
    warm "$bytes"
    local start end
    start=$(date +%s.%N)
    dd if=/dev/zero of="$WORK/dd.bin" bs=8M count=$(( (bytes + 8388607) / 8388608 )) status=none
    end=$(date +%s.%N)
    rm -f "$WORK/dd.bin"
    printf '%s\t%s\t%s\tdd\t%s\t\t\t\t\t%s\n' "$name" "$case" "$size" "$bytes" \
        "$(echo "$end - $start" | bc)" >> "$LOG"
}

echo "before: $(uptime)"
for rep in $(seq "$REPS"); do
    for size in $SIZES; do
        for b in $binaries; do run "${b%%=*}" "${b#*=}" plain "$size"; done
    done
    if [[ "$NOISE" == 1 ]]; then
        for b in $binaries; do
            run "${b%%=*}" "${b#*=}" plain-512 512 --products reflectance,shaded
            run "${b%%=*}" "${b#*=}" noise-512 512 --products reflectance,shaded \
                --set 'sensor.noise={ nedl = 0.01 }'
        done
    fi
done
echo "after: $(uptime)"

python3 - "$LOG" <<'EOF'
import statistics as st, sys, collections
rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1])]
groups = collections.defaultdict(lambda: collections.defaultdict(list))
for r in rows:
    key = (r[0], r[1], r[2])
    if r[3] == "render":
        g = groups[key]
        g["bytes"].append(int(r[4])); g["rss"].append(int(r[5]) / 1024)
        for i, k in enumerate(["shade", "shade_cpu", "write", "total"]):
            g[k].append(float(r[6 + i]))
    else:
        groups[key]["dd"].append(float(r[-1]))
print(f"{'binary':6} {'case':10} {'size':>5} {'GB':>6} {'shade s':>8} {'cpu s':>7} "
      f"{'write s':>8} {'total s':>8} {'dd s':>6} {'tot/dd':>6} {'RSS MB':>7}  (medians of {len(next(iter(groups.values()))['total'])})")
for (b, case, size), g in sorted(groups.items(), key=lambda kv: (kv[0][1], int(kv[0][2]), kv[0][0])):
    m = {k: st.median(v) for k, v in g.items()}
    print(f"{b:6} {case:10} {size:>5} {m['bytes']/1e9:6.2f} {m['shade']:8.2f} {m['shade_cpu']:7.2f} "
          f"{m['write']:8.2f} {m['total']:8.2f} {m['dd']:6.2f} {m['total']/m['dd']:6.2f} {m['rss']:7.0f}")
EOF
