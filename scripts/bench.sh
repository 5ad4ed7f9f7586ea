#!/usr/bin/env bash
# make bench: prints figures; asserts nothing about time.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$root/build/release/bin
tmp=$root/build/release/bench
mkdir -p "$tmp"
echo "== core: fixed point vs Eigen double (one core, release build)"
"$bin/bench_core"
echo
echo "== sins-replay end to end on a 10^6-row recording"
[ -s "$tmp/rec_1e6.csv" ] || "$bin/bench_core" --write-rec "$tmp/rec_1e6.csv" 1000000
best=""
for _ in 1 2 3; do
    t0=$(date +%s.%N)
    "$bin/sins-replay" "$tmp/rec_1e6.csv" -o "$tmp/out_1e6.csv"
    t1=$(date +%s.%N)
    t=$(echo "$t1 - $t0" | bc -l)
    if [ -z "$best" ] || [ "$(echo "$t < $best" | bc -l)" = 1 ]; then best=$t; fi
done
printf 'sins-replay: %.2f M rows/s (best of 3: %.3f s for 10^6 rows; target >= 1 M rows/s)\n' \
    "$(echo "1 / $best" | bc -l)" "$best"
echo
echo "== sins-linux: data-ready edge to CAN frame, in the VM (emulated)"
"$root/scripts/bench-linux.sh"
