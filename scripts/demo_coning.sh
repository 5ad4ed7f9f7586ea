#!/usr/bin/env bash
# The demo's increments section (issue 14, docs/increments.md): the board's
# angle and velocity increments on a classic coning motion with sculling
# vibration against the exact solution, the per-sample composition and plain
# summing (sins-coning: the unchanged application over the simulation HAL),
# then the same recording through sins-replay --increments and --can-proto
# dronecan.
#   demo_coning.sh BIN_DIR OUT_DIR
set -euo pipefail
bin=$1
out=$2
echo "demo: coning at 17 Hz with 2 g sculling, 20 s at 1 kHz: increments against the exact solution" >&2
echo
echo "== Navigation increments (docs/increments.md) =="
"$bin/sins-coning" --seconds 20 --rec "$out/coning.csv"
"$bin/sins-replay" --increments "$out/coning.inc.csv" --can-proto dronecan --can-out "$out/coning.dronecan.log" \
    "$out/coning.csv" -o "$out/coning.out.csv"
echo "sins-replay --increments: $(($(wc -l < "$out/coning.inc.csv") - 1)) rows in coning.inc.csv;" \
     "--can-proto dronecan: $(wc -l < "$out/coning.dronecan.log") frames in coning.dronecan.log"
