#!/usr/bin/env bash
# End-to-end comparison of `mottle expand` with the numpy baseline (bench/expand_numpy.py).
#
# Two jobs, each read → compute → write CSV (7 decimals) → fsync, timed as whole processes:
#   rank-deficient: 20 curves × 2151 bands → 10 000 curves (first 20 of USGS splib07
#                   mineral_feldspar.csv from the shared data folder; without it, the first 20
#                   of the repository's vegetation_marsh_canopy.csv, 1742 bands);
#   full-rank:      500 curves × 224 bands → 10 000 curves (bench/expand_fullrank_input.py).
#
# usage: bench/run_expand_bench.sh [RUNS]        (default 3; prints medians and ratios)
# env:   OUTDIR   where inputs and outputs go (default /dev/shm: tmpfs, so the disk is not timed;
#                 give a folder on disk to include it)
#        PYTHON   a python with numpy (default /tmp/venv-expand/bin/python; created if missing)
#        MOTTLE_SHARED_DATA  the shared data folder (default ../shared/data next to the repository)
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-3}
OUTDIR=${OUTDIR:-/dev/shm}
SHARED=${MOTTLE_SHARED_DATA:-../shared/data}
PYTHON=${PYTHON:-/tmp/venv-expand/bin/python}
if [ ! -x "$PYTHON" ]; then
  python3 -m venv /tmp/venv-expand && /tmp/venv-expand/bin/pip install -q numpy
  PYTHON=/tmp/venv-expand/bin/python
fi
# numpy's OpenBLAS must not be held back by settings meant for other jobs.
unset OPENBLAS_CORETYPE OPENBLAS_L2_SIZE
cargo build --release -q
MOTTLE=target/release/mottle
WORK=$(mktemp -d "$OUTDIR/mottle-bench.XXXXXX")
trap 'rm -rf "$WORK"' EXIT

if [ -f "$SHARED/spectra/usgs_splib07/mineral_feldspar.csv" ]; then
  cut -d, -f1-21 "$SHARED/spectra/usgs_splib07/mineral_feldspar.csv" > "$WORK/rank_deficient.csv"
  echo "rank-deficient input: first 20 curves of mineral_feldspar.csv (2151 bands)"
else
  cut -d, -f1-21 data/spectra/usgs_splib07/vegetation_marsh_canopy.csv > "$WORK/rank_deficient.csv"
  echo "note: shared data not found; rank-deficient input: first 20 marsh-canopy curves (1742 bands)"
fi
"$PYTHON" bench/expand_fullrank_input.py data/spectra/usgs_splib07/vegetation_marsh_canopy.csv \
  "$WORK/full_rank.csv"
echo "full-rank input: 500 curves x 224 bands (bench/expand_fullrank_input.py)"
echo "outputs in $OUTDIR; $RUNS runs each; load average: $(cut -d' ' -f1-3 /proc/loadavg)"

median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
time_cmd() { # prints wall seconds of one run of "$@"
  local t0 t1; t0=$(date +%s.%N); "$@" > /dev/null; t1=$(date +%s.%N)
  echo "$t1 - $t0" | bc -l
}
for job in rank_deficient full_rank; do
  m=(); n=()
  for _ in $(seq "$RUNS"); do
    m+=("$(time_cmd "$MOTTLE" expand "$WORK/$job.csv" -o "$WORK/m_$job.csv" --count 10000 -q)")
    n+=("$(time_cmd "$PYTHON" bench/expand_numpy.py "$WORK/$job.csv" "$WORK/n_$job.csv" --count 10000)")
  done
  tm=$(printf '%s\n' "${m[@]}" | median); tn=$(printf '%s\n' "${n[@]}" | median)
  printf '%-15s mottle %6.2f s (%s MB)   numpy %6.2f s (%s MB)   numpy/mottle %5.1fx   runs: mottle %s | numpy %s\n' \
    "$job" "$tm" "$(( $(stat -c %s "$WORK/m_$job.csv") / 1000000 ))" "$tn" \
    "$(( $(stat -c %s "$WORK/n_$job.csv") / 1000000 ))" "$(echo "$tn / $tm" | bc -l)" "${m[*]}" "${n[*]}"
done
