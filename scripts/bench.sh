#!/usr/bin/env bash
# make bench: prints figures; asserts nothing about time.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bin=$root/build/release/bin
tbin=$root/build/release/tests # benchmarks and test helpers
tmp=$root/build/release/bench
mkdir -p "$tmp"
echo "== core: fixed point vs Eigen double (one core, release build)"
"$tbin/bench_core"
echo
echo "== sins-replay end to end on a 10^6-row recording"
[ -s "$tmp/rec_1e6.csv" ] || "$tbin/bench_core" --write-rec "$tmp/rec_1e6.csv" 1000000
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

echo "== sins-calib --method noise on one hour at 1 kHz (3.6x10^6 rows, 8 sensors; target < 10 s)"
cat > "$tmp/noise_1h.json" <<'JSON'
{"format": "sins-scenario/1", "rate_hz": 1000, "seed": 16,
 "accel": {"all": {"noise_density": 120, "bias_instability": 40, "random_walk": 4}},
 "gyro": {"all": {"noise_density": 5, "bias_instability": 8, "random_walk": 30}},
 "segments": [{"type": "static", "face_up": "+z", "duration_s": 3600}]}
JSON
[ -s "$tmp/noise_1h.csv" ] || "$bin/sins-sim" "$tmp/noise_1h.json" -o "$tmp/noise_1h.csv"
best=""
TIMEFORMAT='%R %U'
for _ in 1 2 3; do
    read -r t u < <({ time "$bin/sins-calib" "$tmp/noise_1h.csv" --method noise -o "$tmp/noise_1h.cal.json" \
        > "$tmp/noise_1h.txt"; } 2>&1)
    if [ -z "$best" ] || [ "$(echo "$t < $best" | bc -l)" = 1 ]; then best=$t; best_u=$u; fi
done
printf 'sins-calib --method noise: %.2f s wall, %.2f s user for %s rows, %s cluster times (best of 3; target < 10 s)\n' \
    "$best" "$best_u" "$(grep -c -v -e '^#' -e '^t_us' "$tmp/noise_1h.csv")" \
    "$(sed -n 's/.* \([0-9]*\) cluster times.*/\1/p' "$tmp/noise_1h.txt")"
echo

echo "== MCU image: heap, flash, RAM, stack, instructions per sample (QEMU mps2-an386)"
cmake --preset cross >/dev/null && cmake --build --preset cross >/dev/null
"$root/scripts/mcu_budgets.sh" all "$root/build/cross" "$bin" || true
echo
echo "== sins-calib on a one-hour 1 kHz recording (300 static poses, lsq)"
[ -s "$tmp/calib_1h.csv" ] || { "$tbin/bench_calib_gen" "$tmp/calib_1h.scn.json" 3600 &&
    "$bin/sins-sim" "$tmp/calib_1h.scn.json" -o "$tmp/calib_1h.csv"; }
best=""
for _ in 1 2 3; do
    t0=$(date +%s.%N)
    "$bin/sins-calib" "$tmp/calib_1h.csv" -o "$tmp/calib_1h.json" >"$tmp/calib_1h.txt"
    t1=$(date +%s.%N)
    t=$(echo "$t1 - $t0" | bc -l)
    if [ -z "$best" ] || [ "$(echo "$t < $best" | bc -l)" = 1 ]; then best=$t; fi
done
printf 'sins-calib: %.2f s for %s rows (best of 3; target < 5 s)\n' "$best" \
    "$(grep -c -v -e '^#' -e '^t_us' "$tmp/calib_1h.csv")"
echo
echo "== cal_six_compute on a Cortex-M4F image under qemu (mps2-an386, -icount shift=0)"
m4=$root/tests/calib/m4
m4f=(-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -Os -ffp-contract=off -std=c11
     -I"$root/firmware/include" -nostartfiles --specs=nano.specs -T "$m4/m4.ld")
m4src=("$m4/m4_bench.c" "$root/firmware/src/cal_six.c" "$root/firmware/src/cal.c" "$root/firmware/src/dmath.c"
       "$root/firmware/src/scratch.c")
arm-none-eabi-gcc "${m4f[@]}" "${m4src[@]}" -lm -o "$tmp/m4_bench.elf"
arm-none-eabi-gcc "${m4f[@]}" -DM4_COUNT \
    -Wl,--wrap=__aeabi_dadd,--wrap=__aeabi_dsub,--wrap=__aeabi_dmul,--wrap=__aeabi_ddiv,--wrap=sqrt \
    "${m4src[@]}" -lm -o "$tmp/m4_count.elf"
m4run() {
    rm -f "$tmp/m4_semi.txt"
    timeout 60 qemu-system-arm -M mps2-an386 -nographic -icount shift=0 -kernel "$1" \
        -semihosting-config enable=on,target=native,chardev=semi \
        -chardev file,id=semi,path="$tmp/m4_semi.txt" </dev/null >/dev/null
    cat "$tmp/m4_semi.txt"
}
out=$(m4run "$tmp/m4_bench.elf")
ticks=$(printf '%s\n' "$out" | sed -n 's/^systicks=//p')
loop=$(printf '%s\n' "$out" | sed -n 's/^loop_200000_insn_systicks=//p')
insn=$(echo "$ticks * 200000 / $loop" | bc)
printf 'cal_six_compute: %s instructions (SysTick %s ticks; scale: 200000 instructions = %s ticks)\n' \
    "$insn" "$ticks" "$loop"
printf 'at 168 MHz: %.3f ms at 1 cycle/instruction, %.3f ms at 1.5, %.3f ms at 2 (target < 2 ms)\n' \
    "$(echo "$insn / 168000" | bc -l)" "$(echo "1.5 * $insn / 168000" | bc -l)" \
    "$(echo "2 * $insn / 168000" | bc -l)"
printf 'soft-double calls: %s\n' "$(m4run "$tmp/m4_count.elf" | grep -E '^(dadd|dsub|dmul|ddiv|sqrt)=' | tr '\n' ' ')"

echo
echo "== FDI Monte Carlo: detection, false alarms over 10^7 samples, isolation, reconfiguration (docs/fdi.md)"
"$tbin/bench_fdi" 10000000
echo
echo "== Drifting board (issue 11): false alarms and detection delays with and without the thermal model, calm,"
echo "   realistic (warm-up, manoeuvres, vibration, bias instability) and with chip B unsynchronised (docs/fdi.md)"
"$tbin/bench_drift" 300 4
echo
echo "== sins-linux: data-ready edge to CAN frame, in the VM (emulated)"
"$root/scripts/bench-linux.sh"
