#!/usr/bin/env bash
# The golden check must be able to fail: change one value in row 100 of a
# copy of a committed output and expect check_golden.sh to fail and name
# that line with both versions.
#   selftest.sh BIN_DIR GOLDEN_DIR
set -uo pipefail
bin=$1
dir=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cp "$dir"/rotation.* "$tmp/"
awk -F, -v OFS=, 'NR == 100 { $2 = $2 "1" } { print }' "$dir/rotation.out.csv" > "$tmp/rotation.out.csv"
"$dir/check_golden.sh" "$bin" "$tmp" rotation > "$tmp/log" 2>&1
rc=$?
cat "$tmp/log"
[ $rc -ne 0 ] && grep -q 'rotation.out.csv differs first at line 100' "$tmp/log" &&
    grep -q "expected: $(sed -n 100p "$tmp/rotation.out.csv" | cut -c1-20)" "$tmp/log" &&
    grep -q 'ok   rotation: sins-replay --cal' "$tmp/log"
