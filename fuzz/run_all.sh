#!/usr/bin/env bash
# Run every fuzz target in turn, one at a time (the machine has 2 shared cores), for SECONDS each
# (default 600), on its corpus in fuzz/corpus/<target> seeded by make_seeds.py. Logs go to
# fuzz/logs/<target>.log; a crash, leak, timeout or OOM stops that target and leaves its input in
# fuzz/artifacts/<target>/. A target with a dictionary fuzz/<target>.dict gets it (-dict=).
#
#   bash fuzz/run_all.sh            # 10 minutes a target
#   bash fuzz/run_all.sh 20         # smoke run: 20 s a target
#   bash fuzz/run_all.sh 600 curves_csv envi_header   # chosen targets
set -uo pipefail
cd "$(dirname "$0")"
secs=${1:-600}
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    mapfile -t targets < <(RUSTC_BOOTSTRAP=1 cargo fuzz list)
fi
[ -d corpus ] || python3 make_seeds.py
mkdir -p logs
export RUSTC_BOOTSTRAP=1
cargo fuzz build -O >/dev/null 2>&1 || { echo "cargo fuzz build failed" >&2; exit 1; }
status=0
for t in "${targets[@]}"; do
    mkdir -p "corpus/$t"
    dict=()
    [ -f "$t.dict" ] && dict=(-dict="$t.dict")
    if cargo fuzz run -O "$t" "corpus/$t" -- -max_total_time="$secs" -rss_limit_mb=2048 \
        -timeout=1 -print_final_stats=1 "${dict[@]}" >"logs/$t.log" 2>&1; then
        result=ok
    else
        result=FAILED
        status=1
    fi
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "logs/$t.log" | grep -o '[0-9]*$')
    rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "logs/$t.log" | grep -o '[0-9]*$')
    printf '%-14s %-6s %12s execs %8s exec/s %6s corpus files\n' "$t" "$result" "${execs:-?}" \
        "${rate:-?}" "$(ls "corpus/$t" | wc -l)"
done
exit $status
