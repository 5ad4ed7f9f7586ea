#!/usr/bin/env bash
# Golden replays: every committed case must come out byte for byte the same.
#   check_golden.sh BIN_DIR GOLDEN_DIR [NAME]
# For each NAME (or the one given): sins-sim on NAME.scenario.json must give
# NAME.rec.csv and NAME.cal.json; sins-replay on NAME.rec.csv must give
# NAME.out.csv, and with --cal NAME.cal.json, NAME.cal.out.csv. On a
# difference: the file, the first differing line, expected and got.
# Regenerate on purpose with scripts/regen-golden.sh.
set -uo pipefail
bin=$1
dir=$2
only=${3:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0
fail=0
same() { # expected got label
    if [ ! -f "$1" ]; then
        fail=$((fail + 1)); echo "FAIL $3: $(basename "$1") is not committed"; return
    fi
    if cmp -s "$1" "$2"; then
        pass=$((pass + 1)); echo "ok   $3"; return
    fi
    fail=$((fail + 1))
    local line
    line=$(cmp "$1" "$2" 2>&1 | sed -n 's/.*line \([0-9]*\).*/\1/p')
    if [ -z "$line" ]; then # one is a prefix of the other
        line=$(( $(wc -l < "$1") < $(wc -l < "$2") ? $(wc -l < "$1") + 1 : $(wc -l < "$2") + 1 ))
    fi
    echo "FAIL $3: $(basename "$1") differs first at line $line"
    echo "  expected: $(sed -n "${line}p" "$1")"
    echo "  got:      $(sed -n "${line}p" "$2")"
}
n_cases=0
for r in "$dir"/*.rec.csv; do
    n=${r%.rec.csv}
    name=$(basename "$n")
    [ -n "$only" ] && [ "$only" != "$name" ] && continue
    n_cases=$((n_cases + 1))
    if [ -f "$n.scenario.json" ]; then
        "$bin/sins-sim" "$n.scenario.json" -o "$tmp/$name.rec.csv" --cal-out "$tmp/$name.cal.json" ||
            { fail=$((fail + 1)); echo "FAIL $name: sins-sim failed"; continue; }
        same "$r" "$tmp/$name.rec.csv" "$name: sins-sim recording"
        same "$n.cal.json" "$tmp/$name.cal.json" "$name: sins-sim true calibration"
    fi
    "$bin/sins-replay" "$r" -o "$tmp/$name.out.csv" ||
        { fail=$((fail + 1)); echo "FAIL $name: sins-replay failed"; continue; }
    same "$n.out.csv" "$tmp/$name.out.csv" "$name: sins-replay"
    if [ -f "$n.cal.json" ]; then
        "$bin/sins-replay" --cal "$n.cal.json" "$r" -o "$tmp/$name.cal.out.csv" ||
            { fail=$((fail + 1)); echo "FAIL $name: sins-replay --cal failed"; continue; }
        same "$n.cal.out.csv" "$tmp/$name.cal.out.csv" "$name: sins-replay --cal"
    fi
done
[ "$n_cases" -gt 0 ] || { echo "FAIL no golden case found in $dir"; exit 1; }
echo "$n_cases cases: $pass passed, $fail failed"
[ $fail -eq 0 ]
