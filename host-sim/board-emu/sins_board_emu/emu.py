"""sins-board-emu ELF REC.csv [--cal CAL.json] [--can-in IN.log] --can-out OUT.log
   [--report R.json] [--trace T.txt] [--chip-b-skew-us N] [--inject SPEC ...]

Runs the unmodified board image on the emulated STM32F405 board (board.py),
its two ICM-42688-P serving REC's counts and temperatures at REC's times:
the first data-ready at REC's first t_us, each next one at its row's t_us.
--cal is written into the flash store (slot A) before power-on, as COMMIT
would have written it (the store format of docs/store.md, made by the
firmware's own code: sins-cal2store). --can-in frames reach the bus just
before the data-ready of the first row at or after their time (the moment
sins-replay delivers them). OUT.log: every frame the board put on the bus,
stamped with its end on the emulated clock (frames before REC's first
t_us, the boot report, at that clock's value clipped to 0).

Chip B samples N microseconds after chip A (shared INTERFACES.md section
8): with --chip-b-skew-us N as given (N in (-500, 500), fractions allowed),
otherwise as the image's own bring-up leaves it (board.py: each chip's
sampling phase is the first CLKIN edge after its signal path starts, with a
synchroniser delay drawn at every start). Its inputs are then the
recording's a0, g0 at that instant, linear between the rows around it.

Test options (docs/board.md, "The emulator"): --inject KIND@T[:ARG] with T
in REC's microseconds: reset@T (reset pin), halt@T:MS (a debugger halts
the core), drdy-stop@T[:MS] (chip A's data-ready stops), reset-a@T,
reset-b@T (a chip resets itself), ones-a@T[:MS], ones-b@T[:MS] (MISO stuck
high), dma-error@T (the next DMA transfer fails), can-fault@T:MS (every
transmission fails: error frames, bus-off), and whoami-a=V, whoami-b=V,
can-load=PERCENT (higher-priority traffic of other nodes), flash=max
(erase at the datasheet's maximum time), chip-b-clock=free (chip B on its
own oscillator), dbg-freeze=off (the model ignores the debug freeze),
boot-ms=MS (power-on to the first data-ready when the image never waits for
a sample, default 300), until=T (stop at REC time T instead of the end).

Exit status 0, 2 on bad input or usage (FILE:LINE: reason), 3 when the
image cannot be emulated (it faulted outside the models).
"""
import json
import os
import subprocess
import sys
import time

from elftools.elf.elffile import ELFFile

from . import candump
from .cli import USAGE, Outputs
from .board import Board, CSR_PIN, can_bits
from .core import EmuError, FLASH_BASE, FLASH_SIZE, TICK_HZ, TICKS_PER_US
from .recording import InputError, Recording

TAIL_US = 3000  # after the last row: the last frames leave, before the board's 5 ms timeout


def usage(msg=None):
    if msg:
        print(msg, file=sys.stderr)
    sys.stderr.write(USAGE)
    sys.exit(2)


def parse_args(argv):
    a = {'inject': []}
    pos = []
    i = 0
    while i < len(argv):
        x = argv[i]
        if x in ('--cal', '--can-in', '--can-out', '--report', '--trace', '--inject', '--chip-b-skew-us'):
            if i + 1 >= len(argv):
                usage("%s needs a value" % x)
            if x == '--inject':
                a['inject'].append(argv[i + 1])
            else:
                a[x[2:]] = argv[i + 1]
            i += 2
        elif x.startswith('--'):
            usage("unknown option %s" % x)
        else:
            pos.append(x)
            i += 1
    if len(pos) != 2:
        usage("ELF and REC.csv are required")
    if 'can-out' not in a:
        usage("--can-out OUT.log is required")
    a['elf'], a['rec'] = pos
    if 'chip-b-skew-us' in a:
        try:
            n = float(a['chip-b-skew-us'])
        except ValueError:
            n = None
        if n is None or not -500.0 < n < 500.0:
            usage("--chip-b-skew-us %s: microseconds in (-500, 500)" % a['chip-b-skew-us'])
        a['chip-b-skew-us'] = n
    return a


def load_elf(path):
    try:
        f = open(path, 'rb')
    except OSError as e:
        raise InputError("%s: cannot open (%s)" % (path, e.strerror))
    try:
        elf = ELFFile(f)
        if elf['e_machine'] != 'EM_ARM':
            raise InputError("%s: not an ARM image" % path)
        segs = []
        for s in elf.iter_segments():
            if s['p_type'] == 'PT_LOAD' and s['p_filesz']:
                segs.append((s['p_paddr'], s.data()))
        if not any(FLASH_BASE <= a < FLASH_BASE + FLASH_SIZE for a, _ in segs):
            raise InputError("%s: nothing to load into flash at 0x08000000" % path)
        syms = {}
        sized = {}
        st = elf.get_section_by_name('.symtab')
        if st is not None:
            for s in st.iter_symbols():
                syms[s.name] = s['st_value']
                if s['st_info']['type'] == 'STT_FUNC':
                    sized[s.name] = (s['st_value'] & ~1, s['st_size'])
        syms['__sized__'] = sized
        wfi = []
        for sec in elf.iter_sections():
            if sec['sh_flags'] & 0x4 and sec['sh_type'] == 'SHT_PROGBITS':  # executable
                d = sec.data()
                base = sec['sh_addr']
                lma = base
                for seg in elf.iter_segments():
                    if seg['p_type'] == 'PT_LOAD' and seg['p_vaddr'] <= base < seg['p_vaddr'] + seg['p_memsz']:
                        lma = base  # executed at its run address
                for k in range(0, len(d) - 1, 2):
                    if d[k] == 0x30 and d[k + 1] == 0xBF:
                        wfi.append(lma + k)
        return segs, syms, wfi
    except InputError:
        raise
    except Exception as e:  # pyelftools on a broken file
        raise InputError("%s: not a readable ELF image (%s)" % (path, e))
    finally:
        f.close()


def cal_store(cal_path, diagonal):
    """The store slot image of CAL.json, made by sins-cal2store beside this tool."""
    here = os.environ.get('SINS_BIN') or os.path.dirname(os.path.abspath(sys.argv[0]))
    tool = os.path.join(here, 'sins-cal2store')
    if not os.path.exists(tool):
        raise EmuError("sins-cal2store not found beside sins-board-emu (%s)" % here)
    p = subprocess.run([tool, cal_path, '-'] + ([] if diagonal else ['--no-diagonal']), capture_output=True)
    if p.returncode != 0:
        sys.stderr.buffer.write(p.stderr)
        sys.exit(2)
    return p.stdout


def parse_inject(specs):
    out = []
    for s in specs:
        if '=' in s and '@' not in s:
            k, v = s.split('=', 1)
            out.append((k, None, v))
            continue
        if '@' not in s:
            usage("--inject %s: KIND@T[:ARG] or KEY=VALUE" % s)
        k, rest = s.split('@', 1)
        t, _, arg = rest.partition(':')
        try:
            out.append((k, int(t), arg))
        except ValueError:
            usage("--inject %s: T must be an integer (microseconds of the recording)" % s)
    return out


def main(argv=None):
    a = parse_args(sys.argv[1:] if argv is None else argv)
    t_wall = time.time()
    # every output checked and opened (as a temporary) before the run
    outs = Outputs()
    ins = [a['elf'], a['rec'], a.get('cal'), a.get('can-in')]
    for k in ('can-out', 'report', 'trace'):
        if k in a:
            why = Outputs.check(a[k], ins + [a[j] for j in ('can-out', 'report', 'trace') if j in a and j != k])
            if why is None and a[k] in [a[j] for j in ('can-out', 'report', 'trace') if j in a and j != k]:
                why = "%s: named twice as an output" % a[k]
            if why:
                print(why, file=sys.stderr)
                return 2
    try:
        rec = Recording(a['rec'])
        segs, syms, wfi = load_elf(a['elf'])
        syms_sized = syms.pop('__sized__')
        rx = candump.read(a['can-in']) if 'can-in' in a else []
    except InputError as e:
        print(str(e), file=sys.stderr)
        return 2
    inj = parse_inject(a['inject'])
    opts = {'chip_b_skew_us': a.get('chip-b-skew-us')}
    boot_ms = 300
    until = None
    for k, t, v in inj:
        try:
            if k in ('whoami-a', 'whoami-b'):
                opts[k.replace('-', '_')] = int(v, 0)
            elif k == 'flash':
                opts['flash_timing'] = v
            elif k == 'chip-b-clock':
                opts['chip_b_clock'] = v
            elif k == 'boot-ms':
                boot_ms = int(v)
            elif k == 'until':
                until = int(v)
            elif k == 'dbg-freeze':
                opts['dbg_freeze'] = v
        except ValueError:
            usage("--inject %s=%s: not a number" % (k, v))
    try:
        can_f = outs.open(a['can-out'])
        rep_f = outs.open(a['report']) if 'report' in a else None
        trace_f = outs.open(a['trace']) if 'trace' in a else None
    except OSError as e:
        outs.abort()
        print(str(e), file=sys.stderr)
        return 2
    try:
        return run(a, segs, syms, syms_sized, wfi, rec, rx, inj, opts, boot_ms, until, t_wall, can_f, rep_f, trace_f,
                   outs)
    except OSError as e:  # a write error mid-run (a full disk): no output left
        outs.abort()
        print("%s: write error: %s" % (e.filename or a['can-out'], e.strerror or e), file=sys.stderr)
        return 2
    except BaseException:
        outs.abort()
        raise


def run(a, segs, syms, syms_sized, wfi, rec, rx, inj, opts, boot_ms, until, t_wall, can_f, rep_f, trace_f, outs):
    frames = []
    board = None

    def log(tick, fid, data):
        frames.append((tick, fid, data))

    def trace(msg, tick):
        if trace_f:
            trace_f.write('%d %s\n' % (board.us_of(tick), msg))
    if trace_f:
        opts['trace'] = trace
    board = Board(segs, rec, opts, log)
    core = board.core
    if 'cal' in a:
        img = cal_store(a['cal'], rec.chip_b)
        base = syms.get('_store_start')
        if base is None:
            print("%s: no _store_start symbol: where is the calibration store?" % a['elf'], file=sys.stderr)
            return 2
        board.uc.mem_write(base, img)
    board.attach(wfi)

    def keep(fn):
        fn.keep = True
        return fn

    rows = rec.rows

    started = []

    def start():
        """The board waits for its first sample: the recording starts 1 ms later."""
        if started:
            return
        started.append(1)
        core.wfi_trigger = None
        board.t0_tick = core.ticks + 1000 * TICKS_PER_US
        schedule()

    def schedule():
        # the host's frames: each just before the data-ready of the first row at or after its time
        rx_at = {}
        j = 0
        for (t, fid, data) in rx:
            while j < len(rows) and rows[j][0] < t:
                j += 1
            if j < len(rows):
                rx_at.setdefault(j, []).append((fid, data))
        state = {'drdy_stop': None, 'ones': {}}
        for k, t, v in inj:
            if k == 'dma-error':
                opts['dma_error'] = board.tick_of(t)
            elif k == 'can-fault':
                board.bus_fault = (board.tick_of(t), board.tick_of(t) + int(float(v or 10) * 1000) * TICKS_PER_US)

        def b_inputs(k, s_us):
            """Chip B's a0, g0 at row k's instant + s_us: linear between the
            rows around it (the row's own at the ends)."""
            t = rows[k][0] + s_us
            j = k
            while s_us > 0 and j + 1 < len(rows) and rows[j + 1][0] <= t:
                j += 1
            while s_us < 0 and j > 0 and rows[j][0] > t:
                j -= 1
            lo, hi = rows[j], rows[min(j + 1, len(rows) - 1)]
            f = 0.0 if hi[0] == lo[0] else min(1.0, max(0.0, (t - lo[0]) / (hi[0] - lo[0])))
            return [int(round(lo[1][c] + (hi[1][c] - lo[1][c]) * f)) for c in ('a0', 'g0')]

        def b_event(k, s_us):
            @keep
            def ev():
                if board.chips_locked():
                    a0, g0 = b_inputs(k, s_us)
                    dt = rows[k][0] - rows[k - 1][0] if k else 1000
                    board.chip[1].sample([a0, 0, 0], [g0, 0, 0], rec.temps(rows[k][1])[1], dt)
            return ev

        def row_event(k):
            @keep
            def ev():
                t, v, _ = rows[k]
                for fid, data in rx_at.get(k, ()):
                    board.can_receive(fid, data)
                ta, tb = rec.temps(v)
                stop = state['drdy_stop']
                a_on = not (stop and stop[0] <= t < stop[1])
                dt = t - rows[k - 1][0] if k else 1000
                if a_on and board.chip[0].sample([v['ax'], v['ay'], v['az']], [v['gx'], v['gy'], v['gz']], ta, dt):
                    board.int1_pulse()
                if rec.chip_b and board.chips_locked():
                    s_us = board.chip_b_skew_us()
                    if s_us == 0:
                        board.chip[1].sample([v['a0'], 0, 0], [v['g0'], 0, 0], tb, dt)
                    elif s_us > 0:
                        core.at(board.tick_of(t) + int(s_us * TICKS_PER_US), b_event(k, s_us))
                    elif k + 1 < len(rows):
                        # chip B ahead: row k+1's sample comes before row k+1's data-ready
                        tb_tick = board.tick_of(rows[k + 1][0]) + int(s_us * TICKS_PER_US)
                        if tb_tick > core.ticks:
                            core.at(tb_tick, b_event(k + 1, s_us))
                if k + 1 < len(rows):
                    core.at(board.tick_of(rows[k + 1][0]), row_event(k + 1))
            return ev

        core.at(board.tick_of(rows[0][0]), row_event(0))
        s0 = board.chip_b_skew_us()
        if rec.chip_b and s0 < 0 and board.tick_of(rows[0][0]) + int(s0 * TICKS_PER_US) > core.ticks:
            core.at(board.tick_of(rows[0][0]) + int(s0 * TICKS_PER_US), b_event(0, s0))  # chip B ahead

        # chip B on its own oscillator (not locked to CLKIN): 0.4 ms out of phase, +500 ppm
        if rec.chip_b:
            period = 1000 * (1 + 500e-6)

            def b_free(n):
                @keep
                def ev():
                    tb_us = rows[0][0] + 400 + n * period
                    if not board.chips_locked():
                        # sample and hold: the latest row at its instant
                        lo, hi = 0, len(rows) - 1
                        if tb_us >= rows[0][0]:
                            while lo < hi:
                                mid = (lo + hi + 1) // 2
                                if rows[mid][0] <= tb_us:
                                    lo = mid
                                else:
                                    hi = mid - 1
                            v = rows[lo][1]
                            board.chip[1].sample([v['a0'], 0, 0], [v['g0'], 0, 0], rec.temps(v)[1], 1000)
                    nxt = rows[0][0] + 400 + (n + 1) * period
                    if nxt <= rows[-1][0]:
                        core.at(board.t0_tick + int((nxt - rows[0][0]) * TICKS_PER_US), b_free(n + 1))
                return ev
            core.at(board.t0_tick + 400 * TICKS_PER_US, b_free(0))

        for k, t, v in inj:
            if t is None:
                continue
            tick = board.tick_of(t)
            dur_ms = float(v) if v else None

            def make(kind, dur):
                @keep
                def ev():
                    if kind == 'reset':
                        core.reset_request = CSR_PIN
                    elif kind == 'halt':
                        board.debugger_halt(int((dur or 100) * 1000) * TICKS_PER_US)
                    elif kind == 'drdy-stop':
                        t_now = board.us_of(core.ticks)
                        state['drdy_stop'] = (t_now, t_now + (dur * 1000 if dur else 1 << 62))
                    elif kind in ('reset-a', 'reset-b'):
                        board.chip[0 if kind == 'reset-a' else 1].reset()
                    elif kind in ('ones-a', 'ones-b'):
                        c = board.chip[0 if kind == 'ones-a' else 1]
                        c.all_ones = True
                        if dur:
                            def off():
                                c.all_ones = False
                            off.keep = True
                            core.after_us(dur * 1000, off)
                return ev
            if k in ('reset', 'halt', 'drdy-stop', 'reset-a', 'reset-b', 'ones-a', 'ones-b'):
                core.at(tick, make(k, dur_ms))
            elif k in ('dma-error', 'can-fault'):
                pass
            else:
                usage("--inject %s: unknown kind" % k)
        for k, t, v in inj:
            if k == 'can-load':
                pct = float(v)
                fb = can_bits(0x080, bytes(8))  # a foreign 8-byte frame, bits with stuffing
                gap = fb / max(pct / 100.0, 1e-6)
                tt = 0.0
                end = rows[-1][0] - rows[0][0] + TAIL_US
                while tt < end:
                    board.foreign.append((board.t0_tick + int(tt * TICKS_PER_US), 0x080, 8))
                    tt += gap

                def foreign_kick(n=0):
                    @keep
                    def ev():
                        board.can_kick()
                    return ev
                for (ft, _, _) in board.foreign[:200000]:
                    core.at(ft, foreign_kick())
        t_end = (until if until is not None else rows[-1][0]) + TAIL_US

        @keep
        def finish():
            core.done = True
        core.at(board.tick_of(t_end), finish)


    wait = syms_sized.get('hal_wait_sample')
    if wait is not None and 'boot-ms' not in [k for k, _, _ in inj]:
        core.wfi_trigger = (wait[0], wait[0] + wait[1], start)
        board.t0_tick = 1 << 60  # not yet known
        # a board that never waits for a sample (it fails at start-up): the recording starts anyway
        fallback = start
        fallback.keep = True
        core.at(boot_ms * 1000 * TICKS_PER_US, fallback)
    else:
        board.t0_tick = boot_ms * 1000 * TICKS_PER_US
        schedule()

    pc = core.core_reset()
    status = 0
    try:
        core.run(pc, board.do_reset)
    except EmuError as e:
        print("%s: the image cannot be emulated further: %s (pc %#x)" %
              (a['elf'], e, board.uc.reg_read(__import__('unicorn').arm_const.UC_ARM_REG_PC)), file=sys.stderr)
        status = 3
    try:
        for tick, fid, data in frames:
            can_f.write(candump.fmt(board.us_of(tick), fid, data) + '\n')
        can_f.flush()
    except OSError as e:
        outs.abort()
        print("%s: write error: %s" % (a['can-out'], e.strerror or e), file=sys.stderr)
        return 2
    wall = time.time() - t_wall
    emu_s = core.ticks / TICK_HZ
    if 'report' in a:
        rep = {
            'instructions': core.instructions,
            'emulated_s': emu_s,
            'wall_s': wall,
            'frames': len(frames),
            'exceptions': core.exceptions_taken,
            'resets': [{'t_us': board.us_of(t), 'cause': c} for t, c in board.resets],
            'erases': [{'t_us': board.us_of(t), 'sector': s, 'seconds': d} for t, s, d in board.erase_log],
            'gpio': [{'t_us': board.us_of(t), 'pin': n, 'level': l} for t, n, l in board.gpio_log],
            'chip_packets': [c.packets for c in board.chip],
            'chip_overflows': [c.overflows for c in board.chip],
            'chips_locked': board.chips_locked(),
            'chip_b_skew_us': board.chip_b_skew_us(),
            'skew_log': [{'t_us': board.us_of(t), 'skew_us': k} for t, k in board.skew_log],
            'chip_starts': [c.starts for c in board.chip],
            'odr_hz': TICK_HZ / board.sample_period_ticks(),
            'spi_violations': [{'t_us': board.us_of(t), 'what': w, 'cr1': c} for t, w, c in board.violations],
            'reserved_writes': [[{'bank': b, 'reg': r, 'value': v} for b, r, v in c.violations]
                                for c in board.chip],
            'flash_cr_stalls': getattr(board, 'flash_cr_stalls', 0),
            'spurious_exti4': board.spurious,
            'stack_low': core.sp_min,
            'stack_top': board.core.rd32(FLASH_BASE),
            'status': status,
        }
        json.dump(rep, rep_f, indent=1)
    why = outs.commit()
    if why:
        print(why, file=sys.stderr)
        return 2
    return status


if __name__ == '__main__':
    sys.exit(main())
