#!/usr/bin/env bash
# Budgets of the MCU images (issue 6, docs/mcu.md, docs/performance.md).
#   mcu_budgets.sh CHECK [CROSS_BUILD_DIR [HOST_BIN]]
# CHECK: heap | heap-detects | stack | size | icount | all (all prints every
# figure, for make bench). Exit 0 when the budget holds, 1 when it is
# exceeded, 2 on missing inputs.
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
xb=${2:-$root/build/cross}
hb=${3:-$root/build/host/bin}
fw=$xb/bin/sins-fw.elf
qe=$xb/bin/sins-qemu.elf

# The budgets (docs/mcu.md).
# Issue 6's targets are 24 KiB flash, 8 KiB RAM, 1 KiB stack, 250
# instructions per sample. The stack target is met (its budget is the
# target); flash, RAM and instructions are missed with fault detection and
# isolation (issue 7) in the image: their budgets sit just above what the
# image reaches now, so that growth is caught; docs/performance.md says by
# how much each target is missed and why.
# Issue 13 (the board brought up: the ICM-42688 driver with FIFO, health
# checks and re-initialisation, the CAN transmit queue, the boot, DIAG and
# HEALTH frames, the erase-safe COMMIT, CLKIN) allows 48 KiB of flash and
# 16 KiB of RAM with all it adds; the budgets sit just above what it takes,
# under that ceiling, so that growth is still caught.
FLASH_MAX=52736       # bytes: .isr_vector + .text + .rodata + .ARM.exidx + .data image (now 52720 with issue 11 item 5's resid in cal_six_compute, +336; 52352 with issue 12's board-side gyro fit, +7432 (calmode_gyro.c: the Gauss-Newton over the turns in soft double, 4 KB of it the fit step; the turn integration in calmode_sample), over 44920: issue 12's unlock and upload, +1352 (upload.c: the nonce gate, the session, the image's checks and admit/write/swap; the wider command decoder) over main's 43568: issue 10's 28520 + 932 for the thermal and noise models (store v2, admission) + 3584 for issue 13 + 4048 for issue 14 (increments, DroneCAN) + 1648 for issue 14's navigation, SYNC, TEMP, CONFIG and the board's 29-bit frames + 1296 for issue 16 (the bias-wander allowance) + 3540 for issue 11 (thermal compensation therm_update/therm_fold, its admission therm_build_quad, the FDI floors and the nominal-axes allowance, store v3); ceiling 53248: the fit in double is what a 1 MB part can afford, its float32 port would save about 3 KB)
RAM_MAX=16128         # bytes: .data + .bss + the reserved stack (now 15944: issue 12's gyro turns, +1480 (12 recorded turns of 100 B, the running and snapshot integrals, the fit's bookkeeping; its numbers share the cold scratch), over 14464: issue 10's 9412 + 1824 for the thermal and noise models (three sins_cal_t copies, the store buffer) + 1204 for issue 13 (256 more stack, the sample ring, the FIFO buffers, the CAN queue) + 560 for issue 14 (the increments state, the last interval, the DroneCAN state, the codec's remainders) + 96 for issue 16 (thresholds in force) + 1368 for issue 11 (the thermal configuration and state in both pipeline copies: the folded coefficient sets, g and h per sensor, the polynomials; the floors' scratch); ceiling 16384)
STACK_SAMPLE_MAX=608  # bytes: app_step and everything it calls (now 504: issue 10 reached 420; issue 14's sins frames in app_sins_tx 472; issue 11: +32 in app_step's frame, the site temperatures in pipe_in_t and the inlined thermal update's locals)
STACK_IMAGE_MAX=1152  # bytes: deepest thread path + deepest ISR + exception frame (now 1076: the boot load through the admission 880 + the sample DMA chain's ISR 88 + 108; issue 13: the ISR decodes the FIFO packets and runs the chain, was 24; the reserved stack is 1280, the emulator measures the low-water mark)
ICOUNT_MAX=1288       # instructions per sample: app_step without the CAN step (now 1279.8; issue 10 reached 808.4 (budget 824); issue 14 +460 for the increments (incr_step: the trapezoidal increments, the coning and rotation+sculling cross products, their 64-bit accumulators); issue 16 +2.2 (the wander allowance); issue 11 +9 (the thermal update, about 4400 instructions once every 256 samples, and reading the site temperatures), docs/performance.md; target 250: missed)

for f in "$fw" "$qe"; do
    [ -f "$f" ] || { echo "mcu_budgets: $f missing (make cross)" >&2; exit 2; }
done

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
        --indirect icm_read_reg=stm32_icm_xfer --indirect icm_write_reg=stm32_icm_xfer \
        --budget app_step=$STACK_SAMPLE_MAX --budget image=$STACK_IMAGE_MAX)
}

check_size() {
    local flash ram
    read -r flash ram < <(arm-none-eabi-size -A "$fw" | awk '
        $1 == ".isr_vector" || $1 == ".text" || $1 == ".ARM.exidx" { f += $2 }
        $1 == ".data" { f += $2; r += $2 }
        $1 == ".bss" || $1 == ".stack" { r += $2 }
        END { print f + 0, r + 0 }')
    local st=0
    printf 'size: flash %d bytes (budget %d) %s\n' "$flash" "$FLASH_MAX" \
        "$([ "$flash" -le $FLASH_MAX ] && echo ok || echo EXCEEDED)"
    printf 'size: ram %d bytes incl. %d of stack (budget %d) %s\n' "$ram" \
        "$(arm-none-eabi-size -A "$fw" | awk '$1 == ".stack" { print $2 }')" "$RAM_MAX" \
        "$([ "$ram" -le $RAM_MAX ] && echo ok || echo EXCEEDED)"
    [ "$flash" -le $FLASH_MAX ] && [ "$ram" -le $RAM_MAX ] || st=1
    return $st
}

check_icount() {
    local tmp
    tmp=$(mktemp -d)
    trap 'rm -rf "$tmp"' RETURN
    # the preamble and header, then the first 200 samples (the +x pose, healthy)
    { grep -E '^(#|t_us)' "$root/tests/data/demo_poses.csv"
      grep -vE '^(#|t_us)' "$root/tests/data/demo_poses.csv" | head -200; } > "$tmp/rec.csv"
    "$hb/../tests/sins-cal2txt" "$root/tests/data/demo_poses.cal.json" "$tmp/cal.txt" || return 2
    local fx f32 mix="${MCU_MIX:-}"
    # The sample path: both quads, both parity checks, the fault logic; the
    # CAN command/output handling (app_can_rx, app_can_tx) is counted apart.
    fx=$(/usr/bin/python3 "$root/scripts/mcu_icount.py" "$qe" "$tmp/rec.csv" "$tmp/cal.txt" \
        --exclude=app_can_rx,app_can_tx $mix) || return 2
    local full core
    full=$(/usr/bin/python3 "$root/scripts/mcu_icount.py" "$qe" "$tmp/rec.csv" "$tmp/cal.txt") || return 2
    # Like for like with the float32 build (which has no FDI and no
    # increments): the quads, both parity checks and the flag assembly,
    # without fdi_step, lever_step and app_publish (the increments).
    core=$(/usr/bin/python3 "$root/scripts/mcu_icount.py" "$qe" "$tmp/rec.csv" "$tmp/cal.txt" \
        --exclude=app_can_rx,app_can_tx,fdi_step,lever_step,app_publish) || return 2
    echo "icount: with the CAN output and calibration-mode step: $(echo "$full" | awk '/instructions\/sample/ { print $3 }') per sample (not budgeted)"
    f32=$(/usr/bin/python3 "$root/scripts/mcu_icount.py" "$qe" "$tmp/rec.csv" "$tmp/cal.txt" --f32 $mix) || return 2
    echo "$fx"
    echo "$f32"
    local a b
    a=$(echo "$fx" | awk '/instructions\/sample/ { print $3 }')
    b=$(echo "$f32" | awk '/instructions\/sample/ { print $3 }')
    local c
    c=$(echo "$core" | awk '/instructions\/sample/ { print $3 }')
    local ok1 ok2
    ok1=$(echo "$a <= $ICOUNT_MAX" | bc -l)
    ok2=$(echo "$c <= $b" | bc -l)
    echo "icount: fixed $a per sample (budget $ICOUNT_MAX) $([ "$ok1" = 1 ] && echo ok || echo EXCEEDED)"
    echo "icount: quads + parity without FDI: fixed $c <= float32 $b $([ "$ok2" = 1 ] && echo ok || echo EXCEEDED)"
    echo "icount: (QEMU counts instructions, not cycles; cycle estimate in docs/performance.md)"
    [ "$ok1" = 1 ] && [ "$ok2" = 1 ]
}

case "${1:-}" in
heap) check_heap ;;
heap-detects) check_heap_detects ;;
stack) check_stack ;;
size) check_size ;;
icount) check_icount ;;
all)
    st=0
    check_heap || st=1
    check_size || st=1
    check_stack || st=1
    MCU_MIX=--mix check_icount || st=1
    exit $st
    ;;
*) echo "usage: mcu_budgets.sh heap|heap-detects|stack|size|icount|all [CROSS_DIR [HOST_BIN]]" >&2; exit 2 ;;
esac
