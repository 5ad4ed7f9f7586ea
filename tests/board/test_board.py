#!/usr/bin/env python3
"""The board image itself (build/cross/bin/sins-fw.elf, unmodified) on the
emulated board (sins-board-emu), against the host replay (sins-replay) of
the same recordings. One case per ctest test:
  test_board.py CASE HOST_BIN CROSS_BIN SRC_ROOT
CASE: replay, cal_over_can, cal_gyro, commit_resets, bus_off, output_1khz, sensor_faults,
debug_freeze, clkin, deterministic, refusals, upload, chip_facts, raw_path.
Recordings are made by sins-sim from tests/board/data/*.scenario.json in the
board's native units (shared INTERFACES.md section 8: 18-bit accel at 8192
LSB/g, full scale 131071; 19-bit gyro at 131 LSB/dps, full scale 262143).
Frames are compared
in order, byte for byte (identifier and data); the frames only the board
sends (BOOT 0x112, DIAG 0x113, HEALTH 0x114) are taken apart and checked on
their own."""
import concurrent.futures
import json
import math
import os
import subprocess
import sys
import tempfile

case, hbin, xbin, root = sys.argv[1:5]
sys.path.insert(0, os.path.join(root, 'tests', 'can'))
from canlib import Checks, frame_crc, read_candump, candump_line, load_dbc, nonce_mix  # noqa: E402

ELF = os.path.join(xbin, 'sins-fw.elf')
EMU = os.path.join(hbin, 'sins-board-emu')
DATA = os.path.join(root, 'tests', 'board', 'data')
BASE = 0x100
BOOT, DIAG, HEALTH = BASE + 0x12, BASE + 0x13, BASE + 0x14
BOARD_ONLY = {BOOT, DIAG, HEALTH}
# TEMP (issue 14) carries what each target measures: the chips' FIFO
# temperatures on the board (one for x, y, z, one for the diagonal), the
# recording's per-site columns in sins-replay; checked apart below.
TEMP = BASE + 0x0B
# TIME and SYNC carry the board's own microsecond clock, which starts at
# reset, before the first sample (sins-replay's is the recording's t_us):
# the same frames with times shifted by one constant, checked apart.
TIME, SYNC = BASE + 0x09, BASE + 0x0A
BOARD_OWN = BOARD_ONLY | {TEMP, TIME, SYNC}
HOST_APART = {TEMP, TIME, SYNC}
STATUS, CMD, REPLY = BASE + 4, BASE + 0x10, BASE + 0x11
F_READ_ERROR, F_LATE, F_NO_CAL, F_TX_DROP, F_EVENT = 1 << 18, 1 << 21, 1 << 15, 1 << 28, 1 << 29
ENTER, CAPTURE, COMPUTE, COMMIT, READ_CAL, UNLOCK = 1, 2, 3, 4, 7, 9
# sins-replay's nonces (the deterministic default hal_nonce) for COMPUTE, COMMIT
HOST_NONCES = (nonce_mix(1), nonce_mix(2))
tmp = tempfile.mkdtemp(prefix='board-')
check = Checks()


def word(d):
    return int.from_bytes(bytes(d[:7]), 'little')


def boot(d):
    w = word(d)
    return {'reset': w & 0xFF, 'whoami_a': (w >> 8) & 0xFF, 'whoami_b': (w >> 16) & 0xFF,
            'version': ((w >> 24) & 0xFF, (w >> 32) & 0xFF, (w >> 40) & 0xFF), 'slot': (w >> 48) & 3,
            'a_up': (w >> 50) & 1, 'b_up': (w >> 51) & 1}


def diag(d):
    w = word(d)
    return {'overruns': w & 0xFFF, 'dma_errors': (w >> 12) & 0xFF, 'tx_drops': (w >> 20) & 0xFFF,
            'tec': (w >> 32) & 0xFF, 'rec': (w >> 40) & 0xFF, 'reinits': (w >> 48) & 0xF}


def health(d):
    w = word(d)

    def s16(v):
        return v - 65536 if v >= 32768 else v
    return {'temp_a': s16(w & 0xFFFF), 'temp_b': s16((w >> 16) & 0xFFFF), 'fifo_full': (w >> 32) & 0xFFF,
            'bus_off': (w >> 44) & 1, 'a_up': (w >> 45) & 1, 'b_up': (w >> 46) & 1}


def status_flags(d):
    return word(d) & 0xFFFFFFFF


def reply(d):
    return {'code': d[0], 'err': d[1] & 15, 'aux': d[2], 'payload': int.from_bytes(d[3:7], 'little')}


def sim(name, seed=None):
    rec = os.path.join(tmp, name + ('_%d' % seed if seed else '') + '.csv')
    cal = rec[:-4] + '.cal.json'
    if not os.path.exists(rec):
        args = [os.path.join(hbin, 'sins-sim'), os.path.join(DATA, name + '.scenario.json'), '-o', rec,
                '--cal-out', cal] + (['--seed', str(seed)] if seed else [])
        subprocess.run(args, check=True, capture_output=True)
    return rec, cal


def strip_diagonal(rec):
    out = rec[:-4] + '.nodiag.csv'
    with open(rec) as f, open(out, 'w') as g:
        idx = None
        for line in f:
            if line.startswith('#'):
                g.write(line)
                continue
            cols = line.rstrip('\n').split(',')
            if idx is None:
                idx = [i for i, c in enumerate(cols) if c not in ('a0', 'g0')]
            g.write(','.join(cols[i] for i in idx) + '\n')
    return out


def emu(tag, rec, cal=None, can_in=None, inject=(), extra=()):
    out = os.path.join(tmp, tag + '.board.log')
    rep = os.path.join(tmp, tag + '.report.json')
    args = [EMU, ELF, rec, '--can-out', out, '--report', rep, '--trace', os.path.join(tmp, tag + '.trace')] + \
        list(extra)
    if cal:
        args += ['--cal', cal]
    if can_in:
        args += ['--can-in', can_in]
    for i in inject:
        args += ['--inject', i]
    p = subprocess.run(args, capture_output=True, text=True, timeout=1200)
    frames = read_candump(out) if os.path.exists(out) else []
    report = json.load(open(rep)) if os.path.exists(rep) else {}
    return p.returncode, frames, report, p.stderr


def replay(tag, rec, cal=None, can_in=None):
    out = os.path.join(tmp, tag + '.replay.log')
    args = [os.path.join(hbin, 'sins-replay')] + (['--cal', cal] if cal else []) + \
        (['--can-in', can_in] if can_in else []) + ['--can-out', out, rec, '-o', os.path.join(tmp, tag + '.csv')]
    subprocess.run(args, check=True, capture_output=True)
    return read_candump(out)


def u48(d):
    return int.from_bytes(d[:6], 'little')


def same(board, host):
    """The board's frames but its own, against the host's: in order, identifier and bytes;
    TIME and SYNC equal but for one constant clock offset."""
    b = [(i, d) for _, i, d in board if i not in BOARD_OWN]
    h = [(i, d) for _, i, d in host if i not in HOST_APART]
    bt = [u48(d) for _, i, d in board if i == TIME]
    ht = [u48(d) for _, i, d in host if i == TIME]
    off = {x - y for x, y in zip(bt, ht)}
    bs = [u48(d) for _, i, d in board if i == SYNC]
    hs = [u48(d) for _, i, d in host if i == SYNC]
    soff = {x - y for x, y in zip(bs[1:], hs[1:])}
    if b == h and len(bt) == len(ht) and len(off) == 1 and len(bs) == len(hs) and soff <= off:
        return True, '%d frames identical, %d TIME and %d SYNC frames at the board clock\'s offset %d us' % (
            len(h), len(bt), len(bs), next(iter(off)))
    if b != h:
        n = next((k for k in range(min(len(b), len(h))) if b[k] != h[k]), min(len(b), len(h)))
        return False, '%d board / %d host frames, first difference at frame %d' % (len(b), len(h), n)
    return False, 'TIME offsets %s, SYNC offsets %s (%d / %d TIME, %d / %d SYNC)' % (
        sorted(off)[:4], sorted(soff)[:4], len(bt), len(ht), len(bs), len(hs))


INCR = {BASE + 0x05, BASE + 0x06, BASE + 0x07, BASE + 0x08}  # DANG_XY, DANG_Z, DVEL_XY, DVEL_Z
_DBC = []


def incr_near(b, h):
    """The board's frames (identifier, bytes) against the host's, where
    increment frames may differ: the board stamps each sample from its DRDY
    capture (cycle counter, interrupt latency), so a step inside an interval
    may be 1 us off the recording's while the interval's end (TIME) is exact;
    h_k f_k + h_k+1 f_k+1 then moves by (f_k - f_k+1) x 1 us, which can round
    one LSB the other way, and the carried remainder (docs/increments.md)
    takes it back later. Returns (the frames that differ, the largest
    difference of a Delta field, the largest difference of a Delta field's
    running sum, whether every other field and frame is identical and every
    differing frame's CRC right)."""
    if not _DBC:
        _DBC.append({m.id: m for m in load_dbc(os.path.join(root, 'docs', 'can', 'sins.dbc')).values()})
    run, n_diff, d_max, run_max, ok = {}, 0, 0, 0, True
    for (i, db), (j, dh) in zip(b, h):
        if i != j:
            return n_diff, d_max, run_max, False
        if i not in INCR:
            ok = ok and db == dh
            continue
        vb, vh = _DBC[0][i].decode(db), _DBC[0][i].decode(dh)
        n_diff += db != dh
        ok = ok and frame_crc(i, db) == db[7]
        for n in vb:
            if n.startswith('Delta'):
                run[n] = run.get(n, 0) + vb[n] - vh[n]
                d_max = max(d_max, abs(vb[n] - vh[n]))
                run_max = max(run_max, abs(run[n]))
            elif n != 'Crc':
                ok = ok and vb[n] == vh[n]
    return n_diff, d_max, run_max, ok


def frame_near(i, db, dh):
    """One board frame against one host frame: identical, or an increment
    frame within incr_near's one LSB per Delta field (every other field
    identical, its CRC right)."""
    if db == dh:
        return True
    if i not in INCR:
        return False
    n, d_max, _, ok = incr_near([(i, db)], [(i, dh)])
    return ok and d_max <= 1


def cmd(t_us, code, ctr, aux=0, arg=0):
    d = bytearray([code, (ctr & 15) << 4, aux]) + arg.to_bytes(4, 'little') + bytes(1)
    d[7] = frame_crc(CMD, d)
    return candump_line(t_us, CMD, d)


# ---------------------------------------------------------------------------
def case_replay():
    seed = int(os.environ.get('SINS_BOARD_SEED', '4711'))
    jobs = []
    for name, s in (('board_clean', None), ('board_fault', None), ('board_fault', seed)):
        rec, cal = sim(name, s)
        tag = os.path.basename(rec)[:-4]
        jobs.append((tag + ' (no cal)', rec, None))
        jobs.append((tag + ' (cal)', rec, cal))
    rec, cal = sim('board_clean')
    jobs.append(('board_clean without a0, g0 (cal)', strip_diagonal(rec), cal))

    def one(j):
        tag, rec, cal = j
        safe = tag.replace(' ', '_').replace('(', '').replace(')', '').replace(',', '')
        rc, frames, rep, err = emu(safe, rec, cal)
        return tag, rc, frames, rep, err, replay(safe, rec, cal)
    with concurrent.futures.ThreadPoolExecutor(2) as ex:
        for tag, rc, frames, rep, err, host in ex.map(one, jobs):
            ok, why = same(frames, host)
            check(rc == 0 and ok, '%s: %s (rc %d %s)' % (tag, why, rc, err.strip()[:200]))
            boots = [boot(d) for _, i, d in frames if i == BOOT]
            check(len(boots) == 1 and not rep.get('resets'), '%s: one boot, no reset' % tag)
            if 'seed' in tag or '4711' in tag:
                print('     (seed %d: a recording made for this run)' % seed)
    # the board-only frames through the DBC: the same fields as the decoders here, CRC right
    dbc = load_dbc(os.path.join(root, 'docs', 'can', 'sins.dbc'))
    rc, frames, rep, err = emu('dbc', *sim('board_fault'))
    names = {BOOT: ('SINS_BOOT', boot, {'reset': 'ResetCause', 'whoami_a': 'WhoAmIA', 'slot': 'CalSlot',
                                          'a_up': 'ChipAUp', 'b_up': 'ChipBUp'}),
             DIAG: ('SINS_DIAG', diag, {'overruns': 'Overruns', 'dma_errors': 'DmaErrors', 'tx_drops': 'TxDrops',
                                          'tec': 'Tec', 'rec': 'Rec', 'reinits': 'Reinits'}),
             HEALTH: ('SINS_HEALTH', health, {'temp_a': 'TempA', 'temp_b': 'TempB', 'fifo_full': 'FifoFull',
                                                'bus_off': 'BusOff', 'a_up': 'ChipAUp', 'b_up': 'ChipBUp'})}
    seen = 0
    good = True
    for t, i, d in frames:
        if i in names:
            msg, fn, m = names[i]
            raw = dbc[msg].decode(d)
            mine = fn(d)
            good = good and dbc[msg].id == i and all(raw[v] == mine[k] for k, v in m.items()) and \
                frame_crc(i, d) == d[7]
            seen += 1
    check(rc == 0 and seen >= 3 and good, 'BOOT, DIAG, HEALTH (%d frames) decode through docs/can/sins.dbc, '
          'CRC right' % seen)
    # TEMP: sites x, y, z read chip A, site 0 chip B: the temperatures
    # HEALTH reports (centi-degrees) in 0.05 C steps
    healths = [(t, dbc['SINS_HEALTH'].decode(d)) for t, i, d in frames if i == HEALTH]
    tgood, tseen = bool(healths), 0
    for t, i, d in frames:
        if i == TEMP and healths:
            v = dbc['SINS_TEMP'].decode(d)
            h = min(healths, key=lambda x: abs(x[0] - t))[1]  # the nearest HEALTH (both 1 Hz)
            a, b = h['TempA'], h['TempB']
            tgood = tgood and v['TempX'] == v['TempY'] == v['TempZ'] and \
                abs(v['TempX'] * 5 - a) <= 50 and abs(v['Temp0'] * 5 - b) <= 50
            tseen += 1
    check(tseen >= 2 and tgood, 'TEMP on the board (%d frames): the chips\' temperatures, as HEALTH '
          'reports them within 0.5 C' % tseen)
    for g in sorted(os.listdir(os.path.join(root, 'tests', 'golden'))):
        if g.endswith('.rec.csv'):
            rc, _, _, err = emu('golden_' + g, os.path.join(root, 'tests', 'golden', g))
            check(rc == 2 and 'native value' in err and ':' in err.split(' ')[0],
                  'golden %s (16-bit units): refused, %s' % (g, err.strip().split('\n')[0][-90:]))


def pose_log(path, extra=(), t_commit=None, nonces=HOST_NONCES):
    """ENTER, a CAPTURE in each of the six poses, UNLOCK and COMPUTE, UNLOCK
    and COMMIT (with nonces: sins-replay's by default, the board's from
    board_nonces), READ_CAL. Returns COMMIT's time."""
    # poses: static 3.0 s each, moves of 0.7 s between (board_poses.scenario.json)
    lines, ctr = [], 0
    lines.append(cmd(50000, ENTER, ctr))
    for p in range(6):
        ctr += 1
        lines.append(cmd(int((p * 3.7 + 0.4) * 1e6), CAPTURE, ctr))
    t = int((5 * 3.7 + 2.8) * 1e6)
    tc = t + 100000 if t_commit is None else t_commit
    for tu, code, n in ((t, COMPUTE, nonces[0]), (tc, COMMIT, nonces[1])):
        ctr += 1
        lines.append(cmd(tu - UNLOCK_BEFORE, UNLOCK, ctr))
        ctr += 1
        lines.append(cmd(tu, code, ctr, arg=n))
    for t2, code, aux in extra:
        ctr += 1
        lines.append(cmd(t2, code, ctr, aux))
    with open(path, 'w') as f:
        f.writelines(lines)
    return t + 100000


UNLOCK_BEFORE = 20000  # UNLOCK 20 ms before the command it unlocks


def board_nonces(tag, rec, cal=None):
    """The board's nonces for pose_log's COMPUTE and COMMIT: its hal_nonce
    mixes the MCU's device ID, the sample's time and the UNLOCK's number,
    which no log can know beforehand; the emulated board is deterministic,
    so a run stopped just after the k-th UNLOCK, with the nonces before it
    already right, shows the one the full run will get."""
    t = int((5 * 3.7 + 2.8) * 1e6)
    nonces = []
    for k, tu in enumerate((t, t + 100000)):
        log = os.path.join(tmp, '%s_nonce%d.in.log' % (tag, k))
        pose_log(log, nonces=tuple(nonces) + (0,) * (2 - len(nonces)))
        rc, frames, rep, err = emu('%s_nonce%d' % (tag, k), rec, cal, log, ('until=%d' % (tu - UNLOCK_BEFORE + 30000),))
        un = [r for _, r in replies(frames) if r['code'] == UNLOCK]
        if not check(rc == 0 and len(un) == k + 1 and un[k]['err'] == 0,
                     '%s: the board answers UNLOCK %d with nonce %08x' % (tag, k + 1, un[-1]['payload'] if un else 0)):
            return (0, 0)
        nonces.append(un[k]['payload'])
    check(nonces[0] != nonces[1] and nonces[0] not in HOST_NONCES,
          '%s: the board\'s nonces are its own (%08x, %08x), not the replay\'s' % (tag, nonces[0], nonces[1]))
    return tuple(nonces)


def unlock_masked(rs):
    """Replies with UNLOCK's nonce masked (the board's differ from the host's)."""
    return [dict(r, payload=0) if r['code'] == UNLOCK else r for r in rs]


def replies(frames):
    return [(t, reply(d)) for t, i, d in frames if i == REPLY]


def case_cal_over_can():
    rec, _ = sim('board_poses')
    log = os.path.join(tmp, 'poses.in.log')
    hlog = os.path.join(tmp, 'poses_host.in.log')
    nonces = board_nonces('poses', rec)
    t_commit = pose_log(log, extra=[(t, READ_CAL, 16) for t in (22600000, )], nonces=nonces)
    pose_log(hlog, extra=[(t, READ_CAL, 16) for t in (22600000, )])
    host = replay('poses', rec, None, hlog)
    jobs = [('typ', ()), ('max', ('flash=max',))]

    def one(j):
        return j[0], emu('poses_' + j[0], rec, None, log, j[1])
    with concurrent.futures.ThreadPoolExecutor(2) as ex:
        res = dict(ex.map(one, jobs))
    rc, frames, rep, err = res['typ']
    check(rc == 0, 'calibration over CAN on the board: exit 0 %s' % err.strip()[:200])
    hr = replies(host)
    br = replies(frames)
    upto = unlock_masked([r for t, r in br if t < t_commit])
    check(upto == unlock_masked([r for t, r in hr if t < t_commit]) and len(upto) >= 15,
          'every reply and event up to COMMIT is the host\'s, UNLOCK\'s nonce apart (%d: ENTER, six CAPTUREs '
          'with their progress and pose events, UNLOCK, COMPUTE, UNLOCK)' % len(upto))
    # UNLOCK's replies carry each target's own nonce: compared above, masked
    b_before = [(i, d) for t, i, d in frames if i not in BOARD_OWN and t < t_commit and not (i == REPLY and d[0] == UNLOCK)]
    h_before = [(i, d) for t, i, d in host if i not in HOST_APART and t < t_commit and not (i == REPLY and d[0] == UNLOCK)]
    # the board's frames leave up to 1.5 ms after the host's time stamps
    # (the sample): the last interval before COMMIT may be cut short.
    # Increment frames may differ by one LSB (incr_near: the board's own
    # sample stamps inside an interval); every other frame is identical.
    n_near, d_max, run_max, same_b = incr_near(b_before, h_before)
    check(same_b and d_max <= 1 and run_max <= 1 and len(h_before) - 12 <= len(b_before) <= len(h_before),
          'every frame up to COMMIT the host\'s (%d of %d): identical but %d increment frames, each Delta field '
          'within %d LSB, their running sums within %d LSB (target 1: the board\'s own sample stamps)'
          % (len(b_before), len(h_before), n_near, d_max, run_max))
    com = [(t, r) for t, r in br if r['code'] == COMMIT]
    hcom = [r for t, r in hr if r['code'] == COMMIT]
    check(len(com) == 1 and com[0][1] == hcom[0] and com[0][1]['err'] == 0,
          'COMMIT: OK, slot %d, sequence %d, as on the host' % (com[0][1]['aux'], com[0][1]['payload'])
          if com else 'COMMIT replied')
    rd = [r for t, r in br if r['code'] == READ_CAL]
    hrd = [r for t, r in hr if r['code'] == READ_CAL]
    check(rd == hrd and rd and rd[0]['err'] == 0, 'READ_CAL after COMMIT: the value the host has in force')
    for kind in ('typ', 'max'):
        rc, frames, rep, err = res[kind]
        com = [(t, r) for t, r in replies(frames) if r['code'] == COMMIT]
        er = rep.get('erases', [])
        t_cmd = t_commit
        dt = (com[0][0] - t_cmd) / 1e3 if com else -1
        check(rc == 0 and not rep.get('resets') and len(er) == 1 and er[0]['sector'] == 10 and com
              and com[0][1]['err'] == 0,
              'COMMIT under the 100 ms watchdog, erase %s (%.1f s, sector %d): no reset, COMMIT took %.0f ms'
              % (kind, er[0]['seconds'] if er else 0, er[0]['sector'] if er else -1, dt))
        d = [diag(x) for _, i, x in frames if i == DIAG]
        check(d and d[-1]['overruns'] > 0, 'COMMIT %s: the samples lost during the erase are counted (%d)'
              % (kind, d[-1]['overruns'] if d else -1))
    # after a reset the stored calibration is in force
    log2 = os.path.join(tmp, 'poses2.in.log')
    pose_log(log2, extra=[(t, READ_CAL, 16) for t in (23500000, )], nonces=nonces)
    rc, frames, rep, err = emu('poses_reset', rec, None, log2, ('reset@23000000', 'until=24000000'))
    boots = [(t, boot(d)) for t, i, d in frames if i == BOOT]
    rd = [r for t, r in replies(frames) if r['code'] == READ_CAL]
    check(rc == 0 and len(boots) == 2 and boots[1][1]['slot'] == 0 and boots[1][1]['reset'] & 2,
          'reset after COMMIT: the boot report says reset pin, slot 0 in force')
    check(rd == hrd, 'reset after COMMIT: READ_CAL gives the committed value')


def case_cal_gyro():
    """Issue 12 item 4 on the board image: the hand-turned board of
    board_gyro.scenario.json (eleven faces, ten turns), the command log of
    tests/can/calgyro.py with the board's own nonces. Its replies are the
    host's (sins-replay, can.calmode_gyro_turns), UNLOCK's nonce masked; the
    COMPUTE reply, which waits for the gyro fit, comes within 0.5 s; no
    sample is lost during the fit (DIAG's overrun count)."""
    import calgyro as cg
    rec, _ = sim('board_gyro')
    t_compute, t_commit, _ = cg.times()
    nonces = []
    for k, tu in enumerate((t_compute, t_commit)):  # as board_nonces: a run stopped after the k-th UNLOCK
        log = os.path.join(tmp, 'gyro_nonce%d.in.log' % k)
        cg.gyro_log(log, nonces=tuple(nonces) + (0,) * (2 - len(nonces)))
        rc, frames, rep, err = emu('gyro_nonce%d' % k, rec, None, log, ('until=%d' % (tu - UNLOCK_BEFORE + 30000),))
        un = [r for _, r in replies(frames) if r['code'] == UNLOCK]
        if not check(rc == 0 and len(un) == k + 1 and un[k]['err'] == 0,
                     'gyro: the board answers UNLOCK %d with nonce %08x %s'
                     % (k + 1, un[-1]['payload'] if un else 0, err.strip()[:200])):
            return
        nonces.append(un[k]['payload'])
    log, hlog = os.path.join(tmp, 'gyro.in.log'), os.path.join(tmp, 'gyro_host.in.log')
    cg.gyro_log(log, nonces=tuple(nonces))
    cg.gyro_log(hlog)
    with concurrent.futures.ThreadPoolExecutor(2) as ex:
        fb = ex.submit(emu, 'gyro', rec, None, log)
        fh = ex.submit(replay, 'gyro', rec, None, hlog)
        rc, frames, rep, err = fb.result()
        host = fh.result()
    check(rc == 0 and not rep.get('resets'), 'gyro calibration on the board: exit 0, no reset %s' % err.strip()[:200])
    br, hr = replies(frames), replies(host)
    bm, hm = unlock_masked([r for _, r in br]), unlock_masked([r for _, r in hr])
    n = next((k for k in range(min(len(bm), len(hm))) if bm[k] != hm[k]), None)
    g = [r for _, r in br if r['code'] == cg.EV_GYRO]
    check(bm == hm and len(bm) >= 11 * 6 + 5 + 47 and g and g[0]['err'] == 0 and g[0]['aux'] == 10,
          'every reply and event is the host\'s, UNLOCK\'s nonce apart (%d: eleven captures with their events, '
          'COMPUTE, EV_GYRO OK from %s turns, RMS %s urad, COMMIT, %d READ_CAL pages)%s'
          % (len(bm), g[0]['aux'] if g else '-', g[0]['payload'] if g else '-', cg.CAL_PAGES,
             '' if n is None else '; first difference at %d: board %s, host %s'
             % (n, bm[n] if n < len(bm) else '-', hm[n] if n < len(hm) else '-')))
    comp = [t for t, r in br if r['code'] == cg.COMPUTE]
    dt = (comp[0] - t_compute) / 1e3 if comp else -1.0
    check(comp and 0 <= dt <= 500, 'COMPUTE\'s reply, after the gyro fit, %.1f ms after the command (limit 500 ms)' % dt)
    d = [(t, diag(x)['overruns']) for t, i, x in frames if i == DIAG]
    before = [o for t, o in d if t <= t_compute]
    after = [o for t, o in d if comp and comp[0] <= t < t_commit]
    check(before and after and after[0] == before[-1],
          'no sample lost during the fit: DIAG overruns %s before COMPUTE, %s after its reply (before COMMIT)'
          % (before[-1] if before else '-', after[0] if after else '-'))
    cal = cg.cal_of_pages([r for _, r in br])
    truth = json.load(open(sim('board_gyro')[1]))
    if check(cal is not None, 'gyro: READ_CAL of all %d pages' % cg.CAL_PAGES):
        ang, sc = cg.gyro_errors(cal, truth)
        check(max(ang) <= 300e-6 and max(abs(x) for x in sc) <= 1e-3,
              'the board\'s gyro axes within 300 urad of the truth (%s), scales within 0.1 %% (%s ppm)'
              % (', '.join('%.1f' % (a * 1e6) for a in ang), ', '.join('%+.0f' % (x * 1e6) for x in sc)))


def case_dronecan():
    """CONFIG switches the board to DroneCAN over CAN; its 29-bit frames leave
    (bxCAN's extended identifiers) as sins-replay's do; a GetNodeInfo
    request (29-bit, received through filter bank 1) is answered."""
    from canlib import EFF
    rec, cal = sim('board_clean')
    log = os.path.join(tmp, 'dcan.in.log')
    d = bytearray([8, 1 << 4, 1, 0, 0, 0, 0, 0])  # CONFIG: protocol 1 (DroneCAN), decimation kept
    d[7] = frame_crc(CMD, d)
    # GetNodeInfo request: service 1, request, to node 42 from node 100, priority 30;
    # no payload, the tail byte only (start, end, transfer ID 0)
    req = EFF | (30 << 24) | (1 << 16) | (1 << 15) | (42 << 8) | (1 << 7) | 100
    with open(log, 'w') as f:
        f.write(candump_line(300000, CMD, d))
        f.write(candump_line(700000, req, bytes([0xC0])))
    # uncalibrated: nothing stored, no erase: the board's frames are the host's
    rc, frames, rep, err = emu('dcan', rec, None, log)
    host = replay('dcan', rec, None, log)
    be = [(t, i, x) for t, i, x in frames if i & EFF]
    he = [(t, i, x) for t, i, x in host if i & EFF]
    check(rc == 0 and len(be) > 100 and [i for _, i, _ in be] == [i for _, i, _ in he],
          'after CONFIG the board sends DroneCAN: %d 29-bit frames with the host\'s identifiers, in order '
          '(%d on the host) %s' % (len(be), len(he), err.strip()[:200]))

    def type_of(i):
        return (i >> 8) & 0xFFFF if not (i >> 7) & 1 else -((i >> 16) & 0xFF)
    fdi_b = [x for _, i, x in be if type_of(i) == 20720]
    fdi_h = [x for _, i, x in he if type_of(i) == 20720]
    check(fdi_b and fdi_b == fdi_h, 'sins.FdiStatus frames byte-identical to the host\'s (%d)' % len(fdi_b))
    info_b = [x for _, i, x in be if type_of(i) == -1]
    info_h = [x for _, i, x in he if type_of(i) == -1]
    # the transfer's payload: the frames without their tail bytes, the
    # first frame's transfer CRC (2 bytes) off; unique_id at 24..39
    # (NodeStatus 7, SoftwareVersion 15, hardware major and minor 2)
    pb = b''.join(x[:-1] for x in info_b)[2:]
    ph = b''.join(x[:-1] for x in info_h)[2:]
    emu_uid = bytes([0x2A, 0x00, 0x11, 0x00, 0x07]) + b'SINSEMU' + bytes(4)  # core.py's UID, 4 zero bytes
    check(len(info_b) >= 3 and len(pb) == len(ph) and pb[24:40] == emu_uid and ph[24:40] == b'sins-imu' + bytes(7) + b'\x01'
          and pb[4:24] == ph[4:24] and pb[40:] == ph[40:],
          'GetNodeInfo answered by the board in %d frames: its unique ID is the MCU\'s device ID (%s), '
          'the rest as on the host' % (len(info_b), pb[24:36].hex()))
    outs = [i for t, i, x in frames if not i & EFF and BASE <= i <= BASE + 0x0B and t > 400000]
    check(not outs, 'no sins output frames after the switch (%d)' % len(outs))
    # calibrated: CONFIG is kept in the store (a sector erase, like COMMIT's, under the watchdog)
    rc, frames, rep, err = emu('dcan_cal', rec, cal, log)
    rp = [r for t, r in replies(frames) if r['code'] == 8]
    er = rep.get('erases', [])
    n_eff = sum(1 for t, i, x in frames if i & EFF)
    check(rc == 0 and rp and rp[0]['err'] == 0 and rp[0]['aux'] & 1 and len(er) == 1 and
          not rep.get('resets') and n_eff > 30,
          'calibrated board: CONFIG kept in the store (erase of sector %s), no reset, DroneCAN after it (%d frames)'
          % (er[0]['sector'] if er else '-', n_eff))


def case_commit_resets():
    """A reset at instants through COMMIT, over a store that holds a calibration:
    after the reboot the old (slot 0) or the new (slot 1) one, never none."""
    rec, cal = sim('board_poses')
    log = os.path.join(tmp, 'cr.in.log')
    t_commit = pose_log(log, nonces=board_nonces('cr', rec, cal))
    rc, frames, rep, err = emu('cr_ref', rec, cal, log, ('until=%d' % (t_commit + 1300000),))
    er = rep.get('erases', [])
    com = [(t, r) for t, r in replies(frames) if r['code'] == COMMIT]
    if not check(rc == 0 and len(er) == 1 and com and com[0][1]['err'] == 0 and com[0][1]['aux'] == 1,
                 'COMMIT over a stored calibration goes to slot 1 (%s)' % err.strip()[:200]):
        return
    e0 = er[0]['t_us']
    e1 = e0 + int(er[0]['seconds'] * 1e6)
    t_rep = com[0][0]
    # random instants (seeded: SINS_BOARD_SEED): one in the erase, two in the
    # programming of the payload and header, and the two ends
    import random
    rng = random.Random(int(os.environ.get('SINS_BOARD_SEED', '4711')))
    instants = [e0 + 300, rng.randrange(e0, e1), rng.randrange(e1, t_rep), rng.randrange(e1, t_rep),
                t_rep + 2000]

    def one(t):
        return t, emu('cr_%d' % t, rec, cal, log, ('reset@%d' % t, 'until=%d' % (t + 400000)))
    with concurrent.futures.ThreadPoolExecutor(2) as ex:
        res = list(ex.map(one, instants))
    seen = set()
    for t, (rc, frames, rep, err) in res:
        boots = [(bt, boot(d)) for bt, i, d in frames if i == BOOT]
        after = [status_flags(d) for bt, i, d in frames if i == STATUS and bt > t + 200000]
        slot = boots[-1][1]['slot'] if len(boots) >= 2 else None
        seen.add(slot)
        check(rc == 0 and len(boots) == 2 and slot in (0, 1) and after and not any(f & F_NO_CAL for f in after),
              'reset at %+d us from the erase: reboots with slot %s in force, flag 15 clear' % (t - e0, slot))
    check(seen == {0, 1}, 'the resets saw both the old and the new calibration')


def case_bus_off():
    rec, cal = sim('board_clean')
    rc, frames, rep, err = emu('busoff', rec, cal, None, ('can-fault@400000:40',))
    host = replay('busoff', rec, cal)
    gap = [t for t, i, d in frames if 400000 <= t < 440000]
    first_after = min([t for t, i, d in frames if t >= 440000] or [0])
    trace = open(os.path.join(tmp, 'busoff.trace')).read()
    check(rc == 0 and not rep.get('resets'), 'bus fault of 40 ms: the board runs on, no reset')
    check('bus-off' in trace and 'bus-off recovered' in trace, 'transmit errors drive the controller bus-off, '
          'and it recovers (128 x 11 recessive bits)')
    check(len(gap) <= 1 and 0 < first_after - 440000 < 12000,
          'no frame on the faulty bus; frames again %.1f ms after it is healthy' % ((first_after - 440000) / 1e3))
    fl = [status_flags(d) for t, i, d in frames if i == STATUS and t > 440000]
    check(any(f & F_TX_DROP for f in fl), 'the STATUS after recovery carries flag 28 (frames dropped)')
    dg = [diag(d) for t, i, d in frames if i == DIAG]
    check(dg and dg[-1]['tx_drops'] > 0 and dg[-1]['tec'] < 8,
          'DIAG: %d frames dropped, TEC back to %d' % (dg[-1]['tx_drops'], dg[-1]['tec']) if dg else 'DIAG sent')
    # what left is the host's, in order (STATUS with flag 28 apart)
    b = [(i, d) for t, i, d in frames if i not in BOARD_OWN and i != STATUS]
    h = [(i, d) for t, i, d in host if i != STATUS and i not in HOST_APART]
    it = iter(h)
    check(all(x in it for x in b), 'the frames that left are the host\'s, in order (%d of %d)' % (len(b), len(h)))


def case_output_1khz():
    rec, cal = sim('board_clean')
    rc, frames, rep, err = emu('out1k', rec, cal)
    host = replay('out1k', rec, cal)
    ok, why = same(frames, host)
    check(rc == 0 and ok, 'at 1 kHz every output frame leaves: %s' % why)
    outs = [(t, i) for t, i, d in frames if BASE <= i <= STATUS]
    hosts = [t for t, i, d in host if BASE <= i <= STATUS]
    late = [bt - ht for (bt, _), ht in zip(outs, hosts)]
    # within 1.5 ms: at most SYNC, DIAG and HEALTH (1 Hz) and the frames of
    # the interval ahead of it (deadline 10 ms)
    check(late and min(late) >= 0 and max(late) < 1500,
          'each output frame is on the bus %.0f to %.0f us after its sample (deadline 10 ms)'
          % (min(late), max(late)) if late else 'frames')
    per = {}
    for t, i, d in host:
        if BASE <= i <= STATUS:
            per.setdefault(t, []).append(i)
    check(all(v == [STATUS, BASE, BASE + 1, BASE + 2, BASE + 3] for v in per.values()),
          'all five output frames per interval (STATUS, ACCEL_XY, ACCEL_Z, RATE_XY, RATE_Z), %d intervals' % len(per))
    dg = [diag(d) for t, i, d in frames if i == DIAG]
    check(dg and dg[-1]['tx_drops'] == 0, 'DIAG: no frame dropped')
    rc, frames, rep, err = emu('out1k_load', rec, cal, None, ('can-load=96',))
    dg = [diag(d) for t, i, d in frames if i == DIAG]
    fl = [status_flags(d) for t, i, d in frames if i == STATUS]
    check(rc == 0 and dg and dg[-1]['tx_drops'] > 0 and any(f & F_TX_DROP for f in fl),
          'a bus 96 %% full of higher-priority traffic (the board needs 13.5 %%): %d frames dropped past their deadline, counted, '
          'flag 28 on STATUS' % (dg[-1]['tx_drops'] if dg else -1))
    b = [(i, d) for t, i, d in frames if i not in BOARD_OWN and i != STATUS]
    h = [(i, d) for t, i, d in host if i != STATUS and i not in HOST_APART]
    # in order, each the host's (an increment frame within one LSB: the
    # board's own sample stamps, incr_near; the load moves the interrupts)
    k, matched, near = 0, 0, 0
    for i, d in b:
        while k < len(h) and not (h[k][0] == i and frame_near(i, d, h[k][1])):
            k += 1
        if k == len(h):
            break
        matched += 1
        near += d != h[k][1]
        k += 1
    check(b and matched == len(b),
          'under load the %d frames that leave are the host\'s, in order (%d increment frames within one LSB)'
          % (len(b), near))



def case_sensor_faults():
    rec, cal = sim('board_clean')
    jobs = [('whoami_a', ('whoami-a=0x12', 'until=300000')), ('whoami_b', ('whoami-b=0x00',)),
            ('ones_b', ('ones-b@500000:30',)), ('drdy', ('drdy-stop@500000:30',)),
            ('reset_b', ('reset-b@500000',)), ('reset_a', ('reset-a@500000',)),
            ('dma', ('dma-error@500000',))]

    def one(j):
        return j[0], emu('sf_' + j[0], rec, cal, None, j[1])
    with concurrent.futures.ThreadPoolExecutor(2) as ex:
        res = dict(ex.map(one, jobs))

    rc, frames, rep, err = res['whoami_a']
    boots = [boot(d) for t, i, d in frames if i == BOOT]
    outs = [i for t, i, d in frames if i not in BOARD_ONLY]
    fault = [g for g in rep.get('gpio', []) if g['pin'] == 'FAULT' and g['level'] == 1]
    check(len(boots) >= 2 and all(b['whoami_a'] == 0x12 and not b['a_up'] for b in boots) and
          boots[1]['reset'] & 0x10 and not outs and fault,
          'chip A answering WHO_AM_I 0x12: a boot report (0x%02x) every boot, FAULT high, watchdog resets '
          '(%d boots), no output' % (boots[0]['whoami_a'] if boots else 0, len(boots)))

    rc, frames, rep, err = res['whoami_b']
    boots = [boot(d) for t, i, d in frames if i == BOOT]
    host = replay('sf_nodiag', strip_diagonal(rec), cal)
    ok, why = same(frames, host)
    check(boots and boots[0]['whoami_b'] == 0 and not boots[0]['b_up'] and ok,
          'chip B missing (WHO_AM_I 0x00): reported, a0 g0 absent, frames = the host\'s without them: ' + why)

    for tag, what in (('ones_b', 'chip B\'s MISO stuck high for 30 ms'),
                      ('drdy', 'chip A\'s data-ready stopped for 30 ms'),
                      ('reset_b', 'chip B reset itself'), ('reset_a', 'chip A reset itself')):
        rc, frames, rep, err = res[tag]
        fl = [(t, status_flags(d)) for t, i, d in frames if i == STATUS]
        err_t = [t for t, f in fl if f & (F_READ_ERROR | F_LATE | F_EVENT)]
        dg = [diag(d) for t, i, d in frames if i == DIAG]
        hl = [health(d) for t, i, d in frames if i == HEALTH]
        clean_end = fl and not fl[-1][1] & (F_READ_ERROR | F_LATE | F_EVENT)
        check(rc == 0 and not rep.get('resets') and err_t and min(err_t) >= 500000 and clean_end and dg and
              dg[-1]['reinits'] >= 1 and hl and hl[-1]['a_up'] and hl[-1]['b_up'],
              '%s: flagged (18/21/29 from %.3f s), re-initialised (%d), running again, no reset'
              % (what, min(err_t) / 1e6 if err_t else -1, dg[-1]['reinits'] if dg else -1))
        # issue 21: the re-initialisation clears the NVIC's latched EXTI4 (no stale,
        # mis-timed interrupt), and realigns both chips (chip B's skew back to 0)
        check(rep.get('spurious_exti4') == 0 and rep.get('chip_b_skew_us') == 0.0,
              '%s: no EXTI4 taken without a data-ready behind it (%s), chip B realigned (skew %s us)'
              % (what, rep.get('spurious_exti4'), rep.get('chip_b_skew_us')))

    rc, frames, rep, err = res['dma']
    dg = [diag(d) for t, i, d in frames if i == DIAG]
    check(rc == 0 and not rep.get('resets') and dg and dg[-1]['dma_errors'] == 1,
          'a DMA transfer error: counted in DIAG (1), that sample flagged, no reset')
    hl = [health(d) for t, i, d in res['reset_b'][1] if i == HEALTH]
    check(hl and 2400 <= hl[0]['temp_a'] <= 2600, 'HEALTH: chip temperatures read from the FIFO (%.2f C)'
          % (hl[0]['temp_a'] / 100 if hl else 0))


NATIVE_HDR = ('# sins-recording v1\n# rate_hz=1000\n# accel_lsb_per_g=8192\n# gyro_lsb_per_dps=131\n'
              '# g_mps2=9.80665\n# accel_fs_counts=131071\n# gyro_fs_counts=262143\n')


def shifted_b(rec, s_us):
    """REC with chip B's columns (a0, g0) at t_us + s_us, linear between rows:
    what chip B reads when it samples s_us after chip A (computed here, apart
    from the emulator's own code)."""
    out = rec[:-4] + '.b%+g.csv' % s_us
    lines = open(rec).read().split('\n')
    hdr = [l for l in lines if l.startswith('#')]
    body = [l for l in lines if l and not l.startswith('#')]
    cols = body[0].split(',')
    rows = [[int(x) for x in l.split(',')] for l in body[1:]]
    ts = [r[0] for r in rows]
    res = []
    for r in rows:
        t = r[0] + s_us
        j = max(0, min(len(rows) - 2, next((i for i in range(len(ts) - 1) if ts[i] <= t < ts[i + 1]),
                                           0 if t < ts[0] else len(rows) - 2)))
        f = min(1.0, max(0.0, (t - ts[j]) / (ts[j + 1] - ts[j])))
        q = list(r)
        for c in ('a0', 'g0'):
            i = cols.index(c)
            q[i] = int(round(rows[j][i] + (rows[j + 1][i] - rows[j][i]) * f))
        res.append(','.join(str(x) for x in q))
    with open(out, 'w') as g:
        g.write('\n'.join(hdr + [body[0]] + res) + '\n')
    return out


def case_chip_facts():
    """Issue 21 on the emulated board: the chip's real packet (18-bit accel,
    19-bit gyro in the 20-bit containers) read as 1 g at rest; a 20 g shock
    clipped by the chip at +-16 g and flagged (ACCEL_SAT, bit 2) on the
    intervals it clips, a 15 g one not; the lock-step bring-up leaving chip B
    in phase; chip B sampled at a set skew (--chip-b-skew-us)."""
    g = 9.80665
    dbc = load_dbc(os.path.join(root, 'docs', 'can', 'sins.dbc'))
    rec, cal = sim('board_clean')

    def rest_norms(frames, t_end=350000):
        xy = [dbc['SINS_ACCEL_XY'].decode(d) for t, i, d in frames if i == BASE and t < t_end]
        z = [dbc['SINS_ACCEL_Z'].decode(d) for t, i, d in frames if i == BASE + 1 and t < t_end]
        lsb = 2.0 ** -14  # m/s^2 (docs/can/sins.dbc: the decoder gives raw values)
        n = [lsb * (a['AccelX'] ** 2 + a['AccelY'] ** 2 + b['AccelZ'] ** 2) ** 0.5 for a, b in zip(xy, z)]
        return sum(n) / len(n) if n else 0.0, len(n)

    rc, frames, rep, err = emu('facts_rest_cal', rec, cal)
    m, n = rest_norms(frames)
    check(rc == 0 and n >= 30 and abs(m - g) <= 0.005,
          'at rest (+z up, calibrated): |a| = %.5f m/s^2 over %d outputs, 1 g within 0.5 mg' % (m, n))
    check(rep.get('odr_hz') == 1000.0 and rep.get('chip_b_skew_us') == 0.0 and rep.get('spurious_exti4') == 0 and
          rep.get('reserved_writes') == [[], []] and rep.get('spi_violations') == [] and
          rep.get('chip_starts', [0, 0])[1] >= 2,
          'bring-up: ODR %s Hz (CLKIN / 32), chip B\'s skew after the lock-step procedure %s us (drawn '
          'synchroniser delays), no reserved bit touched, SPI mode and clock within the chip\'s'
          % (rep.get('odr_hz'), rep.get('chip_b_skew_us')))
    rc, frames, rep, err = emu('facts_rest_nocal', rec)
    m, n = rest_norms(frames)
    check(rc == 0 and n >= 30 and abs(m - g) <= 0.02 * g,
          'at rest, no calibration (nominal 8192 LSB/g): |a| = %.4f m/s^2, 1 g within the sensors\' 2 %% '
          '(scale, bias, misalignment of the scenario)' % m)

    # a 20 g shock on x (samples 148-152), a 15 g one on y (250-254), 1 g on z
    path = os.path.join(tmp, 'shock.csv')
    r3 = 3 ** 0.5
    with open(path, 'w') as f:
        f.write(NATIVE_HDR + 't_us,ax,ay,az,a0,gx,gy,gz,g0\n')
        for k in range(400):
            ax = 20 * 8192 if 148 <= k <= 152 else 0
            ay = 15 * 8192 if 250 <= k <= 254 else 0
            az = 8192
            f.write('%d,%d,%d,%d,%d,0,0,0,0\n' % (k * 1000, ax, ay, az, round((ax + ay + az) / r3)))
    rc, frames, rep, err = emu('facts_shock', path)
    host = replay('facts_shock', path)
    ok, why = same(frames, host)
    check(rc == 0 and ok, '20 g shock: the chip clips at +-16 g as the firmware\'s own range does: %s' % why)
    st = [status_flags(d) for t, i, d in frames if i == STATUS]
    sat = [k for k, fl in enumerate(st) if fl & (1 << 2)]
    check(sat == [14, 15], 'ACCEL_SAT (bit 2) on the intervals of the 20 g shock\'s samples only (14, 15 of %d): '
          '%s; the 15 g one (interval 25) within the chip\'s range' % (len(st), sat))

    # chip B at a set skew: the frames are the host's of REC with chip B's columns shifted
    for s_us in (10, -40):
        rc, frames, rep, err = emu('facts_skew%+d' % s_us, rec, None, None, (), ('--chip-b-skew-us', str(s_us)))
        host = replay('facts_skew%+d' % s_us, shifted_b(rec, s_us))
        ok, why = same(frames, host)
        check(rc == 0 and ok and rep.get('chip_b_skew_us') == float(s_us),
              '--chip-b-skew-us %d: chip B samples %d us after chip A: frames = the host\'s on REC with a0, g0 '
              'taken at t + %d us: %s' % (s_us, s_us, s_us, why))


def case_debug_freeze():
    rec, cal = sim('board_clean')
    rc, frames, rep, err = emu('halt', rec, cal, None, ('halt@500000:500',))
    check(rc == 0 and not rep.get('resets'), 'a debugger halts the core for 500 ms: the watchdog is frozen, no reset')
    rc, frames, rep, err = emu('halt_nofreeze', rec, cal, None, ('halt@500000:500', 'dbg-freeze=off'))
    check(rc == 0 and rep.get('resets'), 'the same with the freeze ignored by the model: a watchdog reset '
          '(the check can fail)')


def case_clkin():
    rec, cal = sim('board_fault')
    rc, frames, rep, err = emu('clk_locked', rec, cal)
    host = replay('clk', rec, cal)
    ok, why = same(frames, host)
    check(rc == 0 and ok and rep.get('chips_locked'), 'both chips on the one CLKIN: chip B in step, ' + why)
    rc, frames, rep, err = emu('clk_free', rec, cal, None, ('chip-b-clock=free',))
    ok, why = same(frames, host)
    check(rc == 0 and not ok and not rep.get('chips_locked'),
          'chip B on its own oscillator (0.4 ms, +500 ppm): the frames differ from the host\'s (%s)' % why)


def case_deterministic():
    rec, cal = sim('board_fault')
    runs = [emu('det%d' % k, rec, cal, None, ('reset-b@700000',)) for k in (1, 2)]
    a, b = runs

    def strip(r):
        return {k: v for k, v in r.items() if k != 'wall_s'}
    check(a[0] == 0 and a[1] == b[1] and strip(a[2]) == strip(b[2]),
          'two runs: the same frames at the same times, the same report (%d instructions, %.2f s emulated in '
          '%.2f s)' % (a[2].get('instructions', 0), a[2].get('emulated_s', 0), a[2].get('wall_s', 0)))


def case_refusals():
    rec, cal = sim('board_clean')
    lines = open(rec).read().split('\n')
    hdr = next(k for k, l in enumerate(lines) if l.startswith('t_us'))

    def variant(name, fn):
        p = os.path.join(tmp, name + '.csv')
        with open(p, 'w') as f:
            f.write('\n'.join(fn(list(lines))))
        return p

    def big(ls):
        f = ls[hdr + 5].split(',')
        f[1] = '600000'
        ls[hdr + 5] = ','.join(f)
        return ls
    cases = [
        ('a count beyond 20 bits', variant('big', big), ':%d: ax: 600000 is beyond' % (hdr + 6)),
        ('a0 without g0', variant('half', lambda ls: ls[:hdr] + [ls[hdr].replace(',g0', ',x0')] + ls[hdr + 1:]),
         ':%d: a0 and g0 come from one chip' % (hdr + 1)),
        ('16-bit metadata', variant('units', lambda ls: [l.replace('accel_lsb_per_g=8192', 'accel_lsb_per_g=4096')
                                                         for l in ls]), ':3: accel_lsb_per_g=4096'),
        ('200 Hz rows', variant('rate', lambda ls: [l.replace('rate_hz=1000', 'rate_hz=200') for l in ls]),
         ':2: rate_hz=200'),
        ('no such file', os.path.join(tmp, 'missing.csv'), 'missing.csv: cannot open'),
    ]
    for what, path, want in cases:
        rc, _, _, err = emu('bad', path)
        check(rc == 2 and want in err and 'Traceback' not in err, 'refused: %s (%s)' % (what, err.strip()[:100]))
    demo_cal = os.path.join(root, 'tests', 'data', 'demo_poses.cal.json')
    rc, _, _, err = emu('badcal', rec, demo_cal)
    check(rc == 2 and 'demo_poses.cal.json:' in err and 'scale' in err,
          'refused: a 16-bit calibration for the board (%s)' % err.strip()[:100])
    p = subprocess.run([EMU, os.path.join(root, 'README.md'), rec, '--can-out', os.path.join(tmp, 'x.log')],
                       capture_output=True, text=True)
    check(p.returncode == 2 and 'README.md:' in p.stderr and 'Traceback' not in p.stderr,
          'refused: an image that is not an ELF (%s)' % p.stderr.strip()[:80])
    p = subprocess.run([EMU, ELF, rec], capture_output=True, text=True)
    check(p.returncode == 2 and 'usage' in p.stderr, 'usage error without --can-out')
    bad_log = os.path.join(tmp, 'bad.log')
    open(bad_log, 'w').write('(0.000100) can0 110#0100\nnot a line\n')
    rc, _, _, err = emu('badlog', rec, None, bad_log)
    check(rc == 2 and 'bad.log:2:' in err, 'refused: a malformed --can-in line (%s)' % err.strip()[:80])


def case_upload():
    """Issue 12: a host-computed calibration uploaded over CAN to the board
    image (UNLOCK with the board's own nonce, UPLOAD, the chunks, UPLOAD end
    with the CRC-32) over a stored one: admitted, written to slot 1 and in
    force, as sins-replay does with the same image; a reset during its
    commit leaves the old or the new calibration, never none."""
    import zlib
    rec, cal = sim('board_poses')
    up = os.path.join(tmp, 'up.cal.json')
    c = json.load(open(cal))
    c['accel']['bias'] = [b + 40.0 for b in c['accel']['bias']]
    json.dump(c, open(up, 'w'), indent=1)
    img = subprocess.run([os.path.join(hbin, 'sins-cal2store'), up, '-', '--upload'], capture_output=True,
                         check=True).stdout
    crc = zlib.crc32(img) & 0xFFFFFFFF
    n_chunks = (len(img) + 4) // 5  # five image bytes a chunk, the last zero-padded
    # in pose 0 (still 0 .. 3.0 s); UPLOAD begin after the first stillness
    # block the UNLOCK armed (rate/10: 100 ms; issue 24)
    t_un, t_begin, t_end, t_read = 500000, 620000, 900000, 2800000
    UPLOAD = 10

    def log_of(path, nonce, full=True):
        lines = [cmd(t_un, UNLOCK, 1)]
        if full:
            lines.append(cmd(t_begin, UPLOAD, 2, 0, nonce))
            for k in range(0, n_chunks):
                d = bytearray(8)
                d[0:2] = k.to_bytes(2, 'little')
                chunk = img[5 * k:5 * k + 5]
                d[2:2 + len(chunk)] = chunk
                d[7] = frame_crc(BASE + 0x15, d)
                # one window of three chunks every 2 ms (bxCAN's FIFO holds three)
                lines.append(candump_line(t_begin + 1000 + (k // 3) * 2000 + (k % 3) * 200, BASE + 0x15, d))
            lines.append(cmd(t_end, UPLOAD, 3, 1, crc))
            lines.append(cmd(t_read, READ_CAL, 4, 20))  # accel bias x
        with open(path, 'w') as f:
            f.writelines(lines)
    # the board's nonce: a run stopped just after UNLOCK (the emulator is deterministic)
    nlog = os.path.join(tmp, 'up_nonce.in.log')
    log_of(nlog, 0, full=False)
    rc, frames, rep, err = emu('up_nonce', rec, cal, nlog, ('until=%d' % (t_un + 30000),))
    un = [r for _, r in replies(frames) if r['code'] == UNLOCK]
    if not check(rc == 0 and len(un) == 1, 'upload: the board answers UNLOCK (%s)' % err.strip()[:200]):
        return
    log = os.path.join(tmp, 'up.in.log')
    log_of(log, un[0]['payload'])
    hlog = os.path.join(tmp, 'up_host.in.log')
    log_of(hlog, nonce_mix(1))
    rc, frames, rep, err = emu('up', rec, cal, log, ('until=%d' % (t_read + 100000),))
    host = replay('up', rec, cal, hlog)
    br = [r for _, r in replies(frames) if r['code'] in (UPLOAD, READ_CAL)]
    hr = [r for _, r in replies(host) if r['code'] in (UPLOAD, READ_CAL)]
    acks = [r for _, r in replies(frames) if r['code'] == 0x42]
    check(rc == 0 and len(br) == 3 and br[0]['err'] == 0 and br[1]['err'] == 0 and br[1]['aux'] == 1
          and br[1]['payload'] == 2,
          'upload on the board: UPLOAD begin OK, end OK (slot %s, sequence %s), %d acknowledgements (%s)'
          % (br[1]['aux'] if len(br) > 1 else '-', br[1]['payload'] if len(br) > 1 else '-', len(acks),
             err.strip()[:200]))
    # sins-replay holds --cal in RAM, not in its store: its upload goes to slot 0, sequence 1
    check([(r['code'], r['err']) for r in br] == [(r['code'], r['err']) for r in hr] and br[-1:] == hr[-1:]
          and len(acks) == -(-n_chunks // 3),
          'the board\'s UPLOAD replies and READ_CAL (the uploaded bias) are the host\'s, one acknowledgement per '
          'window of 3 of the %d chunks (%d): %s' % (n_chunks, len(acks), br))
    er = rep.get('erases', [])
    check(len(er) == 1 and not rep.get('resets'), 'the upload\'s commit: one sector erase, no reset')
    if not er:
        return
    e0 = er[0]['t_us']
    t_rep = [t for t, r in replies(frames) if r['code'] == UPLOAD and r['aux'] == 1][0]
    seen = set()
    for t in (e0 + 300, t_rep + 2000):  # in the erase; after the reply (header programmed)
        rc, frames, rep, err = emu('up_r%d' % t, rec, cal, log, ('reset@%d' % t, 'until=%d' % (t + 400000)))
        boots = [boot(d) for _, i, d in frames if i == BOOT]
        after = [status_flags(d) for bt, i, d in frames if i == STATUS and bt > t + 200000]
        slot = boots[-1]['slot'] if len(boots) >= 2 else None
        seen.add(slot)
        check(rc == 0 and slot in (0, 1) and after and not any(f & F_NO_CAL for f in after),
              'reset at %+d us from the upload\'s erase: slot %s in force, flag 15 clear' % (t - e0, slot))
    check(seen == {0, 1}, 'the resets saw the old and the uploaded calibration')


# ---------------------------------------------------------------------------
# issue 21 item 6: the whole path on the emulated board
RAW, UPLOAD, EV_UPLOAD, UPLOAD_DATA = 11, 10, 0x42, BASE + 0x15
RAW_N = 5
# STATUS flags of the fault detector (docs/fdi.md "Flags"): parity alarms 0-1,
# isolation 4-13, not trusted 19-20, fault kinds 22-27
F_FDI = 0x3 | (0x3FF << 4) | (0x3 << 19) | (0x3F << 22)
F_ACCEL_ALARM, F_A0_ISOLATED = 1 << 0, 1 << 7
# the board of tests/can/test_raw_capture.py (native units, each sensor its own
# misalignment, scale error and bias) with the ICM-42688-P's datasheet noise
# (70 ug/sqrt(Hz), 2.8 mdps/sqrt(Hz)): the board's stillness test (calmode,
# sigma 20 counts) holds it still for the upload
RAW_BOARD = {
    "rate_hz": 1000, "accel_lsb_per_g": 8192, "gyro_lsb_per_dps": 131,
    "accel_fs_counts": 131071, "gyro_fs_counts": 262143, "board_radius_m": 0.02,
    "accel": {"all": {"noise_density": 70, "bias_rw": 0.02},
              "x": {"misalign_deg": [0, 0.8, -0.5], "scale_err": 0.018, "bias": 124},
              "y": {"misalign_deg": [0.6, 0, 0.9], "scale_err": -0.012, "bias": -170},
              "z": {"misalign_deg": [-0.7, 0.4, 0], "scale_err": 0.009, "bias": 80},
              "0": {"misalign_deg": [1.1, -0.6, 0.3], "scale_err": -0.021, "bias": -110}},
    "gyro": {"all": {"noise_density": 2.8},
             "x": {"misalign_deg": [0, 0.5, 0.3], "scale_err": 0.011, "bias": 112},
             "y": {"misalign_deg": [0.4, 0, -0.6], "scale_err": -0.007, "bias": -176},
             "z": {"misalign_deg": [0.2, -0.5, 0], "scale_err": 0.006, "bias": 72},
             "0": {"misalign_deg": [-0.5, 0.3, 0.6], "scale_err": 0.014, "bias": -96}},
}


def hand_scenario(path, n_poses=30, hold_s=2.0, move_s=1.0, seed=2121):
    """A board turned by hand through n_poses random orientations (the first
    +z up), held hold_s each, turned in move_s between them (sins-sim's
    minimum-jerk moves), as tests/can/test_raw_capture.py draws them."""
    import random
    rng = random.Random(seed)
    segs = [{"type": "static", "face_up": "+z", "duration_s": hold_s + 1.0}]
    for _ in range(n_poses - 1):
        segs.append({"type": "static", "move_s": move_s, "duration_s": hold_s,
                     "rpy_deg": [round(rng.uniform(-180, 180), 1), round(rng.uniform(-85, 85), 1),
                                 round(rng.uniform(-180, 180), 1)]})
    sc = dict(RAW_BOARD, format="sins-scenario/1", seed=seed, segments=segs,
              name="hand-turned board, %d poses (issue 21 item 6)" % n_poses)
    json.dump(sc, open(path, 'w'), indent=1)


def sim_file(scen, seed=None):
    rec, cal = scen[:-len('.scenario.json')] + '.csv', scen[:-len('.scenario.json')] + '.truth.json'
    subprocess.run([os.path.join(hbin, 'sins-sim'), scen, '-o', rec, '--cal-out', cal] +
                   (['--seed', str(seed)] if seed else []), check=True, capture_output=True)
    return rec, cal


def _cross(u, v):
    return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]


def _angle(u, v):
    """The angle between two vectors (atan2 of |u x v| and u . v: acos of the
    normalised dot product, exact near 0)."""
    return math.atan2(math.sqrt(sum(x * x for x in _cross(u, v))), sum(a * b for a, b in zip(u, v)))


def lsq_frame(K):
    """The lsq frame of a triad (docs/calibration.md: x along u_x, y in the
    plane of u_x and u_y): its axes in body coordinates, as rows."""
    def unit(v):
        n = math.sqrt(sum(x * x for x in v))
        return [x / n for x in v]
    x = unit(K[0])
    d = sum(a * b for a, b in zip(K[1], x))
    y = unit([a - d * b for a, b in zip(K[1], x)])
    return [x, y, _cross(x, y)]


def cal_errors(fit, truth):
    """Per triad: the angles (rad) between each fitted sensor axis (rows of K,
    then Kp) and the true one (sins-sim --cal-out, rotated into the
    accelerometers' lsq frame), the relative scale errors, and the six
    frame-free angles' errors between the four axes (rad)."""
    R = lsq_frame(truth['accel']['K'])
    out = {}
    for tri in ('accel', 'gyro'):
        f, t = fit[tri], truth[tri]
        fa, ta = list(f['K']) + [f['Kp']], list(t['K']) + [t['Kp']]
        ta = [[sum(r[k] * b[k] for k in range(3)) for r in R] for b in ta]
        pairs = [(i, j) for i in range(4) for j in range(i + 1, 4)]
        out[tri] = ([_angle(a, b) for a, b in zip(fa, ta)],
                    [fs / ts - 1.0 for fs, ts in zip(f['scale'], t['scale'])],
                    [abs(_angle(fa[i], fa[j]) - _angle(ta[i], ta[j])) for i, j in pairs])
    return out


def upload_log(path, img, nonce, t_un, full=True, t_read=None):
    """UNLOCK at t_un, UPLOAD begin 120 ms later with the nonce, the chunks
    (three every 2 ms), UPLOAD end with the CRC-32, READ_CAL of the accel x
    bias at t_read: case_upload's log."""
    import zlib
    lines = [cmd(t_un, UNLOCK, 1)]
    if full:
        t_begin = t_un + 120000
        n_chunks = (len(img) + 4) // 5
        lines.append(cmd(t_begin, UPLOAD, 2, 0, nonce))
        for k in range(n_chunks):
            d = bytearray(8)
            d[0:2] = k.to_bytes(2, 'little')
            chunk = img[5 * k:5 * k + 5]
            d[2:2 + len(chunk)] = chunk
            d[7] = frame_crc(UPLOAD_DATA, d)
            lines.append(candump_line(t_begin + 1000 + (k // 3) * 2000 + (k % 3) * 200, UPLOAD_DATA, d))
        t_end = t_begin + 1000 + (n_chunks // 3 + 1) * 2000 + 20000
        lines.append(cmd(t_end, UPLOAD, 3, 1, zlib.crc32(img) & 0xFFFFFFFF))
        if t_read:
            lines.append(cmd(t_read, READ_CAL, 4, 20))
    with open(path, 'w') as f:
        f.writelines(lines)


def case_raw_path():
    """Issue 21 item 6 on the board image: a hand-turned board of 30 poses
    (sins-sim, native units, 1 kHz; truth from --cal-out) through the
    emulated board with CMD RAW 5 on its CAN-in log; `sins-can record --log`
    of its CAN-out log (a recording v1, raw_decim 5); `sins-calib --method
    lsq` of that; the fit against sins-sim's truth (gyro axes within
    300 urad, accel axes within 100 urad, scales within 300 ppm). Then the
    fitted calibration uploaded over CAN to a new emulated board, which flies
    on it: quiet (no fault-detector flag) until a bias step on A_0, found;
    again with chip B sampling 40 us late: at most one alarm episode."""
    import time
    t0 = time.time()
    # 1. the hand-turned sequence
    scen = os.path.join(tmp, 'hand.scenario.json')
    hand_scenario(scen)
    rec, truth_path = sim_file(scen)
    truth = json.load(open(truth_path))
    # 2. the board image on it, RAW 5 sent 50 ms after the start (in pose 0)
    can_in = os.path.join(tmp, 'hand.in.log')
    with open(can_in, 'w') as f:
        f.write(cmd(50000, RAW, 1, RAW_N))
    rc, frames, rep, err = emu('hand', rec, None, can_in)
    rr = [reply(d) for _, i, d in frames if i == REPLY]
    raw_r = [r for r in rr if r['code'] == RAW]
    t_emu = time.time() - t0
    check(rc == 0 and not rep.get('resets') and raw_r and raw_r[0]['err'] == 0 and raw_r[0]['aux'] == RAW_N,
          'the board takes RAW %d (reply: N %s, bus load %s per mille), %.1f s emulated in %.0f s, skew %s us %s'
          % (RAW_N, raw_r[0]['aux'] if raw_r else '-', raw_r[0]['payload'] if raw_r else '-',
             rep.get('emulated_s', 0), t_emu, rep.get('chip_b_skew_us'), err.strip()[:200]))
    # 3. sins-can record of the board's CAN-out log
    out = os.path.join(tmp, 'hand.board.log')
    cap = os.path.join(tmp, 'hand.cap.csv')
    p = subprocess.run([os.path.join(hbin, 'sins-can'), 'record', '--log', out, '-o', cap], capture_output=True,
                       text=True)
    meta = {}
    if os.path.exists(cap):
        for line in open(cap):
            if not line.startswith('#'):
                break
            if '=' in line:
                k, v = line[2:].strip().split('=', 1)
                meta[k] = v
    if not check(p.returncode == 0 and meta.get('raw_decim') == str(RAW_N) and meta.get('accel_lsb_per_g') ==
                 str(8192 * RAW_N) and meta.get('gyro_lsb_per_dps') == str(131 * RAW_N)
                 and meta.get('rate_hz') == '200',
                 'sins-can record: %s; header raw_decim %s, accel_lsb_per_g %s, gyro_lsb_per_dps %s, rate_hz %s'
                 % (p.stderr.strip()[-160:], meta.get('raw_decim'), meta.get('accel_lsb_per_g'),
                    meta.get('gyro_lsb_per_dps'), meta.get('rate_hz'))):
        return
    # 4. sins-calib lsq of the capture
    cal = os.path.join(tmp, 'hand.cal.json')
    p = subprocess.run([os.path.join(hbin, 'sins-calib'), cap, '--method', 'lsq', '-o', cal], capture_output=True,
                       text=True)
    if not check(p.returncode == 0 and os.path.exists(cal),
                 'sins-calib --method lsq of the capture: exit %d %s' % (p.returncode, p.stderr.strip()[-200:])):
        return
    fit = json.load(open(cal))
    # 5. against sins-sim's truth (in the board's units: sins-calib divides
    # the capture's N-times counts back, raw_decim)
    e = cal_errors(fit, truth)
    targets = (('gyro axes', e['gyro'][0], 300e-6, 1e6, 'urad'), ('accel axes', e['accel'][0], 100e-6, 1e6, 'urad'),
               ('gyro scales', [abs(x) for x in e['gyro'][1]], 300e-6, 1e6, 'ppm'),
               ('accel scales', [abs(x) for x in e['accel'][1]], 300e-6, 1e6, 'ppm'))
    for what, vals, bound, u, unit in targets:
        print('FIGURE: %s (x, y, z, 0) %s %s, worst %.1f %s, target %.0f %s'
              % (what, ', '.join('%.1f' % (v * u) for v in vals), unit, max(vals) * u, unit, bound * u, unit))
        if max(vals) > bound:
            print('XFAIL: %s %.1f %s against %.0f %s' % (what, max(vals) * u, unit, bound * u, unit))
        check(max(vals) <= bound, 'lsq through raw capture: %s within %.0f %s of the truth (worst %.1f)'
              % (what, bound * u, unit, max(vals) * u))
    print('FIGURE: accel x axis 0 by construction (it defines the lsq frame); frame-free, the six angles '
          'between the four axes: accel worst %.1f urad, gyro worst %.1f urad'
          % (max(e['accel'][2]) * 1e6, max(e['gyro'][2]) * 1e6))
    print('FIGURE: signed scale errors ppm: accel %s; gyro %s'
          % (', '.join('%+.0f' % (x * 1e6) for x in e['accel'][1]),
             ', '.join('%+.0f' % (x * 1e6) for x in e['gyro'][1])))
    print('FIGURE: biases (counts) accel %s (true %s), gyro %s (true %s)'
          % (', '.join('%.2f' % x for x in fit['accel']['bias']), ', '.join('%g' % x for x in truth['accel']['bias']),
             ', '.join('%.2f' % x for x in fit['gyro']['bias']), ', '.join('%g' % x for x in truth['gyro']['bias'])))
    raw_flight(cal)
    raw_flight(cal, skew_us=40)
    print('FIGURE: case raw_path took %.0f s' % (time.time() - t0))


def raw_flight(cal, skew_us=None):
    """6. The capture's calibration uploaded over CAN to a new board (no
    calibration stored) in its first still pose, then a flight on it:
    quiet; a bias step of 900 counts on A_0 in the flight found. With
    skew_us, chip B samples that late (--chip-b-skew-us): at most one alarm
    episode before the fault (issue 21's target for its 1000 s flight; the
    board estimates the skew from the samples while it flies)."""
    tag = 'fly' if skew_us is None else 'fly_skew%d' % skew_us
    extra = () if skew_us is None else ('--chip-b-skew-us', str(skew_us))
    scen = os.path.join(tmp, 'fly.scenario.json')
    t_fault = 6.0
    sc = dict(RAW_BOARD, format="sins-scenario/1", seed=2122, name="flight on the raw-path calibration",
              segments=[{"type": "static", "face_up": "+z", "duration_s": 4.0},
                        {"type": "flight", "duration_s": 3.0, "intensity": 0.6}],
              faults=[{"sensor": "accel.0", "kind": "bias_step", "t_s": t_fault, "value": 900}])
    json.dump(sc, open(scen, 'w'), indent=1)
    rec, _ = sim_file(scen)
    img = subprocess.run([os.path.join(hbin, 'sins-cal2store'), cal, '-', '--upload'], capture_output=True,
                         check=True).stdout
    t_un, t_read = 500000, 2800000
    nlog = os.path.join(tmp, tag + '_nonce.in.log')
    upload_log(nlog, img, 0, t_un, full=False)
    rc, frames, rep, err = emu(tag + '_nonce', rec, None, nlog, ('until=%d' % (t_un + 30000),), extra)
    un = [r for _, r in replies(frames) if r['code'] == UNLOCK]
    if not check(rc == 0 and len(un) == 1, '%s: the board answers UNLOCK (%s)' % (tag, err.strip()[:200])):
        return
    log = os.path.join(tmp, tag + '.in.log')
    upload_log(log, img, un[0]['payload'], t_un, t_read=t_read)
    rc, frames, rep, err = emu(tag, rec, None, log, (), extra)
    br = [(t, r) for t, r in replies(frames) if r['code'] in (UPLOAD, READ_CAL)]
    check(rc == 0 and not rep.get('resets') and len(br) == 3 and all(r['err'] == 0 for _, r in br),
          tag + ': sins-cal2store --upload of the capture\'s calibration, uploaded over CAN: UPLOAD begin, end (slot %s, '
          'sequence %s), READ_CAL accel x bias %s %s'
          % (br[1][1]['aux'] if len(br) > 1 else '-', br[1][1]['payload'] if len(br) > 1 else '-',
             '%.3f' % struct_f32(br[2][1]['payload']) if len(br) > 2 else '-', err.strip()[:200]))
    fl = [(t, status_flags(d)) for t, i, d in frames if i == STATUS]
    t_up = br[1][0] if len(br) > 1 else 0
    t_fault_us = int(t_fault * 1e6)
    # after the upload's commit (its erase loses samples: 21 / 29 for a while)
    settled = [(t, f) for t, f in fl if t_up + 500000 <= t < t_fault_us]
    in_flight = [(t, f) for t, f in settled if t >= 4000000]
    noisy = [(t, f) for t, f in settled if f & F_FDI]
    episodes, prev = [], 0
    for t, f in settled:
        if f & F_FDI and not prev:
            episodes.append([t, t])
        if f & F_FDI:
            episodes[-1][1] = t
        prev = f & F_FDI
    ep = ', '.join('%.2f-%.2f s (0x%08x)' % (a / 1e6, b / 1e6, next(f for t, f in settled if t == a))
                   for a, b in episodes)
    if skew_us is None:
        check(in_flight and not noisy and not any(f & F_NO_CAL for t, f in settled),
              '%s: on the uploaded calibration, from %.2f s to the fault at %.1f s (%d STATUS frames, %d in the '
              'flight): flag 15 clear, no fault-detector flag%s'
              % (tag, (t_up + 500000) / 1e6, t_fault, len(settled), len(in_flight), '' if not noisy else
                 ' (%s)' % ep))
    else:
        print('FIGURE: %s: chip B %d us late (board\'s report %s us): %d alarm episode(s) before the fault%s'
              % (tag, skew_us, rep.get('chip_b_skew_us'), len(episodes), ': ' + ep if ep else ''))
        check(in_flight and len(episodes) <= 1 and rep.get('chip_b_skew_us') == float(skew_us)
              and not any(f & F_NO_CAL for t, f in settled),
              '%s: chip B %d us late: flag 15 clear, at most one alarm episode before the fault (%d%s)'
              % (tag, skew_us, len(episodes), ': ' + ep if ep else ''))
    found = [(t, f) for t, f in fl if t >= t_fault_us and f & (F_ACCEL_ALARM | F_A0_ISOLATED)]
    dt = (found[0][0] - t_fault_us) / 1e3 if found else -1
    print('FIGURE: %s on the uploaded calibration: %.2f s before the fault, the A_0 step found after %.1f ms'
          % (tag, (t_fault_us - t_up - 500000) / 1e6, dt))
    # in motion the step is detected, not isolated (flag 19: the gravity test
    # that isolates a bias step needs the board at rest, docs/fdi.md)
    check(found and 0 <= dt <= 100,
          '%s: the 900-count bias step on A_0 at %.1f s (in the flight): the accel parity alarm (bit 0) after '
          '%.1f ms (limit 100)%s' % (tag, t_fault, dt, '' if not found else ', STATUS 0x%08x' % found[0][1]))


def struct_f32(u):
    import struct
    return struct.unpack('<f', struct.pack('<I', u))[0]


globals()['case_' + case]()
check.finish()
