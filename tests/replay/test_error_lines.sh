#!/usr/bin/env bash
# The error lines of every host tool (INTERFACES.md section 7): sins-replay,
# sins-sim, sins-import, sins-calib, sins-linux and sins-can, each driven
# with a missing file, an empty file, a bad line and a bad option. A file
# error is exit 2 and exactly one line on stderr, "FILE:LINE: reason" for a
# position in a file (LINE the offending line) or "FILE: reason" for the
# whole file, with no program name before FILE; a usage error is exit 2,
# on lines of its own ("usage: ..." or "TOOL: ..."), never a traceback.
#   test_error_lines.sh BIN_DIR SRC_DIR
set -uo pipefail
bin=$1
src=$2
. "$(dirname "$0")/../lib/check.sh"
dbc=$src/docs/can/sins.dbc

# the path as an extended regular expression
req() { printf '%s' "$1" | sed 's/[].[\*^$()+?{}|]/\\&/g'; }

# file_err LABEL REGEX CMD...: exit 2, one line on stderr matching REGEX
file_err() {
    local label=$1 re=$2
    shift 2
    "$@" > "$tmp/stdout" 2> "$tmp/err" < /dev/null
    local rc=$? n
    n=$(wc -l < "$tmp/err")
    if [ $rc -eq 2 ] && [ "$n" -eq 1 ] && grep -Eq -- "$re" "$tmp/err"; then
        ok "$label: $(cat "$tmp/err")"
    else
        ko "$label: rc=$rc, $n lines, want one line /$re/, got: $(head -3 "$tmp/err")"
    fi
}

# usage_err LABEL CMD...: exit 2, every line a usage line, no traceback
usage_err() {
    local label=$1
    shift
    "$@" > /dev/null 2> "$tmp/err" < /dev/null
    local rc=$?
    if [ $rc -eq 2 ] && [ -s "$tmp/err" ] && ! grep -q 'Traceback' "$tmp/err" &&
        grep -Eq '^(usage: |sins-[a-z]+: )' "$tmp/err" && ! grep -Eq '^/' "$tmp/err"; then
        ok "$label: $(head -1 "$tmp/err")"
    else
        ko "$label: rc=$rc: $(head -3 "$tmp/err")"
    fi
}

missing=$tmp/no-such-file.csv
: > "$tmp/empty.csv"
: > "$tmp/empty.json"
: > "$tmp/empty.log"
: > "$tmp/empty.dbc"
# a recording whose line 5 is bad (3 fields), one whose header (line 3) lacks az
printf '# sins-recording v1\n# rate_hz=100\nt_us,ax,ay,az\n10,1,2,3\n20,1,2\n' > "$tmp/bad_row.csv"
printf '# sins-recording v1\n# rate_hz=100\nt_us,ax,ay\n10,1,2\n' > "$tmp/bad_header.csv"
good=$src/tests/data/demo_poses.csv
M=$(req "$missing") E=$(req "$tmp/empty.csv") R=$(req "$tmp/bad_row.csv") H=$(req "$tmp/bad_header.csv")

# ---- sins-replay ----
t=$bin/sins-replay
file_err "sins-replay: missing input" "^$M: cannot open: .+$" "$t" "$missing" -o "$tmp/o.csv"
file_err "sins-replay: empty input" "^$E: empty file" "$t" "$tmp/empty.csv" -o "$tmp/o.csv"
file_err "sins-replay: bad row at line 5" "^$R:5: row has 3 fields" "$t" "$tmp/bad_row.csv" -o "$tmp/o.csv"
printf '(0.000000) can0 110#0102030405060708\nnot a frame\n' > "$tmp/bad.log"
file_err "sins-replay: bad --can-in line 2" "^$(req "$tmp/bad.log"):2: [^ ]" "$t" --can-in "$tmp/bad.log" "$good" -o "$tmp/o.csv"
file_err "sins-replay: missing --can-in" "^$(req "$tmp/none.log"): cannot open: .+$" "$t" --can-in "$tmp/none.log" "$good" -o "$tmp/o.csv"
file_err "sins-replay: missing --cal" "^$(req "$tmp/none.json"): cannot open: .+$" "$t" --cal "$tmp/none.json" "$good" -o "$tmp/o.csv"
file_err "sins-replay: empty --cal" "^$(req "$tmp/empty.json"): empty file" "$t" --cal "$tmp/empty.json" "$good" -o "$tmp/o.csv"
usage_err "sins-replay: bad option" "$t" --bogus "$good" -o "$tmp/o.csv"

# ---- sins-sim ----
t=$bin/sins-sim
printf '{\n  "format": "sins-scenario/1",\n  "rate_hz": "x",\n  "segments": []\n}\n' > "$tmp/bad.json"
file_err "sins-sim: missing scenario" "^$M: cannot open: .+$" "$t" "$missing" -o "$tmp/o.csv"
file_err "sins-sim: empty scenario" "^$(req "$tmp/empty.json"): empty file" "$t" "$tmp/empty.json" -o "$tmp/o.csv"
file_err "sins-sim: bad key at line 3" "^$(req "$tmp/bad.json"):3: rate_hz: must be a number" "$t" "$tmp/bad.json" -o "$tmp/o.csv"
usage_err "sins-sim: bad option" "$t" --bogus "$tmp/bad.json" -o "$tmp/o.csv"

# ---- sins-import ----
t=$bin/sins-import
printf '0 1 2 3\n0.1 1 x 3\n' > "$tmp/bad.mat"
printf '0 1 2 3\n0.1 1 2 3\n' > "$tmp/good.mat"
file_err "sins-import: missing input" "^$M: cannot open: .+$" "$t" "$missing" -o "$tmp/o.csv"
file_err "sins-import: empty input" "^$E: empty file" "$t" "$tmp/empty.csv" -o "$tmp/o.csv"
file_err "sins-import: bad value at line 2" "^$(req "$tmp/bad.mat"):2: y value 'x'" "$t" "$tmp/bad.mat" -o "$tmp/o.csv"
file_err "sins-import: missing --gyro" "^$M: cannot open: .+$" "$t" "$tmp/good.mat" --gyro "$missing" -o "$tmp/o.csv"
usage_err "sins-import: bad option" "$t" --bogus 1 "$tmp/bad.mat" -o "$tmp/o.csv"

# ---- sins-calib ----
t=$bin/sins-calib
file_err "sins-calib: missing recording" "^$M: cannot open: .+$" "$t" "$missing" -o "$tmp/o.json"
file_err "sins-calib: empty recording" "^$E: empty file" "$t" "$tmp/empty.csv" -o "$tmp/o.json"
file_err "sins-calib: bad row at line 5" "^$R:5: row has 3 fields" "$t" "$tmp/bad_row.csv" -o "$tmp/o.json"
usage_err "sins-calib: bad option" "$t" "$good" --bogus -o "$tmp/o.json"
usage_err "sins-calib: unknown method" "$t" "$good" --method magic -o "$tmp/o.json"

# ---- sins-linux (the recording is opened before the CAN interface and the GPIO chip) ----
t=$bin/sins-linux
lx=(--can vcan-none --gpiochip none --drdy 0 --fault 1)
file_err "sins-linux: missing recording" "^$M: cannot open: .+$" "$t" "${lx[@]}" --recording "$missing"
file_err "sins-linux: empty recording" "^$E: empty file" "$t" "${lx[@]}" --recording "$tmp/empty.csv"
file_err "sins-linux: bad header at line 3" "^$H:3: header lacks the required column 'az'" "$t" "${lx[@]}" --recording "$tmp/bad_header.csv"
usage_err "sins-linux: bad option" "$t" "${lx[@]}" --recording "$good" --bogus 1
usage_err "sins-linux: missing --drdy" "$t" --can vcan-none --gpiochip none --fault 1 --recording "$good"

# ---- sins-can (decode: a candump -L log through the DBC) ----
t=$bin/sins-can
printf '(1.000000) can0 100#0000000000000000\nnot a frame\n' > "$tmp/bad.log"
printf 'VERSION ""\nBO_ 256 X: 8 SINS\n SG_ broken\n' > "$tmp/bad.dbc"
file_err "sins-can: missing log" "^$(req "$tmp/none.log"): cannot open: .+$" "$t" decode --dbc "$dbc" "$tmp/none.log"
file_err "sins-can: empty log" "^$(req "$tmp/empty.log"): empty file" "$t" decode --dbc "$dbc" "$tmp/empty.log"
file_err "sins-can: bad log line 2" "^$(req "$tmp/bad.log"):2: not a candump -L line" "$t" decode --dbc "$dbc" "$tmp/bad.log"
file_err "sins-can: missing DBC" "^$(req "$tmp/none.dbc"): cannot open: .+$" "$t" decode --dbc "$tmp/none.dbc" "$tmp/bad.log"
file_err "sins-can: empty DBC" "^$(req "$tmp/empty.dbc"): empty file" "$t" decode --dbc "$tmp/empty.dbc" "$tmp/bad.log"
file_err "sins-can: bad DBC line 3" "^$(req "$tmp/bad.dbc"):3: malformed SG_ line" "$t" decode --dbc "$tmp/bad.dbc" "$tmp/bad.log"
printf '\xff\xfe(1.000000) can0 100#00\n' > "$tmp/binary.log"
file_err "sins-can: log not UTF-8, line 1" "^$(req "$tmp/binary.log"):1: [^ ]" "$t" decode --dbc "$dbc" "$tmp/binary.log"
usage_err "sins-can: bad option" "$t" decode --bogus
usage_err "sins-can: bad --base" "$t" decode --dbc "$dbc" --base 0x7ff "$tmp/bad.log"

check_done
