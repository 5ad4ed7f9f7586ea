#!/usr/bin/python3
"""Issue 21 item 4: raw capture from the CAN bus to the host calibrations.

A hand-turned board in the board's native units (shared/INTERFACES.md
section 8) at 1 kHz, simulated by sins-sim with a warming temperature,
goes through sins-replay with a RAW 5 command in its CAN-in log; its
CAN-out log through `sins-can record --log`. Checked:
 1. the recording's rows are the sums of five rows of the simulated
    recording, computed here from the CSV (t_us the fifth's, the
    temperature their mean to the frame's 0.05 C), and its header says
    N times the native sensitivity and full scale;
 2. sins-calib --method lsq on the capture gives the calibration of the
    full-rate recording within the fit's own standard errors (every
    accel and gyro parameter; scales and biases compared per native
    count: the capture's over N);
 3. sins-calib --method thermal and --method noise accept the capture,
    with the capture's own calibration (in the board's units) as --base;
    the files sins-calib writes from a capture are in the board's units;
 4. bad logs: a malformed line, a wrong CRC, a lost frame, a lost
    interval, two streams, no stream: `FILE:LINE: reason`, exit 2, no
    file written.

usage: test_raw_capture.py BIN_DIR SOURCE_DIR
"""
import json
import math
import os
import random
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tempfile

import canlib  # noqa: E402  (the tests' own CAN helpers: the CRC)

BIN = sys.argv[1]
SRC = sys.argv[2]
N = 5


def native_fs():
    """The firmware's native full scales (hal/drivers/icm42688/icm42688.h),
    as sins-can record takes them (one ICM_FS_COUNTS for both where the
    header has one)."""
    import re
    h = open(os.path.join(SRC, "hal/drivers/icm42688/icm42688.h")).read()
    one = re.search(r"#define ICM_FS_COUNTS (\d+)", h)
    a = re.search(r"#define ICM_ACCEL_FS_COUNTS (\d+)", h) or one
    g = re.search(r"#define ICM_GYRO_FS_COUNTS (\d+)", h) or one
    return int(a.group(1)), int(g.group(1))
fails = 0


def check(ok, what):
    global fails
    print("%s: %s" % ("ok" if ok else "FAIL", what))
    if not ok:
        fails += 1


def run(*args, ok=True):
    p = subprocess.run(list(args), capture_output=True, text=True)
    if ok and p.returncode != 0:
        sys.exit("FAIL: %s: exit %d\n%s%s" % (" ".join(args), p.returncode, p.stdout, p.stderr))
    return p


def read_rec(path):
    meta, rows, cols = {}, [], None
    for line in open(path):
        line = line.rstrip("\n")
        if line.startswith("#"):
            if "=" in line:
                k, v = line[2:].split("=", 1)
                meta[k] = v
            continue
        if cols is None:
            cols = line.split(",")
            continue
        rows.append([int(x) for x in line.split(",")])
    return meta, cols, rows


def cmd_line(t_s, code, aux, ctr):
    fid = 0x110
    d = bytearray(8)
    d[0], d[1], d[2] = code, (ctr & 15) << 4, aux
    d[7] = canlib.frame_crc(fid, d)
    return "(%d.%06d) can0 %03X#%s" % (int(t_s), round((t_s % 1) * 1e6), fid, d.hex().upper())


tmp = tempfile.mkdtemp(prefix="sins_raw_")
rng = random.Random(21)
# the board: native units, each sensor with its own errors (as scripts/demo.sh)
board = {
    "rate_hz": 1000, "accel_lsb_per_g": 8192, "gyro_lsb_per_dps": 131,
    "accel_fs_counts": 131071, "gyro_fs_counts": 262143, "board_radius_m": 0.02,
    "accel": {"all": {"noise_density": 120, "bias_rw": 0.02},
              "x": {"misalign_deg": [0, 0.8, -0.5], "scale_err": 0.018, "bias": 124},
              "y": {"misalign_deg": [0.6, 0, 0.9], "scale_err": -0.012, "bias": -170},
              "z": {"misalign_deg": [-0.7, 0.4, 0], "scale_err": 0.009, "bias": 80},
              "0": {"misalign_deg": [1.1, -0.6, 0.3], "scale_err": -0.021, "bias": -110}},
    "gyro": {"all": {"noise_density": 5},
             "x": {"misalign_deg": [0, 0.5, 0.3], "scale_err": 0.011, "bias": 112},
             "y": {"misalign_deg": [0.4, 0, -0.6], "scale_err": -0.007, "bias": -176},
             "z": {"misalign_deg": [0.2, -0.5, 0], "scale_err": 0.006, "bias": 72},
             "0": {"misalign_deg": [-0.5, 0.3, 0.6], "scale_err": 0.014, "bias": -96}},
}
segs = [{"type": "static", "face_up": "+z", "duration_s": 3}]
for _ in range(30):
    segs.append({"type": "static", "move_s": 1.5, "duration_s": 3,
                 "rpy_deg": [round(rng.uniform(-180, 180), 1), round(rng.uniform(-85, 85), 1),
                             round(rng.uniform(-180, 180), 1)]})
sc = {"format": "sins-scenario/1", "name": "raw capture: 30 poses turned by hand", "seed": 2121,
      "temperature": {"profile": "warmup", "start_c": 15, "end_c": 60, "tau_s": 45,
                      "lag_s": [2, 3, 4, 8]},
      "segments": segs}
sc.update(board)
scen = os.path.join(tmp, "hand.scenario.json")
json.dump(sc, open(scen, "w"), indent=1)
full = os.path.join(tmp, "hand.csv")
run(os.path.join(BIN, "sins-sim"), scen, "-o", full)

# RAW 5 with the first row: the stream starts with the second sample
can_in = os.path.join(tmp, "in.log")
with open(can_in, "w") as f:
    f.write(cmd_line(0.0, 11, N, 1) + "\n")
can_out = os.path.join(tmp, "out.log")
run(os.path.join(BIN, "sins-replay"), full, "-o", os.path.join(tmp, "out.csv"), "--can-in", can_in,
    "--can-out", can_out)
cap = os.path.join(tmp, "cap.csv")
p = run(os.path.join(BIN, "sins-can"), "record", "--log", can_out, "-o", cap)
print(p.stderr.strip())

# ---- 1. the capture against the recording ---------------------------------
fmeta, fcols, frows = read_rec(full)
cmeta, ccols, crows = read_rec(cap)
check(ccols == fcols, "the capture has the recording's columns (%s)" % ",".join(ccols))
check(cmeta.get("accel_lsb_per_g") == "40960" and cmeta.get("gyro_lsb_per_dps") == "655"
      and cmeta.get("accel_fs_counts") == str(N * native_fs()[0])
      and cmeta.get("gyro_fs_counts") == str(N * native_fs()[1])
      and cmeta.get("rate_hz") == "200" and cmeta.get("raw_decim") == "5",
      "header: N x the native sensitivity and full scale, rate 200 Hz, raw_decim 5 (%s)"
      % {k: cmeta.get(k) for k in ("rate_hz", "accel_lsb_per_g", "gyro_lsb_per_dps", "accel_fs_counts",
                                   "gyro_fs_counts", "raw_decim")})
ti = [fcols.index(c) for c in fcols if c.startswith("temp_")]
nexp = (len(frows) - 1) // N
bad = 0
for k, row in enumerate(crows):
    grp = frows[1 + N * k: 1 + N * (k + 1)]
    exp = [grp[-1][0]] + [sum(r[j] for r in grp) for j in range(1, len(fcols))]
    for j in ti:  # the mean, rounded half away from zero, then 0.05 C (the frame's), in cdeg
        m = sum(r[j] for r in grp) / N
        cd = int(math.copysign(math.floor(abs(m) + 0.5), m))
        exp[j] = int(math.copysign(math.floor(abs(cd) / 5 + 0.5), cd)) * 5
    bad += row != exp
check(len(crows) == nexp and bad == 0,
      "%d rows (%d expected), each the sums of five recording rows, t_us the fifth's, temperature their "
      "mean (%d rows differ)" % (len(crows), nexp, bad))

# ---- 2. lsq: the capture's calibration is the full rate's ------------------
def lsq(rec, out):
    run(os.path.join(BIN, "sins-calib"), rec, "--method", "lsq", "-o", out)
    return json.load(open(out))


cf = lsq(full, os.path.join(tmp, "full.cal.json"))
cc = lsq(cap, os.path.join(tmp, "cap.cal.json"))
pf, pc = cf["report"]["params"], cc["report"]["params"]
# accel: k_yx, k_zx, k_zy (unitless), s (counts/(m/s^2)), b (counts): the
# capture's counts are N native counts
worst = 0.0
for j, name in enumerate(pf["names"]):
    u = N if name[0] in "sb" else 1
    z = abs(pc["p"][j] / u - pf["p"][j]) / pf["stderr"][j]
    worst = max(worst, z)
    check(z <= 1.0, "accel %s: capture %.6g, full rate %.6g +- %.3g (%.2f standard errors)"
          % (name, pc["p"][j] / u, pf["p"][j], pf["stderr"][j], z))
gnames = pf.get("gyro_names") or ["gyro_%d" % j for j in range(len(pf["gyro_stderr"]))]
gkeys = [k for k in pf if k.startswith("gyro_p") or k == "gyro_params"]
check(len(pf["gyro_stderr"]) == len(pc["gyro_stderr"]), "both fit the gyro triad")
gp_f = pf[gkeys[0]] if gkeys else None
gp_c = pc[gkeys[0]] if gkeys else None
if gp_f is not None:
    for j, se in enumerate(pf["gyro_stderr"]):
        name = gnames[j] if j < len(gnames) else str(j)
        u = N if name.startswith("s") or name.startswith("b") else 1
        z = abs(gp_c[j] / u - gp_f[j]) / se
        worst = max(worst, z)
        check(z <= 1.0, "gyro %s: capture %.6g, full rate %.6g +- %.3g (%.2f standard errors)"
              % (name, gp_c[j] / u, gp_f[j], se, z))
print("worst difference: %.2f standard errors" % worst)
# the capture's calibration file is in the board's units (raw_decim: sins-calib
# writes scale / N, bias / N), so sins-can upload puts it in force as it is
names = pf["names"]
for j, tri in enumerate("xyz"):
    for what, k in (("scale", names.index("s_" + tri)), ("bias", names.index("b_" + tri))):
        a, b = cc["accel"][what][j], cf["accel"][what][j]
        check(abs(a - b) <= pf["stderr"][k], "cap.cal.json accel %s %s: %.6g, full rate %.6g +- %.3g (board units)"
              % (what, tri, a, b, pf["stderr"][k]))
for j in range(4):
    a, b = cc["gyro"]["scale"][j], cf["gyro"]["scale"][j]
    check(abs(a / b - 1) < 1e-4, "cap.cal.json gyro scale %d: %.6g, full rate %.6g (board units)" % (j, a, b))
    a, b = cc["accel"]["noise"][j], cf["accel"]["noise"][j]
    check(abs(a / b - 1) < 0.1, "cap.cal.json accel noise %d: %.4g counts, full rate %.4g (one sample at 1 kHz)"
          % (j, a, b))

# ---- 3. thermal and noise take the capture as it is ------------------------
p = run(os.path.join(BIN, "sins-calib"), cap, "--method", "thermal", "--base", os.path.join(tmp, "cap.cal.json"),
        "-o", os.path.join(tmp, "cap.th.json"), ok=False)
check(p.returncode == 0, "sins-calib --method thermal accepts the capture (exit %d: %s)"
      % (p.returncode, (p.stderr.strip().splitlines() or [""])[-1]))
# noise: a board at rest, captured the same way
still = dict(sc, name="raw capture: at rest", seed=2122, segments=[{"type": "static", "face_up": "+z",
                                                                    "duration_s": 60}])
still.pop("temperature")
json.dump(still, open(os.path.join(tmp, "still.scenario.json"), "w"), indent=1)
run(os.path.join(BIN, "sins-sim"), os.path.join(tmp, "still.scenario.json"), "-o", os.path.join(tmp, "still.csv"))
run(os.path.join(BIN, "sins-replay"), os.path.join(tmp, "still.csv"), "-o", os.path.join(tmp, "still.out.csv"),
    "--can-in", can_in, "--can-out", os.path.join(tmp, "still.log"))
run(os.path.join(BIN, "sins-can"), "record", "--log", os.path.join(tmp, "still.log"), "-o",
    os.path.join(tmp, "still.cap.csv"))
p = run(os.path.join(BIN, "sins-calib"), os.path.join(tmp, "still.cap.csv"), "--method", "noise", "--base",
        os.path.join(tmp, "cap.cal.json"), "-o", os.path.join(tmp, "cap.noise.json"), ok=False)
check(p.returncode == 0, "sins-calib --method noise accepts a capture at rest (exit %d: %s)"
      % (p.returncode, (p.stderr.strip().splitlines() or [""])[-1]))

# ---- 4. bad logs ----------------------------------------------------------
lines = open(can_out).read().splitlines()
raw_idx = [i for i, l in enumerate(lines) if l.split()[2][:3] in ("116", "117", "118", "119", "11A", "11B")
           and len(l.split()[2].split("#")[0]) == 3]


def bad_log(name, edit, want):
    ls = list(lines)
    edit(ls)
    path = os.path.join(tmp, name + ".log")
    open(path, "w").write("\n".join(ls) + "\n")
    out = os.path.join(tmp, name + ".csv")
    p = run(os.path.join(BIN, "sins-can"), "record", "--log", path, "-o", out, ok=False)
    err = p.stderr.strip()
    check(p.returncode == 2 and err.startswith(path) and want in err and not os.path.exists(out),
          "%s: exit %d, '%s'" % (name, p.returncode, err))


def spoil_crc(ls):
    i = raw_idx[40]
    head, data = ls[i].rsplit("#", 1)
    ls[i] = head + "#" + data[:-2] + "%02X" % (int(data[-2:], 16) ^ 1)


def short(ls):
    i = raw_idx[41]
    ls[i] = ls[i][:-2]


def second_stream(ls):
    # the same log again later: a START flag in the middle
    last_t = float(ls[-1].split()[0].strip("()"))
    for l in [lines[i] for i in raw_idx[:60]]:
        t = float(l.split()[0].strip("()")) + last_t + 1.0
        ls.append("(%.6f) %s %s" % (t, l.split()[1], l.split()[2]))


bad_log("malformed", lambda ls: ls.insert(raw_idx[10], "(1.0) can0 zz#00"), "not a candump -L line")
bad_log("crc", spoil_crc, "CRC-8 wrong")
bad_log("dlc", short, "data bytes (8 expected)")
def drop(first, count):
    def edit(ls):
        for i in sorted(raw_idx[first:first + count], reverse=True):
            ls.pop(i)
    return edit


bad_log("lost_frame", drop(62, 1), "frames lost")
bad_log("lost_interval", drop(60, 6), "1 interval(s) lost")
bad_log("lost_16_intervals", drop(60, 6 * 16), "a gap of")
bad_log("two_streams", second_stream, "a second raw stream")
bad_log("no_stream", lambda ls: [ls.pop(i) for i in reversed(raw_idx)], "too few")
p = run(os.path.join(BIN, "sins-can"), "record", "--log", os.path.join(tmp, "none.log"), "-o",
        os.path.join(tmp, "x.csv"), ok=False)
check(p.returncode == 2 and "cannot open" in p.stderr, "a missing log: exit 2 (%s)" % p.stderr.strip())

if fails:
    sys.exit("%d check(s) failed" % fails)
print("all checks passed")
