#!/usr/bin/env bash
# What radiance and thermal emission add to the demo's trace-and-shade time: the demo scene
# rendered with its [radiometry] section and temperatures ("on") and without them ("off"),
# interleaved, N runs each; medians of report.json's trace_and_shade (wall) and
# trace_and_shade_cpu (worker CPU). Outputs go to /dev/shm. Run from the repository root after
# `cargo build --release`:   bench/radiance_overhead.sh [N=7]
set -euo pipefail
N=${1:-7}
BIN=${BIN:-target/release/mottle}
W=$(mktemp -d /dev/shm/radiance-overhead.XXXXXX)
trap 'rm -rf "$W"' EXIT
"$BIN" demo -o "$W/demo" --quiet
cp -r "$W/demo/scene" "$W/on"
cp -r "$W/demo/scene" "$W/off"
# "off": drop the [radiometry] section (up to the next blank line) and every temperature.
python3 - "$W/off/demo.toml" <<'PY'
import re, sys
p = sys.argv[1]
s = open(p).read()
s = re.sub(r"\n\[radiometry\][^\n]*\n(?:[^\n]+\n)*", "\n", s)
s = re.sub(r"\ntemperature = [^\n]*", "", s)
open(p, "w").write(s)
PY
uptime
for i in $(seq "$N"); do
  for v in on off; do
    rm -rf "$W/out-$v"
    "$BIN" render "$W/$v/demo.toml" -o "$W/out-$v" --quiet
    python3 -c "import json,sys; t=json.load(open(sys.argv[1]))['timings_s']; print(sys.argv[2], t['trace_and_shade'], t['trace_and_shade_cpu'])" "$W/out-$v/report.json" "$v" >> "$W/times"
  done
done
uptime
python3 - "$W/times" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
med = {v: [statistics.median(float(r[k]) for r in rows if r[0] == v) for k in (1, 2)] for v in ("on", "off")}
for v in ("on", "off"):
    print(f"{v:>3}: trace_and_shade {med[v][0]:.3f} s wall, {med[v][1]:.3f} s worker CPU (medians of {sum(r[0]==v for r in rows)})")
print(f"radiance + thermal add {100*(med['on'][0]/med['off'][0]-1):+.1f} % wall, {100*(med['on'][1]/med['off'][1]-1):+.1f} % CPU")
PY
