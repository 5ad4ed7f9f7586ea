#!/usr/bin/python3
"""End to end over CAN: a simulated recording with seven still poses (the six
of the method, then a tilted one) and moves between them, candump logs of
commands encoded from docs/can/sins.dbc, through sins-replay --can-in/--can-out.
Checks the replies (decoded with the DBC), the rows, and that every output
frame the C encoder produced decodes through the DBC to the row's values.
  test_can_e2e.py BIN_DIR DATA_DIR DBC"""
import json
import math
import os
import random
import subprocess
import sys
import atexit
import shutil
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from canlib import load_dbc, frame_crc, read_candump, candump_line, nonce_mix  # noqa: E402

bin_dir, data_dir, dbc_path = sys.argv[1:4]
replay = os.path.join(bin_dir, 'sins-replay')
dbc = load_dbc(dbc_path)
CMD, REPLY = dbc['SINS_CMD'], dbc['SINS_REPLY']
G = 9.80665
RATE = 200
POSE_S, MOVE_S = 6.0, 2.0
fails = 0


def check(cond, what):
    global fails
    print(('ok   ' if cond else 'FAIL ') + what)
    if not cond:
        fails += 1


# ---- the recording: true parameters of the demo board --------------------
truth = json.load(open(os.path.join(data_dir, 'demo_poses.cal.json')))
ta, tg = truth['accel'], truth['gyro']
Ua = ta['K'] + [ta['Kp']]
Ug = tg['K'] + [tg['Kp']]
rng = random.Random(4242)
dirs = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1),
        (math.sin(math.radians(30)), 0, math.cos(math.radians(30)))]  # the last: tilted
segments = []  # (kind, t0_us, t1_us, index)
rows = []
t = 0
dt = 1000000 // RATE


def sample(f, w):
    ma = [round(ta['scale'][i] * sum(Ua[i][k] * f[k] for k in range(3)) + ta['bias'][i]
                + rng.gauss(0, 3.0)) for i in range(4)]
    mg = [round(tg['scale'][i] * sum(Ug[i][k] * w[k] for k in range(3)) + tg['bias'][i]
                + rng.gauss(0, 2.5)) for i in range(4)]
    return ma + mg


for p, d in enumerate(dirs):
    if p > 0:  # move from the previous pose: through a third direction
        a, b = dirs[p - 1], d
        c = [1 - abs(a[k]) - abs(b[k]) for k in range(3)]
        c = [max(v, 0) for v in c]
        if not any(c):
            c = [0, 1, 0]
        t0 = t
        for i in range(int(MOVE_S * RATE)):
            s = (i + 1) / (MOVE_S * RATE)
            v = [(1 - s) * a[k] + s * b[k] + math.sin(math.pi * s) * c[k] for k in range(3)]
            n = math.sqrt(sum(x * x for x in v))
            rows.append([t] + sample([G * x / n for x in v], [0.3, -0.2, 0.5]))
            t += dt
        segments.append(('move', t0, t, p))
    t0 = t
    for i in range(int(POSE_S * RATE)):
        rows.append([t] + sample([G * x for x in d], [0, 0, 0]))
        t += dt
    segments.append(('pose', t0, t, p))
pose_t0 = {s[3]: s[1] for s in segments if s[0] == 'pose'}

tmp = tempfile.mkdtemp()
atexit.register(shutil.rmtree, tmp, True)
rec = os.path.join(tmp, 'rec.csv')
with open(rec, 'w') as fh:
    fh.write('# sins-recording v1\n# rate_hz=%d\n# accel_lsb_per_g=4096\n'
             '# gyro_lsb_per_dps=16.4\nt_us,ax,ay,az,a0,gx,gy,gz,g0\n' % RATE)
    for r in rows:
        fh.write(','.join(str(v) for v in r) + '\n')


# ---- commands ------------------------------------------------------------
def cmd_frame(code, ctr, aux=0, arg=0, dlc=8, bad_crc=False):
    data = CMD.encode(Command=code, Counter=ctr & 15, Aux=aux, Arg=arg)
    data[7] = frame_crc(CMD.id, data) ^ (0x55 if bad_crc else 0)
    return CMD.id, bytes(data[:dlc])


ENTER, CAPTURE, COMPUTE, COMMIT, ABORT, STATUS, READ_CAL = range(1, 8)
UNLOCK = 9
EV_PROGRESS, EV_POSE = 0x40, 0x41
ERR = {0: 'OK', 1: 'STATE', 2: 'MOVING', 3: 'REPEATED', 4: 'TILTED', 5: 'TIMEOUT',
       6: 'INCOMPLETE', 7: 'EQ9', 8: 'CALCHECK', 9: 'NVM', 10: 'NO_CAL', 11: 'BUSY', 14: 'LOCKED'}


def write_log(path, cmds):
    """COMPUTE and COMMIT carry the nonce of the last UNLOCK before them
    (sins-replay's deterministic one, canlib.nonce_mix) unless given."""
    unlocks = 0
    with open(path, 'w') as fh:
        for i, (t_s, code, kw) in enumerate(cmds):
            unlocks += code == UNLOCK
            if code in (COMPUTE, COMMIT) and 'arg' not in kw and unlocks:
                kw = dict(kw, arg=nonce_mix(unlocks))
            cid, data = cmd_frame(code, i, **kw)
            fh.write(candump_line(int(round(t_s * 1e6)), cid, data))


def run(name, cmds, cal=None):
    log_in = os.path.join(tmp, name + '.in.log')
    log_out = os.path.join(tmp, name + '.out.log')
    csv_out = os.path.join(tmp, name + '.csv')
    write_log(log_in, cmds)
    args = [replay] + (['--cal', cal] if cal else []) + ['--can-in', log_in, '--can-out',
                                                         log_out, rec, '-o', csv_out]
    p = subprocess.run(args, capture_output=True, text=True)
    check(p.returncode == 0, '%s: sins-replay exit 0 (%s)' % (name, p.stderr.strip()))
    frames = read_candump(log_out)
    out_rows = {}
    with open(csv_out) as fh:
        next(fh)
        for line in fh:
            f = line.rstrip('\n').split(',')
            out_rows[int(f[0])] = f
    replies = [(t_us, REPLY.decode(d)) for t_us, cid, d in frames if cid == REPLY.id]
    return frames, replies, out_rows


def T(p, dt_s):
    return pose_t0[p] / 1e6 + dt_s


# ---- 1. the whole calibration over CAN -------------------------------------
last_pose_end = T(5, POSE_S)
good = [(0.05, ENTER, {})]
for p in range(6):
    good.append((T(p, 0.3), CAPTURE, {}))
good += [(last_pose_end - 0.51, UNLOCK, {}), (last_pose_end - 0.5, COMPUTE, {}),
         (last_pose_end - 0.46, UNLOCK, {}), (last_pose_end - 0.45, COMMIT, {}),
         (last_pose_end - 0.4, READ_CAL, {'aux': 0}), (last_pose_end - 0.35, READ_CAL, {'aux': 16}),
         (last_pose_end - 0.3, STATUS, {})]
frames, replies, out_rows = run('good', good)
cmd_replies = [r for _, r in replies if r['Code'] < 0x40]
pose_ev = [r for _, r in replies if r['Code'] == EV_POSE]
check([r['Code'] for r in cmd_replies] == [c for _, c, _ in good],
      'every command answered once, in order')
check(all(r['Error'] == 0 for r in cmd_replies),
      'every reply OK: %s' % [ERR[r['Error']] for r in cmd_replies])
check([(r['Error'], r['Aux']) for r in pose_ev] == [(0, p) for p in range(6)],
      'six poses accepted and recognised +x,-x,+y,-y,+z,-z: %s' % [(ERR[r['Error']], r['Aux']) for r in pose_ev])
check(pose_ev and pose_ev[-1]['Payload'] & 0xFF == 0x3F, 'pose mask complete')
# issue 12: EV_POSE bits 8-15 count the turns (every still capture after the first ends one)
check([(r['Payload'] >> 8) & 0xFF for r in pose_ev] == list(range(6)),
      'EV_POSE counts the turns between the captures: %s' % [(r['Payload'] >> 8) & 0xFF for r in pose_ev])
prog = [r['Payload'] for _, r in replies if r['Code'] == EV_PROGRESS]
check(prog == [0, 25, 50, 75] * 6, 'progress 0/25/50/75 %% per pose, then the pose result: %s' % prog[:5])
comp = [r for r in cmd_replies if r['Code'] == COMPUTE][0]
check(comp['Payload'] < 5000, 'compute: max | |a|-g | = %d um/s^2 < 5000' % comp['Payload'])
commit = [r for r in cmd_replies if r['Code'] == COMMIT][0]
check(commit['Payload'] == 1, 'commit: sequence number 1 (slot %d)' % commit['Aux'])
import struct  # noqa: E402
pages = {r['Aux']: struct.unpack('<f', struct.pack('<I', r['Payload']))[0]
         for r in cmd_replies if r['Code'] == READ_CAL}
check(abs(pages[0] - G) < 1e-5, 'READ_CAL page 0 is g: %r' % pages[0])
check(abs(pages[16] / ta['scale'][0] - 1) < 1e-3, 'READ_CAL page 16 is accel scale x: %r vs %r'
      % (pages[16], ta['scale'][0]))
t_commit = int(round((last_pose_end - 0.45) * 1e6))
t_enter = 50000
before = [r for t_, r in out_rows.items() if t_ < t_enter]
during = [r for t_, r in out_rows.items() if t_enter < t_ < t_commit]
# COMMIT runs between samples (app_can_idle): the sample that received it
# still shows the old state, the next one the new.
after = [r for t_, r in out_rows.items() if t_ > t_commit + dt]
check(all(int(r[9], 16) == 0x8000 for r in before), 'before ENTER: flag 15 only')
check(all(int(r[9], 16) & 0xC000 == 0xC000 for r in during), 'in calibration mode: flags 14 and 15')
bad_after = [r for r in after if int(r[9], 16) & 0xC000 != 0]  # FDI may flag the uncalibrated gyro axes in the moves
check(after and not bad_after, "after COMMIT: flags clear (no 14, no 15): %s" % [(r[0], r[9]) for r in bad_after[:5]])
def mean_norm_err(rows_by_t):
    still = [r for t_, r in rows_by_t.items() if t_ > pose_t0[6] + 100000]
    return sum(math.sqrt(sum(float(x) ** 2 for x in r[1:4])) for r in still) / len(still) - G


raw_csv = os.path.join(tmp, 'raw.csv')
subprocess.run([replay, rec, '-o', raw_csv], check=True)
raw_rows = {int(line.split(',')[0]): line.split(',') for line in open(raw_csv).read().splitlines()[1:]}
err, err0 = mean_norm_err(out_rows), mean_norm_err(raw_rows)
check(abs(err) < 0.005 and abs(err0) > 0.05,
      'after COMMIT, tilted still pose (not one of the six): mean |a| - g = %.5f m/s^2 '
      '(uncalibrated %.5f)' % (err, err0))

# the DBC against the C encoder: every output frame decodes to its row
bad_crc = 0
mism = 0
ctr_gaps = 0
last_ctr = {}
scale = {'AccelX': 1, 'AccelY': 2, 'AccelZ': 3, 'AccelResidual': 7, 'RateX': 4, 'RateY': 5,
         'RateZ': 6, 'RateResidual': 8}
n_out = 0
# Issue 14 changed what the output frames carry on purpose: no longer the
# interval's last sample (which aliased whatever vibrates above the output
# rate) but the interval's means (docs/can.md): the trapezoidal mean of the
# rates and specific force over the interval (from the previous interval's
# last sample to this one), the mean residual of its samples, its flags
# ORed. So each frame is compared with the means of the CSV rows; the
# means are rounded once to the output Q format before the frame's own
# rounding, hence half an LSB plus 2^-21.
DECIM = 10
row_t = sorted(out_rows)
row_i = {t_: i for i, t_ in enumerate(row_t)}


def interval_means(t_end):
    i1 = row_i[t_end]
    i0 = max(i1 - DECIM, 0)
    T = row_t[i1] - row_t[i0]
    m = {}
    for col in (1, 2, 3, 4, 5, 6):
        acc = sum((float(out_rows[row_t[k - 1]][col]) + float(out_rows[row_t[k]][col])) / 2
                  * (row_t[k] - row_t[k - 1]) for k in range(i0 + 1, i1 + 1))
        m[col] = acc / T
    first = i0 if i1 - DECIM < 0 else i0 + 1
    for col in (7, 8):
        vals = [float(out_rows[row_t[k]][col]) for k in range(first, i1 + 1) if out_rows[row_t[k]][col]]
        m[col] = sum(vals) / len(vals) if vals else 0.0
    fl = 0
    for k in range(first, i1 + 1):
        fl |= int(out_rows[row_t[k]][9], 16)
    m[9] = fl
    return m


means = {}
for t_us, cid, d in frames:
    if frame_crc(cid, d) != d[7] or len(d) != 8:
        bad_crc += 1
    msg = [m for m in dbc.values() if m.id == cid][0]
    vals = msg.phys(d)
    c = int(vals['Counter'])
    if cid in last_ctr and c != (last_ctr[cid] + 1) % 16:
        ctr_gaps += 1
    last_ctr[cid] = c
    if t_us not in means:
        means[t_us] = interval_means(t_us)
    row = means[t_us]
    for name, col in scale.items():
        if name in vals:
            n_out += 1
            lsb = msg.signals[name].factor
            if abs(vals[name] - row[col]) > lsb / 2 + 2.0 ** -21 + 1e-9:
                mism += 1
    if 'Flags' in vals:
        n_out += 1
        if int(vals['Flags']) != row[9]:
            mism += 1
# a real candump reader (python-can) reads OUT.log the same way
import can  # noqa: E402
pc = [(round(m.timestamp * 1e6), m.arbitration_id, bytes(m.data))
      for m in can.io.CanutilsLogReader(os.path.join(tmp, 'good.out.log'))]
check(pc == frames, 'python-can reads OUT.log as the same %d frames' % len(pc))
check(bad_crc == 0, 'every frame sent has DLC 8 and a valid CRC-8 (%d frames)' % len(frames))
check(ctr_gaps == 0, 'rolling counters advance by one per identifier')
check(n_out > 5000 and mism == 0,
      'DBC decode of %d output signals equals the interval means of the CSV rows within half an LSB (%d mismatches)'
      % (n_out, mism))
n_status = sum(1 for _, cid, _ in frames if cid == dbc['SINS_STATUS'].id)
check(n_status == len(out_rows) // 10, 'outputs at 1/10 of the sample rate (%d status frames)' % n_status)

# ---- 2. refusals: the calibration in force stays -----------------------------
cal = os.path.join(data_dir, 'demo_poses.cal.json')
bad = [(0.02, ENTER, {'bad_crc': True}),       # rejected: no reply, not entered
       (0.03, ENTER, {'dlc': 7}),              # rejected
       (0.04, 12, {}),                         # unknown command: rejected
       (0.05, ENTER, {}),
       (0.2, UNLOCK, {}),                      # (the first stillness block, from ENTER, ends at 0.15 s)
       (0.201, COMMIT, {}),                    # STATE: nothing computed
       (T(0, 0.3), CAPTURE, {}),               # +x OK
       (T(0, 0.31), CAPTURE, {}),              # BUSY
       (T(0, 4.5), CAPTURE, {}),               # averaging runs into the move: MOVING
       (T(1, 0.3), CAPTURE, {}),               # -x OK
       (T(1, 2.8), CAPTURE, {}),               # -x again: REPEATED
       (T(6, 0.3), CAPTURE, {}),               # tilted: TILTED
       (T(6, 2.95), COMPUTE, {}),              # LOCKED: no nonce
       (T(6, 2.99), UNLOCK, {}),
       (T(6, 3.0), COMPUTE, {}),               # INCOMPLETE
       (T(6, 3.1), READ_CAL, {'aux': 47}),     # out of range: rejected
       (T(6, 3.2), ABORT, {})]
# the duplicate-counter case: same counter as the accepted frame before it
frames2, replies2, rows2 = run('bad', bad, cal)
log = open(os.path.join(tmp, 'bad.in.log')).read().splitlines()
cmd_replies = [r for _, r in replies2 if r['Code'] < 0x40]
check([(r['Code'], ERR[r['Error']]) for r in cmd_replies] ==
      [(ENTER, 'OK'), (UNLOCK, 'OK'), (COMMIT, 'STATE'), (CAPTURE, 'OK'), (CAPTURE, 'BUSY'), (CAPTURE, 'OK'),
       (CAPTURE, 'OK'), (CAPTURE, 'OK'), (CAPTURE, 'OK'), (COMPUTE, 'LOCKED'), (UNLOCK, 'OK'),
       (COMPUTE, 'INCOMPLETE'), (ABORT, 'OK')],
      'malformed frames get no reply; replies: %s' % [(r['Code'], ERR[r['Error']]) for r in cmd_replies])
pose_ev = [(ERR[r['Error']], r['Aux']) for _, r in replies2 if r['Code'] == EV_POSE]
check(pose_ev == [('OK', 0), ('MOVING', 255), ('OK', 1), ('REPEATED', 1), ('TILTED', 255)],
      'pose results: +x ok, moving, -x ok, repeated, tilted: %s' % pose_ev)
ref = os.path.join(tmp, 'ref.csv')
subprocess.run([replay, '--cal', cal, rec, '-o', ref], check=True)
same = True
for line in open(ref).read().splitlines()[1:]:
    f = line.split(',')
    g = rows2[int(f[0])]
    if f[:9] != g[:9] or (int(f[9], 16) | 0x4000) != (int(g[9], 16) | 0x4000):
        same = False
check(same, 'refusals and ABORT: outputs identical to the run without CAN except flag 14')
t_abort = int(round(T(6, 3.2) * 1e6))
check(all(int(r[9], 16) & 0x4000 == 0 for t_, r in rows2.items() if t_ > t_abort or t_ < 50000),
      'flag 14 only between ENTER and ABORT')

# ---- 2a. issue 12: unlocked commands are refused while the board moves --------
mov = [(T(2, -MOVE_S / 2), UNLOCK, {}), (T(2, -MOVE_S / 2) + 0.01, COMPUTE, {}),
       (T(2, 1.0), UNLOCK, {}), (T(2, 1.01), COMPUTE, {})]
_, replies3, _ = run('moving', mov, cal)
got = [(r['Code'], ERR[r['Error']]) for _, r in replies3 if r['Code'] < 0x40]
check(got == [(UNLOCK, 'OK'), (COMPUTE, 'MOVING'), (UNLOCK, 'OK'), (COMPUTE, 'STATE')],
      'COMPUTE during a move: MOVING; when still, past the unlock (STATE: not in calibration mode): %s' % got)
nonces = [r['Payload'] for _, r in replies3 if r['Code'] == UNLOCK]
check(nonces == [nonce_mix(1), nonce_mix(2)], 'UNLOCK: the deterministic nonces of the replay %s' % nonces)

# ---- 2b. navigation frames, time, temperatures (issue 14) ---------------------
# The same recording with site temperatures; sins-replay writes the
# increments rows (the exact fixed-point values to 9 decimals) beside the
# frames, and every DANG/DVEL/TIME frame is checked against its row.
from decimal import Decimal  # noqa: E402
rec_t = os.path.join(tmp, 'rec_t.csv')
with open(rec_t, 'w') as fh:
    fh.write('# sins-recording v1\n# rate_hz=%d\n# accel_lsb_per_g=4096\n'
             '# gyro_lsb_per_dps=16.4\nt_us,ax,ay,az,a0,gx,gy,gz,g0,temp_x,temp_y,temp_z,temp_0\n' % RATE)
    temps = {}
    for k, r in enumerate(rows):
        tt = [2000 + k // 7, 2100 + k // 5, -1000 + k // 3, 3333 - k // 11]  # centi-degrees
        temps[r[0]] = tt
        fh.write(','.join(str(v) for v in r + tt) + '\n')
inc_csv = os.path.join(tmp, 'inc.csv')
nav_log = os.path.join(tmp, 'nav.out.log')
p = subprocess.run([replay, '--cal', os.path.join(data_dir, 'demo_poses.cal.json'), '--can-out', nav_log,
                    '--increments', inc_csv, rec_t, '-o', os.path.join(tmp, 'nav.csv')],
                   capture_output=True, text=True)
check(p.returncode == 0, 'navigation frames: sins-replay exit 0 (%s)' % p.stderr.strip())
inc = []
with open(inc_csv) as fh:
    next(fh)
    for line in fh:
        f = line.rstrip('\n').split(',')
        inc.append((int(f[0]), int(f[1]), [int(Decimal(x) * 10 ** 9) for x in f[2:8]]))
nav = {}
by_name = {m.id: m for m in dbc.values()}
syncs, temp_frames = [], []
for t_us, cid, d in read_candump(nav_log):
    m = by_name.get(cid)
    if m is None:
        continue
    if m.name == 'SINS_SYNC':
        syncs.append((t_us, m.decode(d)['PrevSyncUs']))
    elif m.name == 'SINS_TEMP':
        temp_frames.append((t_us, m.decode(d)))
    elif m.name in ('SINS_DANG_XY', 'SINS_DANG_Z', 'SINS_DVEL_XY', 'SINS_DVEL_Z', 'SINS_TIME'):
        nav.setdefault(t_us, {}).update(m.decode(d))
check(len(nav) == len(inc) and sorted(nav) == [r[0] for r in inc],
      'one set of navigation frames per increments row (%d, %d rows)' % (len(nav), len(inc)))
LSB_TH, LSB_V = 250, 500  # nano-rad, nano-m/s
worst_one, worst_sum = 0, 0
sums = [0] * 6
exact = [0] * 6
time_ok = True
for t_us, dt_us, e in inc:
    v = nav.get(t_us, {})
    got = [v.get('DeltaAngleX', 0) * LSB_TH, v.get('DeltaAngleY', 0) * LSB_TH, v.get('DeltaAngleZ', 0) * LSB_TH,
           v.get('DeltaVelX', 0) * LSB_V, v.get('DeltaVelY', 0) * LSB_V, v.get('DeltaVelZ', 0) * LSB_V]
    for i in range(6):
        lsb = LSB_TH if i < 3 else LSB_V
        worst_one = max(worst_one, abs(got[i] - e[i]) / lsb)
        sums[i] += got[i]
        exact[i] += e[i]
        worst_sum = max(worst_sum, abs(sums[i] - exact[i]) / lsb)
    time_ok = time_ok and v.get('TimeUs') == t_us and v.get('IntervalUs') == dt_us and \
        v.get('Samples') == (DECIM if t_us != inc[0][0] else DECIM)
n_inc = len(inc)
# each frame within one LSB of its row (half for the rounding, half the
# carried remainder); the running sums within half an LSB plus the rows'
# own printing (0.5e-9 each, n_inc of them) - plain rounding would drift
# by sqrt(n) x 0.29 LSB (about 9 LSB here)
check(worst_one <= 1.0 + 1.0 / LSB_TH, 'each increment frame within one LSB of its row (worst %.3f LSB)' % worst_one)
check(worst_sum <= 0.5 + 0.5 * n_inc / LSB_TH,
      'running sums of %d intervals within half an LSB of the exact sums (worst %.3f LSB): the remainder is carried'
      % (n_inc, worst_sum))
check(time_ok, 'TIME is the interval\'s last sample time, DANG_Z its length, DVEL_Z its %d samples' % DECIM)
# SYNC: with the first interval, then once per second of the board clock;
# each carries the time of the interval the previous one went with
first_t = inc[0][0]
ok = bool(syncs) and syncs[0] == (first_t, 0)
for k in range(1, len(syncs)):
    ok = ok and syncs[k][1] == syncs[k - 1][0] and syncs[k][0] // 1000000 == syncs[k - 1][0] // 1000000 + 1
dur_s = (inc[-1][0] - first_t) / 1e6
check(ok and abs(len(syncs) - dur_s) <= 1.0,
      'SYNC at 1 Hz (%d over %.1f s), each with the previous one\'s time' % (len(syncs), dur_s))
tok = len(temp_frames) == len(syncs)
for t_us, v in temp_frames:
    want = temps[t_us]
    for name, c in zip(('TempX', 'TempY', 'TempZ', 'Temp0'), want):
        # 0.05 C steps, nearest (half away from zero)
        q = int((abs(c) + 2) // 5) * (1 if c >= 0 else -1)
        tok = tok and v[name] == q
check(tok, 'TEMP with every SYNC: the four sites\' temperatures of that sample in 0.05 C (%d frames)'
      % len(temp_frames))
# a recording without temperature columns: every TEMP site says none
frames_nt = read_candump(os.path.join(tmp, 'good.out.log'))
tn = [dbc['SINS_TEMP'].decode(d) for _, cid, d in frames_nt if cid == dbc['SINS_TEMP'].id]
check(tn and all(v[k] == -4096 for v in tn for k in ('TempX', 'TempY', 'TempZ', 'Temp0')),
      'no temperature columns: TEMP says none for every site (-204.8 C)')

# ---- 3. bad logs: FILE:LINE: reason, exit 2 -------------------------------------
for text, why in [('(0.000100) can0 110#0102\n(x) can0 1#00\n', 'timestamp'),
                  ('(0.000100) can0 110#0102\n(0.000050) can0 110#00\n', 'backwards'),
                  ('(0.000100) can0 110#010\n', 'hex'),
                  ('(0.000100) can0 12345#00\n', '8 (29-bit)'),
                  ('(0.000100) can0 110#000102030405060708\n', '8 data bytes')]:
    p = os.path.join(tmp, 'badlog.log')
    open(p, 'w').write(text)
    r = subprocess.run([replay, '--can-in', p, rec, '-o', os.path.join(tmp, 'x.csv')],
                       capture_output=True, text=True)
    line = text.count('\n') if why in ('timestamp', 'backwards') else 1
    check(r.returncode == 2 and ('%s:%d:' % (p, line)) in r.stderr and why in r.stderr
          and not os.path.exists(os.path.join(tmp, 'x.csv')),
          'bad candump (%s): exit 2 with FILE:LINE: reason: %s' % (why, r.stderr.strip()))

# mutated candump lines: exit 0 or 2 (with FILE:LINE:), never a crash
tiny = os.path.join(tmp, 'tiny.csv')
open(tiny, 'w').write('# sins-recording v1\n# rate_hz=100\nt_us,ax,ay,az\n10,0,0,4096\n20,0,0,4096\n')
base_line = candump_line(10, *cmd_frame(ENTER, 1)).rstrip('\n')
alphabet = '()#. 0123456789ABCDEFabcdefRxyz\t\r'
frng = random.Random(7)
crashes, unclear = 0, 0
for i in range(150):
    ln = list(base_line)
    for _ in range(frng.randint(1, 4)):
        op, k = frng.randint(0, 2), frng.randrange(len(ln) + 1)
        if op == 0 and ln:
            del ln[min(k, len(ln) - 1)]
        elif op == 1:
            ln.insert(k, frng.choice(alphabet))
        elif ln:
            ln[min(k, len(ln) - 1)] = frng.choice(alphabet)
    p = os.path.join(tmp, 'fz.log')
    open(p, 'w').write(''.join(ln) + '\n')
    r = subprocess.run([replay, '--can-in', p, '--can-out', os.path.join(tmp, 'fz.out'), tiny, '-o',
                        os.path.join(tmp, 'fz.csv')], capture_output=True, text=True)
    if r.returncode not in (0, 2):
        crashes += 1
    elif r.returncode == 2 and (p + ':1: ') not in r.stderr:
        unclear += 1
check(crashes == 0 and unclear == 0,
      '150 mutated candump lines: exit 0 or 2 with FILE:LINE: reason (%d crashes, %d unclear)'
      % (crashes, unclear))

print('%d failed' % fails)
sys.exit(1 if fails else 0)
