#!/usr/bin/env python3
"""The board emulator's core model on tiny images (tests/board/mini/mini.c),
before it runs the board image: exception entry and return with nesting,
tail-chaining, FP state and stack realignment; the flash stall of a sector
erase against the watchdog: from flash, from RAM with interrupts on (the
board's defect), from RAM with interrupts masked (the fix).
  test_core.py SRC_ROOT   (run with the emulator's venv python)"""
import os
import struct
import subprocess
import sys
import tempfile

root = sys.argv[1]
sys.path.insert(0, os.path.join(root, 'host-sim', 'board-emu'))
from sins_board_emu.board import Board  # noqa: E402
from sins_board_emu.core import TICKS_PER_US  # noqa: E402
from sins_board_emu.emu import load_elf  # noqa: E402

fails = 0


def check(cond, what):
    global fails
    print(('ok   ' if cond else 'FAIL ') + what)
    if not cond:
        fails += 1


class NoRecording:
    chip_b = False
    rows = [(0, {}, 1)]


def build(mode, tmp):
    out = os.path.join(tmp, 'mini_%s.elf' % mode)
    src = os.path.join(root, 'tests', 'board', 'mini')
    subprocess.run(['arm-none-eabi-gcc', '-DMODE_' + mode, '-mcpu=cortex-m4', '-mthumb', '-mfloat-abi=hard',
                    '-mfpu=fpv4-sp-d16', '-O1', '-nostdlib', '-nostartfiles', '-Wall', '-Wextra', '-Werror',
                    '-T', os.path.join(src, 'mini.ld'), os.path.join(src, 'mini.c'), '-o', out], check=True)
    return out


def run(elf, ms):
    segs, syms, wfi = load_elf(elf)
    b = Board(segs, NoRecording(), {}, lambda *a: None)
    b.t0_tick = 0
    b.attach(wfi)
    core = b.core

    def finish():
        core.done = True
    finish.keep = True
    core.at(ms * 1000 * TICKS_PER_US, finish)
    core.run(core.core_reset(), b.do_reset)
    names = ('magic', 'systicks', 'exti', 'nested', 'bad', 'loops', 'boots', 'erased')
    vals = struct.unpack('<8I', b.uc.mem_read(syms['res'], 32))
    return dict(zip(names, vals)), b


with tempfile.TemporaryDirectory() as tmp:
    r, b = run(build('EXC', tmp), 100)
    check(r['magic'] == 0x600DF00D, 'exceptions: the thread ran to its end (%d loops)' % r['loops'])
    check(r['bad'] == 0, 'exceptions: r0-r3, r12, s0, s15 survive every return (misaligned stack on odd loops)')
    check(r['exti'] >= 25, 'exceptions: EXTI4 taken each time it was pended (%d)' % r['exti'])
    check(r['systicks'] > 100, 'exceptions: SysTick every 300 cycles (%d)' % r['systicks'])
    check(r['nested'] >= r['exti'], 'exceptions: SysTick (priority 0) preempts EXTI4 (0x40): %d nested' % r['nested'])
    check(b.core.active == [], 'exceptions: nothing left active')

    r, b = run(build('ERASE_FLASH', tmp), 1500)
    resets = [c for t, c in b.resets]
    check(r['boots'] >= 2 and resets and resets[0] & (1 << 29),
          'erase started from flash: its fetches stall, the watchdog resets the core (%d boots, causes %s)'
          % (r['boots'], [hex(c) for c in resets]))

    r, b = run(build('ERASE_RAM_IRQ', tmp), 1500)
    resets = [c for t, c in b.resets]
    check(r['boots'] >= 2 and resets and resets[0] & (1 << 29),
          'erase from RAM with interrupts on (the old board code): SysTick from flash stalls, watchdog reset')

    r, b = run(build('ERASE_RAM', tmp), 1500)
    check(r['boots'] == 1 and r['erased'] == 1 and not b.resets,
          'erase from RAM, interrupts masked, watchdog fed: no reset, the erase ends')
    check(bytes(b.uc.mem_read(0x080E0000, 16)) == b'\xff' * 16, 'erase: sector 11 reads 0xFF')

print('%d failed' % fails)
sys.exit(1 if fails else 0)
