#!/usr/bin/env bash
# Instructions per sample of pipe_step (quad_run x 2, lever_step, fdi_step) on a Cortex-M4 (QEMU
# mps2-an386, one instruction per translation block, exec trace), by
# function. Not part of ctest (needs qemu-system-arm).
#   tests/fdi/m4/count.sh [-Os|-O2] [0|1: lever arms off/on]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
fw=$here/../../../firmware
opt=${1:--Os}
pos=${2:-1}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
arm-none-eabi-gcc -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 "$opt" -ffp-contract=off \
    -DNDEBUG -DWITH_POS="$pos" -I"$fw/include" "$here/main.c" "$fw/src/fdi.c" "$fw/src/fdi_cal.c" \
    "$fw/src/cal.c" "$fw/src/dmath.c" "$fw/src/scratch.c" "$fw/src/quad.c" "$fw/src/lever.c" \
    "$fw/src/admit.c" -T "$here/link.ld" -nostartfiles --specs=nano.specs \
    --specs=nosys.specs -lm -o "$tmp/t.elf" 2> >(grep -v "is not implemented" >&2)
# the program ends on a breakpoint QEMU cannot take: it stops there
timeout 60 qemu-system-arm -M mps2-an386 -cpu cortex-m4 -nographic -kernel "$tmp/t.elf" -singlestep \
    -d exec,nochain -D "$tmp/log.txt" -monitor none -serial none > /dev/null 2>&1 || true
/usr/bin/python3 - "$tmp/log.txt" "$tmp/t.elf" <<'PY'
import bisect, collections, re, subprocess, sys
syms = []
for l in subprocess.run(["arm-none-eabi-nm", "-n", sys.argv[2]], capture_output=True, text=True).stdout.splitlines():
    p = l.split()
    if len(p) >= 3 and p[1] in "tTW":
        syms.append((int(p[0], 16), p[2]))
addrs = [a for a, _ in syms]
name = {n: a for a, n in syms}
b, e = name["mark_begin"] & ~1, name["mark_end"] & ~1
pcs = [int(m.group(1), 16) for m in (re.search(r"\[[0-9a-f]+/([0-9a-f]+)/", l) for l in open(sys.argv[1])) if m]
starts = [i for i, p in enumerate(pcs) if p == b]
tot = []
for s in starts:
    tot.append(next(i for i in range(s, len(pcs)) if pcs[i] == e) - s)
s = starts[5]
t = s + tot[5]
c = collections.Counter(syms[bisect.bisect_right(addrs, p) - 1][1] for p in pcs[s:t])
print("instructions per sample (between markers):", sorted(set(tot)))
print("by function:", c.most_common())
PY
