#!/bin/sh
# Runs the given fuzz targets one after another, niced, one worker each,
# for FUZZ_SECONDS (default 600) each. Logs go to $FUZZ_LOGS (default
# /tmp/ballcover-fuzz-logs). Usage: fuzz/run.sh [target...]
set -u
cd "$(dirname "$0")"
export RUSTC_BOOTSTRAP=1
: "${CARGO_TARGET_DIR:=/work/target-fuzz}"; export CARGO_TARGET_DIR
secs=${FUZZ_SECONDS:-600}
logs=${FUZZ_LOGS:-/tmp/ballcover-fuzz-logs}
mkdir -p "$logs"
[ -d corpus ] || python3 seeds.py
targets=${*:-read_obj read_stl read_ply read_off validate delaunay cover label refine}
for t in $targets; do
    case $t in read_*) len=16384 ;; *) len=4096 ;; esac
    echo "== $t start $(date -u +%H:%M:%S)" >>"$logs/summary.txt"
    ( cd "$logs" && nice -n 19 cargo +stable fuzz run --fuzz-dir "$OLDPWD" "$t" -- \
        -max_total_time="$secs" -max_len="$len" -jobs=1 -workers=1 -print_final_stats=1 \
        >"$logs/$t.out" 2>&1 )
    mv "$logs/fuzz-0.log" "$logs/$t.log" 2>/dev/null
    echo "== $t end $(date -u +%H:%M:%S) corpus $(ls corpus/$t | wc -l) artifacts $(ls artifacts/$t 2>/dev/null | wc -l)" >>"$logs/summary.txt"
    grep -E "stat::number_of_executed_units|^#[0-9]+.*DONE" "$logs/$t.log" | tail -2 >>"$logs/summary.txt"
done
