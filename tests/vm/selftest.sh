#!/bin/bash
# Guest script proving the tests/vm harness: vcan0 with can-utils and
# python-can, and the gpio-sim chip with the libgpiod 1.6 tools.
# Run: tests/vm/run tests/vm/selftest.sh
set -uo pipefail

: "${SINS_VM:?run me through tests/vm/run}"
py=/usr/bin/python3          # Debian's python3, which has python3-can
toggle="$SINS_VM_TOOLS/gpiosim-toggle"
work=$(mktemp -d)
failed=()

pass() { echo "selftest: PASS $1"; }
fail() { echo "selftest: FAIL $1: ${2:-}"; failed+=("$1"); }

# Wait until line $1 of the sim chip is requested by some consumer.
wait_used() {
    local i
    for ((i = 0; i < 100; i++)); do
        gpioinfo "$SINS_GPIOCHIP" 2>/dev/null | grep -E "^[[:space:]]+line[[:space:]]+$1:" | grep -q '\[used' && return 0
        sleep 0.05
    done
    return 1
}

# 1. can-utils: candump sees a frame sent by cansend.
candump -n 1 -T 5000 -L "$SINS_CAN" > "$work/candump" 2>&1 &
dump=$!
sleep 0.3
cansend "$SINS_CAN" '123#DEADBEEF'
wait "$dump"
if grep -q "$SINS_CAN 123#DEADBEEF" "$work/candump"; then
    pass "cansend/candump"
else
    fail "cansend/candump" "got '$(cat "$work/candump")'"
fi

# 2. python-can: one bus sends, a second receives (classic and CAN FD).
if out=$("$py" - "$SINS_CAN" 2>&1 <<'PY'
import sys
import can
ch = sys.argv[1]
with can.Bus(interface="socketcan", channel=ch, fd=True) as rx, \
     can.Bus(interface="socketcan", channel=ch, fd=True) as tx:
    tx.send(can.Message(arbitration_id=0x1A5, data=[1, 2, 3, 4], is_extended_id=False))
    m = rx.recv(timeout=3.0)
    assert m is not None, "no classic frame received"
    assert m.arbitration_id == 0x1A5 and bytes(m.data) == b"\x01\x02\x03\x04", m
    fd_data = bytes(range(64))
    tx.send(can.Message(arbitration_id=0x1A6, data=fd_data, is_fd=True,
                        bitrate_switch=True, is_extended_id=False))
    m = rx.recv(timeout=3.0)
    assert m is not None, "no CAN FD frame received"
    assert m.is_fd and m.arbitration_id == 0x1A6 and bytes(m.data) == fd_data, m
print("python-can", can.__version__, "ok")
PY
); then
    pass "python-can ($out)"
else
    fail "python-can" "$out"
fi

# 3. The sim chip carries its label, and gpiofind finds IMU_DRDY by name.
det=$(gpiodetect 2>&1)
if grep -q "^$SINS_GPIOCHIP_NAME \[imu-sim\] (8 lines)" <<<"$det"; then
    pass "gpiodetect: $SINS_GPIOCHIP_NAME [imu-sim] (8 lines)"
else
    fail "gpiodetect" "got '$det'"
fi
found=$(gpiofind IMU_DRDY 2>&1)
if [[ $found == "$SINS_GPIOCHIP_NAME 0" ]]; then
    pass "gpiofind IMU_DRDY -> $found"
else
    fail "gpiofind" "got '$found', want '$SINS_GPIOCHIP_NAME 0'"
fi

# 4. gpiomon sees the rising and falling edge of one DRDY pulse.
"$toggle" -s down
gpiomon -n 2 "$SINS_GPIOCHIP" 0 > "$work/gpiomon" 2>&1 &
mon=$!
if wait_used 0; then
    "$toggle" -n 1 -r 20
    for ((i = 0; i < 50; i++)); do kill -0 "$mon" 2>/dev/null || break; sleep 0.1; done
    kill "$mon" 2>/dev/null
    wait "$mon" 2>/dev/null
    if grep -q 'RISING EDGE' "$work/gpiomon" && grep -q 'FALLING EDGE' "$work/gpiomon"; then
        pass "gpiomon edges after pull toggle"
    else
        fail "gpiomon" "got '$(cat "$work/gpiomon")'"
    fi
else
    kill "$mon" 2>/dev/null
    fail "gpiomon" "line 0 never requested: $(cat "$work/gpiomon")"
fi

# 5. gpioset drives IMU_FAULT (line 1); the sim side's value follows.
for v in 1 0; do
    gpioset --mode=signal "$SINS_GPIOCHIP" "1=$v" &
    set_pid=$!
    if wait_used 1; then
        got=$(<"$SINS_GPIOSIM_DIR/sim_gpio1/value")
        if [[ $got == "$v" ]]; then
            pass "gpioset 1=$v read back as sim_gpio1/value=$got"
        else
            fail "gpioset 1=$v" "sim_gpio1/value=$got"
        fi
    else
        fail "gpioset 1=$v" "line 1 never requested"
    fi
    kill "$set_pid" 2>/dev/null
    wait "$set_pid" 2>/dev/null
done

# 6. A result written in the guest lands in the repository on the host.
mkdir -p "$SINS_REPO/build/vm-selftest"
if echo "written in the guest by $(uname -r)" > "$SINS_REPO/build/vm-selftest/result.txt"; then
    pass "repository writable at $SINS_REPO"
else
    fail "repository write" "$SINS_REPO/build/vm-selftest/result.txt"
fi

rm -rf "$work"
if [[ ${#failed[@]} -eq 0 ]]; then
    echo "selftest: all passed"
    exit 0
fi
echo "selftest: ${#failed[@]} failed: ${failed[*]}"
exit 1
