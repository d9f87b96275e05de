#!/usr/bin/env bash
# ENVI interop check: mottle writes cubes and a spectral library, Spectral Python and GDAL
# (through rasterio) read them back and compare with the expected values.
#
#   tests/interop/run.sh [VENV]        (default VENV: /tmp/mottle-interop-venv)
#
# Creates the venv if it is missing and pip-installs numpy, spectral, rasterio and rio-cogeo into it
# (rasterio's wheels bundle GDAL, so no system GDAL is needed). Exits non-zero on any mismatch.
set -euo pipefail

venv="${1:-/tmp/mottle-interop-venv}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"

if [[ ! -x "$venv/bin/python" ]]; then
    echo "creating venv $venv" >&2
    python3 -m venv "$venv"
fi
# rio-cogeo: `rio cogeo validate` for check_geotiff.py.
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check numpy spectral rasterio rio-cogeo

out="$(mktemp -d "${TMPDIR:-/tmp}/mottle-interop.XXXXXX")"
trap 'rm -rf "$out"' EXIT

(cd "$root" && cargo run --quiet --release --example interop_fixtures -- "$out")
"$venv/bin/python" "$here/check_envi.py" "$out"
