#!/usr/bin/env bash
# Robustness corpus of the recording and calibration readers, through
# sins-replay (see tests/corpus/gen_corpus.py for the files):
# - every bad_* file: exit 2, first stderr line 'FILE:LINE: reason' (no program prefix)
#   starting with its .expect ('LINE: reason-prefix', or ' reason' for a
#   whole-file error: 'FILE: reason'), no output file;
# - every good_* file (CRLF, BOM, trailing blank lines, ...): exit 0 and
#   output bytes identical to those of the clean LF version;
# - a 1 GiB line, streamed through a pipe and as a sparse file: exit 2 with
#   the line, and the reader stops early (the pipe's writer gets SIGPIPE).
#   run_corpus.sh BIN_DIR CORPUS_DIR
set -uo pipefail
bin=$1/sins-replay
corpus=$2
CHECK_QUIET=1
. "$(dirname "$0")/../lib/check.sh"

expect_bad() { # label file expect-file replay-args...
    local label=$1 f=$2 want
    want=$(head -1 "$3")
    shift 3
    rm -f "$tmp/out.csv"
    "$bin" "$@" -o "$tmp/out.csv" 2> "$tmp/err"
    local rc=$? got
    got=$(head -1 "$tmp/err")
    if [ $rc -eq 2 ] && [[ "$got" == "$f:$want"* ]] && [ ! -e "$tmp/out.csv" ] &&
        [ -z "$(ls "$tmp" | grep '\.tmp\.')" ]; then
        ok
    else
        ko "$label: rc=$rc, want '$f:$want...', got '$got'"
    fi
}

# ---- recordings ----
R=$corpus/recording
"$bin" "$R/good_lf.csv" -o "$tmp/ref.csv" || ko "good_lf.csv does not replay"
[ "$(wc -l < "$tmp/ref.csv")" -eq 6 ] || ko "good_lf.csv: $(wc -l < "$tmp/ref.csv") output lines, want 6"
nbad=0 ngood=0
for f in "$R"/*.csv; do
    b=$(basename "$f")
    case "$b" in
    bad_*)
        nbad=$((nbad + 1))
        [ -f "$f.expect" ] || { ko "$b has no .expect"; continue; }
        expect_bad "$b" "$f" "$f.expect" "$f" ;;
    good_*)
        ngood=$((ngood + 1))
        if "$bin" "$f" -o "$tmp/g.csv" 2> "$tmp/err" && cmp -s "$tmp/g.csv" "$tmp/ref.csv"; then
            ok
        else
            ko "$b: not read as good_lf.csv: $(cat "$tmp/err") $(cmp "$tmp/g.csv" "$tmp/ref.csv" 2>&1)"
        fi ;;
    esac
done
# stdin ("-") reads the same
"$bin" - -o "$tmp/s.csv" < "$R/good_crlf.csv" && cmp -s "$tmp/s.csv" "$tmp/ref.csv" && ok ||
    ko "good_crlf.csv through stdin"

# 1 GiB line through a pipe: refused at line 6; the writer is cut off by SIGPIPE
# (status 141), so the reader did not consume the whole GiB.
pre=$(head -5 "$R/good_lf.csv")
{ printf '%s\n' "$pre"; head -c 1073741824 /dev/zero | tr '\0' 7; } | "$bin" - -o "$tmp/big.out" 2> "$tmp/err"
st=("${PIPESTATUS[@]}")
if [ "${st[1]}" -eq 2 ] && [ "$(head -1 "$tmp/err")" = "-:6: line is longer than 65536 bytes" ] &&
    [ "${st[0]}" -ne 0 ] && [ ! -e "$tmp/big.out" ]; then
    ok
else
    ko "1 GiB line via pipe: status ${st[*]}: $(head -1 "$tmp/err")"
fi
# 1 GiB line as a sparse file in the temp dir (no disk used), deleted by the trap
{ printf '%s\n' "$pre"; printf '10,'; } > "$tmp/big.csv"
truncate -s +1G "$tmp/big.csv"
"$bin" "$tmp/big.csv" -o "$tmp/big.out" 2> "$tmp/err"
rc=$?
[ $rc -eq 2 ] && [ "$(head -1 "$tmp/err")" = "$tmp/big.csv:6: line is longer than 65536 bytes" ] && ok ||
    ko "1 GiB sparse file: rc=$rc $(head -1 "$tmp/err")"
rm -f "$tmp/big.csv"

# ---- calibrations (replayed over good_lf.csv) ----
C=$corpus/cal
"$bin" --cal "$C/good.json" "$R/good_lf.csv" -o "$tmp/cref.csv" || ko "cal good.json does not load"
# the ideal calibration at the nominal scale: flag 15 clear, unlike the uncalibrated run
grep -q ',0x00008000$' "$tmp/ref.csv" && ! grep -q ',0x0000[89a-f]' "$tmp/cref.csv" && ok ||
    ko "cal good.json: calibration not in force"
for f in "$C"/*.json; do
    b=$(basename "$f")
    case "$b" in
    bad_*)
        nbad=$((nbad + 1))
        [ -f "$f.expect" ] || { ko "$b has no .expect"; continue; }
        expect_bad "$b" "$f" "$f.expect" --cal "$f" "$R/good_lf.csv" ;;
    good_no_gyro.json)
        ngood=$((ngood + 1))
        "$bin" --cal "$f" "$R/good_lf.csv" -o "$tmp/g.csv" 2> "$tmp/err" &&
            cmp -s <(cut -d, -f1-4 "$tmp/g.csv") <(cut -d, -f1-4 "$tmp/cref.csv") && ok ||
            ko "$b: $(cat "$tmp/err")" ;;
    good_*)
        ngood=$((ngood + 1))
        if "$bin" --cal "$f" "$R/good_lf.csv" -o "$tmp/g.csv" 2> "$tmp/err" && cmp -s "$tmp/g.csv" "$tmp/cref.csv"; then
            ok
        else
            ko "$b: not read as good.json: $(cat "$tmp/err")"
        fi ;;
    esac
done

# a calibration over 1 MiB is refused, not truncated
{ head -c 1100000 /dev/zero | tr '\0' ' '; cat "$C/good.json"; } > "$tmp/huge.json"
expect_bad "huge.json" "$tmp/huge.json" <(echo " file is larger than 1048576 bytes") --cal "$tmp/huge.json" "$R/good_lf.csv"
# a missing calibration file
expect_bad "missing.json" "$tmp/missing.json" <(echo " cannot open") --cal "$tmp/missing.json" "$R/good_lf.csv"

echo "corpus: $nbad bad and $ngood good files"
[ $nbad -gt 80 ] && ok "the corpus holds more than 80 bad files" || ko "only $nbad bad files"
check_done
