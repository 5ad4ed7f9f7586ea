"""sins-calib's overlapping Allan deviation against allantools' oadev (PyPI,
pinned in scripts/requirements-allan.txt, installed into build/venv-allan by
scripts/install-deps.sh test) on the same calibrated series.

A 2-hour 100 Hz still sins-sim recording with white noise, bias instability
and random walk on every sensor (and a warm-up with a thermal model in the
base: the series is (m - bias(T)) / scale(T)) is calibrated with
--method noise; here the recording is read again, the same series
y_i = (m_i - bias_i(T)) / scale_i(T) is formed from the base calibration,
and allantools.oadev(y, rate, "freq", taus=[1, 10, 100]) must agree with the
"adev" curves in the output within 1 % (target; they are the same estimator,
so the difference is rounding).
  <venv python> test_allantools.py BIN_DIR"""
import json
import math
import os
import subprocess
import sys
import tempfile

import numpy as np

try:
    import allantools
except ImportError as e:
    print("FAIL allantools is not importable (%s): run scripts/install-deps.sh test" % e)
    print("0 passed, 1 failed")
    sys.exit(1)

passed = failed = 0


def check(cond, what):
    global passed, failed
    passed += bool(cond)
    failed += not cond
    print(("ok   " if cond else "FAIL ") + what)


def read_rec(path):
    skip = 0
    with open(path) as f:
        for line in f:
            skip += 1
            if not line.startswith("#"):
                cols = line.strip().split(",")
                break
    data = np.loadtxt(path, delimiter=",", skiprows=skip, dtype=np.int64)
    return {c: data[:, k] for k, c in enumerate(cols)}


def series(rec, quad, j, name):
    """(m - bias(T)) / scale(T) of sensor j, the model of docs/formats.md."""
    m = rec[name].astype(np.float64)
    th = quad.get("thermal")
    if th is None:
        return (m - quad["bias"][j]) / quad["scale"][j]
    site = "temp_" + "xyz0"[j]
    dT = rec[site].astype(np.float64) * 0.01 - th["t_ref_c"]
    b = np.full_like(m, quad["bias"][j])
    k = np.ones_like(m)
    for d, c in enumerate(th["bias_poly"][j]):
        b += c * dT ** (d + 1)
    for d, c in enumerate(th["scale_poly"][j]):
        k += c * dT ** (d + 1)
    return (m - b) / (quad["scale"][j] * k)


def one(bin_dir, tmp, label, scenario, base_edit):
    scn = os.path.join(tmp, "s.json")
    rec = os.path.join(tmp, "s.csv")
    tcal = os.path.join(tmp, "true.json")
    out = os.path.join(tmp, "noise.json")
    json.dump(scenario, open(scn, "w"))
    subprocess.run([bin_dir + "/sins-sim", scn, "-o", rec, "--cal-out", tcal], check=True)
    if base_edit:
        cal = json.load(open(tcal))
        base_edit(cal)
        json.dump(cal, open(tcal, "w"))
        base_edit(None, rec)
    subprocess.run([bin_dir + "/sins-calib", rec, "--method", "noise", "--base", tcal, "-o", out],
                   check=True, stdout=subprocess.DEVNULL)
    res = json.load(open(out))
    base = json.load(open(tcal))
    r = read_rec(rec)
    rate = scenario["rate_hz"]
    worst = 0.0
    raw_diff = 0.0  # what the thermal model changes (0 without one)
    for tri, cols in (("accel", ("ax", "ay", "az", "a0")), ("gyro", ("gx", "gy", "gz", "g0"))):
        al = res[tri]["allan"]
        taus = al["tau_s"]
        for j, c in enumerate(cols):
            y = series(r, base[tri], j, c)
            t, ad, _, _ = allantools.oadev(y, rate=rate, data_type="freq", taus=[1.0, 10.0, 100.0])
            for tk, a in zip(t, ad):
                k = min(range(len(taus)), key=lambda i: abs(taus[i] - tk))
                mine = al["adev"][j][k]
                worst = max(worst, abs(mine / a - 1.0))
            if "thermal" in base[tri]:
                plain = dict(base[tri])
                del plain["thermal"]
                _, ad0, _, _ = allantools.oadev(series(r, plain, j, c), rate=rate, data_type="freq", taus=[100.0])
                raw_diff = max(raw_diff, abs(ad0[0] / ad[-1] - 1.0))
    check(worst < 0.01, "%s: adev at tau 1, 10, 100 s within 1 %% of allantools %s oadev (worst %.2e)"
          % (label, allantools.__version__, worst))
    if base_edit:
        check(raw_diff > 0.1, "%s: the thermal model matters (adev at 100 s without it off by %.0f %%)"
              % (label, 100 * raw_diff))


def main():
    bin_dir = sys.argv[1]
    board = {"accel": {"all": {"noise_counts": 3.0, "random_walk": 6.0, "bias_instability": 60.0},
                       "y": {"scale_err": 0.01, "bias": 50}},
             "gyro": {"all": {"noise_counts": 2.0, "random_walk": 40.0, "bias_instability": 20.0},
                      "0": {"scale_err": -0.01, "bias": -7}}}
    sc = {"format": "sins-scenario/1", "name": "allantools", "rate_hz": 100, "seed": 77,
          "segments": [{"type": "static", "face_up": "+z", "duration_s": 7200.0}]}
    sc.update(board)
    with tempfile.TemporaryDirectory() as tmp:
        one(bin_dir, tmp, "2 h at 100 Hz, white + flicker + random walk", sc, None)

        # a warm-up: temperature columns added to the recording, a thermal
        # model in the base (the series depends on T sample by sample)
        def warm(cal, rec=None):
            if cal is not None:
                for tri in ("accel", "gyro"):
                    cal[tri]["thermal"] = {"t_ref_c": 25.0,
                                           "bias_poly": [[0.8, -0.01], [-0.5], [0.3, 0.002], [1.1]],
                                           "scale_poly": [[5e-5], [-3e-5, 1e-7], [2e-5], [0.0]]}
                return
            lines = open(rec).read().split("\n")
            outl, k = [], 0
            for ln in lines:
                if ln.startswith("#") or not ln:
                    outl.append(ln)
                elif ln.startswith("t_us"):
                    outl.append(ln + ",temp_x,temp_y,temp_z,temp_0")
                else:
                    tt = k / 100.0
                    temps = [int(round(100 * (20.0 + 25.0 * (1 - math.exp(-tt / (900.0 + 60 * s)))))) for s in range(4)]
                    outl.append(ln + "," + ",".join(str(v) for v in temps))
                    k += 1
            open(rec, "w").write("\n".join(outl))

        sc2 = dict(sc, seed=78, segments=[{"type": "static", "face_up": "-y", "duration_s": 3600.0}])
        one(bin_dir, tmp, "1 h warm-up with a thermal model in the base", sc2, warm)
    print("%d passed, %d failed" % (passed, failed))
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
