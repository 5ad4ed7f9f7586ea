#!/usr/bin/env bash
# Lists the targets missed this round: every `XFAIL: ...` line the last ctest
# run printed (tests marked with sins_expected_failure, tests/CMakeLists.txt),
# and every `SKIP: ...` line with its reason. Prints nothing when there is
# none; always exits 0. Also every `FIGURE: ...` line (a time measured, never asserted).
#   xfail-summary.sh BUILD_DIR
log=${1:-build/host}/Testing/Temporary/LastTest.log
[ -f "$log" ] || exit 0
x=$(grep -a -E '^XFAIL: ' "$log" | sort -u)
s=$(grep -a -E '^SKIP: ' "$log" | sort -u)
f=$(grep -a -E '^FIGURE: ' "$log" | sort -u)
red=$'\e[31m' off=$'\e[0m'
[ -t 1 ] || { red=; off=; }
if [ -n "$x" ]; then
    printf '%sExpected failures: targets missed this round (%d)%s\n' "$red" "$(printf '%s\n' "$x" | wc -l)" "$off"
    printf '%s\n' "$x"
fi
if [ -n "$s" ]; then
    printf 'Skipped cases (%d)\n' "$(printf '%s\n' "$s" | wc -l)"
    printf '%s\n' "$s"
fi
if [ -n "$f" ]; then
    printf 'Figures measured (%d)\n' "$(printf '%s\n' "$f" | wc -l)"
    printf '%s\n' "$f"
fi
exit 0
