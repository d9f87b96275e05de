#!/usr/bin/env bash
# `mottle expand` to CSV, to ENVI .sli and to DIRSIG .ems against numpy, interleaved in the same run:
#   20 curves × 2151 bands → 10 000 curves (first 20 of USGS splib07 mineral_feldspar.csv from the
#   shared data folder; without it, the first 20 of the repository's vegetation_marsh_canopy.csv,
#   1742 bands), each a whole process: read → compute → write → fsync.
# Peers (bench/expand_numpy.py): `multivariate_normal` + `savetxt` (CSV) and + `tofile` float32.
# Prints per job the median wall time, the peak RSS (GNU time's %M) and the ratio to numpy.
#
# usage: bench/run_expand_sli_bench.sh [RUNS]     (default 3)
#        JOBS="mottle_csv mottle_ems …" to run some jobs only; the jobs dd_csv and dd_ems copy
#        the bytes of mottle's CSV and .ems outputs with `dd` to the same medium (dd also pays
#        a read copy); floor_csv:MODE and floor_ems:MODE write the same number of ready bytes
#        with bench/write_floor.c (MODE: write:4M, write:64M, fwrite:4M, mmap:1, mmap:2 …, see
#        there): the floor under any writer of those bytes, with the same temporary-name-fsync-
#        rename as mottle
# env:   OUTDIR (default /dev/shm), PYTHON (default /tmp/venv-expand/bin/python, created if
#        missing), MOTTLE_SHARED_DATA (default ../shared/data)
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
unset OPENBLAS_CORETYPE OPENBLAS_L2_SIZE
cargo build --release -q
MOTTLE=target/release/mottle
WORK=$(mktemp -d "$OUTDIR/mottle-bench.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
if [ -f "$SHARED/spectra/usgs_splib07/mineral_feldspar.csv" ]; then
  cut -d, -f1-21 "$SHARED/spectra/usgs_splib07/mineral_feldspar.csv" > "$WORK/in.csv"
  echo "input: first 20 curves of mineral_feldspar.csv (2151 bands) → 10 000 curves"
else
  cut -d, -f1-21 data/spectra/usgs_splib07/vegetation_marsh_canopy.csv > "$WORK/in.csv"
  echo "note: shared data not found; input: first 20 marsh-canopy curves (1742 bands)"
fi
echo "outputs in $OUTDIR; $RUNS runs each, interleaved; load average: $(cut -d' ' -f1-3 /proc/loadavg)"

if [[ " ${JOBS:-} " == *" dd_"* || " ${JOBS:-} " == *" floor_"* ]]; then
  "$MOTTLE" expand "$WORK/in.csv" -o "$WORK/src.csv" --count 10000 -q
  "$MOTTLE" expand "$WORK/in.csv" -o "$WORK/src.ems" --count 10000 -q
  cc -O2 -pthread -o "$WORK/write_floor" bench/write_floor.c
fi
median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
declare -A T R
jobs=${JOBS:-"mottle_csv numpy_csv mottle_sli mottle_ems numpy_f32"}
for _ in $(seq "$RUNS"); do
  for j in $jobs; do
    case $j in
      mottle_csv) cmd=("$MOTTLE" expand "$WORK/in.csv" -o "$WORK/m.csv" --count 10000 -q) ;;
      mottle_sli) cmd=("$MOTTLE" expand "$WORK/in.csv" -o "$WORK/m.sli" --count 10000 -q) ;;
      mottle_ems) cmd=("$MOTTLE" expand "$WORK/in.csv" -o "$WORK/m.ems" --count 10000 -q) ;;
      numpy_csv) cmd=("$PYTHON" bench/expand_numpy.py "$WORK/in.csv" "$WORK/n.csv" --count 10000) ;;
      numpy_f32) cmd=("$PYTHON" bench/expand_numpy.py "$WORK/in.csv" "$WORK/n.f32" --count 10000) ;;
      dd_csv) cmd=(dd if="$WORK/src.csv" of="$WORK/d.csv" bs=4M conv=fsync status=none) ;;
      dd_ems) cmd=(dd if="$WORK/src.ems" of="$WORK/d.ems" bs=4M conv=fsync status=none) ;;
      floor_csv:*) cmd=("$WORK/write_floor" "$WORK/f.csv" "$(stat -c %s "$WORK/src.csv")" "${j#*:}") ;;
      floor_ems:*) cmd=("$WORK/write_floor" "$WORK/f.ems" "$(stat -c %s "$WORK/src.ems")" "${j#*:}") ;;
    esac
    # Every job writes a new file: the previous run's outputs are removed untimed, so no job
    # pays for freeing an old file's pages when its rename replaces it.
    rm -f "$WORK"/m.* "$WORK"/n.* "$WORK"/d.* "$WORK"/f.*
    t0=$(date +%s.%N)
    /usr/bin/time -f %M -o "$WORK/rss" "${cmd[@]}" > "$WORK/stdout"
    t1=$(date +%s.%N)
    if [[ $j == floor_* ]]; then
      # The floor's own clock: from creating the file to the rename, without making the bytes.
      T[$j]+="$(cut -d' ' -f2 "$WORK/stdout") "
    else
      T[$j]+="$(echo "$t1 - $t0" | bc -l) "
    fi
    R[$j]+="$(tail -1 "$WORK/rss") "
  done
done
for j in $jobs; do
  t=$(printf '%s\n' ${T[$j]} | median); r=$(printf '%s\n' ${R[$j]} | median)
  printf '%-20s median %6.3f s   peak %4d MB   runs: %s\n' "$j" "$t" "$((r / 1024))" "${T[$j]}"
  [[ $j == *:* ]] || declare "M_$j=$t"
done
ratio() { [[ -n "${!1:-}" && -n "${!2:-}" ]] && printf '%.2f' "$(echo "${!1} / ${!2}" | bc -l)" || printf -- '-'; }
echo "numpy/mottle: CSV $(ratio M_numpy_csv M_mottle_csv)x, SLI (vs tofile float32) $(ratio M_numpy_f32 M_mottle_sli)x, EMS (vs tofile float32) $(ratio M_numpy_f32 M_mottle_ems)x"
echo "time relative to CSV: SLI $(ratio M_mottle_sli M_mottle_csv), EMS $(ratio M_mottle_ems M_mottle_csv)"
echo "dd of the same bytes relative to mottle's CSV: CSV bytes $(ratio M_dd_csv M_mottle_csv), EMS bytes $(ratio M_dd_ems M_mottle_csv); mottle's .ems over dd of its bytes $(ratio M_mottle_ems M_dd_ems)"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
