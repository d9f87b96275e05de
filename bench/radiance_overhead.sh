#!/usr/bin/env bash
# What radiance, thermal emission and the sensor noise add to the demo's trace-and-shade time:
# the demo scene rendered with its [radiometry] section and temperatures ("on"), without them
# ("off"), and "on" with noise (`[sensor] noise = { nedl = 0.05 }`, "noise"), interleaved, N
# runs each; medians of report.json's trace_and_shade (wall), trace_and_shade_cpu (worker CPU)
# and sensor_cpu (the workers' CPU in the sensor stage: the noise, which runs with the products
# after each strip's shading, so trace_and_shade_cpu excludes it). The noise goes on every cube
# that takes the sensor — the demo's reflectance, shaded and radiance, the same work on each —
# so the radiance cube's noise is sensor_cpu / 3. Writing the noise-free `-ideal` cubes is
# write time, not counted. Outputs go to /dev/shm. Run from the repository root after
# `cargo build --release`:   bench/radiance_overhead.sh [N=7]
set -euo pipefail
N=${1:-7}
BIN=${BIN:-target/release/mottle}
W=$(mktemp -d /dev/shm/radiance-overhead.XXXXXX)
trap 'rm -rf "$W"' EXIT
"$BIN" demo -o "$W/demo" --quiet
cp -r "$W/demo/scene" "$W/on"
cp -r "$W/demo/scene" "$W/off"
cp -r "$W/demo/scene" "$W/noise"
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
  for v in on off noise; do
    rm -rf "$W/out-$v"
    set_noise=()
    [ "$v" = noise ] && set_noise=(--set 'sensor.noise={ nedl = 0.05 }')
    "$BIN" render "$W/$v/demo.toml" -o "$W/out-$v" --quiet "${set_noise[@]}"
    python3 -c "import json,sys; r=json.load(open(sys.argv[1])); t=r['timings_s']; p=r['pixels']; print(sys.argv[2], t['trace_and_shade'], t['trace_and_shade_cpu'], t.get('sensor_cpu', 0), (p['full']+p['partial'])*r['bands'])" "$W/out-$v/report.json" "$v" >> "$W/times"
  done
done
uptime
python3 - "$W/times" <<'PY'
import statistics, sys
rows = [l.split() for l in open(sys.argv[1])]
variants = ("on", "off", "noise")
med = {v: [statistics.median(float(r[k]) for r in rows if r[0] == v) for k in (1, 2, 3)] for v in variants}
for v in variants:
    print(f"{v:>5}: trace_and_shade {med[v][0]:.3f} s wall, {med[v][1]:.3f} s worker CPU, sensor_cpu {med[v][2]:.3f} s (medians of {sum(r[0]==v for r in rows)})")
print(f"radiance + thermal add {100*(med['on'][0]/med['off'][0]-1):+.1f} % wall, {100*(med['on'][1]/med['off'][1]-1):+.1f} % CPU")
# Per run: trace + shade + the radiance cube's noise (a third of sensor_cpu), then the median.
noisy = statistics.median(float(r[2]) + float(r[3]) / 3 for r in rows if r[0] == "noise")
values = max(float(r[4]) for r in rows if r[0] == "noise")  # pixels with data × bands
per_value = med["noise"][2] / 3 / values * 1e9 if values else float("nan")
print(f"noise on the radiance cube: {med['noise'][2] / 3:.3f} s worker CPU ({per_value:.2f} ns a value)")
print(f"radiance + thermal + noise: {noisy:.3f} s worker CPU against {med['off'][1]:.3f} s off, {100*(noisy/med['off'][1]-1):+.1f} %")
PY
