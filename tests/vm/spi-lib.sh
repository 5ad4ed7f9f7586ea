# shellcheck shell=bash
# Helpers for the emulated SPI sensors inside the tests/vm guest, sourced by
# tests/vm/spi-replay and tests/linux/vm_spi.sh.
#
#   spisim_up         load spi-sim.ko (once), bind spidev to its two chip
#                     selects; sets SPISIM_DEV_A, SPISIM_DEV_B (/dev/spidevN.0, .1)
#   spi_model_start WORK REC [MODEL OPTIONS...]
#                     start tests/vm/spi-model in hold (the chips answer,
#                     their clock not running yet) with WORK/ready, done,
#                     progress, model.json; sets SPI_MODEL_PID; 2 when the
#                     model refused REC (its message on stderr)
#   spi_model_go      start the model's clock (SIGUSR1)
#   spi_model_stop    SIGTERM and wait (WORK/model.json written)
#   spi_model_row     the last row the model has sampled (from WORK/progress)

: "${SINS_VM:?run me through tests/vm/run}"
SPI_VM_TOOLS=${SINS_VM_TOOLS:-$SINS_REPO/tests/vm}

spisim_up() {
    if [[ ! -e /dev/spi-sim ]]; then
        local ko=${SINS_VM_SPISIM:-}
        [[ -n $ko && -f $ko ]] || { echo "spi-sim.ko not found ('$ko'): run tests/vm/setup" >&2; return 1; }
        insmod "$ko" ncs=2 || return 1
        local i
        for ((i = 0; i < 100; i++)); do
            [[ -e /dev/spi-sim ]] && break
            sleep 0.02
        done
    fi
    local d name n=0
    SPISIM_DEV_A='' SPISIM_DEV_B=''
    for d in /sys/devices/platform/spi-sim/spi_master/spi*/spi*.*; do
        [[ -e $d ]] || continue
        name=$(basename "$d")
        if [[ ! -e $d/driver ]]; then
            echo spidev > "$d/driver_override"
            echo "$name" > /sys/bus/spi/drivers/spidev/bind
        fi
        local i node=/dev/spidev${name#spi}
        for ((i = 0; i < 100; i++)); do
            [[ -c $node ]] && break
            sleep 0.02
        done
        [[ -c $node ]] || { echo "$node did not appear" >&2; return 1; }
        case ${name##*.} in
            0) SPISIM_DEV_A=$node ;;
            1) SPISIM_DEV_B=$node ;;
        esac
        n=$((n + 1))
    done
    [[ -n $SPISIM_DEV_A && -n $SPISIM_DEV_B ]] || { echo "spi-sim: no spidev on chip selects 0 and 1" >&2; return 1; }
    export SPISIM_DEV_A SPISIM_DEV_B
}

spi_model_start() {
    local work=$1 rec=$2
    shift 2
    rm -f "$work/ready" "$work/done" "$work/progress" "$work/model.json"
    /usr/bin/python3 "$SPI_VM_TOOLS/spi-model" "$rec" --drdy "$SINS_GPIOSIM_DIR/sim_gpio0/pull" --hold \
        --ready "$work/ready" --done "$work/done" --progress "$work/progress" --stats "$work/model.json" \
        --rate "${SINS_SPI_RATE:-250}" "$@" 2> "$work/model.err" &
    SPI_MODEL_PID=$!
    local i
    for ((i = 0; i < 600; i++)); do
        [[ -f $work/ready ]] && return 0
        if ! kill -0 "$SPI_MODEL_PID" 2>/dev/null; then
            local rc=0
            wait "$SPI_MODEL_PID" || rc=$?
            SPI_MODEL_PID=
            cat "$work/model.err" >&2
            return $((rc == 2 ? 2 : 1))
        fi
        sleep 0.05
    done
    echo "spi-model did not start: $(cat "$work/model.err")" >&2
    return 1
}

spi_model_go() { kill -USR1 "$SPI_MODEL_PID"; }

spi_model_stop() {
    [[ -n ${SPI_MODEL_PID:-} ]] || return 0
    if [[ -n ${SINS_SPI_TRACE:-} && -r /proc/$SPI_MODEL_PID/stat ]]; then
        local f
        read -r -a f < "/proc/$SPI_MODEL_PID/stat"
        echo "spi-model: cpu user $((f[13] * 10)) ms, system $((f[14] * 10)) ms" >&2
    fi
    kill -TERM "$SPI_MODEL_PID" 2>/dev/null
    wait "$SPI_MODEL_PID" 2>/dev/null
    SPI_MODEL_PID=
}

spi_model_row() {
    local work=$1 r=0
    [[ -f $work/progress ]] && read -r r < "$work/progress"
    echo "${r:-0}"
}
