# tests/lib/check.sh - sourced by the shell tests: a temporary directory
# ($tmp, removed at exit), the ok/ko counters and the closing line
# ("N passed, N failed"; check_done's status is the test's).
# CHECK_QUIET=1 before sourcing: ok prints nothing (long corpora).
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
pass=0
fail=0
ok() { pass=$((pass + 1)); [ -n "${CHECK_QUIET:-}" ] || echo "ok   $1"; }
ko() { fail=$((fail + 1)); echo "FAIL $1"; }
check_done() { echo "$pass passed, $fail failed"; [ "$fail" -eq 0 ]; }
