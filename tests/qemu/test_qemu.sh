#!/usr/bin/env bash
# The same core on an emulated Cortex-M4: every recording v1 under
# tests/data/ and tests/golden/ (found by its first line, with its
# calibration R.cal.json, or X.cal.json for X.rec.csv, or cal.json beside
# it when there is one), plus
# generated edge cases, run through sins-replay (host) and sins-qemu.elf
# (mps2-an386, semihosting); the outputs must be byte-identical.
#   test_qemu.sh HOST_BIN CROSS_BIN SRC_ROOT
set -uo pipefail
hbin=$1
xbin=$2
root=$3
elf=$(cd "$xbin" 2>/dev/null && pwd)/sins-qemu.elf
. "$(dirname "$0")/../lib/check.sh"
[ -f "$elf" ] || { echo "FAIL $elf missing (make cross)"; exit 1; }

qemu() { # args... (run from $tmp: semihosting paths are relative to it)
    (cd "$tmp" && timeout 120 qemu-system-arm -M mps2-an386 -nographic -monitor none \
        -serial none -semihosting-config enable=on,target=native -kernel "$elf" -append "$*")
}

# compare NAME REC [CAL.json [dronecan]]: the rows, the increments rows and
# the CAN frames sent (sins protocol, or DroneCAN) must be byte-identical
compare() {
    local name=$1 rec=$2 cal=${3:-} proto=${4:-sins}
    cp "$rec" "$tmp/in.csv"
    local hargs=() qcal=""
    if [ -n "$cal" ]; then
        "$hbin/../tests/sins-cal2txt" "$cal" "$tmp/cal.txt" || { ko "$name: sins-cal2txt"; return; }
        hargs=(--cal "$cal")
        qcal=cal.txt
    fi
    local qproto=""
    [ "$proto" = dronecan ] && qproto=--dronecan
    "$hbin/sins-replay" "${hargs[@]}" --increments "$tmp/host.inc" --can-out "$tmp/host.can" \
        --can-proto "$proto" "$tmp/in.csv" -o "$tmp/host.csv" 2> "$tmp/herr"
    local hrc=$?
    rm -f "$tmp/qemu.csv" "$tmp/qemu.inc" "$tmp/qemu.can"
    qemu --inc qemu.inc --can qemu.can $qproto in.csv qemu.csv $qcal 2> "$tmp/qerr"
    local qrc=$?
    if [ $hrc -ne 0 ]; then
        # host refused the input: the target must refuse it too, same reason
        if [ $qrc -eq 2 ] && grep -q "$(sed 's/.*: //' "$tmp/herr" | head -1)" "$tmp/qerr"; then
            ok "$name: refused on both ($(head -1 "$tmp/herr"))"
        else
            ko "$name: host rc=$hrc, qemu rc=$qrc: $(cat "$tmp/herr" "$tmp/qerr")"
        fi
        return
    fi
    if [ $qrc -eq 0 ] && [ -s "$tmp/host.csv" ] && cmp -s "$tmp/host.csv" "$tmp/qemu.csv" &&
       cmp -s "$tmp/host.inc" "$tmp/qemu.inc" && cmp -s "$tmp/host.can" "$tmp/qemu.can"; then
        ok "$name: $(($(wc -l < "$tmp/host.csv") - 1)) rows, $(($(wc -l < "$tmp/host.inc") - 1)) increments, $(wc -l < "$tmp/host.can") $proto frames byte-identical"
    else
        ko "$name: qemu rc=$qrc $(cat "$tmp/qerr"); $(cmp "$tmp/host.csv" "$tmp/qemu.csv" 2>&1 | head -1) $(cmp "$tmp/host.inc" "$tmp/qemu.inc" 2>&1 | head -1) $(cmp "$tmp/host.can" "$tmp/qemu.can" 2>&1 | head -1)"
    fi
}

found=0
while IFS= read -r rec; do
    [ "$(head -c 19 "$rec")" = "# sins-recording v1" ] || continue
    found=$((found + 1))
    cal=""
    for c in "${rec%.csv}.cal.json" "${rec%.rec.csv}.cal.json" "$(dirname "$rec")/cal.json"; do
        if [ -f "$c" ]; then cal=$c; break; fi
    done
    rel=${rec#"$root"/}
    compare "$rel (no cal)" "$rec"
    [ -n "$cal" ] && compare "$rel (cal ${cal#"$root"/})" "$rec" "$cal"
    [ -n "$cal" ] && compare "$rel (cal, DroneCAN)" "$rec" "$cal" dronecan
done < <(find "$root/tests/data" "$root/tests/golden" -name '*.csv' 2>/dev/null | sort)
[ $found -gt 0 ] && ok "$found recordings found" || ko "no recordings found"

# generated edge cases: saturation in and out, missing sensors, large times
demo=$root/tests/data/demo_poses.cal.json
printf '# sins-recording v1\n# rate_hz=1000\n# accel_fs_counts=4000\n# gyro_fs_counts=30000\nt_us,ax,ay,az,a0,gx,gy,gz,g0\n' > "$tmp/sat.csv"
awk 'BEGIN { srand(7); for (i = 0; i < 2000; i++) { printf "18446744073709%06d", i;
     for (j = 0; j < 8; j++) printf ",%d", int((rand() - 0.5) * 70000); printf "\n" } }' >> "$tmp/sat.csv"
compare "generated: saturation, 64-bit times" "$tmp/sat.csv" "$demo"
compare "generated: saturation, 64-bit times, DroneCAN" "$tmp/sat.csv" "$demo" dronecan
# coning and sculling (the increments' own test motion, 3 s)
"$hbin/sins-coning" --seconds 3 --quiet --rec "$tmp/coning.csv" > /dev/null
compare "generated: coning + sculling" "$tmp/coning.csv"
compare "generated: coning + sculling, DroneCAN" "$tmp/coning.csv" "" dronecan
# thermal compensation (issue 11): a board warming -10 -> +55 C in 8 s with
# its thermal truth; the same with a temperature column missing (the site at
# t_ref, flagged) and without any
cat > "$tmp/warm.json" <<'EOF2'
{"format": "sins-scenario/1", "rate_hz": 1000, "seed": 4,
 "temperature": {"profile": "warmup", "start_c": -10, "end_c": 55, "tau_s": 2, "lag_s": [0, 0.5, 1, 2]},
 "accel": {"all": {"noise_counts": 4.5, "bias_tc": [0.6, 0.004, -2e-5], "scale_tc": [5e-5, 2e-7, -1e-9]},
           "y": {"bias": -30, "bias_tc": [-0.5, 0.003]}},
 "gyro": {"all": {"noise_counts": 0.75, "bias_tc": [0.08, -0.0004]}},
 "segments": [{"type": "flight", "duration_s": 8}]}
EOF2
"$hbin/sins-sim" "$tmp/warm.json" -o "$tmp/warm.csv" --cal-out "$tmp/warm.cal.json"
compare "generated: thermal compensation, warm-up" "$tmp/warm.csv" "$tmp/warm.cal.json"
awk -F, 'BEGIN { OFS = "," } /^#/ { print; next } { NF = NF - 1; print }' "$tmp/warm.csv" > "$tmp/warm3.csv"
compare "generated: thermal compensation, temp_0 missing" "$tmp/warm3.csv" "$tmp/warm.cal.json"
awk -F, 'BEGIN { OFS = "," } /^#/ { print; next } { NF = NF - 4; print }' "$tmp/warm.csv" > "$tmp/warm0.csv"
compare "generated: thermal model, no temperatures" "$tmp/warm0.csv" "$tmp/warm.cal.json"
# gyro g-sensitivity (issue 23): a tilting, turning flight whose gyros see
# 0.05-0.2 deg/s per g, with its truth's gsens; the same recording with the
# gyros pushed to full scale (the compensation's saturation), and with gsens
# at the admission's limit
cat > "$tmp/gs.json" <<'EOF2'
{"format": "sins-scenario/1", "rate_hz": 1000, "seed": 23,
 "accel_lsb_per_g": 8192, "accel_fs_counts": 131071, "gyro_lsb_per_dps": 131, "gyro_fs_counts": 262143,
 "accel": {"all": {"noise_counts": 3}},
 "gyro": {"all": {"noise_counts": 4, "gsens_dps_per_g": [0.05, -0.1, 0.2]},
          "y": {"gsens_dps_per_g": [-0.2, 0.15, 0.02]}, "0": {"gsens_dps_per_g": [0.1, 0.1, -0.1]}},
 "segments": [{"type": "flight", "duration_s": 4, "intensity": 2}]}
EOF2
"$hbin/sins-sim" "$tmp/gs.json" -o "$tmp/gs.csv" --cal-out "$tmp/gs.cal.json"
compare "generated: gyro g-sensitivity, tilting flight" "$tmp/gs.csv" "$tmp/gs.cal.json"
awk -F, 'BEGIN { OFS = "," } /^#/ || /^t_us/ { print; next } NR % 7 == 0 { $6 = 262143; $9 = -262143 } { print }' \
    "$tmp/gs.csv" > "$tmp/gssat.csv"
compare "generated: gyro g-sensitivity, gyros at full scale" "$tmp/gssat.csv" "$tmp/gs.cal.json"
sed 's/"gsens": \[/"gsens": [[0.01, -0.01, 0.01], [-0.01, 0.01, -0.01], [0.01, 0.01, 0.01], [-0.01, -0.01, -0.01]], "gsens_was": [/' \
    "$tmp/gs.cal.json" > "$tmp/gsmax.cal.json"
compare "generated: gyro g-sensitivity at its limit" "$tmp/gs.csv" "$tmp/gsmax.cal.json"
printf '# sins-recording v1\n# rate_hz=100\nt_us,az,ay,ax,gx,gy,gz\n10,4096,0,0,1,2,3\n20,0,4096,0,-4,5,6\n' > "$tmp/nodiag.csv"
compare "generated: no diagonal sensors" "$tmp/nodiag.csv" "$demo"
compare "generated: no diagonal sensors, no cal" "$tmp/nodiag.csv"
printf '# sins-recording v1\n# rate_hz=100\nt_us,ax,ay,az\n10,1,2,3\n20,1,2\n' > "$tmp/bad.csv"
compare "generated: bad row" "$tmp/bad.csv"

# the target refuses a malformed calibration text
printf 'sins-caltxt/1\n 9.8 1 1\n 1 2\n' > "$tmp/badcal.txt"
cp "$root/tests/data/demo_poses.csv" "$tmp/in.csv"
qemu in.csv q.csv badcal.txt 2> "$tmp/qerr"
rc=$?
[ $rc -eq 2 ] && grep -q 'badcal.txt:1: malformed' "$tmp/qerr" && ok "malformed calibration text: exit 2" ||
    ko "malformed calibration text rc=$rc $(cat "$tmp/qerr")"

check_done
