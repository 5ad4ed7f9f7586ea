#!/usr/bin/env python3
"""DroneCAN mode of sins-replay (--can-proto dronecan), decoded by the
reference implementation (PyPI dronecan, pinned, build/dronecan-venv):

  test_dronecan.py BIN_DIR DSDL_DIR

On the coning + sculling recording of sins-coning (1 kHz, intervals of 10
samples) and on a golden fault replay: every frame of --can-out goes
through dronecan's own transfer reassembly (TransferManager) and decoding
(Transfer.from_frames: tail bytes, toggle bits, transfer IDs, the transfer
CRC with the data type's signature), with no transfer error; one RawIMU per
increments row, its integrals equal to the row within float32 rounding and
its interval to dt_us; NodeStatus at least once a second of the board's
clock with health and mode from the flags; a GetNodeInfo request fed with
--can-in answered (name, version, unique ID); GlobalTimeSync once a second;
sins.FdiStatus (the vendor message) per interval equal to the flags; the
bus load at 1 Mbit/s under 50 %; --node-id and bad options.
"""
import math
import os
import struct
import subprocess
import sys
import tempfile

import dronecan
from dronecan import transport

bindir, dsdl = sys.argv[1], sys.argv[2]
dronecan.load_dsdl(dsdl)
replay = os.path.join(bindir, 'sins-replay')
fails = 0


def check(ok, what):
    global fails
    print(('ok   ' if ok else 'FAIL ') + what)
    fails += 0 if ok else 1


def f32(x):
    return struct.unpack('<f', struct.pack('<f', x))[0]


def read_log(path):
    out = []
    for line in open(path):
        ts, _, frame = line.split()
        cid, data = frame.split('#')
        t_us = int(ts[1:-1].replace('.', ''))
        out.append((t_us, int(cid, 16), len(cid) == 8, bytes.fromhex(data)))
    return out


def decode(frames):
    """Every extended frame through dronecan's TransferManager and
    Transfer.from_frames; returns [(t_us, transfer)], the error count and
    the number of frames of unfinished transfers."""
    tm = transport.TransferManager()
    got, errors = [], 0
    for t_us, cid, ext, data in frames:
        if not ext:
            continue
        fr = transport.Frame(cid, bytearray(data))
        done = tm.receive_frame(fr)
        if done:
            tr = transport.Transfer()
            try:
                tr.from_frames(done)
                got.append((t_us, tr))
            except Exception as e:  # noqa: BLE001 - any decoding error counts
                errors += 1
                print('     transfer error at %d: %s' % (t_us, e))
    return got, errors, sum(len(v) for v in tm.active_transfers.values())


def bus_load(frames, seconds):
    """Worst-case bits on the wire per second at 1 Mbit/s: a frame with n
    data bytes takes 47 + 8n bits (11-bit id) or 67 + 8n (29-bit) plus the
    worst-case stuff bits (one per 4 bits of the stuffed region)."""
    bits = 0
    for _, _, ext, d in frames:
        n = len(d)
        stuffed = (54 if ext else 34) + 8 * n
        bits += (67 if ext else 47) + 8 * n + (stuffed - 1) // 4
    return bits / seconds / 1e6


tmp = tempfile.mkdtemp()
rec = os.path.join(tmp, 'coning.csv')
subprocess.run([os.path.join(bindir, 'sins-coning'), '--seconds', '5', '--quiet', '--rec', rec],
               check=True, capture_output=True)
NODE, ASKER = 42, 100
# a GetNodeInfo request from node 100 to node 42 at t = 2.5 s (an empty
# single-frame service request: tail SOT | EOT | transfer ID 7)
req_id = (30 << 24) | (1 << 16) | (1 << 15) | (NODE << 8) | (1 << 7) | ASKER
canin = os.path.join(tmp, 'req.log')
open(canin, 'w').write('(2.500000) can0 %08X#C7\n' % req_id)


def run(rec_path, extra, name):
    out, inc, log = (os.path.join(tmp, name + x) for x in ('.out.csv', '.inc.csv', '.can.log'))
    p = subprocess.run([replay, '--can-proto', 'dronecan', '--increments', inc, '--can-out', log] + extra +
                       [rec_path, '-o', out], capture_output=True, text=True)
    check(p.returncode == 0, '%s: sins-replay --can-proto dronecan exit 0 %s' % (name, p.stderr.strip()))
    rows = [line.rstrip('\n').split(',') for line in open(inc)][1:]
    return rows, read_log(log)


rows, frames = run(rec, ['--node-id', str(NODE), '--can-in', canin], 'coning')
got, errors, pending = decode(frames)
check(errors == 0 and pending == 0 and len(got) > 0,
      'coning: %d frames, %d transfers decoded by dronecan, %d transfer errors, %d frames left over'
      % (len(frames), len(got), errors, pending))
check(all(ext for _, _, ext, _ in frames), 'DroneCAN mode sends 29-bit frames only (no sins frames)')

# sins-can decode of the same log (Debian's python3, no dronecan package):
# the same transfers in order, by name, CRC good, and every field it gives
# equal to the reference's (floats exactly: float16/float32 both ways; NaN as null)
import json  # noqa: E402
sc = subprocess.run([os.path.join(bindir, 'sins-can'), 'decode', os.path.join(tmp, 'coning.can.log')],
                    capture_output=True, text=True)
mine = [r for r in map(json.loads, sc.stdout.splitlines()) if 'transfer' in r]
errs = [r for r in map(json.loads, sc.stdout.splitlines()) if 'error' in r]


def ref_field(payload, name):
    v = payload
    for part in name.split('.'):
        v = getattr(v, part)
    try:
        return [None if isinstance(x, float) and x != x else x for x in v]
    except TypeError:
        return None if isinstance(v, float) and v != v else v


mism, nfields = [], 0
for r, (_, tr) in zip(mine, got):
    full = dronecan.get_dronecan_data_type(tr.payload).full_name
    if r['name'] != full or r['transfer']['crc_ok'] is not True:
        mism.append('%s CRC %s against %s' % (r['name'], r['transfer']['crc_ok'], full))
        continue
    if r['transfer']['fields'] is None and full != 'uavcan.protocol.GetNodeInfo':
        mism.append('%s: no fields decoded' % full)
    for k, v in (r['transfer']['fields'] or {}).items():
        nfields += 1
        if ref_field(tr.payload, k) != v:
            mism.append('%s.%s = %r, dronecan %r' % (full, k, v, ref_field(tr.payload, k)))
check(sc.returncode == 0 and len(mine) == len(got) and not mism and not errs and nfields > 0,
      'sins-can decode: %d transfers (dronecan %d) by name, CRC good, %d field values equal to dronecan\'s%s' % (
          len(mine), len(got), nfields, ('; ' + '; '.join(mism[:3])) if mism else ''))
p = subprocess.run('"%s" decode "%s" | head -1' % (os.path.join(bindir, 'sins-can'), os.path.join(tmp, 'coning.can.log')),
                   shell=True, capture_output=True, text=True, executable='/bin/bash')
p2 = subprocess.run(['/bin/bash', '-c', '"$0" decode "$1" | head -1 > /dev/null; echo ${PIPESTATUS[0]}',
                     os.path.join(bindir, 'sins-can'), os.path.join(tmp, 'coning.can.log')], capture_output=True, text=True)
check(p.stderr == '' and p2.stdout.strip() == '0' and p2.stderr == '',
      'sins-can decode LOG | head: ends quietly (exit %s, stderr %r)' % (p2.stdout.strip(), (p.stderr + p2.stderr)[:80]))


def of(kind):
    return [(t, tr) for t, tr in got if dronecan.get_dronecan_data_type(tr.payload).full_name == kind]


raw = of('uavcan.equipment.ahrs.RawIMU')
check(len(raw) == len(rows), 'one RawIMU per increments row (%d, %d rows)' % (len(raw), len(rows)))
worst = 0.0
bad = 0
for (t, tr), r in zip(raw, rows):
    m = tr.payload
    want = [float(x) for x in r[2:8]]
    have = list(m.rate_gyro_integral) + list(m.accelerometer_integral)
    for w, h in zip(want, have):
        # the row has 9 decimals of the exact value: float32 rounding of it
        tol = abs(w) * 2.0 ** -24 + 5e-10
        worst = max(worst, abs(h - w) / (abs(w) * 2.0 ** -24 + 5e-10))
        bad += abs(h - w) > tol
    bad += abs(m.integration_interval - f32(int(r[1]) * 1e-6)) > 0
    bad += m.timestamp.usec != int(r[0]) or t != int(r[0])
    bad += m.source_node_id if hasattr(m, 'source_node_id') else 0
check(bad == 0, 'RawIMU integrals equal the increments rows within float32 rounding, its interval dt_us and '
      'its timestamp t_us (worst %.2f of the bound)' % worst)
check(all(tr.source_node_id == NODE for _, tr in got), 'every transfer from node %d' % NODE)

st = of('uavcan.protocol.NodeStatus')
ts = [t for t, _ in st]
gaps = [b - a for a, b in zip(ts, ts[1:])]
t_end = int(rows[-1][0])
check(len(st) >= 5 and max(gaps) <= 1000000 and ts[0] <= 10000 and t_end - ts[-1] <= 1000000,
      'NodeStatus at least once a second (%d in %.1f s, largest gap %d us)' % (len(st), t_end / 1e6, max(gaps)))
check(all(tr.payload.uptime_sec == t // 1000000 for t, tr in st), 'NodeStatus uptime = the board clock in s')
check(all(tr.payload.mode == 0 for _, tr in st[1:]) and st[0][1].payload.mode in (0, 1),
      'NodeStatus mode OPERATIONAL')
# no calibration given: flag 15, so health WARNING and the vendor code holds bit 15
check(all(tr.payload.health == 1 and tr.payload.vendor_specific_status_code & 0x8000 for _, tr in st),
      'NodeStatus health WARNING without a calibration (flag 15 in the vendor code)')

sync = of('uavcan.protocol.GlobalTimeSync')
check(len(sync) == len(st) and sync[0][1].payload.previous_transmission_timestamp_usec == 0 and
      all(tr.payload.previous_transmission_timestamp_usec == sync[i][0] for i, (_, tr) in enumerate(sync[1:])),
      'GlobalTimeSync once a second, each carrying the previous one\'s transmission time (%d)' % len(sync))

fdi = of('sins.FdiStatus')
check(len(fdi) == len(rows) and all(tr.payload.flags == int(r[8], 16) & 0xFFFFFF for (_, tr), r in zip(fdi, rows)),
      'sins.FdiStatus per interval with the interval\'s flags (%d)' % len(fdi))
check(all(math.isfinite(tr.payload.accel_residual) and math.isfinite(tr.payload.gyro_residual)
          and abs(tr.payload.accel_residual) < 0.05 for _, tr in fdi),
      'sins.FdiStatus residuals (float16) small and finite on the healthy board')

info = [(t, tr) for t, tr in got if tr.service_not_message]
check(len(info) == 1 and info[0][0] == 2500000 and not info[0][1].request_not_response and
      info[0][1].dest_node_id == ASKER and info[0][1].transfer_id == 7,
      'GetNodeInfo request answered at once, to node %d, same transfer ID' % ASKER)
if info:
    r = info[0][1].payload
    name = bytes(r.name).decode()
    check(name == 'org.sins-imu.board' and r.software_version.major == 1 and
          bytes(r.hardware_version.unique_id)[:8] == b'sins-imu' and any(r.hardware_version.unique_id),
          'GetNodeInfo: name %s, software %d.%d, unique ID %s' % (
              name, r.software_version.major, r.software_version.minor, bytes(r.hardware_version.unique_id).hex()))

load = bus_load(frames, t_end / 1e6)
check(load < 0.5, 'bus load at 1 Mbit/s, worst-case stuffing: %.1f %% (100 Hz RawIMU)' % (100 * load))
tids, tid_bad = {}, 0
for _, tr in got:
    if not tr.service_not_message:
        k = tr.data_type_id
        tid_bad += k in tids and (tids[k] + 1) % 32 != tr.transfer_id
        tids[k] = tr.transfer_id
check(tid_bad == 0, 'transfer IDs advance by one per data type')

# a golden fault replay with its calibration: health and isolation in the messages
gold = os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'golden')
frec = os.path.join(gold, 'fault_bias_step.rec.csv')
# committed with the golden replays: missing, it is a failure (never a silent skip)
check(os.path.exists(frec), 'fault replay: %s is there' % os.path.relpath(frec))
if os.path.exists(frec):
    rows2, frames2 = run(frec, ['--cal', os.path.join(gold, 'fault_bias_step.cal.json')], 'fault')
    got = decode(frames2)[0]
    fdi = of('sins.FdiStatus')
    det = [tr.payload.flags for _, tr in fdi if tr.payload.flags & 0xFF3]
    st = of('uavcan.protocol.NodeStatus')
    check(len(det) > 0 and any(tr.payload.health == 2 for _, tr in st) and st[0][1].payload.health == 0,
          'fault replay: the detection in sins.FdiStatus (%d intervals), NodeStatus health OK, then ERROR'
          % len(det))
    check(all(int(r[8], 16) & 0xFFFFFF == tr.payload.flags for (_, tr), r in zip(fdi, rows2)),
          'fault replay: sins.FdiStatus flags = the increments rows\' flags')

# the node ID set by CONFIG (aux bit 0 the protocol, bits 1-7 the node ID)
# in the middle of a run: dronecan sees node 42, then node 77 only, with
# no transfer error; node 77 starts with GlobalTimeSync and NodeStatus and
# answers a GetNodeInfo request at its ID
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from canlib import frame_crc  # noqa: E402
NEW = 77
cmd = bytes([8, 0x10, 1 | (NEW << 1), 0, 0, 0, 0])  # CONFIG, counter 1, DroneCAN, node 77
req77 = (30 << 24) | (1 << 16) | (1 << 15) | (NEW << 8) | (1 << 7) | ASKER
canin2 = os.path.join(tmp, 'node.log')
open(canin2, 'w').write('(1.500000) can0 110#%s%02X\n(3.000000) can0 %08X#C3\n'
                        % (cmd.hex().upper(), frame_crc(0x110, cmd), req77))
rows3, frames3 = run(rec, ['--can-in', canin2], 'node')
got, errors, pending = decode(frames3)
src = [(t, tr.source_node_id) for t, tr in got]
switch = next((i for i, (_, n) in enumerate(src) if n != NODE), len(src))
reply = [d for _, cid, ext, d in frames3 if not ext and cid == 0x111]
check(errors == 0 and pending == 0 and 0 < switch < len(src) and all(n == NEW for _, n in src[switch:]) and
      all(t < 1510000 for t, _ in src[:switch]) and len(reply) == 1 and reply[0][2] == NEW << 1,
      'CONFIG node ID %d at 1.5 s: %d transfers from node %d before, %d from node %d after, 0 transfer errors, '
      'reply aux 0x%02X (node ID in force; not stored: no calibration)'
      % (NEW, switch, NODE, len(src) - switch, NEW, reply[0][2] if reply else -1))
first = [dronecan.get_dronecan_data_type(tr.payload).full_name for _, tr in got[switch:switch + 1]]
check(first == ['uavcan.protocol.GlobalTimeSync'], 'node %d starts with GlobalTimeSync (%s)' % (NEW, first))
info = [(t, tr) for t, tr in got if tr.service_not_message]
check(len(info) == 1 and info[0][0] == 3000000 and info[0][1].source_node_id == NEW and
      info[0][1].dest_node_id == ASKER and bytes(info[0][1].payload.name).decode() == 'org.sins-imu.board',
      'GetNodeInfo to node %d answered by node %d' % (NEW, NEW))

# usage errors
for args, why in [(['--can-proto', 'uavcan'], 'not sins or dronecan'), (['--node-id', '0'], 'node ID'),
                  (['--node-id', '126'], 'node ID'), (['--decim', '0'], '--decim'),
                  (['--decim', '401'], 'longer than')]:
    p = subprocess.run([replay] + args + [rec, '-o', os.path.join(tmp, 'u.csv')], capture_output=True, text=True)
    check(p.returncode == 2 and why in p.stderr and not os.path.exists(os.path.join(tmp, 'u.csv')),
          'usage %s: exit 2, %s' % (' '.join(args), p.stderr.strip().splitlines()[0] if p.stderr else ''))

print('all passed' if not fails else '%d failed' % fails)
sys.exit(1 if fails else 0)
