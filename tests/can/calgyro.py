"""The board's gyro calibration from the turns between poses (issue 12 item
4): the command log of tests/board/data/board_gyro.scenario.json and the
decoding of its replies. Shared by test_calmode_gyro.py (sins-replay) and
tests/board/test_board.py's cal_gyro case (the board image)."""
import math
import struct

from canlib import candump_line, frame_crc, nonce_mix

BASE = 0x100
CMD, REPLY, STATUS = BASE + 0x10, BASE + 0x11, BASE + 0x04
ENTER, CAPTURE, COMPUTE, COMMIT, READ_CAL, UNLOCK = 1, 2, 3, 4, 7, 9
EV_POSE, EV_GYRO = 0x41, 0x43
ERR_OK, ERR_INCOMPLETE, ERR_CALCHECK = 0, 6, 8
CAL_PAGES = 47
# board_gyro.scenario.json: 11 static poses of 3.0 s, moves of 0.7 s
# between them (pose p still from p * 3.7 s), then 4 s still on the last
POSE_PERIOD_S, N_POSES = 3.7, 11
UNLOCK_BEFORE = 20000   # us: UNLOCK 20 ms before the command it unlocks
# us after COMPUTE: its reply (the fit) comes within 0.5 s; the board's 1 Hz
# DIAG frame then falls between that reply and COMMIT (whose erase loses samples)
COMMIT_AFTER = 1500000
# us after COMMIT: the first READ_CAL, after the board's sector erase (about
# 1 s on the STM32F4, during which commands are lost: bxCAN's FIFO holds three)
READ_AFTER = 1500000
READ_STEP = 5000        # us between READ_CAL pages (the board queues four commands)
# sins-replay's nonces (the deterministic default hal_nonce): the k-th UNLOCK's
HOST_NONCES = (nonce_mix(1), nonce_mix(2))


def cmd(t_us, code, ctr, aux=0, arg=0):
    d = bytearray([code, (ctr & 15) << 4, aux]) + arg.to_bytes(4, 'little') + bytes(1)
    d[7] = frame_crc(CMD, d)
    return candump_line(t_us, CMD, d)


def times(n_poses=N_POSES, commit_after=COMMIT_AFTER):
    """(COMPUTE, COMMIT, first READ_CAL) times in us of a log of n_poses
    captures: COMPUTE 2.8 s into the last pose's still (its capture done)."""
    t = int(((n_poses - 1) * POSE_PERIOD_S + 2.8) * 1e6)
    return t, t + commit_after, t + commit_after + READ_AFTER


def gyro_log(path, n_poses=N_POSES, nonces=HOST_NONCES, commit=True, pages=range(CAL_PAGES),
             commit_after=COMMIT_AFTER):
    """ENTER, one CAPTURE 0.4 s into each of the first n_poses stills,
    UNLOCK and COMPUTE with nonces[0], UNLOCK and COMMIT with nonces[1]
    (commit), READ_CAL of each page. Returns times(n_poses, commit_after)."""
    t_compute, t_commit, t_read = times(n_poses, commit_after)
    lines, ctr = [cmd(50000, ENTER, 0)], 0
    for p in range(n_poses):
        ctr += 1
        lines.append(cmd(int((p * POSE_PERIOD_S + 0.4) * 1e6), CAPTURE, ctr))
    for tu, code, n in ((t_compute, COMPUTE, nonces[0]),) + (((t_commit, COMMIT, nonces[1]),) if commit else ()):
        ctr += 1
        lines.append(cmd(tu - UNLOCK_BEFORE, UNLOCK, ctr))
        ctr += 1
        lines.append(cmd(tu, code, ctr, arg=n))
    for k, p in enumerate(pages):
        ctr += 1
        lines.append(cmd(t_read + k * READ_STEP, READ_CAL, ctr, p))
    with open(path, 'w') as f:
        f.writelines(lines)
    return t_compute, t_commit, t_read


def reply(d):
    return {'code': d[0], 'err': d[1] & 15, 'aux': d[2], 'payload': int.from_bytes(d[3:7], 'little')}


def replies(frames):
    """(time us, reply dict) of every REPLY frame of a read_candump list."""
    return [(t, reply(d)) for t, i, d in frames if i == REPLY]


def f32(u):
    return struct.unpack('<f', struct.pack('<I', u))[0]


def cal_of_pages(rs):
    """The calibration in force from READ_CAL replies (page in aux, float32
    bits in payload), as sins-can read-cal decodes it; None when a page is
    missing or refused."""
    pages = {r['aux']: f32(r['payload']) for r in rs if r['code'] == READ_CAL and r['err'] == 0}
    if any(p not in pages for p in range(CAL_PAGES)):
        return None
    cal = {'g_mps2': pages[0]}
    for k, name in ((1, 'accel'), (24, 'gyro')):
        q = [pages[k + j] for j in range(23)]
        cal[name] = {'K': [q[0:3], q[3:6], q[6:9]], 'Kp': q[9:12], 'K0': q[12:15],
                     'scale': q[15:19], 'bias': q[19:23]}
    return cal


def angle(u, v):
    """The angle between two vectors, rad (atan2 of |u x v| and u . v: exact near 0)."""
    c = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
    return math.atan2(math.sqrt(sum(x * x for x in c)), sum(a * b for a, b in zip(u, v)))


def axes(triad):
    """The four sensor axes of a triad of a calibration: the rows of K, then Kp."""
    return list(triad['K']) + [triad['Kp']]


def gyro_errors(found, truth):
    """([axis errors x, y, z, 0 in rad], [relative scale errors]) of the
    gyros of a calibration against the truth (sins-sim --cal-out)."""
    f, t = found['gyro'], truth['gyro']
    return ([angle(a, b) for a, b in zip(axes(f), axes(t))],
            [fs / ts - 1.0 for fs, ts in zip(f['scale'], t['scale'])])
