#!/usr/bin/python3
"""The detector with the noise model (docs/fdi.md section 1, "bias wander"):
a board whose biases wander as its Allan parameters allow raises no parity
alarm, while a drift fault of 0.1 sigma/s is still found within 60 s.

1. A 100 Hz board with white noise, bias instability and random walk on
   every sensor (sins-sim). Its noise is characterised on a 2-hour still
   recording (sins-calib --method noise, base: the true geometry), so the
   detector is given fitted B and K, not the generator's.
2. Fresh one-hour still recordings (other seeds), replayed through the
   firmware (sins-replay): with the fitted calibration no parity alarm;
   with the same calibration less its "allan" blocks (the white noise
   only) the wander raises alarms (so the test can fail).
3. A drift of 0.1 sigma/s on a sensor from t = 1800 s (the allowance has
   grown for half an hour): detected (parity, isolation or not-trusted
   flag of its quad) within 60 s, on an axis sensor and the diagonal of
   each quad.
  test_fdi_wander.py BIN_DIR"""
import json
import math
import os
import subprocess
import sys
import tempfile

passed = failed = 0
RATE = 100


def check(cond, what):
    global passed, failed
    passed += bool(cond)
    failed += not cond
    print(("ok   " if cond else "FAIL ") + what)


BOARD = {
    "rate_hz": RATE, "accel_lsb_per_g": 4096, "gyro_lsb_per_dps": 131,
    "accel": {"all": {"noise_counts": 3.5, "bias_instability": 40, "random_walk": 5.5},
              "x": {"misalign_deg": [0, 0.4, -0.3], "scale_err": 0.01, "bias": 30, "random_walk": 6.5},
              "y": {"misalign_deg": [0.3, 0, 0.5], "scale_err": -0.008, "bias": -45},
              "z": {"misalign_deg": [-0.2, 0.3, 0], "scale_err": 0.006, "bias": 20, "noise_counts": 3.0},
              "0": {"misalign_deg": [0.5, -0.3, 0.2], "scale_err": -0.012, "bias": -25, "random_walk": 4.5}},
    "gyro": {"all": {"noise_counts": 3.0, "bias_instability": 4, "random_walk": 32},
             "x": {"misalign_deg": [0, 0.3, 0.2], "scale_err": 0.007, "bias": 40, "random_walk": 38},
             "y": {"misalign_deg": [0.2, 0, -0.4], "scale_err": -0.005, "bias": -60},
             "z": {"misalign_deg": [0.1, -0.3, 0], "scale_err": 0.004, "bias": 25, "noise_counts": 2.5},
             "0": {"misalign_deg": [-0.3, 0.2, 0.4], "scale_err": 0.009, "bias": -30, "random_walk": 28}}}


def sim(bin_dir, tmp, name, seed, seconds, faults=(), cal_out=None, face="+z"):
    sc = {"format": "sins-scenario/1", "name": name, "seed": seed,
          "initial": {"face_up": face},
          "segments": [{"type": "static", "face_up": face, "duration_s": seconds}],
          "faults": list(faults)}
    sc.update(BOARD)
    scn = os.path.join(tmp, name + ".json")
    rec = os.path.join(tmp, name + ".csv")
    json.dump(sc, open(scn, "w"))
    cmd = [bin_dir + "/sins-sim", scn, "-o", rec]
    if cal_out:
        cmd += ["--cal-out", cal_out]
    subprocess.run(cmd, check=True)
    return rec


def replay(bin_dir, tmp, rec, cal):
    out = rec + ".out.csv"
    subprocess.run([bin_dir + "/sins-replay", "--cal", cal, rec, "-o", out], check=True)
    rows = []
    with open(out) as f:
        next(f)
        for ln in f:
            p = ln.rsplit(",", 1)
            rows.append((int(ln[:ln.index(",")]), int(p[1], 16)))
    os.unlink(out)
    return rows


ACCEL_BITS = 0x1 | (0xF << 4) | (1 << 19)   # parity, isolated x..0, not trusted
GYRO_BITS = 0x2 | (0xF << 8) | (1 << 20)


def alarms(rows):
    """Rising edges of the parity flags (bits 0, 1) per quad."""
    n = [0, 0]
    prev = 0
    for _, fl in rows:
        for q in (0, 1):
            b = 1 << q
            if fl & b and not prev & b:
                n[q] += 1
        prev = fl
    return n


def main():
    bin_dir = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        true_cal = os.path.join(tmp, "true.cal.json")
        still = sim(bin_dir, tmp, "still2h", 101, 7200, cal_out=true_cal)
        fitted = os.path.join(tmp, "fitted.cal.json")
        subprocess.run([bin_dir + "/sins-calib", still, "--method", "noise", "--base", true_cal, "-o", fitted],
                       check=True, stdout=subprocess.DEVNULL)
        os.unlink(still)
        cal = json.load(open(fitted))
        plain = os.path.join(tmp, "plain.cal.json")
        p = json.loads(json.dumps(cal))
        for t in ("accel", "gyro"):
            del p[t]["allan"]
        json.dump(p, open(plain, "w"))

        # 2. wandering, healthy: no alarm with the model; alarms without it
        plain_alarms = 0
        for seed in (201, 202, 203):
            rec = sim(bin_dir, tmp, "run%d" % seed, seed, 3600, face=["+z", "-x", "+y"][seed % 3])
            a_fit = alarms(replay(bin_dir, tmp, rec, fitted))
            a_plain = alarms(replay(bin_dir, tmp, rec, plain))
            os.unlink(rec)
            plain_alarms += sum(a_plain)
            check(a_fit == [0, 0], "seed %d, 1 h still, wandering biases, with the noise model: parity alarms "
                  "accel %d, gyro %d (target 0); white noise only: %d, %d" % (seed, a_fit[0], a_fit[1],
                                                                             a_plain[0], a_plain[1]))
        check(plain_alarms > 0, "without the noise model the same wander raises alarms (%d): the test can fail"
              % plain_alarms)

        # 3. drift 0.1 sigma/s from 1800 s, found within 60 s
        t0 = 1800.0
        for k, sensor in enumerate(("accel.y", "accel.0", "gyro.x", "gyro.0")):
            tri, idx = sensor.split(".")
            j = "xyz0".index(idx)
            sigma = cal[tri]["noise"][j]  # counts per sample (the calibration's, from N)
            sign = -1.0 if k % 2 else 1.0
            fault = {"sensor": sensor, "kind": "drift", "t_s": t0, "value": sign * 0.1 * sigma}
            rec = sim(bin_dir, tmp, "drift%d" % k, 300 + k, t0 + 120, faults=[fault])
            rows = replay(bin_dir, tmp, rec, fitted)
            os.unlink(rec)
            bits = ACCEL_BITS if tri == "accel" else GYRO_BITS
            early = any(fl & bits for t, fl in rows if t < t0 * 1e6)
            hit = next((t for t, fl in rows if t >= t0 * 1e6 and fl & bits), None)
            delay = (hit * 1e-6 - t0) if hit is not None else float("inf")
            check(not early and delay <= 60.0,
                  "%s drift %+.3f counts/s (0.1 sigma/s) from %.0f s: found after %.1f s (target 60 s)%s"
                  % (sensor, fault["value"], t0, delay, "; FLAGGED BEFORE IT" if early else ""))
    print("%d passed, %d failed" % (passed, failed))
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
