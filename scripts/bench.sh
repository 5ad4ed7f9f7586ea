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
echo "== sins-sim: recording v1 writer on a 4x10^6-row scenario (8 sensors, noise, random walk, flight)"
cat > "$tmp/sim_4e6.json" <<'JSON'
{"format": "sins-scenario/1", "rate_hz": 1000, "board_radius_m": 0.02,
 "accel": {"all": {"noise_density": 120, "bias": 20, "bias_rw": 0.3}},
 "gyro": {"all": {"noise_density": 5, "bias": -5}},
 "segments": [{"type": "flight", "duration_s": 2000},
              {"type": "static", "face_up": "+x", "move_s": 1, "duration_s": 1999}]}
JSON
best=""
best_cpu=""
TIMEFORMAT='%R %U'
for _ in 1 2 3; do
    read -r t u < <({ time "$bin/sins-sim" "$tmp/sim_4e6.json" -o "$tmp/sim_4e6.csv"; } 2>&1)
    if [ -z "$best" ] || [ "$(echo "$t < $best" | bc -l)" = 1 ]; then best=$t; fi
    if [ -z "$best_cpu" ] || [ "$(echo "$u < $best_cpu" | bc -l)" = 1 ]; then best_cpu=$u; fi
done
printf 'sins-sim: %.2f M rows/s wall, %.2f M rows/s of user CPU (best of 3: %.3f s wall, %.3f s user for 4x10^6 rows; target >= 2 M rows/s)\n' \
    "$(echo "4 / $best" | bc -l)" "$(echo "4 / $best_cpu" | bc -l)" "$best" "$best_cpu"

echo "== MCU image: heap, flash, RAM, stack, instructions per sample (QEMU mps2-an386)"
cmake --preset cross >/dev/null && cmake --build --preset cross >/dev/null
"$root/scripts/mcu_budgets.sh" all "$root/build/cross" "$bin" || true
