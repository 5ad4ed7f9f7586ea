#!/usr/bin/env bash
# Every tool (shared INTERFACES.md section 8): each file in BIN_DIR is a tool
# the README's tool table lists (`NAME ...` in its first column), whose
# --help prints a usage line on stdout and exits 0 (nothing on stderr), and
# whose --version prints "NAME VERSION" (the CMake project version) and
# exits 0. Nothing else (no test, no benchmark, no helper) is in BIN_DIR.
#   test_every_tool.sh BIN_DIR SRC_DIR VERSION
set -uo pipefail
bin=$1
src=$2
version=$3
. "$(dirname "$0")/../lib/check.sh"
readme=$src/README.md
# the tool table: rows after "## The tools" up to the next heading
listed=$(awk '/^## The tools/ { on = 1; next } /^## / { on = 0 } on && /^\| `/' "$readme" |
    sed -E 's/^\| `([a-z0-9-]+).*/\1/' | sort -u)
[ -n "$listed" ] && ok "the README's tool table lists: $(echo $listed)" || ko "no tool table in $readme"
n=0
for f in "$bin"/*; do
    [ -f "$f" ] || continue
    t=$(basename "$f")
    n=$((n + 1))
    if grep -qxF "$t" <<< "$listed"; then ok "$t: in the README's tool table"; else ko "$t: in $bin but not in the README's tool table"; fi
    [ -x "$f" ] || { ko "$t: not executable"; continue; }
    out=$("$f" --help 2> "$tmp/err")
    rc=$?
    if [ $rc -eq 0 ] && grep -qi '^usage: ' <<< "$out" && [ ! -s "$tmp/err" ]; then
        ok "$t --help: exit 0, the usage on stdout"
    else
        ko "$t --help: exit $rc, stdout '$(head -1 <<< "$out")', stderr '$(head -1 "$tmp/err")'"
    fi
    out=$("$f" --version 2> "$tmp/err")
    rc=$?
    [ $rc -eq 0 ] && [ "$out" = "$t $version" ] && ok "$t --version: $out" ||
        ko "$t --version: exit $rc, '$out' (want '$t $version'), stderr '$(head -1 "$tmp/err")'"
done
[ $n -gt 0 ] && ok "$n tools in $bin" || ko "no tool in $bin"
# every tool the README lists is built (a listed tool missing from BIN_DIR)
for t in $listed; do
    [ -e "$bin/$t" ] && ok "$t (README) is in $bin" || ko "$t is in the README's tool table but not in $bin"
done
check_done
