#!/usr/bin/env bash
# sins-calib --method noise on the command line: bad input (a reason, exit
# 2, nothing written), the plot, an accel-only recording, and the output
# admitted by sins-replay.
#   test_noise_cli.sh BIN_DIR
set -uo pipefail
bin=$1
cal=$bin/sins-calib
. "$(dirname "$0")/../lib/check.sh"

scen() { # NAME RATE SEGMENTS [FAULTS]
    cat > "$tmp/$1.json" <<JSON
{"format": "sins-scenario/1", "rate_hz": $2, "seed": 3,
 "accel": {"all": {"noise_counts": 3, "random_walk": 5, "bias_instability": 40}},
 "gyro": {"all": {"noise_counts": 2, "random_walk": 30}},
 "segments": [$3], "faults": [${4:-}]}
JSON
    "$bin/sins-sim" "$tmp/$1.json" -o "$tmp/$1.csv" --cal-out "$tmp/$1.true.json"
}
refused() { # NAME PATTERN CMD...: exit 2, PATTERN on stderr, no output file
    local name=$1 pat=$2
    shift 2
    rm -f "$tmp/out.json"
    "$@" > "$tmp/stdout" 2> "$tmp/stderr"
    local rc=$?
    if [ $rc -eq 2 ] && grep -Eq -- "$pat" "$tmp/stderr" && [ ! -e "$tmp/out.json" ] &&
        ! grep -q "sins-calib: .*csv" "$tmp/stderr"; then
        ok "$name: exit 2, $(head -c 160 "$tmp/stderr")"
    else
        ko "$name: rc=$rc stderr: $(cat "$tmp/stderr")"
    fi
}

# a good one, with the plot
scen good 100 '{"type": "static", "face_up": "+z", "duration_s": 600}'
if "$cal" "$tmp/good.csv" --method noise -o "$tmp/good.out.json" --plot "$tmp/plots" > "$tmp/good.txt" 2> "$tmp/good.err"; then
    ok "600 s still: exit 0"
else
    ko "600 s still: $(cat "$tmp/good.err")"
fi
for t in accel gyro; do
    f=$tmp/plots/allan_$t.png
    [ -s "$f" ] && [ "$(head -c 8 "$f" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] &&
        [ "$(stat -c %s "$f")" -gt 20000 ] && ok "--plot: allan_$t.png is a PNG" || ko "--plot: allan_$t.png"
done
grep -q '^accel.x  N ' "$tmp/good.txt" && grep -q '^gyro.0   N ' "$tmp/good.txt" &&
    ok "report: a line per sensor" || ko "report: $(head -5 "$tmp/good.txt")"
/usr/bin/python3 - "$tmp/good.out.json" <<'PY' && ok "allan blocks: 4 curves on tau_s, 4 coefficients each, noise" || ko "allan blocks"
import json, sys
c = json.load(open(sys.argv[1]))
for t in ("accel", "gyro"):
    a = c[t]["allan"]
    assert len(a["adev"]) == 4 and all(len(x) == len(a["tau_s"]) for x in a["adev"])
    for k in ("white", "bias_instability", "random_walk"):
        assert len(a[k]) == 4 and all(v >= 0 for v in a[k])
    assert all(v > 0 for v in c[t]["noise"])
assert c["report"]["method"] == "noise" and len(c["report"]["sensors"]) == 8
PY
"$bin/sins-replay" --cal "$tmp/good.out.json" "$tmp/good.csv" -o "$tmp/good.replay.csv" &&
    ok "sins-replay admits the result" || ko "sins-replay refuses the result"
# the base's fields are kept
"$cal" "$tmp/good.csv" --method noise --base "$tmp/good.true.json" -o "$tmp/based.json" > /dev/null &&
    /usr/bin/python3 -c "
import json, sys
a, b = json.load(open('$tmp/based.json')), json.load(open('$tmp/good.true.json'))
assert a['accel']['bias'] == b['accel']['bias'] and a['gyro']['scale'] == b['gyro']['scale']
assert a['accel']['pos_m'] == b['accel']['pos_m'] if 'pos_m' in b['accel'] else True
" && ok "--base: its scales, biases and positions are kept" || ko "--base"

# accel only
grep -v '^#' "$tmp/good.csv" | cut -d, -f1-5 > "$tmp/body"
{ grep '^#' "$tmp/good.csv"; cat "$tmp/body"; } > "$tmp/acc.csv"
"$cal" "$tmp/acc.csv" --method noise -o "$tmp/acc.json" > /dev/null &&
    /usr/bin/python3 -c "
import json; c = json.load(open('$tmp/acc.json')); assert 'allan' in c['accel'] and 'gyro' not in c" &&
    ok "accel-only recording: the accel triad only" || ko "accel only"

# too short
scen short 100 '{"type": "static", "face_up": "+z", "duration_s": 5}'
refused "5 s recording" "short.csv: too short for the cluster times: 500 rows, 5.00 s" \
    "$cal" "$tmp/short.csv" --method noise -o "$tmp/out.json"
# motion in the middle: a turn at 120-122 s, named by time and line
scen moving 100 '{"type": "static", "face_up": "+z", "duration_s": 120},
  {"type": "rotate", "rate_dps": [0, 0, 20], "duration_s": 2},
  {"type": "static", "face_up": "+z", "move_s": 1, "duration_s": 177}'
refused "motion at 120-123 s" "moving.csv:1[0-9]{4}: motion at t = 1(19|20)\.[0-9]+-12[2-4]\.[0-9]+ s.*longest still stretch is t = 1[2-3][0-9]\.[0-9]+-300\.00 s" \
    "$cal" "$tmp/moving.csv" --method noise -o "$tmp/out.json"
line=$(grep -o 'moving.csv:[0-9]*' "$tmp/stderr" | cut -d: -f2)
row=$(sed -n "${line}p" "$tmp/moving.csv" | cut -d, -f1)
[ -n "$row" ] && [ "$row" -ge 119000000 ] && [ "$row" -le 121000000 ] &&
    ok "the motion's line is its first row (t_us $row)" || ko "motion line $line: $row"
# one pose tilted by a bump (a mean jump, no rotation left): still found
scen bump 100 '{"type": "static", "face_up": "+z", "duration_s": 100},
  {"type": "static", "rpy_deg": [3, 0, 0], "move_s": 0.2, "duration_s": 100}'
refused "a 3 deg bump at 100 s" "bump.csv:[0-9]+: motion at t = (99|100)\.[0-9]+" \
    "$cal" "$tmp/bump.csv" --method noise -o "$tmp/out.json"
# no rate
sed '/^# rate_hz=/d' "$tmp/good.csv" > "$tmp/norate.csv"
refused "no rate_hz" "norate.csv:[0-9]+: .*rate_hz" "$cal" "$tmp/norate.csv" --method noise -o "$tmp/out.json"
# the rate does not match the rows
sed 's/^# rate_hz=100$/# rate_hz=200/' "$tmp/good.csv" > "$tmp/rate200.csv"
refused "rate_hz=200 on 100 Hz rows" "rate200.csv: the rows are 10000.0 us apart on average, but rate_hz=200" \
    "$cal" "$tmp/rate200.csv" --method noise -o "$tmp/out.json"
# rows missing (a gap)
scen gap 100 '{"type": "static", "face_up": "+z", "duration_s": 100}' \
    '{"kind": "missing", "t_s": 50, "duration_s": 0.5}'
refused "a 0.5 s gap" "gap.csv:[0-9]+: rows missing: t_us jumps by 510000 us after 49.99" \
    "$cal" "$tmp/gap.csv" --method noise -o "$tmp/out.json"
# a bad base
printf '{"format": "sins-cal/1",\n "g_mps2": 12}\n' > "$tmp/bad.base.json"
refused "a base out of range" "bad.base.json:2: " "$cal" "$tmp/good.csv" --method noise --base "$tmp/bad.base.json" -o "$tmp/out.json"
refused "a base that does not exist" "nope.json: " "$cal" "$tmp/good.csv" --method noise --base "$tmp/nope.json" -o "$tmp/out.json"
# usage
refused "no -o" "^usage: sins-calib STILL.csv --method noise" "$cal" "$tmp/good.csv" --method noise
refused "unknown option" "unknown option '--fast'" "$cal" "$tmp/good.csv" --method noise --fast -o "$tmp/out.json"
refused "--plot with standard output" "--plot: needs -o to name a file" \
    "$cal" "$tmp/good.csv" --method noise -o - --plot "$tmp/p2"
# a failed run leaves an older output as it was
echo '{"old": 1}' > "$tmp/keep.json"
"$cal" "$tmp/short.csv" --method noise -o "$tmp/keep.json" 2> /dev/null
[ "$(cat "$tmp/keep.json")" = '{"old": 1}' ] && ok "a refused run keeps an older output" || ko "older output clobbered"
check_done
