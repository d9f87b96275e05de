#!/usr/bin/env bash
# Instruction and branch-mispredict counts of the tracer, under valgrind's cachegrind: exact and
# repeatable where this machine's wall-clock times of the same binary vary by ±25 % between
# processes. For each mottle binary given, renders a 100 × 40 px window of the detection-style
# scene (bench/detection_scene.sh) at 64 rays/px on one thread with every product (so the sun's
# shadow rays are traced), and prints the whole run's instructions and mispredicted branches and
# those of the tracer's closest-hit and shadow-ray (any-hit) functions, one by one or in packets
# (with the packets' set-up, shared by both, apart), their inlined traversal
# included. Rays traced on parallel-ray grids (an orthographic camera's, shadow rays) are walked
# inside the loops that collect their results, so they count in the whole run only. Needs
# valgrind; about 10 s a binary.
#
# usage: bench/traversal_counts.sh MOTTLE [MOTTLE ...]   (default target/release/mottle)
set -euo pipefail
cd "$(dirname "$0")/.."
BINS=("$@")
[ ${#BINS[@]} -gt 0 ] || BINS=(target/release/mottle)
OUTDIR=${OUTDIR:-/dev/shm}
WORK=$(mktemp -d "$OUTDIR/mottle-counts.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
SCENE_TO="$WORK/detection.toml" bash bench/detection_scene.sh
printf '%-40s %12s %12s   %-28s %-28s %-28s\n' binary instructions mispredicts \
  "closest hits (instr / misp)" "shadow rays (instr / misp)" "packet set-up (instr / misp)"
for bin in "${BINS[@]}"; do
  rm -rf "$WORK/out"
  valgrind --tool=cachegrind --cache-sim=no --branch-sim=yes \
    --cachegrind-out-file="$WORK/cg.out" --log-file="$WORK/cg.log" \
    "$bin" render "$WORK/detection.toml" -o "$WORK/out" --quiet --threads 1 \
    --window 150,150,100,40 --set render.rays_per_pixel=64
  # cg_annotate lists (counts, file:function) per source file; sum each function over its files.
  cg_annotate --show=Ir,Bcm --threshold=0 "$WORK/cg.out" | python3 -c '
import re, sys
total = (0, 0)
# Single rays and packets (Tracer::closest_hits, the occlusion packets).
names = {"closest": ["Tracer::closest_hit", "Tracer::closest_hits"],
         "occluded": ["Tracer::occluded", "Tracer::occluded_where", "Tracer::occluded_each",
                      "Tracer::occluded_each_where", "Tracer::occluded_packets"],
         "packets": ["Packet::new", "Packet::fill"]}
per = {key: [0, 0] for key in names}
for line in sys.stdin:
    m = re.match(r"\s*([\d,]+) \(\s*[\d.]+%\)\s+([\d,]+|\.)(?: \(\s*[\d.]+%\))?\s+(\S.*)$", line)
    if not m:
        continue
    ir, bcm = int(m[1].replace(",", "")), int(m[2].replace(",", "").replace(".", "0"))
    where = m[3]
    if where.startswith("PROGRAM TOTALS"):
        total = (ir, bcm)
    for key, sums in per.items():
        if any(where.endswith(f) or f + "::{{closure}}" in where for f in names[key]):
            sums[0] += ir
            sums[1] += bcm
(ci, cm), (oi, om), (pi, pm) = per.values()
print(f"{sys.argv[1]:<40} {total[0] / 1e6:10.0f} M {total[1] / 1e6:10.2f} M   "
      f"{ci / 1e6:8.0f} M / {cm / 1e6:6.2f} M          {oi / 1e6:8.0f} M / {om / 1e6:6.2f} M"
      f"          {pi / 1e6:8.0f} M / {pm / 1e6:6.2f} M")
' "$bin"
done
