#!/usr/bin/env bash
# make demo's script end to end (the tools of the host build: about a minute
# with the sanitizers): the report has its sections and sane numbers, the
# plots are PNG files.
#   test_demo.sh SOURCE_DIR BIN_DIR
set -uo pipefail
src=$1
export SINS_BIN=$2
. "$(dirname "$0")/../lib/check.sh"
DEMO_OUT=$tmp "$src/scripts/demo.sh" > "$tmp/stdout" 2> "$tmp/stderr"
rc=$?
[ $rc -eq 0 ] && ok "demo.sh exits 0" || { ko "demo.sh rc=$rc: $(tail -5 "$tmp/stderr")"; }
r=$tmp/report.txt
cmp -s "$r" "$tmp/stdout" && ok "report on stdout and in report.txt" || ko "report.txt vs stdout"
for s in "1. Calibration" "2. |a| - g per pose" "3. Flight" "flagged:" "isolated:" "threshold k*sigma" \
         "Navigation increments" "attitude drift < summing / 10"; do
    grep -qF -- "$s" "$r" && ok "section '$s'" || ko "section '$s' missing"
done
grep -q '^demo: ' "$tmp/stderr" && ! grep -q '^demo: ' "$tmp/stdout" && ok "progress on stderr only" ||
    ko "progress messages"
# |a| - g: worst pose mean before calibration > 0.1, after < 0.005 m/s^2
awk '/worst \|mean\|/ { b = $4 + 0; a = $6 + 0 } END { exit !(b > 0.1 && a < 0.005) }' "$r" &&
    ok "|a| - g: worst before > 0.1, after < 0.005 m/s^2" || ko "|a| - g: $(grep worst "$r")"
# accel scale found within 0.1 % and biases within 3 counts of the truth
awk '/^   accel\.[xyz0] / { p = $4 < 0 ? -$4 : $4; d = $5 - $6; d = d < 0 ? -d : d;
     n++; if (p > 1000 || d > 3) bad = 1 } END { exit !(n == 4 && !bad) }' "$r" &&
    ok "accel scales within 1000 ppm, biases within 3 counts" || ko "calibration table"
# the fault shifts ra by the expected amount (within 5 %), and not before it
awk '/expected shift of ra/ { e = $(NF-1) + 0 } /^   ra .* before/ { b = $4 + 0 } /^   ra .* after/ { a = $4 + 0 }
     END { d = a - e; d = d < 0 ? -d : d; bb = b < 0 ? -b : b; exit !(e < -0.1 && d < 0.05 * -e && bb < 0.02) }' "$r" &&
    ok "ra moves by the fault's expected shift after it, ~0 before" || ko "ra shift: $(grep '^   ra' "$r")"
# the detector: no false alarm before the fault, the right sensor isolated,
# the reconfigured output's |f| error within 1.5 times the healthy one
awk '/parity flag \(bit/ { n++; if ($6 != 0) bad = 1 } END { exit !(n == 2 && !bad) }' "$r" &&
    ok "no parity false alarm before the fault" || ko "false alarms: $(grep 'parity flag' "$r")"
grep -q '^   isolated: accel.y first at' "$r" && ok "accel.y isolated" || ko "isolation: $(grep isolated "$r")"
awk '/reconfigured \(bit 12\)/ { for (i = 1; i <= NF; i++) { if ($i == "rms") { v[++k] = $(i + 1) + 0 } } }
     END { exit !(k == 2 && v[1] <= 1.5 * v[2]) }' "$r" &&
    ok "reconfigured output error <= 1.5 x healthy" || ko "reconfiguration: $(grep reconfigured "$r")"
# 4. noise characterisation: a line per sensor with N within 5 % of the truth, the Allan plots
awk '/^    (accel|gyro)\.[xyz0] / { n++; t = $3; gsub(/[()]/, "", t); d = $2 / t; if (d < 0.95 || d > 1.05) bad = 1 }
     END { exit !(n == 8 && !bad) }' "$r" && ok "noise: 8 sensors, N within 5 % of the truth" ||
    ko "noise table: $(grep -A10 '^4. Noise' "$r")"
# issue 11: the thermal section, compensated warm-up without alarms, the
# residual's worst mean per 5 C at most 0.3 mg / 0.003 deg/s once compensated
grep -qF "== Thermal calibration and compensation" "$r" && ok "section 'Thermal calibration'" || ko "thermal section missing"
grep -q '^compensated *: parity flagged on 0.0 % of samples, a sensor isolated on 0.0 %' "$r" &&
    ok "thermal: no alarm once compensated" || ko "thermal alarms: $(grep 'parity flagged on' "$r")"
awk '/^largest mean per 5 C:/ { a = $9 + 0; g = $14 + 0; n++ } END { exit !(n == 1 && a <= 0.3 && g <= 0.003) }' "$r" &&
    ok "thermal: residual means within 0.3 mg, 0.003 deg/s" || ko "thermal residuals: $(grep "^largest mean per 5 C" "$r")"
# issue 12 item 4: the board's own procedure over CAN fits its gyros from
# the ten turns (axes within 300 urad of the truth, the issue's target) and
# the flight with that calibration leaves both parity checks quiet in turns
grep -q '^   EV_GYRO: fitted from 10 turns' "$r" && ok "board calibration: EV_GYRO fitted from 10 turns" ||
    ko "board EV_GYRO: $(grep EV_GYRO "$r")"
awk '/^   board gyro\.[xyz0] / { n++; if ($3 > 300) bad = 1 } END { exit !(n == 4 && !bad) }' "$r" &&
    ok "board calibration: gyro axes within 300 urad" || ko "board gyro axes: $(grep '^   board gyro' "$r")"
grep -q "^     board's calibration (gyros fitted): accel 0, gyro 0 " "$r" &&
    grep -q "^   board's own calibration: both parity checks quiet in the turns" "$r" &&
    ok "board calibration: no parity alarm in the flight's turns" || ko "board flight: $(grep -A4 'parity alarms in' "$r")"
# ... and its gyro check sees a 0.15 deg/s gyro bias step in the flight within 0.5 s
awk '/^     flagged .* with the board.s calibration/ { n++; if ($2 + 0 > 0.5 || $2 == "never") bad = 1 }
     END { exit !(n == 1 && !bad) }' "$r" && ok "board calibration: a small gyro fault flagged within 0.5 s" ||
    ko "board gyro fault: $(grep -B1 'with the six faces only$' "$r")"
for p in poses residual allan_accel allan_gyro residual_vs_temp thermal_fit; do
    [ "$(head -c 8 "$tmp/$p.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] &&
        [ "$(stat -c %s "$tmp/$p.png")" -gt 20000 ] && ok "$p.png is a PNG" || ko "$p.png"
done
# what the plots claim, against the data (tests/sim/test_plots.py)
while IFS= read -r line; do
    case $line in ok\ \ \ *) ok "${line#ok   }" ;; FAIL\ *) ko "${line#FAIL }" ;; esac
done < <(/usr/bin/python3 "$(dirname "$0")/test_plots.py" "$tmp" 2>&1)
# report section 4: a K marked '*' (not resolved) has the note that says so
if grep -qE '^    (accel|gyro)\.[xyz0] .*[0-9]\* \(' "$r"; then
    grep -q '^   \* K not resolved for ' "$r" && ok "report section 4: the unresolved K are said so" ||
        ko "report section 4: K marked unresolved without the note"
else
    ok "report section 4: every K resolved"
fi
check_done
