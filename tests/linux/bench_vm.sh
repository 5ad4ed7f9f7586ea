#!/bin/bash
# Latency bench of sins-linux, run inside the tests/vm guest (emulated: QEMU
# TCG, no KVM): tests/vm/run tests/linux/bench_vm.sh BIN_DIR N HZ
# DRDY pulses at HZ until sins-linux has processed N samples, every sample
# publishing its frames (--decim 1). Latency per sample = CLOCK_MONOTONIC
# from the data-ready edge's kernel timestamp (taken by gpiolib in the
# interrupt handler) to the return of write() of the sample's first frame
# (ACCEL_XY) on the raw CAN socket, as sins-linux logs it (--latency-log).
set -euo pipefail
: "${SINS_VM:?run me through tests/vm/run}"
bin=$(cd "$1" && pwd)
n=$2
hz=$3
work=$(mktemp -d)
lat=$work/lat.txt
"$bin/sins-linux" --can "$SINS_CAN" --gpiochip "$SINS_GPIOCHIP" --drdy IMU_DRDY --fault IMU_FAULT \
    --recording "$SINS_REPO/tests/data/demo_poses.csv" --loop --decim 1 --samples "$n" \
    --latency-log "$lat" 2> "$work/err" &
lpid=$!
for ((i = 0; i < 200; i++)); do grep -q 'running on' "$work/err" && break; sleep 0.05; done
"$bin/../tests/drdy_pulse" "$SINS_GPIOSIM_DIR/sim_gpio0/pull" $((n * 3)) "$hz" > "$work/pulse" &
ppid=$!
t0=$SECONDS
wait "$lpid"
kill "$ppid" 2>/dev/null || true
wait "$ppid" 2>/dev/null || true
grep 'samples=' "$work/err" | sed 's/^sins-linux: //'
sort -n "$lat" | awk -v hz="$hz" -v secs=$((SECONDS - t0)) '
    { v[NR] = $1 }
    END {
        if (NR == 0) { print "bench: no samples"; exit 1 }
        med = v[int((NR + 1) / 2)]; p999 = v[int(NR * 0.999 + 0.999)]
        printf "sins-linux edge -> first frame on vcan0 (QEMU TCG, emulated, no KVM): %d samples, DRDY at %d Hz, %d s\n", NR, hz, secs
        printf "  median %.1f us, 99.9th percentile %.1f us, max %.1f us\n", med / 1000, p999 / 1000, v[NR] / 1000
    }'
