#!/usr/bin/env bash
# cal_six_compute gives bit-identical results on the host and on a Cortex-M4F
# (soft double, built like the cross preset, run under qemu mps2-an386):
#   test_m4_bitexact.sh HOST_CASE_BIN SOURCE_ROOT WORK_DIR
set -euo pipefail
host=$1
root=$2
work=$3
m4=$root/tests/calib/m4
mkdir -p "$work"
arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -Os -ffp-contract=off \
    -std=c11 -Wall -Wextra -Werror -I"$root/firmware/include" -nostartfiles --specs=nano.specs \
    -T "$m4/m4.ld" "$m4/m4_bench.c" "$root/firmware/src/cal_six.c" "$root/firmware/src/cal.c" \
    "$root/firmware/src/dmath.c" "$root/firmware/src/scratch.c" -lm \
    -o "$work/m4_bench.elf"
rm -f "$work/m4_semi.txt"
timeout 60 qemu-system-arm -M mps2-an386 -nographic -icount shift=0 -kernel "$work/m4_bench.elf" \
    -semihosting-config enable=on,target=native,chardev=semi \
    -chardev file,id=semi,path="$work/m4_semi.txt" </dev/null >/dev/null
m4_rc=$(sed -n 's/^rc+100=//p' "$work/m4_semi.txt")
m4_hash=$(sed -n 's/^hash=//p' "$work/m4_semi.txt")
h_rc=$("$host" | sed -n 's/^rc=//p')
h_hash=$("$host" | sed -n 's/^hash=//p')
echo "cortex-m4: rc=$((m4_rc - 100)) hash=$m4_hash; host: rc=$h_rc hash=$h_hash"
[ "$((m4_rc - 100))" = 0 ] && [ "$h_rc" = 0 ] && [ -n "$m4_hash" ] && [ "$m4_hash" = "$h_hash" ]
