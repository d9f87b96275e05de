#!/usr/bin/env bash
# `mottle view` on a 2048² cube: makes the cube once (mottle select, random choice from the real
# earthlib bare-sand family: 2048 × 2048 × 180 bands float32 BIL, 3.0 GB, in /dev/shm), then runs
# bench/view_bench.py (needs numpy, spectral, rasterio: the CI venv has them).
#
#   bench/view_bench.sh [PYTHON] [DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
py="${1:-/tmp/mottle-ci-venv/bin/python}"
dir="${2:-/dev/shm/mottle-view-bench}"
cargo build --release --quiet
mkdir -p "$dir"
if [[ ! -f "$dir/reflectance.bil" ]]; then
    target/release/mottle select --family data/spectra/earthlib/bare_sand.csv --random \
        --size 2048x2048 --seed 1 -o "$dir/reflectance.bil" --index-map "$dir/curve-index.img" --quiet
fi
"$py" bench/view_bench.py target/release/mottle "$dir" 15
