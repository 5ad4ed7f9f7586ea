#!/usr/bin/env bash
# Budgets of the MCU images (issues 6, 13, 24; docs/mcu.md, docs/performance.md).
#   mcu_budgets.sh CHECK [CROSS_BUILD_DIR [HOST_BIN]] [xfail]
# CHECK: heap | heap-detects | stack | flash | ram | icount-demo | icount-mix |
# like-for-like | size (flash and ram) | icount (the three counts) | all
# (every figure with its target, for make bench: exit status ignored there).
# Each budget prints `BUDGET: FIGURE against TARGET: ok` and exits 0 when
# it holds; when it is missed it prints `XFAIL: BUDGET FIGURE against
# TARGET` and exits 1 (a failure, unless ctest marks the test with
# sins_expected_failure, tests/CMakeLists.txt). With the last argument
# `xfail` (the marked tests) a met target prints `XPASS: ...` and exits 1,
# so that the mark gets removed. Exit 2 on missing inputs or a broken count.
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
xb=${2:-$root/build/cross}
hb=${3:-$root/build/host/bin}
mode=${4:-}
fw=$xb/bin/sins-fw.elf
qe=$xb/bin/sins-qemu.elf

# The budgets are the targets (issue 24): never raised to pass. A target
# missed this round stays here and its ctest test is an expected failure;
# docs/performance.md says by how much and why.
#
# Flash, issue 13's ceiling for the board with everything of the open
# issues in: .isr_vector + .text + .rodata + .ARM.exidx + the .data image
# of sins-fw.elf (the board image: the pipeline, FDI, increments, thermal
# compensation, calibration mode with its six-position and gyro fits, the
# store, the upload, the ICM-42688 driver, CAN and DroneCAN).
FLASH_MAX=49152
# RAM, issue 13's ceiling: .data + .bss + the reserved stack (1280 B) of
# sins-fw.elf (the calibration in force and calibration mode's result, the
# pipeline configuration and the FDI state of both quads, the increments,
# the calibration mode's accumulators and turns, the cold-path scratch, the
# sample ring, FIFO buffers, CAN queue).
RAM_MAX=16384
# Stack (issue 6's target: 1 KiB for the sample path's deepest chain plus
# an ISR, kept as the image budget with the upload's admission): the
# sample path app_step and all it calls, and the whole image (deepest
# thread path + deepest ISR + exception frame) within the reserved 1280 B.
STACK_SAMPLE_MAX=608
STACK_IMAGE_MAX=1152
# Instructions per sample, issue 24's target: app_step without the CAN step
# (app_can_rx, app_can_tx) on the emulated Cortex-M4: the sensor reads,
# both quads (with the thermal fold and update), both parity residuals,
# the lever arm (positions), the FDI (per-sensor checks, threshold, CUSUM,
# block tests, isolation, reconfiguration), the flags, the FAULT line and
# the navigation increments (app_publish, incr_step). Later issues add the
# g-sensitivity (<= 40) and skew compensation within the same target.
# Taken on demo_poses (200 healthy static samples, no thermal model, no
# positions) and on the mix (tests/data/mcu_mix.scenario.json: manoeuvring,
# thermal model on, positions on, a stuck gyro isolated and reconfigured).
ICOUNT_MAX=824

for f in "$fw" "$qe"; do
    [ -f "$f" ] || { echo "mcu_budgets: $f missing (make cross)" >&2; exit 2; }
done

# verdict NAME FIGURE TARGET UNIT: the budget's line and status (above).
verdict() {
    local ok
    ok=$(echo "$2 <= $3" | bc -l)
    if [ "$ok" = 1 ]; then
        if [ "$mode" = xfail ]; then
            echo "XPASS: $1 $2${4:+ $4} against $3${4:+ $4} (met: remove the expected-failure mark)"
            return 1
        fi
        echo "$1: $2${4:+ $4} against $3${4:+ $4}: ok"
        return 0
    fi
    echo "XFAIL: $1 $2${4:+ $4} against $3${4:+ $4}"
    return 1
}

HEAP_SYMS='malloc|free|calloc|realloc|_sbrk|_sbrk_r|_malloc_r|_free_r|_calloc_r|_realloc_r|__malloc_av_|_malloc_r'
heap_syms() { arm-none-eabi-nm "$1" | awk '{print $NF}' | grep -E "^($HEAP_SYMS)$" | sort -u | tr '\n' ' '; }

check_heap() {
    local s
    s=$(heap_syms "$fw")
    if [ -n "$s" ]; then echo "heap: sins-fw.elf links $s: EXCEEDED"; return 1; fi
    echo "heap: sins-fw.elf links no malloc, free, calloc, realloc or _sbrk: ok"
}

# The check must see an allocator where there is one: the QEMU test image
# uses newlib stdio, which allocates.
check_heap_detects() {
    local s
    s=$(heap_syms "$qe")
    if [ -z "$s" ]; then echo "heap-detects: no allocator found in sins-qemu.elf: check broken"; return 1; fi
    echo "heap-detects: sins-qemu.elf (test image) links $s: detected, as it should"
}

check_stack() {
    (cd "$xb" && /usr/bin/python3 "$root/scripts/mcu_stack.py" --elf "$fw" \
        --objs firmware hal/mcu/stm32f4 \
        --root app_step --root stm32_reset_handler \
        --root hal_nvm_erase --root hal_nvm_write --root hal_can_send --root hal_can_recv \
        --isr stm32_exti4_handler --isr stm32_dma2_s0_handler --isr stm32_systick_handler \
        --isr stm32_can1_tx_handler \
        --isr stm32_default_handler --isr stm32_hardfault_handler --isr stm32_nmi_handler \
        --isr stm32_fault_handler \
        --indirect app_step=stm32_sensor_read --indirect app_read_quad=stm32_sensor_read \
        --indirect app_step=stm32_sensor_read_quad --indirect app_read_quad=stm32_sensor_read_quad \
        --indirect app_read=stm32_sensor_read --indirect app_read=stm32_sensor_read_quad \
        --indirect icm_init=stm32_icm_xfer --indirect icm_init=stm32_icm_delay \
        --indirect icm_configure=stm32_icm_delay \
        --indirect icm_read_reg=stm32_icm_xfer --indirect icm_write_reg=stm32_icm_xfer \
        --budget app_step=$STACK_SAMPLE_MAX --budget image=$STACK_IMAGE_MAX)
}

# flash and RAM of sins-fw.elf (the sections above)
size_of() {
    arm-none-eabi-size -A "$fw" | awk -v what="$1" '
        $1 == ".isr_vector" || $1 == ".text" || $1 == ".ARM.exidx" { f += $2 }
        $1 == ".data" { f += $2; r += $2 }
        $1 == ".bss" || $1 == ".stack" { r += $2 }
        END { print (what == "flash" ? f : r) + 0 }'
}

check_flash() { verdict "flash of sins-fw.elf" "$(size_of flash)" "$FLASH_MAX" B; }
check_ram() {
    echo "ram: of which $(arm-none-eabi-size -A "$fw" | awk '$1 == ".stack" { print $2 }') B reserved stack"
    verdict "ram of sins-fw.elf" "$(size_of ram)" "$RAM_MAX" B
}

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# The recordings of the counts, with their calibrations as the QEMU image
# reads them: demo_poses' first 200 samples (the +x pose, healthy, static),
# and the mix (2000 samples generated from its scenario with its truth as
# the calibration: thermal model and positions in it).
rec_demo() {
    [ -s "$tmp/demo.csv" ] && return 0
    { grep -E '^(#|t_us)' "$root/tests/data/demo_poses.csv"
      grep -vE '^(#|t_us)' "$root/tests/data/demo_poses.csv" | head -200; } > "$tmp/demo.csv"
    "$hb/../tests/sins-cal2txt" "$root/tests/data/demo_poses.cal.json" "$tmp/demo.txt" || return 2
}
rec_mix() {
    [ -s "$tmp/mix.csv" ] && return 0
    "$hb/sins-sim" "$root/tests/data/mcu_mix.scenario.json" -o "$tmp/mix.csv" \
        --cal-out "$tmp/mix.cal.json" >/dev/null || return 2
    "$hb/../tests/sins-cal2txt" "$tmp/mix.cal.json" "$tmp/mix.txt" || return 2
}

# count NAME [mcu_icount.py options]: instructions per sample on recording NAME
count() {
    local name=$1 out
    shift
    out=$(/usr/bin/python3 "$root/scripts/mcu_icount.py" "$qe" "$tmp/$name.csv" "$tmp/$name.txt" "$@") || return 2
    [ -n "${MCU_VERBOSE:-}" ] && echo "$out" >&2
    echo "$out" | awk '/instructions\/sample/ { print $3 }'
}

# The sample path: everything app_step runs but the CAN command/output
# handling (app_can_rx, app_can_tx), which is counted apart.
check_icount_on() {
    local name=$1 what=$2 a full
    "rec_$name" || return 2
    a=$(count "$name" --exclude=app_can_rx,app_can_tx ${MCU_MIX:-}) || return 2
    if [ "$name" = demo ]; then
        full=$(count "$name") || return 2
        echo "icount $name: with the CAN step (commands, output frames, calibration mode): $full per sample (not budgeted)"
    fi
    verdict "instructions per sample without the CAN step, $what," "$a" "$ICOUNT_MAX" ""
}
check_icount_demo() { check_icount_on demo "demo_poses (200 healthy static samples)"; }
check_icount_mix() {
    check_icount_on mix "mix (manoeuvring, thermal model, positions, a stuck gyro reconfigured; 2000 samples)"
}

# Like for like with the float32 build (which has no FDI and no increments):
# the quads, both parity checks and the flag assembly, without fdi_step,
# lever_step, skew_quad_step (the inter-chip skew estimator, issue 21) and
# app_publish (the increments), at most the float32 count.
check_like_for_like() {
    local c b
    rec_demo || return 2
    c=$(count demo --exclude=app_can_rx,app_can_tx,fdi_step,lever_step,skew_quad_step,app_publish) || return 2
    b=$(count demo --f32) || return 2
    verdict "quads + parity without FDI and increments, demo_poses, against the float32 build's" "$c" "$b" ""
}

case "${1:-}" in
heap) check_heap ;;
heap-detects) check_heap_detects ;;
stack) check_stack ;;
flash) check_flash ;;
ram) check_ram ;;
size) st=0; check_flash || st=1; check_ram || st=1; exit $st ;;
icount-demo) check_icount_demo ;;
icount-mix) check_icount_mix ;;
like-for-like) check_like_for_like ;;
icount) st=0; check_icount_demo || st=1; check_icount_mix || st=1; check_like_for_like || st=1; exit $st ;;
all)
    st=0
    check_heap || st=1
    check_flash || st=1
    check_ram || st=1
    check_stack || st=1
    MCU_MIX="--mix --by-function" MCU_VERBOSE=1 check_icount_demo || st=1
    MCU_MIX="--mix --by-function" MCU_VERBOSE=1 check_icount_mix || st=1
    check_like_for_like || st=1
    echo "icount: (QEMU counts instructions, not cycles; cycle estimate in docs/performance.md)"
    exit $st
    ;;
*) echo "usage: mcu_budgets.sh heap|heap-detects|stack|flash|ram|size|icount-demo|icount-mix|like-for-like|icount|all [CROSS_DIR [HOST_BIN]] [xfail]" >&2; exit 2 ;;
esac
