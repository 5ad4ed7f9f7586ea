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
work=$(mktemp -d)
sim=$SINS_GPIOSIM_DIR
failed=()
lpid=

pass() { echo "linux-vm: PASS $1"; }
fail() { echo "linux-vm: FAIL $1: ${2:-}"; failed+=("$1"); }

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
# at least 90 % of the pulses seen.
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
    elif [[ $(stat edges) != "$rows" || $rows -lt $((n * 9 / 10)) || $rows -gt $n ]]; then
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
    want_fault=$(( (last & 0x40ff3) != 0 ? 1 : 0 ))
    if [[ $fault_during == "$want_fault" && $status_during == 0 && $(<"$sim/sim_gpio1/value") == 0 ]]; then
        pass "FAULT and STATUS lines (fault=$fault_during for flags $last, status=0 uncalibrated, low after exit)"
    else
        fail "FAULT and STATUS lines" "fault=$fault_during want $want_fault (flags $last), status=$status_during"
    fi
    grep -q 'stopped by signal' "$work/err" && pass "SIGTERM: clean exit 0" || fail "SIGTERM: clean exit" "$(tail -2 "$work/err")"
fi

# ---- 3. the interface taken down and up again: sampling goes on, socket reopened ----
n=400
if start_linux --out "$work/rows2.csv"; then
    "$toggle" -n $n -r 200 &
    tpid=$!
    sleep 0.6
    ip link set "$SINS_CAN" down
    sleep 0.5
    ip link set "$SINS_CAN" up
    wait "$tpid"
    sleep 0.5
    rc=0
    stop_linux || rc=$?
    rows=$(wc -l < "$work/rows2.csv")
    if [[ $rc -eq 0 && $(stat edges) == "$rows" && $rows -ge $((n * 9 / 10)) && $(stat reopens) -ge 1 ]] &&
        grep -q 'retrying' "$work/err" && grep -q 'reopened' "$work/err"; then
        pass "interface down and up (reopens=$(stat reopens), $rows rows, none lost)"
    else
        fail "interface down and up" "rc=$rc rows=$rows $(grep -v '^$' "$work/err" | tail -3)"
    fi
fi

[[ -n $lpid ]] && stop_linux
rm -rf "$work"
if ((${#failed[@]})); then
    echo "linux-vm: ${#failed[@]} FAILED: ${failed[*]}"
    exit 1
fi
echo "linux-vm: all passed"
