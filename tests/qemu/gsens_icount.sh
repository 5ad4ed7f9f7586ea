#!/usr/bin/env bash
# Issue 23's cost target: the gyro g-sensitivity compensation costs at most
# 40 instructions per sample on the emulated Cortex-M4. Measured as the
# difference of mcu_icount.py's sample-path count (without the CAN step)
# between demo_poses' calibration with a gyro.gsens and the same without,
# on the first 200 samples of demo_poses.csv. Prints the figure, then
# 'XPASS: ...' when the target is met or 'XFAIL: ...' when it is not (the
# ctest is sins_expected_failure); exit 1 on any other failure.
#   gsens_icount.sh TESTS_BIN CROSS_BIN SRC_ROOT (TESTS_BIN: sins-cal2txt)
set -uo pipefail
hb=$1
xb=$2
root=$3
target=40
qe=$xb/sins-qemu.elf
[ -f "$qe" ] || { echo "FAIL $qe missing (make cross)"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
{ grep -E '^(#|t_us)' "$root/tests/data/demo_poses.csv"
  grep -vE '^(#|t_us)' "$root/tests/data/demo_poses.csv" | head -200; } > "$tmp/rec.csv"
/usr/bin/python3 - "$root/tests/data/demo_poses.cal.json" "$tmp/gs.cal.json" <<'PY' || exit 1
import json, sys
d = json.load(open(sys.argv[1]))
d["gyro"]["gsens"] = [[1e-4, -2e-4, 3e-4], [2e-4, 1e-4, -1e-4], [-3e-4, 1e-4, 2e-4], [1e-4, 1e-4, 1e-4]]
json.dump(d, open(sys.argv[2], "w"), indent=2)
PY
"$hb/sins-cal2txt" "$root/tests/data/demo_poses.cal.json" "$tmp/cal.txt" || exit 1
"$hb/sins-cal2txt" "$tmp/gs.cal.json" "$tmp/gs.txt" || exit 1
grep -q '^ gsens' "$tmp/gs.txt" || { echo "FAIL the calibration text has no gsens"; exit 1; }
count() {
    /usr/bin/python3 "$root/scripts/mcu_icount.py" "$qe" "$tmp/rec.csv" "$1" --exclude=app_can_rx,app_can_tx |
        awk '/instructions\/sample/ { print $3 }'
}
a=$(count "$tmp/cal.txt") && [ -n "$a" ] || { echo "FAIL mcu_icount without gsens"; exit 1; }
b=$(count "$tmp/gs.txt") && [ -n "$b" ] || { echo "FAIL mcu_icount with gsens"; exit 1; }
d=$(echo "$b - $a" | bc -l)
echo "gsens: $a instructions per sample without gsens, $b with: the compensation costs $d"
if [ "$(echo "$d <= $target" | bc -l)" = 1 ]; then
    echo "XPASS: $d instructions per sample against $target"
else
    echo "XFAIL: $d instructions per sample against $target"
fi
