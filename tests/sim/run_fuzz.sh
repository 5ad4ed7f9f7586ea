#!/usr/bin/env bash
# Builds the scenario-reader fuzzer with clang (libFuzzer, ASan, UBSan) and
# runs it for a bounded time from the committed scenarios as seed corpus.
#   run_fuzz.sh SOURCE_DIR WORK_DIR SECONDS
# Fails on any crash, sanitizer report or trap (a refusal without FILE:LINE).
# FUZZ_SEED (default 1): libFuzzer's seed, fixed so that every run (CI too)
# walks the same inputs first; another seed explores further.
set -euo pipefail
src=$1
mkdir -p "$2"
work=$(cd "$2" && pwd)
secs=$3
mkdir -p "$work/corpus"
jansson_cflags=$(pkg-config --cflags jansson)
jansson_libs=$(pkg-config --libs jansson)
bin=$work/fuzz_scenario
if [ ! -x "$bin" ] || [ -n "$(find "$src/host-sim/sim" "$src/tests/sim/fuzz_scenario.cpp" "$src/firmware/include/sins/cal.h" -newer "$bin" -name '*.[ch]*')" ]; then
    # shellcheck disable=SC2086
    clang++ -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all \
        -ffp-contract=off -I"$src/host-sim/sim" -I"$src/firmware/include" -isystem /usr/include/eigen3 $jansson_cflags \
        "$src/tests/sim/fuzz_scenario.cpp" "$src/host-sim/sim/scenario.cpp" \
        "$src/host-sim/sim/simulator.cpp" "$src/host-sim/sim/vibration.cpp" $jansson_libs -o "$bin"
fi
cp "$src"/tests/sim/good/*.json "$src"/tests/sim/bad/*.json "$work/corpus/"
cp "$src"/tests/golden/*.scenario.json "$work/corpus/" 2> /dev/null || true
cd "$work"
"$bin" -seed="${FUZZ_SEED:-1}" -max_total_time="$secs" -max_len=8192 -rss_limit_mb=2048 -timeout=10 \
    -print_final_stats=1 corpus 2>&1 | tail -15
