#!/usr/bin/env bash
# sins-replay end to end: determinism, calibration in force or not, missing
# sensors, and bad input (exit 2, FILE:LINE: reason, no partial output).
#   test_replay.sh BIN_DIR DATA_DIR
set -uo pipefail
bin=$1/sins-replay
data=$2
. "$(dirname "$0")/../lib/check.sh"

rec=$data/demo_poses.csv
cal=$data/demo_poses.cal.json

# 1. the same recording twice gives the same bytes
"$bin" --cal "$cal" "$rec" -o "$tmp/a.csv" && "$bin" --cal "$cal" "$rec" -o "$tmp/b.csv" &&
    cmp -s "$tmp/a.csv" "$tmp/b.csv" && [ -s "$tmp/a.csv" ] &&
    ok "same recording twice gives byte-identical output" || ko "determinism"

# 2. one row per input row, header exact
nin=$(grep -vc '^#' "$rec")
nout=$(wc -l < "$tmp/a.csv")
[ "$nin" -eq "$nout" ] && [ "$(head -1 "$tmp/a.csv")" = "t_us,ax,ay,az,gx,gy,gz,ra,rg,flags" ] &&
    ok "one output row per input row under the fixed header" || ko "row count $nin vs $nout"

# 3. with the true calibration |a| is g within 3 mg in every row, no flag 15;
#    without it, flag 15 on every row and |a| - g is far larger somewhere
awk -F, 'NR>1 { a=sqrt($2^2+$3^2+$4^2); d=a-9.80665; if (d<0) d=-d; if (d>m) m=d;
     if ($10 != "0x00000000") bad=1 } END { exit !(m < 0.03 && !bad) }' "$tmp/a.csv" &&
    ok "calibrated |a| within 0.03 m/s^2 of g, flags clear" || ko "calibrated |a|"
"$bin" "$rec" -o "$tmp/n.csv"
awk -F, 'NR>1 { a=sqrt($2^2+$3^2+$4^2); d=a-9.80665; if (d<0) d=-d; if (d>m) m=d;
     if ($10 != "0x00008000") bad=1 } END { exit !(m > 0.1 && !bad) }' "$tmp/n.csv" &&
    ok "no calibration: flag 15 on every row, nominal scale only" || ko "uncalibrated flags"

# 4. a recording without gyros and diagonal sensors prints empty fields
printf '# sins-recording v1\n# rate_hz=100\nt_us,az,ay,ax,temp_c\n10,4096,0,0,21.5\n20,0,4096,0,x\n' > "$tmp/acc.csv"
"$bin" "$tmp/acc.csv" -o "$tmp/acc.out" &&
    [ "$(sed -n 2p "$tmp/acc.out")" = "10,0.000000000,0.000000000,9.806650162,,,,,,0x00008000" ] &&
    ok "missing gyro triad and diagonals print empty fields" || ko "missing sensors: $(sed -n 2p "$tmp/acc.out")"

# 5. bad recording: exit 2, FILE:LINE: reason, no output, older output kept
printf '# sins-recording v1\n# rate_hz=100\nt_us,ax,ay,az\n10,1,2,3\n20,1,2\n' > "$tmp/bad.csv"
echo keep > "$tmp/keep.csv"
"$bin" "$tmp/bad.csv" -o "$tmp/keep.csv" 2> "$tmp/err"
rc=$?
[ $rc -eq 2 ] && grep -q "$tmp/bad.csv:5: row has 3 fields" "$tmp/err" && [ "$(cat "$tmp/keep.csv")" = keep ] &&
    [ -z "$(ls "$tmp" | grep '\.tmp\.')" ] &&
    ok "bad row: exit 2, FILE:LINE: reason, earlier output untouched" || ko "bad row rc=$rc $(cat "$tmp/err")"

# 6. bad calibrations: exit 2 with the line of the offending field
sed 's/"sins-cal\/1"/"sins-cal\/2"/' "$cal" > "$tmp/c1.json"
/usr/bin/python3 - "$cal" "$tmp" <<'PY'
import json, sys
c = json.load(open(sys.argv[1])); t = sys.argv[2]
d = json.loads(json.dumps(c)); d["accel"]["K0"][1] += 1e-6; json.dump(d, open(t + "/c2.json", "w"), indent=2)
d = json.loads(json.dumps(c)); del d["gyro"]["bias"]; json.dump(d, open(t + "/c3.json", "w"), indent=2)
d = json.loads(json.dumps(c)); d["gyro"]["scale"][2] = -1; json.dump(d, open(t + "/c4.json", "w"), indent=2)
d = json.loads(json.dumps(c)); d["accel"]["K"][1] = d["accel"]["K"][0]; json.dump(d, open(t + "/c5.json", "w"), indent=2)
PY
printf '{"format": "sins-cal/1",\n "g_mps2": 9.8,\n "accel": {"K": [[1,0,0],[0,1,0]\n' > "$tmp/c6.json"
check_cal() { # file expected-line expected-text
    "$bin" --cal "$1" "$rec" -o "$tmp/x.csv" 2> "$tmp/err"
    local rc=$?
    if [ $rc -eq 2 ] && grep -q "$1:$2: .*$3" "$tmp/err" && [ ! -e "$tmp/x.csv" ]; then
        ok "bad calibration ($3) refused at line $2"
    else
        ko "bad calibration $1 rc=$rc: $(cat "$tmp/err")"
    fi
}
check_cal "$tmp/c1.json" 2 'expected "sins-cal/1"'
line=$(grep -n '"K0"' "$tmp/c2.json" | head -1 | cut -d: -f1)
check_cal "$tmp/c2.json" "$((line + 2))" "accel.K0\\[1\\]: .*K0 differs"
line=$(grep -n '"gyro"' "$tmp/c3.json" | head -1 | cut -d: -f1)
check_cal "$tmp/c3.json" "$line" "gyro.bias: missing field"
# the line of the offending element itself (indent 2: one element per line)
line=$(awk '/"gyro"/{g=1} g && /"scale"/{print NR + 3; exit}' "$tmp/c4.json")
check_cal "$tmp/c4.json" "$line" "gyro.scale\\[2\\]: calibration scale"
line=$(grep -n '"K"' "$tmp/c5.json" | head -1 | cut -d: -f1)
check_cal "$tmp/c5.json" "$line" "singular"
check_cal "$tmp/c6.json" 4 ""

# 7. usage errors exit 2
for args in "" "--cal" "$rec" "$rec -o" "--bogus $rec -o x" "$rec $rec -o x"; do
    # shellcheck disable=SC2086
    "$bin" $args > /dev/null 2>&1
    rc=$?
    [ $rc -eq 2 ] && ok "usage '$args' exits 2" || ko "usage '$args' rc=$rc"
done

check_done
