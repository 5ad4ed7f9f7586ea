#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz_rec, fuzz_cal, fuzz_import) with clang in BUILD_DIR (default
# <repo>/build/fuzz) and runs each for FUZZ_SECONDS (default 20) seeded from
# the committed corpus (tests/corpus/*); fails on any crash, leak, sanitizer
# report or property violation. New inputs go to a temp dir, not the tree.
# FUZZ_SEED (default 1): libFuzzer's seed, fixed so that every run (CI too)
# walks the same inputs first; another seed explores further.
#   run.sh [BUILD_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${1:-$root/build/fuzz}
secs=${FUZZ_SECONDS:-20}
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_C_COMPILER=clang -DCMAKE_BUILD_TYPE=Debug > "$build.log" 2>&1 ||
    { cat "$build.log"; exit 1; }
cmake --build "$build" -j2 >> "$build.log" 2>&1 || { cat "$build.log"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
status=0
for t in rec:recording cal:cal import:import; do
    name=${t%%:*} seeds=$root/tests/corpus/${t#*:}
    extra=()
    [ "$name" = import ] && extra=(-close_fd_mask=2)
    mkdir -p "$tmp/$name"
    echo "fuzz_$name: ${secs}s from $(ls "$seeds" | grep -vc '\.expect$') seeds"
    if ! (cd "$tmp" && "$build/fuzz_$name" -seed="${FUZZ_SEED:-1}" -max_total_time="$secs" -rss_limit_mb=1024 -timeout=10 \
        -max_len=140000 -print_final_stats=1 "${extra[@]}" "$tmp/$name" "$seeds" > "$tmp/$name.log" 2>&1); then
        echo "fuzz_$name FAILED:"; tail -60 "$tmp/$name.log"
        ls "$tmp"/crash-* "$tmp"/leak-* "$tmp"/timeout-* 2>/dev/null | while read -r f; do
            echo "reproducer $f:"; od -c "$f" | head -20; done
        status=1
    else
        grep -E '^stat::(number_of_executed_units|peak_rss_mb)|^#[0-9]+.*DONE' "$tmp/$name.log" | tr '\n' ' '; echo
    fi
done
exit $status
