#!/usr/bin/env bash
# The inter-chip skew from a replayed recording alone (issue 21 item 2):
# sins-sim makes a vibrating, manoeuvring board whose chip B (a0, g0,
# temp_0) samples chip_b_skew_us after chip A; sins-replay runs the
# firmware over it with the true calibration and reports the skew it
# estimated (--skew-report). Against the scenario's truth: within 5 % (the
# centred derivative's response, docs/fdi.md) and 6 standard deviations;
# with no skew, none is found (sd_ns=0) and the output's bytes are those
# of a replay without the report.   test_skew_replay.sh BIN_DIR
set -uo pipefail
bin=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
scen() { # $1: the sampling object
    cat <<JSON
{"format": "sins-scenario/1", "rate_hz": 1000, "accel_lsb_per_g": 4096, "gyro_lsb_per_dps": 16.4,
 "accel": {"all": {"noise_counts": 4.5}}, "gyro": {"all": {"noise_counts": 0.75}},
 "vibration": {"rpm": 6000, "rpm_end": 6600, "rpm_ramp_s": 1000, "harmonics": [
    {"order": 1, "accel_g": [0.05, 0.05, 0.1], "rate_dps": [0.5, 0.5, 0.3]},
    {"order": 2, "accel_g": [0.02, 0.02, 0.05], "rate_dps": [0.2, 0.2, 0.2], "phase_deg": 40}],
   "broadband": {"band_hz": [20, 400], "accel_g_rms": [0.03, 0.03, 0.03], "rate_dps_rms": [0.2, 0.2, 0.2], "tones": 16}},
 $1
 "segments": [{"type": "flight", "duration_s": 40}]}
JSON
}
for us in 0 23.5 40 -15; do
    if [ "$us" = 0 ]; then smp=""; else smp="\"sampling\": {\"chip_b_skew_us\": $us},"; fi
    scen "$smp" > "$tmp/s.json"
    "$bin/sins-sim" "$tmp/s.json" -o "$tmp/rec.csv" --cal-out "$tmp/cal.json" --seed 7 || { echo "FAIL: sins-sim"; exit 1; }
    rep=$("$bin/sins-replay" --cal "$tmp/cal.json" --skew-report "$tmp/rec.csv" -o "$tmp/out.csv") || { echo "FAIL: sins-replay"; exit 1; }
    echo "skew $us us: $rep"
    est=$(echo "$rep" | sed -n 's/^skew_ns=\(-\{0,1\}[0-9]*\) sd_ns=\([0-9]*\)$/\1 \2/p')
    [ -n "$est" ] || { echo "FAIL: no report line"; fail=1; continue; }
    set -- $est
    if ! /usr/bin/python3 -c "
import sys
us, est, sd = float(sys.argv[1]), float(sys.argv[2]) / 1e3, float(sys.argv[3]) / 1e3
if us == 0:
    sys.exit(0 if sd == 0 and est == 0 else 1)
sys.exit(0 if sd > 0 and abs(est - us) <= 0.05 * abs(us) + 6 * sd else 1)" "$us" "$1" "$2"; then
        echo "FAIL: skew $us us estimated as $1 ns (sd $2 ns)"
        fail=1
    fi
    if [ "$us" = 0 ]; then
        "$bin/sins-replay" --cal "$tmp/cal.json" "$tmp/rec.csv" -o "$tmp/out0.csv" || exit 1
        cmp -s "$tmp/out.csv" "$tmp/out0.csv" || { echo "FAIL: --skew-report changed the output"; fail=1; }
    fi
done
[ $fail = 0 ] && echo "PASS"
exit $fail
