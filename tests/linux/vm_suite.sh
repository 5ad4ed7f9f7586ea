#!/bin/bash
# The Linux HAL suite, run inside the tests/vm guest (one boot for all cases):
#   tests/vm/run tests/linux/vm_suite.sh BUILD_BIN_DIR
# sins-linux on vcan0 and the gpio-sim chip, its DRDY line toggled here;
# can-utils and python-can (sins-can) as the peers. Exit 0 when every case
# passed; each case prints PASS or FAIL with the reason.
set -uo pipefail

: "${SINS_VM:?run me through tests/vm/run}"
bin=$(cd "${1:?usage: vm_suite.sh BIN_DIR}" && pwd)
py=/usr/bin/python3
toggle="$SINS_VM_TOOLS/gpiosim-toggle"
data="$SINS_REPO/tests/data"
rec="$data/demo_poses.csv"
rate=$(sed -n "s/^# rate_hz=//p" "$rec")
work=$(mktemp -d)
sim=$SINS_GPIOSIM_DIR
failed=()
lpid=

pass() { echo "linux-vm: PASS [${SECONDS}s] $1"; }
fail() { echo "linux-vm: FAIL [${SECONDS}s] $1: ${2:-}"; failed+=("$1"); }

# Start sins-linux in the background (extra options in "$@"), stderr to $work/err.
start_linux() {
    : > "$work/err"
    "$bin/sins-linux" --can "$SINS_CAN" --gpiochip "$SINS_GPIOCHIP" --drdy IMU_DRDY \
        --fault IMU_FAULT --status IMU_STATUS --recording "$rec" "$@" 2> "$work/err" &
    lpid=$!
    local i
    for ((i = 0; i < 200; i++)); do
        grep -q 'running on' "$work/err" && return 0
        kill -0 "$lpid" 2>/dev/null || break
        sleep 0.05
    done
    echo "sins-linux did not start: $(cat "$work/err")"
    return 1
}

# SIGTERM and wait; returns sins-linux's exit status.
stop_linux() {
    kill -TERM "$lpid" 2>/dev/null
    local rc=0
    wait "$lpid" || rc=$?
    lpid=
    return $rc
}

# Value of a counter in the final stats line (e.g. stat edges).
stat() { sed -n "s/.*[ ]$1=\([0-9]*\).*/\1/p" "$work/err" | tail -1; }

# ---- 1. a missing interface, chip or line: exit 2 with a clear message ----
check_exit2() {
    local name=$1 want=$2
    shift 2
    local out rc=0
    out=$("$bin/sins-linux" "$@" --recording "$rec" 2>&1) || rc=$?
    if [[ $rc -eq 2 && $out == *"$want"* ]]; then
        pass "$name"
    else
        fail "$name" "rc=$rc out='$out'"
    fi
}
base=(--gpiochip "$SINS_GPIOCHIP" --drdy IMU_DRDY --fault IMU_FAULT)
check_exit2 "missing interface" "CAN interface 'nosuch0': No such device" --can nosuch0 "${base[@]}"
check_exit2 "missing chip" "GPIO chip 'nochip': not found" --can "$SINS_CAN" --gpiochip nochip --drdy 0 --fault 1
check_exit2 "missing line name" "GPIO line 'NO_SUCH_LINE'" --can "$SINS_CAN" --gpiochip "$SINS_GPIOCHIP" --drdy NO_SUCH_LINE --fault 1
check_exit2 "missing line number" "GPIO line '99'" --can "$SINS_CAN" --gpiochip "$SINS_GPIOCHIP" --drdy 0 --fault 99

# ---- 2. every DRDY edge latches the next row: rows equal sins-replay's ----
# gpio-sim under TCG merges or drops a few edges (a pulse whose two writes
# land before the simulated interrupt runs): the rig, not sins-linux. So the
# cases require one sample per edge the kernel delivered (stats: edges), and
# at least half of the pulses seen (about 80 % are, under TCG).
"$bin/sins-replay" "$rec" -o "$work/ref.csv" || fail "reference replay" "sins-replay failed"
n=300
if start_linux --out "$work/rows.csv"; then
    "$toggle" -n $n -r 200
    sleep 0.3
    fault_during=$(<"$sim/sim_gpio1/value")
    status_during=$(<"$sim/sim_gpio2/value")
    rc=0
    stop_linux || rc=$?
    rows=$(wc -l < "$work/rows.csv")
    if [[ $rc -ne 0 ]]; then
        fail "edges pace the samples" "exit $rc: $(cat "$work/err")"
    elif [[ $(stat edges) != "$rows" || $rows -lt $((n / 2)) || $rows -gt $n ]]; then
        fail "edges pace the samples" "edges=$(stat edges) rows=$rows, want one row per edge, ~$n"
    elif ! diff <(cut -d, -f2- "$work/rows.csv") <(sed -n "2,$((rows + 1))p" "$work/ref.csv" | cut -d, -f2-) > "$work/diff"; then
        fail "edges pace the samples" "rows differ from sins-replay: $(head -4 "$work/diff")"
    elif ! awk -F, 'NR > 1 && $1 <= p { exit 1 } { p = $1 }' "$work/rows.csv"; then
        fail "edges pace the samples" "edge timestamps not increasing"
    else
        pass "edges pace the samples ($rows of $n pulses seen as edges, one row each, equal to sins-replay's)"
    fi
    # FAULT follows the fault flags of the last sample; STATUS is low without a calibration.
    last=$(tail -1 "$work/rows.csv" | awk -F, '{ print $NF }')
    want_fault=$(( (last & 0x1c0ff3) != 0 ? 1 : 0 ))  # SINS_F_FAULT_LINE_MASK
    if [[ $fault_during == "$want_fault" && $status_during == 0 && $(<"$sim/sim_gpio1/value") == 0 ]]; then
        pass "FAULT and STATUS lines (fault=$fault_during for flags $last, status=0 uncalibrated, low after exit)"
    else
        fail "FAULT and STATUS lines" "fault=$fault_during want $want_fault (flags $last), status=$status_during"
    fi
    grep -q 'stopped by signal' "$work/err" && pass "SIGTERM: clean exit 0" || fail "SIGTERM: clean exit" "$(tail -2 "$work/err")"
fi

# ---- 2c. issue 21: --raw-out, the full-rate raw recording ----
# One row per sample with the counts the application read: with a
# recording source, the recording's own rows (sensor columns by name), in
# the board's units its header states.
if start_linux --raw-out "$work/raw.csv"; then
    "$toggle" -n 200 -r 200
    sleep 0.3
    rc=0
    stop_linux || rc=$?
    if [[ $rc -ne 0 ]]; then
        fail "--raw-out" "exit $rc: $(tail -2 "$work/err")"
    elif out=$("$py" - "$work/raw.csv" "$rec" "$(stat edges)" <<'PY' 2>&1
import sys
def rows(path):
    meta, cols, out = {}, None, []
    for line in open(path):
        line = line.strip()
        if line.startswith("#"):
            if "=" in line:
                k, v = line[2:].split("=", 1)
                meta[k] = v
        elif cols is None:
            cols = line.split(",")
        else:
            out.append(dict(zip(cols, line.split(","))))
    return meta, cols, out
rm, rc_, rr = rows(sys.argv[1])
sm, sc, sr = rows(sys.argv[2])
edges = int(sys.argv[3])
names = ["ax", "ay", "az", "a0", "gx", "gy", "gz", "g0"]
assert len(rr) == edges and len(rr) > 50, "rows %d, edges %d" % (len(rr), edges)
bad = sum(any(r[k] != s[k] for k in names if k in s) for r, s in zip(rr, sr))
assert bad == 0, "%d rows differ from the recording's" % bad
assert rm["accel_lsb_per_g"] == sm["accel_lsb_per_g"] and rm["rate_hz"] == sm["rate_hz"], (rm, sm)
print("%d rows, equal to the recording's" % len(rr))
PY
); then
        pass "--raw-out: $out"
    else
        fail "--raw-out" "$out"
    fi
fi

# ---- 2b. a write error of --out in the middle of the run ----
# Files limited to 4 KiB (ulimit -f, SIGXFSZ ignored: the write fails with
# EFBIG), rows buffered 16 KiB at a time: the first flush fails mid-run.
# Then a full disk (a 64 KiB tmpfs: ENOSPC). Each: exit 2 (issue 10, as the
# other tools), "FILE: write error: ...", no rows file and no temporary, an
# older file kept.
write_error_case() { # $1 what, $2 rows file, $3 the expected strerror, $4 ulimit -f or "unlimited"
    echo older > "$2"
    : > "$work/err"
    (trap '' XFSZ && ulimit -f "$4" && exec "$bin/sins-linux" --can "$SINS_CAN" --gpiochip "$SINS_GPIOCHIP" \
        --drdy IMU_DRDY --fault IMU_FAULT --recording "$rec" --out "$2") 2> "$work/err" &
    lpid=$!
    for ((i = 0; i < 200; i++)); do
        grep -q 'running on' "$work/err" && break
        sleep 0.05
    done
    "$toggle" -n 500 -r 200
    sleep 0.3
    rc=0
    stop_linux || rc=$?
    if [[ $rc -eq 2 ]] && grep -qx "$2: write error: $3" "$work/err" &&
        [[ $(<"$2") == older ]] && ! ls "$2".tmp.* > /dev/null 2>&1 &&
        (( $(stat edges) * 60 > 16384 )); then
        pass "--out $1 mid-run: exit 2, '$(grep 'write error' "$work/err")', older file kept, no temporary"
    else
        fail "--out $1 mid-run" "rc=$rc edges=$(stat edges) $(grep -v '^sins-linux: ' "$work/err" | head -3)"
    fi
}
write_error_case "write error" "$work/full.csv" "File too large" 4
mkdir -p "$work/small"
if mount -t tmpfs -o size=64k tmpfs "$work/small"; then
    # the older file fills some of it; the rows (60 bytes each, 500 edges) need more than is left
    head -c 52000 /dev/zero > "$work/small/pad"
    write_error_case "full disk" "$work/small/full.csv" "No space left on device" unlimited
    umount "$work/small"
else
    fail "--out full disk mid-run" "cannot mount a small tmpfs in the guest"
fi

# ---------------------------------------------------------------------------
# The cases below need the board's CAN protocol (branch can: canp.c).
check="$py $SINS_REPO/tests/linux/vm_check.py"
sc="$bin/sins-can"
dbc="$SINS_REPO/docs/can/sins.dbc"
pulse="$bin/../tests/drdy_pulse"
pull="$sim/sim_gpio0/pull"

# Start candump -L into $1, for the board's identifiers only (a kernel
# filter: a flood of other frames does not overflow candump's socket).
start_dump() {
    candump -L "$SINS_CAN,100:7E0" > "$1" 2>/dev/null &
    dpid=$!
    sleep 0.3
}
stop_dump() { sleep 0.3; kill "$dpid" 2>/dev/null; wait "$dpid" 2>/dev/null; }

# A command frame from its 8 bytes minus the CRC (hex, 14 digits), CRC added.
cmd_frame() { $py -c "import sys; sys.path.insert(0, '$SINS_REPO/tests/linux'); import vm_check as v; sc = v.load_sins_can('$sc'); d = bytes.fromhex('$1'); print('%s#%s' % ('$2', (d + bytes([sc.frame_crc(int('$2', 16), d)])).hex()))"; }

# ---- 3. output frames: rate, counters, checksums, values (DBC-decoded) ----
if [[ -f $dbc ]]; then
    decim=5 n=500
    start_dump "$work/dump4.log"
    if start_linux --decim $decim --out "$work/rows4.csv"; then
        "$pulse" "$pull" $n 200 > /dev/null
        sleep 0.3
        stop_linux
        stop_dump
        if out=$($check frames "$sc" "$dbc" "$work/dump4.log" "$work/rows4.csv" $decim --rate "$rate"); then
            pass "output frames at 1/$decim of the samples ($out)"
        else
            fail "output frames" "$out"
        fi
        "$sc" decode --dbc "$dbc" "$work/dump4.log" > "$work/dec4.json" 2>&1
        if [[ $(grep -c '"name": "SINS_ACCEL_XY", "crc_ok": true' "$work/dec4.json") -ge 10 ]]; then
            pass "sins-can decode of the capture"
        else
            fail "sins-can decode of the capture" "$(head -2 "$work/dec4.json")"
        fi
    fi

    # ---- 4. a malformed and an unknown command: ignored, counted ----
    start_dump "$work/dump5.log"
    if start_linux --decim 0; then
        good=$(cmd_frame 06100000000000 110)    # STATUS, counter 1: answered
        unknown=$(cmd_frame 2A200000000000 110) # command 0x2A: unknown
        badcrc=$(cmd_frame 06300000000000 110)  # STATUS, counter 3, CRC then spoilt
        last=${badcrc: -2}
        badcrc=${badcrc%??}$(printf '%02x' $((0x$last ^ 0xFF)))
        cansend "$SINS_CAN" 110#0620             # DLC 2: malformed
        cansend "$SINS_CAN" "$unknown"
        cansend "$SINS_CAN" "$badcrc"
        cansend "$SINS_CAN" "$good"
        "$pulse" "$pull" 20 200 > /dev/null
        # Error frames (CAN_ERR_FLAG): a controller problem, then bus-off.
        cansend "$SINS_CAN" 20000004#0004000000000000
        cansend "$SINS_CAN" 20000040#0000000000000000
        "$pulse" "$pull" 20 200 > /dev/null
        sleep 0.5
        stop_linux
        stop_dump
        if [[ $(stat err_frames) == 2 && $(stat bus_off) == 1 && $(stat reopens) -ge 1 ]] &&
            grep -q 'bus-off; retrying' "$work/err"; then
            pass "error frames counted (err_frames=2, bus_off=1), bus-off handled by a reopen"
        else
            fail "error frames" "$(grep -E 'samples=|retry' "$work/err")"
        fi
        replies=$(grep -c "$SINS_CAN 111#" "$work/dump5.log")
        if grep -q 'rej_dlc=1 rej_crc=1 rej_cmd=1' "$work/err" && grep -q 'rx_cmd=1 ' "$work/err" &&
            [[ $replies == 1 ]]; then
            pass "malformed, bad-CRC and unknown commands ignored and counted; a good one answered"
        else
            fail "malformed and unknown commands" "replies=$replies $(grep protocol "$work/err")"
        fi
    fi

    # ---- 5. a flood of foreign frames at the bus limit while sampling ----
    decim=1 n=400
    start_dump "$work/dump6.log"
    if start_linux --decim $decim --out "$work/rows6.csv"; then
        cangen "$SINS_CAN" -g 0 -I 7FF -L 8 -D i -n 30000 -i 2> /dev/null &
        gpid=$!
        "$pulse" "$pull" $n 200 > /dev/null
        wait "$gpid"
        sleep 0.3
        stop_linux
        stop_dump
        if out=$($check frames "$sc" "$dbc" "$work/dump6.log" "$work/rows6.csv" $decim --rate "$rate") &&
            [[ $(stat edges) == $(wc -l < "$work/rows6.csv") && $(stat can_rx) == 0 && $(stat tx_dropped) == 0 ]]; then
            pass "flood of 30000 foreign frames (id 7FF, cangen -g 0): none reached the app, no sample or frame lost ($out)"
        else
            fail "flood of foreign frames" "$out; $(grep samples= "$work/err")"
        fi
    fi

    # ---- 6. the interface taken down and up again: sampling goes on, frames resume ----
    # Three phases of pulses, each finished before the link changes: up,
    # down (sends fail), up again (a dump opened only now sees the frames).
    n=200
    if start_linux --decim 1 --out "$work/rows7.csv"; then
        "$pulse" "$pull" $n 200 > /dev/null
        ip link set "$SINS_CAN" down
        "$pulse" "$pull" $n 200 > /dev/null
        ip link set "$SINS_CAN" up
        sleep 0.6                      # > the longest reopen backoff (250 ms)
        start_dump "$work/dump7.log"
        "$pulse" "$pull" $n 200 > /dev/null
        sleep 0.3
        rc=0
        stop_linux || rc=$?
        stop_dump
        rows=$(wc -l < "$work/rows7.csv")
        after=$(grep -c "$SINS_CAN 100#" "$work/dump7.log")
        if [[ $rc -eq 0 && $(stat edges) == "$rows" && $rows -ge $((3 * n / 2)) && $(stat reopens) -ge 1 &&
            $(stat tx_dropped) -gt 0 && $after -ge $((n / 2)) ]] && grep -q 'retrying' "$work/err" &&
            grep -q 'reopened' "$work/err"; then
            pass "interface down and up: $(stat tx_dropped) frames refused while down, socket reopened, $rows samples (one per edge), $after ACCEL_XY frames after the link came back"
        else
            fail "interface down and up" "rc=$rc rows=$rows after=$after $(grep -E 'retry|reopen|samples' "$work/err")"
        fi
    fi

    # ---- 7. a whole calibration driven by sins-can calibrate --script ----
    store="$work/store.bin"
    if start_linux --store "$store" --loop --cal-avg-ms 500; then
        "$pulse" "$pull" 100000 1000 > /dev/null &
        tpid=$!
        timeout 100 "$sc" monitor --can "$SINS_CAN" --count 120 --timeout 90 > "$work/mon.out" 2>&1 &
        mpid=$!
        printf '\n\n\n\n\n\n' | timeout 150 "$sc" calibrate --can "$SINS_CAN" --script --yes > "$work/cal.out" 2>&1
        crc=$?
        wait "$mpid"
        if [[ $(grep -c ' SINS_STATUS .*CalState=' "$work/mon.out") -ge 5 && $(grep -c ' SINS_ACCEL_XY .*AccelX=' "$work/mon.out") -ge 5 ]] &&
            ! grep -q 'CRC-BAD' "$work/mon.out"; then
            pass "sins-can monitor decodes the live frames ($(grep -m1 SINS_ACCEL_Z "$work/mon.out" | cut -d' ' -f2-))"
        else
            fail "sins-can monitor" "$(head -3 "$work/mon.out")"
        fi
        status_after=$(<"$sim/sim_gpio2/value")
        timeout 60 "$sc" read-cal --can "$SINS_CAN" -o "$work/cal.json" > "$work/readcal.out" 2>&1
        rrc=$?
        kill "$tpid" 2>/dev/null; wait "$tpid" 2>/dev/null
        lrc=0
        stop_linux || lrc=$?
        if [[ $crc -eq 0 && $rrc -eq 0 ]] && grep -q 'commit: stored in slot' "$work/cal.out" &&
            out=$($check cal "$work/cal.json" "$data/demo_poses.cal.json") &&
            sout=$($check store "$store") && [[ $status_after == 1 ]]; then
            pass "calibration over CAN: six poses, committed ($sout), read back: $out; STATUS high"
        else
            fail "calibration over CAN" "rc=$crc/$rrc status=$status_after ${out:-} ${sout:-} $(tail -5 "$work/cal.out") $(cat "$work/readcal.out"); sins-linux exit $lrc, its last lines: $(tail -4 "$work/err")"
        fi
        grep -E 'refused|captured|eq. 9' "$work/cal.out" | head -20
    fi

    # ---- 8. SIGTERM during a commit: the store stays valid ----
    if [[ -s $store ]] && start_linux --store "$store" --loop --cal-avg-ms 500; then
        grep -q 'calibration from the store' "$work/err" && pass "boot with the stored calibration" ||
            fail "boot with the stored calibration" "$(head -2 "$work/err")"
        "$pulse" "$pull" 100000 1000 > /dev/null &
        tpid=$!
        mkfifo "$work/answers"
        timeout 150 "$sc" calibrate --can "$SINS_CAN" --script < "$work/answers" > "$work/cal2.out" 2>&1 &
        cpid=$!
        exec {afd}> "$work/answers"
        # six poses; then 'skip' if it asks for more gyro turns (whether it
        # does depends on how many refused but still captures made turns
        # already: the input stays open here, so its end cannot answer)
        printf '\n\n\n\n\n\n' >&$afd
        skipped=0
        for ((i = 0; i < 1500; i++)); do
            grep -q 'Commit this calibration' "$work/cal2.out" && break
            if ((skipped == 0)) && grep -q "for the gyros; 'skip'" "$work/cal2.out"; then
                echo skip >&$afd
                skipped=1
            fi
            kill -0 "$cpid" 2>/dev/null || break   # it ended: writing to the pipe would kill this script
            sleep 0.1
        done
        kill -0 "$cpid" 2>/dev/null && echo y >&$afd
        sleep 0.05
        kill -TERM "$lpid"
        rc=0
        wait "$lpid" || rc=$?
        lpid=
        exec {afd}>&-
        wait "$cpid" 2>/dev/null
        kill "$tpid" 2>/dev/null; wait "$tpid" 2>/dev/null
        if [[ $rc -eq 0 ]] && grep -q 'Commit this calibration' "$work/cal2.out" && sout=$($check store "$store"); then
            pass "SIGTERM during a commit: exit 0, store valid ($sout, $(grep -o 'store_writes=[0-9]*' "$work/err"))"
        else
            fail "SIGTERM during a commit" "rc=$rc $sout $(tail -3 "$work/cal2.out")"
        fi
        if start_linux --store "$store"; then
            grep -q 'calibration from the store' "$work/err" && pass "restart after SIGTERM: calibration from the store" ||
                fail "restart after SIGTERM" "$(head -2 "$work/err")"
            stop_linux
        fi
    fi

    # ---- 9. CONFIG live: sins-can config sets the decimation, kept in the store ----
    if [[ -s $store ]] && start_linux --store "$store" --loop; then
        "$pulse" "$pull" 100000 200 > /dev/null &
        tpid=$!
        start_dump "$work/dump9a.log"
        sleep 2
        stop_dump
        cout=$(timeout 60 "$sc" config --can "$SINS_CAN" --decim 5 2>&1)
        crc=$?
        start_dump "$work/dump9b.log"
        sleep 2
        stop_dump
        kill "$tpid" 2>/dev/null; wait "$tpid" 2>/dev/null
        stop_linux
        # decimation 10 -> 5: twice the STATUS frames for the same edges
        sa=$(grep -c "$SINS_CAN 104#" "$work/dump9a.log")
        sb=$(grep -c "$SINS_CAN 104#" "$work/dump9b.log")
        if [[ $crc -eq 0 ]] && grep -q 'decimation 5, .*kept in the store' <<< "$cout" &&
            ((sa > 10 && 10 * sb >= 16 * sa && 10 * sb <= 24 * sa)) && sout=$($check store "$store"); then
            pass "CONFIG over CAN: '$cout'; STATUS frames in 2 s: $sa before, $sb after ($sout)"
        else
            fail "CONFIG over CAN" "rc=$crc '$cout' status $sa before, $sb after"
        fi
        if start_linux --store "$store" --loop; then
            "$pulse" "$pull" 100000 200 > /dev/null &
            tpid=$!
            cout=$(timeout 60 "$sc" config --can "$SINS_CAN" 2>&1)
            kill "$tpid" 2>/dev/null; wait "$tpid" 2>/dev/null
            stop_linux
            if grep -q 'protocol sins, decimation 5,' <<< "$cout"; then
                pass "CONFIG kept: after a restart the stored decimation is in force ('$cout')"
            else
                fail "CONFIG kept" "'$cout'"
            fi
        fi
    fi

    # ---- 10. issue 12: sins-can upload; an upload cut by the interface going down ----
    up="$work/up.cal.json"
    $py -c "import json, sys; c = json.load(open(sys.argv[1])); c['accel']['bias'] = [b + 10.0 for b in c['accel']['bias']]; json.dump(c, open(sys.argv[2], 'w'), indent=1)" \
        "$data/demo_poses.cal.json" "$up"
    ustore="$work/ustore.bin"          # its own store: independent of case 7's calibration
    if start_linux --store "$ustore" --loop; then
        "$pulse" "$pull" 100000 200 > /dev/null &
        tpid=$!
        sleep 0.5
        uout=$(timeout 60 "$sc" upload "$up" --can "$SINS_CAN" 2>&1)
        urc=$?
        timeout 60 "$sc" read-cal --can "$SINS_CAN" -o "$work/up1.json" > /dev/null 2>&1
        timeout 60 "$sc" upload "$data/demo_poses.cal.json" --can "$SINS_CAN" > "$work/up2.out" 2>&1 &
        upid=$!
        for ((i = 0; i < 500; i++)); do
            grep -q '%' "$work/up2.out" && break
            sleep 0.01
        done
        ip link set "$SINS_CAN" down
        u2rc=0
        wait "$upid" || u2rc=$?
        sleep 2.5                      # > the board's session timeout (2 s of samples)
        ip link set "$SINS_CAN" up
        sleep 0.6                      # > the longest reopen backoff
        timeout 60 "$sc" read-cal --can "$SINS_CAN" -o "$work/up2.json" > /dev/null 2>&1
        kill "$tpid" 2>/dev/null; wait "$tpid" 2>/dev/null
        stop_linux
        if [[ $urc -eq 0 ]] && grep -q 'admitted, stored in slot' <<< "$uout" &&
            out=$($check cal "$work/up1.json" "$up") && ! $check cal "$work/up1.json" "$data/demo_poses.cal.json" > /dev/null &&
            sout=$($check store "$ustore"); then
            pass "sins-can upload: '$(tail -1 <<< "$uout")'; read back: $out ($sout)"
        else
            fail "sins-can upload" "rc=$urc '$uout' ${out:-} ${sout:-}"
        fi
        if [[ $u2rc -ne 0 ]] && grep -q 'upload interrupted after' "$work/up2.out" &&
            out2=$($check cal "$work/up2.json" "$up") && sout=$($check store "$ustore"); then
            pass "upload cut by 'ip link set down': exit $u2rc, '$(grep -o 'upload interrupted.*' "$work/up2.out" | head -1)'; the board kept the uploaded calibration ($out2, $sout)"
        else
            fail "upload cut by the interface going down" "rc=$u2rc $(tr '\r' '\n' < "$work/up2.out" | tail -3) ${out2:-}"
        fi
    fi

else
    fail "protocol cases" "no docs/can/sins.dbc: the CAN protocol is not merged"
fi

# ---- 11. DroneCAN live: a python-dronecan node reads sins-linux; the node ID by CONFIG ----
. "$SINS_REPO/tests/linux/vm_dronecan.sh"

[[ -n $lpid ]] && stop_linux
rm -rf "$work"
if ((${#failed[@]})); then
    echo "linux-vm: ${#failed[@]} FAILED: ${failed[*]}"
    exit 1
fi
echo "linux-vm: all passed"
