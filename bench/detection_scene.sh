#!/usr/bin/env bash
# A detection-style scene (the kind that needs many rays per pixel for its sub-pixel truth),
# rendered at 16, 64 and 256 rays per pixel by one or more mottle binaries, interleaved:
#   400 × 400 px nadir orthographic camera of 0.5 m over a 200 m × 200 m heightfield (the
#   repository's 129 × 129 demo DEM, 0–10 m of relief), a material map (the Bahamas classes)
#   with grass and gravel texture maps, a sun, 199 bands 0.42–2.40 µm, and 20 square paint
#   panels of 0.5–3 m on 1.5 m stands (above the relief), half on the pixel grid and half off.
# Prints per binary and ray count the median of report.json's trace_and_shade, its worker CPU
# time and the total wall time. Outputs go to OUTDIR (default /dev/shm).
#
# usage: bench/detection_scene.sh [RUNS] [MOTTLE ...]   (default 3 runs, target/release/mottle)
#        RAYS="16 64 256" to choose the ray counts
#        SCENE_TO=FILE writes the scene file there and exits (bench/traversal_counts.sh uses it)
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-3}
shift || true
BINS=("$@")
[ ${#BINS[@]} -gt 0 ] || BINS=(target/release/mottle)
RAYS=${RAYS:-"16 64 256"}
OUTDIR=${OUTDIR:-/dev/shm}
WORK=$(mktemp -d "$OUTDIR/mottle-detection.XXXXXX")
trap '[ -n "${KEEP:-}" ] || rm -rf "$WORK"' EXIT
DATA="$PWD/data"
{
  cat <<TOML
[sensor]
start = 0.42
stop = 2.40
step = 0.01
fwhm = 0.012

[camera]
kind = "orthographic"
centre = [100.0, 100.0]
gsd = 0.5
width = 400
height = 400

[render]
rays_per_pixel = 16
seed = 7

[illumination]
sun_zenith = 35.0
sun_azimuth = 150.0

[[material]]
name = "ground"
curves = "$DATA/spectra/earthlib/bare_soil_santa_barbara.csv"
maps = ["landcover"]

[[material]]
name = "water"
curves = "$DATA/dirsig/muddy_water.ems"

[[material]]
name = "vegetation"
curves = "$DATA/spectra/usgs_splib07/vegetation_marsh_canopy.csv"
maps = ["grass"]

[[material]]
name = "bare"
curves = "$DATA/spectra/earthlib/bare_sand.csv"
maps = ["gravel"]

[[material]]
name = "built"
curves = "$DATA/spectra/earthlib/built_sidewalk.csv"

[[material]]
name = "paint"
curves = "$DATA/spectra/earthlib/built_tile_roof.csv"

[[map]]
name = "landcover"
type = "material"
image = "$DATA/maps/bahamas_classes.png"
projector = { type = "drape", insert = [0.0, 200.0], gsd = 0.78125 }
lut = [
  { dc = 0, material = "water" },
  { dc = 85, material = "vegetation" },
  { dc = 170, material = "bare" },
  { dc = 255, material = "built" },
]

[[map]]
name = "grass"
type = "texture"
projector = { type = "drape", insert = [0.0, 200.0], gsd = 0.125, extend = "mirror" }
bands = [{ image = "$DATA/textures/grass.png", bandpass = ["420nm", "700nm"] }]

[[map]]
name = "gravel"
type = "texture"
projector = { type = "drape", insert = [0.0, 200.0], gsd = 0.125, extend = "mirror" }
bands = [{ image = "$DATA/textures/gravel.png", bandpass = ["420nm", "700nm"] }]

[[object]]
kind = "heightfield"
name = "ground"
dem = "$DATA/maps/demo_dem.png"
cell_size = 1.5625
height_scale = 0.00015
material = "ground"
TOML
  for k in $(seq 0 19); do
    size=$(echo "0.5 + 2.5 * $k / 19" | bc -l)
    x=$(echo "20 + 40 * $((k % 5)) + $((k % 2)) * 0.3" | bc -l)
    y=$(echo "25 + 40 * $((k / 5)) + $((k % 2)) * 0.6" | bc -l)
    printf '\n[[object]]\nkind = "plane"\nname = "panel%02d"\nmaterial = "paint"\nsize = [%.4f, %.4f]\ntranslate = [%.4f, %.4f, 11.5]\n' \
      "$((k + 1))" "$size" "$size" "$x" "$y"
  done
} > "$WORK/detection.toml"
if [ -n "${SCENE_TO:-}" ]; then cp "$WORK/detection.toml" "$SCENE_TO"; exit 0; fi
echo "scene: $WORK/detection.toml; $RUNS runs, interleaved; load average: $(cut -d' ' -f1-3 /proc/loadavg)"
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
declare -A TS CPU TOT
for _ in $(seq "$RUNS"); do
  for rays in $RAYS; do
    for i in "${!BINS[@]}"; do
      rm -rf "$WORK/out"
      "${BINS[$i]}" render "$WORK/detection.toml" -o "$WORK/out" --quiet --set "render.rays_per_pixel=$rays"
      read -r ts cpu tot < <(python3 -c "import json,sys; t=json.load(open(sys.argv[1]))['timings_s']; print(t['trace_and_shade'], t.get('trace_and_shade_cpu', 0), t['total'])" "$WORK/out/report.json")
      TS[$i,$rays]+="$ts "; CPU[$i,$rays]+="$cpu "; TOT[$i,$rays]+="$tot "
    done
  done
done
for rays in $RAYS; do
  for i in "${!BINS[@]}"; do
    printf '%4s rays/px  %-40s trace+shade %6.2f s  (worker CPU %6.2f s)  total %6.2f s\n' "$rays" "${BINS[$i]}" \
      "$(printf '%s\n' ${TS[$i,$rays]} | median)" "$(printf '%s\n' ${CPU[$i,$rays]} | median)" "$(printf '%s\n' ${TOT[$i,$rays]} | median)"
  done
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
