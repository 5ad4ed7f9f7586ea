#!/bin/bash
# Latency bench of sins-linux on the SPI path (the FIFO reader), inside the
# tests/vm guest (emulated: QEMU TCG, no KVM):
#   tests/vm/run tests/linux/bench_vm_spi.sh BIN_DIR [ROWS]
# The flight scenario (its first ROWS rows; default all, 2197) through tests/vm/spi-replay
# with every sample publishing its frames (--decim 1). Latency per sample =
# CLOCK_MONOTONIC from the data-ready edge's kernel timestamp of the
# wake-up that read the sample from the FIFO to the return of write() of
# its first frame (--latency-log): every sample of one FIFO read counts
# from that read's edge, so a backlog shows as latency. Prints figures,
# asserts nothing; the edge-per-row path of today is bench_vm.sh.
set -euo pipefail
: "${SINS_VM:?run me through tests/vm/run}"
bin=$(cd "$1" && pwd)
rows=${2:-1000000}
work=$(mktemp -d)
scen=$SINS_REPO/tests/linux/data/spi_flight.scenario.json
"$bin/sins-sim" "$scen" -o "$work/sim.csv" --cal-out "$work/cal.json" > /dev/null
hdr=$(grep -c '^#' "$work/sim.csv")
head -n $((hdr + 1 + rows)) "$work/sim.csv" > "$work/rec.csv"
n=$(($(grep -vc '^#' "$work/rec.csv") - 1))
mkdir -p "$work/w"
t0=$SECONDS
SINS_SPI_WORK=$work/w SINS_SPI_LINUX_ARGS="--decim 1 --latency-log $work/lat.txt" \
    "$SINS_VM_TOOLS/spi-replay" "$work/rec.csv" "$work/cal.json" "$work/out.log" 2> "$work/err" || {
    tail -5 "$work/err"
    exit 1
}
grep -E 'samples=|spi:' "$work/w/linux.err" | sed 's/^sins-linux: //'
sort -n "$work/lat.txt" | awk -v secs=$((SECONDS - t0)) -v rows="$n" '
    { v[NR] = $1 }
    END {
        if (NR == 0) { print "bench: no samples"; exit 1 }
        med = v[int((NR + 1) / 2)]; p999 = v[int(NR * 0.999 + 0.999)]
        printf "sins-linux --spi, FIFO read -> first frame on vcan0 (QEMU TCG, emulated, spidev on spi-sim and the Python chip model): %d samples of %d rows, %d s\n", NR, rows, secs
        printf "  median %.1f us, 99.9th percentile %.1f us, max %.1f us\n", med / 1000, p999 / 1000, v[NR] / 1000
    }'
rm -rf "$work"
