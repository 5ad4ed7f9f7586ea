#!/usr/bin/env bash
# An output that names an existing device node or FIFO (`-o /dev/null`, a
# named pipe) is written in place: every tool's atomic writer (temporary
# renamed over the output) must not replace the node itself with a regular
# file. A private character device like /dev/null (root: mknod) and a FIFO
# stand in for the real /dev/null, so that a failure cannot break the machine.
#   test_device_outputs.sh BIN_DIR SRC_DIR
set -uo pipefail
bin=$1
src=$2
. "$(dirname "$0")/../lib/check.sh"
rec=$src/tests/data/demo_poses.csv

if mknod -m 666 "$tmp/null" c 1 3 2>/dev/null; then
    node="$tmp/null" kind=c
else
    echo "SKIP: mknod needs root: the FIFO case below stands in for it"
    node="" kind=""
fi
case_node() { # LABEL CMD... (the node is the output; it stays what it was)
    local label=$1
    shift
    "$@" > "$tmp/stdout" 2> "$tmp/err"
    local rc=$?
    if [ $rc -eq 0 ] && [ -"$kind" "$node" ] && ! ls "$node".tmp.* > /dev/null 2>&1; then
        ok "$label: exit 0, $node still a device, no temporary"
    else
        ko "$label: rc=$rc, $(ls -l "$node" 2>&1), $(head -c 300 "$tmp/err")"
    fi
}
if [ -n "$node" ]; then
    printf '{"format": "sins-scenario/1", "rate_hz": 100, "segments": [{"type": "static", "face_up": "+z", "duration_s": 2}]}\n' \
        > "$tmp/s.json"
    case_node "sins-replay -o DEVICE" "$bin/sins-replay" "$rec" -o "$node"
    case_node "sins-replay --can-out DEVICE --increments DEVICE" "$bin/sins-replay" "$rec" -o "$tmp/o.csv" \
        --can-out "$node" --increments "$node"
    case_node "sins-sim -o DEVICE --truth DEVICE --cal-out DEVICE" "$bin/sins-sim" "$tmp/s.json" -o "$node" \
        --truth "$node" --cal-out "$node"
    "$bin/sins-sim" "$tmp/s.json" -o "$tmp/s.csv" > /dev/null 2>&1
    case_node "sins-calib -o DEVICE" "$bin/sins-calib" "$src/tests/data/demo_poses.csv" -o "$node"
fi
# a FIFO, read by cat: written in place, the reader sees every row
mkfifo "$tmp/fifo"
cat "$tmp/fifo" > "$tmp/fifo.out" &
reader=$!
"$bin/sins-replay" "$rec" -o "$tmp/fifo" 2> "$tmp/err"
rc=$?
wait $reader
if [ $rc -eq 0 ] && [ -p "$tmp/fifo" ] && [ "$(wc -l < "$tmp/fifo.out")" -eq 2401 ]; then
    ok "sins-replay -o FIFO: exit 0, still a FIFO, 2401 lines through it"
else
    ko "sins-replay -o FIFO: rc=$rc, $(ls -l "$tmp/fifo"), $(wc -l < "$tmp/fifo.out") lines, $(head -c 300 "$tmp/err")"
fi
# a directory as the output: refused, exit 2, left as it was
mkdir "$tmp/dir"
"$bin/sins-replay" "$rec" -o "$tmp/dir" > /dev/null 2> "$tmp/err"
rc=$?
if [ $rc -eq 2 ] && [ -d "$tmp/dir" ] && [ -z "$(ls -A "$tmp/dir")" ] && grep -q "^$tmp/dir: " "$tmp/err"; then
    ok "sins-replay -o DIR: exit 2, $(head -c 160 "$tmp/err")"
else
    ko "sins-replay -o DIR: rc=$rc, $(head -c 300 "$tmp/err")"
fi
check_done
