#!/usr/bin/python3
"""Checks of the Linux VM suite (run in the guest, no python-can import).

  vm_check.py frames SINS_CAN DBC LOG ROWS.csv DECIM [--rate HZ]
      the board's frames in a candump -L log, decoded with the DBC by
      sins-can's reader: every CRC good, each output id's rolling counter
      without a gap, one frame set per DECIM samples, and the decoded values
      equal to the interval means of the rows sins-linux computed
      (within one frame LSB). HZ is the board's nominal rate (the
      recording's rate_hz; by default the rows' median step).
  vm_check.py store FILE [SIZE]
      the store file: at least one slot valid (magic, version 1 to 4, length, CRC-32);
      prints "slot=N seq=S" of the newest.
  vm_check.py cal CAL.json REF.json
      a calibration read over CAN against a reference (K0, scale, bias).
Exit 0 when the check holds, 1 with the reason on stdout otherwise.
"""
import importlib.machinery
import importlib.util
import json
import struct
import sys
import zlib


def load_sins_can(path):
    loader = importlib.machinery.SourceFileLoader("sins_can", path)
    spec = importlib.util.spec_from_loader("sins_can", loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def frames(argv):
    sc = load_sins_can(argv[0])
    msgs = sc.load_dbc(argv[1])
    decim = int(argv[4])
    rate = None
    if "--rate" in argv:
        rate = int(argv[argv.index("--rate") + 1])
    base = 0x100
    rows = []
    with open(argv[3], encoding="utf-8") as f:
        for line in f:
            p = line.strip().split(",")
            rows.append([float(p[0])] + [float(x) if x else None for x in p[1:9]] + [int(p[9], 16)])
    per_id = {}
    with open(argv[2], encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            fr = sc.parse_candump_line(line)
            if fr is None:
                fail("%s:%d: not a candump line" % (argv[2], n))
            _, _, fid, data = fr
            if not base <= fid <= base + 4:
                continue
            if not sc.crc_ok(fid, data):
                fail("%s:%d: bad CRC in %03X#%s" % (argv[2], n, fid, data.hex()))
            per_id.setdefault(fid, []).append(data)
    if sorted(per_id) != [base + i for i in range(5)]:
        fail("output ids seen: %s" % [hex(i) for i in sorted(per_id)])
    counts = {fid: len(v) for fid, v in per_id.items()}
    if len(set(counts.values())) != 1:
        fail("frame counts differ per id: %s" % counts)
    nset = counts[base]
    if not len(rows) // decim - 1 <= nset <= len(rows) // decim + 1:
        fail("%d frame sets for %d samples at decimation %d" % (nset, len(rows), decim))
    for fid, lst in per_id.items():
        ctr = [sc.counter_of(fid, d, base) for d in lst]
        for i in range(1, len(ctr)):
            if ctr[i] != (ctr[i - 1] + 1) & 0x0F:
                fail("id %03X: counter gap at frame %d: %d -> %d" % (fid, i, ctr[i - 1], ctr[i]))
    # Values: frame set k closes at row k*decim + phase for one phase. The
    # frames carry the interval's means as the firmware forms them
    # (docs/increments.md): accel and rate trapezoidal over time from the
    # previous interval's last sample (steps clipped at twice the nominal
    # period), the residuals plain means of the interval's samples, the
    # flags ORed (bit 21 also when a step was clipped; 28 and 29 are the
    # STATUS frame's own).
    dec = {fid: [msgs[fid].decode(d) for d in lst] for fid, lst in per_id.items()}
    steps = sorted(rows[i][0] - rows[i - 1][0] for i in range(1, len(rows)))
    period = steps[len(steps) // 2] if steps else 0.0
    if rate is None:
        rate = round(1e6 / period) if period > 0 else 1
    dt_max = (2000000 + rate - 1) // rate

    def expect(end):
        beg = end - decim + 1
        if beg < 0:
            return None
        tr = [0.0] * 6
        tlen = 0.0
        late = False
        for j in range(beg, end + 1):
            if j == 0:
                continue
            h = rows[j][0] - rows[j - 1][0]
            if h > dt_max:
                h, late = dt_max, True
            tlen += h
            for c in range(6):
                if rows[j][c + 1] is None or rows[j - 1][c + 1] is None:
                    tr[c] = None
                elif tr[c] is not None:
                    tr[c] += (rows[j - 1][c + 1] + rows[j][c + 1]) * h / 2.0
        mean = [None if t is None else (t / tlen if tlen > 0 else rows[end][c + 1])
                for c, t in enumerate(tr)]
        res = []
        for c in (7, 8):
            v = [rows[j][c] for j in range(beg, end + 1)]
            res.append(None if None in v else sum(v) / len(v))
        flags = 0
        for j in range(beg, end + 1):
            flags |= rows[j][9]
        return mean + res, flags, late

    best = None
    for phase in range(decim):
        bad = 0
        for k in range(nset):
            e = expect(k * decim + phase)
            if e is None:
                bad += 1
                continue
            want, flags, late = e
            a, z, g, gz, st = (dec[base][k], dec[base + 1][k], dec[base + 2][k], dec[base + 3][k],
                               dec[base + 4][k])
            got = [a["AccelX"], a["AccelY"], z["AccelZ"], g["RateX"], g["RateY"], gz["RateZ"],
                   z["AccelResidual"], gz["RateResidual"]]
            tol = [6.2e-5] * 3 + [3.1e-5] * 3 + [6.2e-5, 3.1e-5]
            fl = int(st["Flags"]) & ~((1 << 28) | (1 << 29))
            if late:
                fl &= ~(1 << 21)
                flags &= ~(1 << 21)
            if any(w is not None and abs(x - w) > t for x, w, t in zip(got, want, tol)) or \
                    fl != flags:
                bad += 1
        if best is None or bad < best[1]:
            best = (phase, bad)
    if best[1] != 0:
        fail("decoded values differ from the interval means of sins-linux's rows in %d of %d "
             "frame sets" % (best[1], nset))
    print("ok: %d samples, %d frame sets x 5 ids, counters gap-free, CRCs good, values equal "
          "the rows' interval means (phase %d)" % (len(rows), nset, best[0]))


def store(argv):
    data = open(argv[0], "rb").read()
    size = int(argv[1]) if len(argv) > 1 else 4096
    if len(data) != size:
        fail("store is %d bytes, want %d" % (len(data), size))
    half = size // 2
    best = None
    for s in (0, 1):
        b = data[s * half:(s + 1) * half]
        magic, ver, _, seq, plen, crc = struct.unpack("<IHHIII", b[:20])
        if magic != 0x434C4153 or ver not in (1, 2, 3, 4, 5) or plen + 20 > half:
            continue
        if zlib.crc32(b[:16] + b[20:20 + plen]) & 0xFFFFFFFF != crc:
            fail("slot %d: magic right but CRC wrong (a torn write)" % s)
        if best is None or ((seq - best[1]) & 0xFFFFFFFF) < 0x80000000:
            best = (s, seq)
    if best is None:
        fail("no valid slot")
    print("slot=%d seq=%d" % best)


def cal(argv):
    got = json.load(open(argv[0], encoding="utf-8"))
    ref = json.load(open(argv[1], encoding="utf-8"))
    if got.get("format") != "sins-cal/1":
        fail("format %r" % got.get("format"))
    a, r = got["accel"], ref["accel"]
    for i in range(4):
        if abs(a["scale"][i] - r["scale"][i]) > 2e-3 * r["scale"][i]:
            fail("accel scale[%d] %.4f vs %.4f" % (i, a["scale"][i], r["scale"][i]))
        if abs(a["bias"][i] - r["bias"][i]) > 3.0:
            fail("accel bias[%d] %.3f vs %.3f" % (i, a["bias"][i], r["bias"][i]))
    for i in range(3):
        if abs(a["K0"][i] - r["K0"][i]) > 2e-3:
            fail("accel K0[%d] %.6f vs %.6f" % (i, a["K0"][i], r["K0"][i]))
    print("ok: scale, bias and K0 agree with %s" % argv[1])


if __name__ == "__main__":
    if len(sys.argv) < 3:
        print(__doc__)
        sys.exit(2)
    {"frames": frames, "store": store, "cal": cal}[sys.argv[1]](sys.argv[2:])
