#!/usr/bin/env bash
# Regenerates the golden replays in tests/golden/ ON PURPOSE (after a
# deliberate change of the simulator or the firmware output). Review the diff
# (git diff --stat tests/golden) before committing it.
#   scripts/regen-golden.sh            (builds the host preset first)
# For each case NAME:
#   NAME.scenario.json  -> NAME.rec.csv + NAME.cal.json (sins-sim --cal-out)
#   (a case with only NAME.rec.csv, e.g. an imported real recording, keeps it)
#   NAME.rec.csv        -> NAME.out.csv      (sins-replay, no calibration)
#   NAME.rec.csv + NAME.cal.json -> NAME.cal.out.csv (sins-replay --cal)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cmake --preset host > /dev/null
cmake --build --preset host -j2 --target sins-sim sins-replay > /dev/null
bin=$root/build/host/bin
dir=$root/tests/golden
for s in "$dir"/*.scenario.json; do
    n=${s%.scenario.json}
    echo "regen-golden: $(basename "$n"): simulating" >&2
    "$bin/sins-sim" "$s" -o "$n.rec.csv" --cal-out "$n.cal.json"
done
for r in "$dir"/*.rec.csv; do
    n=${r%.rec.csv}
    echo "regen-golden: $(basename "$n"): replaying" >&2
    "$bin/sins-replay" "$r" -o "$n.out.csv"
    if [ -f "$n.cal.json" ]; then
        "$bin/sins-replay" --cal "$n.cal.json" "$r" -o "$n.cal.out.csv"
    fi
done
du -ch "$dir" | tail -1 | sed 's/^/regen-golden: total /' >&2
