#!/usr/bin/env bash
# make bench, Linux part: sins-linux's data-ready-to-frame latency in the
# tests/vm guest (QEMU TCG: emulated, not a real host's figure). Prints
# figures, asserts nothing.   scripts/bench-linux.sh [N] [HZ]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
n=${1:-100000}
hz=${2:-1000}
tests/vm/setup > /dev/null
SINS_VM_TIMEOUT=${SINS_VM_TIMEOUT:-600} tests/vm/run tests/linux/bench_vm.sh build/release/bin "$n" "$hz"
# The SPI path (issue 15): the FIFO reader on spidev, the chip model behind
# spi-sim; its figures beside the edge-per-row path's above.
SINS_VM_TIMEOUT=${SINS_VM_TIMEOUT:-600} tests/vm/run tests/linux/bench_vm_spi.sh build/release/bin "${SINS_BENCH_SPI_ROWS:-1000000}"
