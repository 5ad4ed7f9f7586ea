#!/usr/bin/python3
"""The board's own gyro calibration (issue 12 item 4) through sins-replay:
a sins-sim board turned by hand (tests/board/data/board_gyro.scenario.json:
gyro axes 0.2-1.5 deg off, scales within 3 %, ICM-42688-class noise; the
six faces, then five more reached by turns about other axes), driven over
CAN by a command log (ENTER, a CAPTURE per pose, UNLOCK + COMPUTE, UNLOCK +
COMMIT, READ_CAL of every page). Asserts the issue's target on the
calibration the board put in force: every gyro axis (x, y, z, diagonal)
within 300 urad of sins-sim's truth, scales within 0.1 %; EV_GYRO OK with
the ten turns; the same log with only the six faces: EV_GYRO INCOMPLETE,
four more turns needed.
  test_calmode_gyro.py BIN_DIR SRC_ROOT"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from canlib import Checks, read_candump  # noqa: E402
import calgyro as cg  # noqa: E402

bin_dir, root = sys.argv[1:3]
SCEN = os.path.join(root, 'tests', 'board', 'data', 'board_gyro.scenario.json')
AXIS_MAX_URAD, SCALE_MAX = 300.0, 1e-3   # issue 12: board-side gyro axes within 300 urad
tmp = tempfile.mkdtemp(prefix='calgyro-')
check = Checks()


def run(args):
    p = subprocess.run(args, capture_output=True, text=True, timeout=1200)
    if p.returncode != 0:
        sys.exit('%s: exit %d: %s' % (os.path.basename(args[0]), p.returncode, p.stderr.strip()[:400]))


rec, truth_path = os.path.join(tmp, 'gyro.csv'), os.path.join(tmp, 'gyro.true.cal.json')
run([os.path.join(bin_dir, 'sins-sim'), SCEN, '-o', rec, '--cal-out', truth_path])
truth = json.load(open(truth_path))


def replay(tag, **kw):
    log, out = os.path.join(tmp, tag + '.in.log'), os.path.join(tmp, tag + '.out.log')
    t = cg.gyro_log(log, **kw)
    run([os.path.join(bin_dir, 'sins-replay'), '--can-in', log, '--can-out', out, rec,
         '-o', os.path.join(tmp, tag + '.csv')])
    return t, cg.replies(read_candump(out))


# ---- eleven poses: ten turns, the gyro fit -------------------------------
(t_compute, t_commit, _), rs = replay('full')
poses = [r for _, r in rs if r['code'] == cg.EV_POSE]
turns = [(r['payload'] >> 8) & 0xFF for r in poses]
check([r['err'] for r in poses] == [0] * 6 + [3] * 5 and turns == list(range(11)),
      'eleven captures: six faces OK, five REPEATED, EV_POSE payload bits 8-15 count the turns %s' % turns)
comp = [(t, r) for t, r in rs if r['code'] == cg.COMPUTE]
gyro = [(t, r) for t, r in rs if r['code'] == cg.EV_GYRO]
check(len(comp) == 1 and comp[0][1]['err'] == 0,
      'COMPUTE OK, eq. 9 max %.6f m/s^2, after %.0f ms' % (comp[0][1]['payload'] * 1e-6, (comp[0][0] - t_compute) / 1e3)
      if comp else 'COMPUTE replied')
nxt = [r for t, r in rs if comp and t >= comp[0][0]]
check(len(gyro) == 1 and len(nxt) > 1 and nxt[0]['code'] == cg.COMPUTE and nxt[1]['code'] == cg.EV_GYRO,
      'EV_GYRO right after the COMPUTE reply')
if gyro:
    g = gyro[0][1]
    check(g['err'] == cg.ERR_OK and g['aux'] == 10,
          'EV_GYRO: err %d, fitted from %d turns (want OK from 11 - 1 = 10), RMS turn residual %d urad'
          % (g['err'], g['aux'], g['payload']))
com = [r for _, r in rs if r['code'] == cg.COMMIT]
check(len(com) == 1 and com[0]['err'] == 0, 'COMMIT OK (slot %d, sequence %d)' % (com[0]['aux'], com[0]['payload'])
      if com else 'COMMIT replied')
cal = cg.cal_of_pages([r for _, r in rs])
if check(cal is not None, 'READ_CAL: all %d pages read back' % cg.CAL_PAGES):
    ang, sc = cg.gyro_errors(cal, truth)
    names = ('x', 'y', 'z', '0')
    check(max(ang) * 1e6 <= AXIS_MAX_URAD,
          'gyro axes against the truth: %s urad (target %g)' % (
              ', '.join('%s %.1f' % (n, a * 1e6) for n, a in zip(names, ang)), AXIS_MAX_URAD))
    check(max(abs(s) for s in sc) <= SCALE_MAX,
          'gyro scales against the truth: %s ppm (target %g)' % (
              ', '.join('%s %+.0f' % (n, s * 1e6) for n, s in zip(names, sc)), SCALE_MAX * 1e6))
    # the check can fail: the nominal axes the six faces alone leave are
    # far off the truth (0.2-1.5 deg), as the INCOMPLETE case below shows
    nominal = {'gyro': {'K': [[1, 0, 0], [0, 1, 0], [0, 0, 1]], 'Kp': [3 ** -0.5] * 3,
                        'scale': truth['gyro']['scale']}}
    nang, _ = cg.gyro_errors(nominal, truth)
    check(min(nang) * 1e6 > AXIS_MAX_URAD, 'nominal axes would fail the target: %s urad'
          % ', '.join('%.0f' % (a * 1e6) for a in nang))

# ---- the six faces only: five turns, too few ---------------------------
# (COMMIT 150 ms after COMPUTE: the board starts its next move 0.2 s after it)
_, rs6 = replay('six', n_poses=6, pages=range(24, 33), commit_after=150000)
g6 = [r for _, r in rs6 if r['code'] == cg.EV_GYRO]
c6 = [r for _, r in rs6 if r['code'] == cg.COMPUTE]
check(len(c6) == 1 and c6[0]['err'] == 0 and len(g6) == 1 and g6[0]['err'] == cg.ERR_INCOMPLETE and
      g6[0]['aux'] == 4 and g6[0]['payload'] == 5,
      'six faces: COMPUTE OK, EV_GYRO INCOMPLETE, aux %s (4 more turns, bit 7 clear: the axes span), '
      '%s turns recorded' % (g6[0]['aux'] if g6 else '-', g6[0]['payload'] if g6 else '-'))
k6 = {r['aux']: cg.f32(r['payload']) for _, r in rs6 if r['code'] == cg.READ_CAL and r['err'] == 0}
m6 = [r for _, r in rs6 if r['code'] == cg.COMMIT]
check(len(m6) == 1 and m6[0]['err'] == 0 and len(k6) == 9 and
      [k6[24 + j] for j in range(9)] == [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0],
      'six faces: committed, the gyro K in force stays nominal (READ_CAL pages 24-32: %s)'
      % [round(k6.get(24 + j, -9), 6) for j in range(9)])

check.finish()
