#!/bin/bash
# The SPI cases of the Linux VM suite (issue 15), run inside the tests/vm
# guest: sins-linux --spi on the kernel's spidev, the chips being the board
# emulator's ICM-42688-P model behind the spi-sim controller
# (tests/vm/spi-model, spi-sim/spi-sim.ko), data-ready on the gpio-sim line
# IMU_DRDY. ctest linux.vm_spi runs it in a boot of its own:
#   tests/vm/run tests/linux/vm_spi.sh BUILD_BIN_DIR
# Each case prints PASS or FAIL with the reason; exit 0 when all passed.
# SINS_SPI_SEED=N replays a run's recording (the seed is printed);
# SINS_SPI_KEEP=DIR keeps the run's files in DIR (under $SINS_REPO to see them).
#
# Robust under load: the SPI cases are not timed against the wall clock.
# The model runs at its own pace (SINS_SPI_RATE rows per second at most;
# the chips' FIFO timestamps say 1 kHz whatever the pace), and it paces the
# stalls itself (spi-model --stall): sins-linux stopped once it has caught
# up, for a given number of rows the model samples meanwhile. The
# watchdog cases are timed (that is what a watchdog is), with margins of
# seconds against keep-alives due every 1.25 s.
set -uo pipefail

: "${SINS_VM:?run me through tests/vm/run}"
bin=$(cd "${1:?usage: vm_spi.sh BIN_DIR}" && pwd)
py=/usr/bin/python3
tools=$SINS_VM_TOOLS
scen=$SINS_REPO/tests/linux/data/spi_flight.scenario.json
work=${SINS_SPI_KEEP:-$(mktemp -d)}  # SINS_SPI_KEEP=DIR: the run's files kept there
mkdir -p "$work"
failed=()
export SINS_BIN=$bin

pass() { echo "linux-vm: PASS [${SECONDS}s] spi: $1"; }
fail() { echo "linux-vm: FAIL [${SECONDS}s] spi: $1: ${2:-}"; failed+=("spi: $1"); }

# shellcheck source=tests/vm/spi-lib.sh
. "$tools/spi-lib.sh"

# Value of a counter in sins-linux's end-of-run lines (FILE KEY).
stat_of() { sed -n "s/.*[ ]$2=\([0-9-]*\).*/\1/p" "$1" | tail -1; }

base0=(--can "$SINS_CAN" --gpiochip "$SINS_GPIOCHIP" --drdy IMU_DRDY --fault IMU_FAULT)

# ---- the recording: a seed nobody has seen, temperatures added ----
# sins-sim's flight scenario in the board's native units; temperature
# columns added here (chip A in x, y, z, a ramp; chip B in 0, a slower one).
seed=${SINS_SPI_SEED:-$(( (RANDOM << 15 | RANDOM) % 1000000 + 1000 ))}
echo "linux-vm: spi: recording from $scen, seed $seed"
if ! "$bin/sins-sim" "$scen" -o "$work/sim.csv" --seed "$seed" --cal-out "$work/cal.json" > "$work/sim.out" 2>&1; then
    fail "recording" "sins-sim: $(cat "$work/sim.out")"
fi
awk -F, 'BEGIN { OFS = "," } /^#/ { print; next }
         !h { print $0, "temp_x,temp_y,temp_z,temp_0"; h = 1; next }
         { n++; a = 2150 + int(n / 3); b = 3010 - int(n / 7); print $0, a, a, a, b }' \
    "$work/sim.csv" > "$work/rec.csv"
rows=$(grep -vc '^#' "$work/rec.csv")
rows=$((rows - 1))

# ---- 1. the recording through SPI: the frames of sins-replay; a 50 ms stall loses nothing ----
"$bin/sins-replay" --cal "$work/cal.json" --can-out "$work/ref.log" -o "$work/ref.csv" "$work/rec.csv" \
    > "$work/replay.out" 2>&1 || fail "reference replay" "$(cat "$work/replay.out")"
w1=$work/run1
mkdir -p "$w1"
# the kernel's software watchdog, told not to reboot when it fires (it says so)
wdog=
if modprobe -d "$SINS_VM_MODROOT" softdog soft_noboot=1 2> "$work/modprobe.err" && [[ -c /dev/watchdog ]]; then
    wdog="--watchdog /dev/watchdog --watchdog-timeout 10"
else
    fail "softdog" "$(cat "$work/modprobe.err")"
fi
dmesg -c > /dev/null
# the model stops sins-linux (SIGSTOP) at row 400 for 50 rows and 50 ms at least
rc=0
SINS_SPI_WORK=$w1 SINS_SPI_LINUX_ARGS="$wdog" \
    SINS_SPI_MODEL_ARGS="--stall 400:50:50 --pid-file $w1/linux.pid --stall-out $w1/stall" \
    "$tools/spi-replay" "$work/rec.csv" "$work/cal.json" "$work/spi.log" 2> "$work/spi1.err" || rc=$?
read -r srows sms < "$w1/stall" || srows=0 sms=0
err=$w1/linux.err
if [[ $rc -ne 0 ]]; then
    fail "frames through SPI" "spi-replay exit $rc: $(tail -5 "$work/spi1.err")"
elif ! diff <(awk '{ print $3 }' "$work/ref.log") <(awk '{ print $3 }' "$work/spi.log") > "$work/fdiff"; then
    fail "frames through SPI" "$(grep -c . "$work/spi.log") frames, sins-replay $(grep -c . "$work/ref.log"); first difference: $(head -3 "$work/fdiff" | tr '\n' ' ')"
else
    pass "$rows rows (seed $seed) through spidev: $(grep -c . "$work/spi.log") CAN frames identical, in order, to sins-replay --can-out"
fi
if [[ $rc -eq 0 ]] && diff <(tail -n +2 "$work/ref.csv") "$w1/rows.csv" > /dev/null && ((srows >= 50 && sms >= 50)); then
    pass "sins-linux stopped (SIGSTOP) for $sms ms while the model sampled $srows rows ($srows ms of the chips' clock): no sample lost, rows (times included) equal to sins-replay's, largest FIFO read $(stat_of "$err" max_backlog) packets"
else
    fail "a 50 ms stall loses no sample" "rc=$rc stall: $srows rows in $sms ms; samples=$(stat_of "$err" samples) of $rows, lost_samples=$(stat_of "$err" lost_samples)"
fi
# the watchdog: armed with its timeout, kept alive, disarmed by the magic close at exit
if [[ -n $wdog ]]; then
    dmesg > "$work/dmesg1"
    kicks=$(sed -n 's/.*watchdog: kicks=\([0-9]*\).*/\1/p' "$err")
    if grep -q 'watchdog /dev/watchdog armed, timeout 10 s' "$err" && ((${kicks:-0} >= 2)) &&
        ! grep -qE 'did not stop|Triggered' "$work/dmesg1"; then
        pass "watchdog (softdog): armed with a 10 s timeout, $kicks keep-alives, disarmed at exit (no 'did not stop' from the kernel)"
    else
        fail "watchdog kept alive and disarmed" "kicks=${kicks:-?} $(grep watchdog "$err") $(grep -E 'watchdog|softdog' "$work/dmesg1")"
    fi
fi
# the temperatures through the FIFO: the last row's, both chips
last=$(tail -1 "$work/rec.csv")
IFS=, read -r -a f <<< "$last"
if [[ $(stat_of "$err" temp_a) == "${f[-4]}" && $(stat_of "$err" temp_b) == "${f[-1]}" ]]; then
    pass "temperatures through the FIFO: chip A $(stat_of "$err" temp_a), chip B $(stat_of "$err" temp_b) cdeg, the recording's"
else
    fail "temperatures through the FIFO" "temp_a=$(stat_of "$err" temp_a) temp_b=$(stat_of "$err" temp_b), want ${f[-4]} ${f[-1]}"
fi

# ---- 2. chip B stops answering; sins-linux stopped past a full FIFO ----
# The first 1200 rows; chip B silent (MISO high, no samples) for rows
# 300-499, then powered up from reset; sins-linux stopped from row 700 until
# the model has sampled 160 more rows (the FIFO holds 102 packets).
head -n "$(($(grep -c '^#' "$work/rec.csv") + 1 + 1200))" "$work/rec.csv" > "$work/rec2.csv"
n2=1200
w2=$work/run2
mkdir -p "$w2"
rc=0
# 100 rows/s: chip B's re-alignment needs no sample instant between two
# transfers (flush B, count A), which the emulated bus (ms per transfer)
# makes likely at the model's 250 rows/s (docs/linux.md)
SINS_SPI_RATE=100 SINS_SPI_WORK=$w2 SINS_SPI_LINUX_ARGS="--idle-exit 4000" \
    SINS_SPI_MODEL_ARGS="--silent B:300:200 --stall 700:160:50 --pid-file $w2/linux.pid --stall-out $w2/stall" \
    "$tools/spi-replay" "$work/rec2.csv" "$work/cal.json" "$work/spi2.log" 2> "$work/spi2.err" || rc=$?
read -r srows sms < "$w2/stall" || srows=0 sms=0
err=$w2/linux.err
took=$(stat_of "$err" samples)
lost=$(stat_of "$err" lost_samples)
mlost=$($py -c "import json; print(json.load(open('$w2/model.json'))['chips'][0]['overflows'])" 2>/dev/null)
chk=$($py "$SINS_REPO/tests/linux/vm_spi_check.py" "$work/rec2.csv" "$w2/rows.csv" "$w2/model.json" 300 499 2>&1)
ov=$(grep 'overflow:' <<< "$chk")
cb=$(grep 'chip B:' <<< "$chk")
if [[ -n $took && -n $lost ]] && ((srows > 102 && lost > 0 && took + lost == n2)) && [[ $lost == "$mlost" && $ov == ok:* ]] &&
    (($(stat_of "$err" fifo_overflows) >= 1)); then
    pass "FIFO overflow counted: stopped $sms ms over $srows rows, fifo_overflows=$(stat_of "$err" fifo_overflows), lost_samples=$lost (the model dropped $mlost), $took samples + $lost lost = $n2 rows; ${ov#ok: overflow: }"
else
    fail "FIFO overflow counted" "rc=$rc stall $srows rows; samples=$took lost=$lost model=$mlost rows=$n2; $chk; $(grep 'spi:' "$err")"
fi
# chip B: flagged (A0, G0 read errors: flag 18) while silent, re-initialised after
if (($(stat_of "$err" read_errors_b) > 0 && $(stat_of "$err" reinits_b) >= 1)) && [[ $cb == ok:* ]] &&
    grep -q 'chip B .*back: re-initialised' "$err"; then
    pass "chip B silent for 200 rows: $(stat_of "$err" read_errors_b) bad reads; ${cb#ok: chip B: }; $(grep -o 'chip B ([^)]*): back[^,]*' "$err" | head -1)"
else
    fail "a chip that stops answering" "$chk; $(grep -E 'chip B|spi:' "$err" | head -6)"
fi

# ---- 2b. the watchdog: kept alive while samples flow, fires once sins-linux is killed ----
# The pulses run before sins-linux starts, so that it kicks from its first
# sample (it kicks only from the sample loop: no samples, no keep-alive).
if [[ -n $wdog ]]; then
    dmesg -c > /dev/null
    "$bin/../tests/drdy_pulse" "$SINS_GPIOSIM_DIR/sim_gpio0/pull" 1000000 200 > /dev/null &
    ppid=$!
    "$bin/sins-linux" "${base0[@]}" --recording "$work/rec2.csv" --loop --watchdog /dev/watchdog \
        --watchdog-timeout 5 2> "$work/wd.err" &
    wpid=$!
    for ((i = 0; i < 400; i++)); do
        grep -q 'running on' "$work/wd.err" && break
        sleep 0.05
    done
    sleep 6                               # longer than the timeout: the keep-alives hold it
    dmesg > "$work/dmesg2a"
    kill -KILL "$wpid"
    wait "$wpid" 2>/dev/null
    for ((i = 0; i < 150; i++)); do
        dmesg | grep -q 'Triggered' && break
        sleep 0.1
    done
    kill "$ppid" 2>/dev/null
    wait "$ppid" 2>/dev/null
    dmesg > "$work/dmesg2"
    if ! grep -q 'Triggered' "$work/dmesg2a" && grep -q 'did not stop' "$work/dmesg2" &&
        grep -q 'softdog: Triggered - Reboot ignored' "$work/dmesg2"; then
        pass "watchdog: 6 s of samples with a 5 s timeout held by the keep-alives; sins-linux killed (SIGKILL, no magic close): 'did not stop', and it fired"
    else
        fail "watchdog fires after a kill" "before the kill: $(grep -E 'watchdog|softdog' "$work/dmesg2a"); after: $(grep -E 'watchdog|softdog' "$work/dmesg2") $(head -3 "$work/wd.err")"
    fi
fi

# ---- 3. start-up: a wrong WHO_AM_I, nothing answering, no such spidev ----
spisim_up
base=("${base0[@]}")
w3=$work/run3
mkdir -p "$w3"
check_start() {
    local name=$1 want=$2
    shift 2
    local out rc=0
    out=$("$bin/sins-linux" "${base[@]}" "$@" 2>&1) || rc=$?
    if [[ $rc -eq 2 && $out == *"$want"* ]]; then
        pass "$name: exit 2, '$(grep -F "$want" <<< "$out" | head -1)'"
    else
        fail "$name" "rc=$rc out='$(tail -3 <<< "$out")'"
    fi
}
if spi_model_start "$w3" "$work/rec2.csv" --whoami B=0x12; then
    check_start "wrong WHO_AM_I" "$SPISIM_DEV_B: WHO_AM_I 0x12: not an ICM-42688-P (0x47)" --spi "$SPISIM_DEV_A,$SPISIM_DEV_B"
    spi_model_stop
fi
check_start "no chip answering" "$SPISIM_DEV_A: no ICM-42688-P answers (WHO_AM_I reads 0xFF)" --spi "$SPISIM_DEV_A"
check_start "no such spidev" "/dev/spidev9.9: No such file or directory" --spi /dev/spidev9.9
check_start "--spi and --recording" "one sensor source, not both" --spi "$SPISIM_DEV_A" --recording "$work/rec2.csv"
# a recording not in the board's native units: the model refuses it
sed 's/^# gyro_lsb_per_dps=131$/# gyro_lsb_per_dps=16.4/' "$work/rec2.csv" > "$work/bad.csv"
rc=0
out=$("$tools/spi-replay" "$work/bad.csv" - "$work/bad.log" 2>&1) || rc=$?
if [[ $rc -eq 2 && $out == *"bad.csv:"*": gyro_lsb_per_dps=16.4, the board's native value is 131"* ]]; then
    pass "a recording in other units refused: exit 2, '$(grep -m1 'gyro_lsb' <<< "$out")'"
else
    fail "a recording in other units refused" "rc=$rc $(tail -2 <<< "$out")"
fi

[[ -n ${SINS_SPI_KEEP:-} ]] || rm -rf "$work"
if ((${#failed[@]})); then
    echo "linux-vm: spi: ${#failed[@]} FAILED: ${failed[*]}"
    exit 1
fi
echo "linux-vm: spi: all passed"
