#!/usr/bin/python3
"""sins-calib --method noise against the truth of sins-sim still recordings
(docs/calibration.md, "Noise characterisation").

Each case draws a board (per sensor: white noise, random walk and, in the
flicker cases, bias instability) from its own seed, simulates a still
recording, calibrates it with the true calibration as --base, and compares
the fitted N, K (and B) with the truth:
  N_true = sqrt(sigma^2 + 1/12) / scale * sqrt(dt)   (white noise and rounding)
  K_true = the random walk in SI units, B_true = the bias instability in SI.
Targets (issue 16): N within 5 %, K within 50 % on 2-hour 100 Hz records;
B within 35 % where the flicker floor is the curve's lowest part.
  test_noise_sim.py BIN_DIR [CASES]"""
import json
import math
import os
import random
import subprocess
import sys
import tempfile

G = 9.80665
DEG = math.pi / 180.0
passed = failed = 0


def check(cond, what):
    global passed, failed
    if cond:
        passed += 1
        print("ok   " + what)
    else:
        failed += 1
        print("FAIL " + what)


def run(cmd):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        print("command failed (%d): %s\n%s" % (p.returncode, " ".join(cmd), p.stderr))
    return p


def board(rng, flicker):
    """A sensor set: per sensor noise_counts, random_walk (physical units),
    optional bias_instability (physical units)."""
    acc, gyr = {}, {}
    for name in ("x", "y", "z", "0"):
        a = {"noise_counts": round(rng.uniform(1.5, 6.0), 2),
             "random_walk": round(rng.uniform(3.0, 12.0), 2),        # ug/sqrt(s)
             "scale_err": round(rng.uniform(-0.02, 0.02), 4), "bias": rng.randint(-90, 90)}
        g = {"noise_counts": round(rng.uniform(1.0, 4.0), 2),
             "random_walk": round(rng.uniform(25.0, 90.0), 1),       # deg/h/sqrt(h)
             "scale_err": round(rng.uniform(-0.02, 0.02), 4), "bias": rng.randint(-30, 30)}
        if flicker:  # the floor between the white noise and a random walk below it
            a["bias_instability"] = round(rng.uniform(30.0, 80.0), 1)   # ug
            a["random_walk"] = round(rng.uniform(0.3, 1.0), 2)
            a["noise_counts"] = round(rng.uniform(2.0, 5.0), 2)
            g["bias_instability"] = round(rng.uniform(10.0, 30.0), 1)   # deg/h
            g["random_walk"] = round(rng.uniform(2.0, 6.0), 2)
            g["noise_counts"] = round(rng.uniform(1.0, 3.0), 2)
        acc[name], gyr[name] = a, g
    return acc, gyr


def truth(sc, cal):
    rate = sc["rate_hz"]
    out = {}
    for tri, bu, ku in (("accel", 1e-6 * G, 1e-6 * G), ("gyro", DEG / 3600.0, DEG / 3600.0 / 60.0)):
        for j, name in enumerate(("x", "y", "z", "0")):
            s = sc[tri][name]
            scale = cal[tri]["scale"][j]
            out["%s.%s" % (tri, name)] = dict(
                N=math.sqrt(s["noise_counts"] ** 2 + 1.0 / 12.0) / scale / math.sqrt(rate),
                K=s["random_walk"] * ku, B=s.get("bias_instability", 0.0) * bu, scale=scale)
    return out


def case(bin_dir, tmp, seed, hours, rate, flicker):
    rng = random.Random(1000 + seed)
    acc, gyr = board(rng, flicker)
    sc = {"format": "sins-scenario/1", "name": "noise truth %d" % seed, "rate_hz": rate,
          "seed": 5000 + seed, "accel": acc, "gyro": gyr,
          "initial": {"face_up": "+z"},
          "segments": [{"type": "static", "rpy_deg": [rng.uniform(-20, 20), rng.uniform(-20, 20), 0],
                        "duration_s": hours * 3600.0}]}
    scn = os.path.join(tmp, "s%d.json" % seed)
    rec = os.path.join(tmp, "s%d.csv" % seed)
    tcal = os.path.join(tmp, "s%d.true.json" % seed)
    out = os.path.join(tmp, "s%d.noise.json" % seed)
    json.dump(sc, open(scn, "w"))
    if run([bin_dir + "/sins-sim", scn, "-o", rec, "--cal-out", tcal]).returncode != 0:
        check(False, "sins-sim case %d" % seed)
        return
    p = run([bin_dir + "/sins-calib", rec, "--method", "noise", "--base", tcal, "-o", out])
    os.unlink(rec)
    if p.returncode != 0:
        check(False, "sins-calib --method noise case %d" % seed)
        return
    cal = json.load(open(out))
    tr = truth(sc, json.load(open(tcal)))
    label = "%s %g h at %d Hz, seed %d" % ("white + flicker + random walk" if flicker else
                                          "white + random walk", hours, rate, seed)
    worst = {"N": 0.0, "K": 0.0, "B": 0.0}
    bad = {"N": [], "K": [], "B": [], "noise": []}
    for tri in ("accel", "gyro"):
        al = cal[tri]["allan"]
        for j, name in enumerate(("x", "y", "z", "0")):
            sn = "%s.%s" % (tri, name)
            t = tr[sn]
            n, k, b = al["white"][j], al["random_walk"][j], al["bias_instability"][j]
            en, ek = n / t["N"] - 1.0, k / t["K"] - 1.0
            worst["N"] = max(worst["N"], abs(en))
            worst["K"] = max(worst["K"], abs(ek))
            if abs(en) > 0.05:
                bad["N"].append("%s %+.1f%%" % (sn, 100 * en))
            print("     %s N %+.2f%% K %+.1f%% (K truth %.3g, K sqrt(tau/3) = N/sqrt(tau) at %.0f s)%s" % (
                sn, 100 * en, 100 * ek, t["K"], math.sqrt(3.0) * t["N"] / t["K"],
                (" B %+.1f%%" % (100 * (b / t["B"] - 1.0))) if flicker else ""))
            if abs(ek) > 0.5 and not flicker:  # flicker cases: the walk stays below the floor
                bad["K"].append("%s %+.0f%%" % (sn, 100 * ek))
            if flicker:
                eb = b / t["B"] - 1.0
                worst["B"] = max(worst["B"], abs(eb))
                if abs(eb) > 0.35:
                    bad["B"].append("%s %+.0f%%" % (sn, 100 * eb))
            noise = cal[tri]["noise"][j]
            if abs(noise / (n * math.sqrt(rate) * t["scale"]) - 1.0) > 1e-9:
                bad["noise"].append(sn)
    check(not bad["N"], "%s: N within 5 %% of the truth (worst %.2f %%) %s" % (label, 100 * worst["N"], bad["N"]))
    if not flicker:
        check(not bad["K"], "%s: K within 50 %% of the truth (worst %.1f %%) %s" % (label, 100 * worst["K"], bad["K"]))
    if flicker:
        check(not bad["B"], "%s: B within 35 %% of the truth (worst %.1f %%) %s" % (label, 100 * worst["B"], bad["B"]))
    check(not bad["noise"], "%s: noise per sample = N sqrt(rate) scale %s" % (label, bad["noise"]))
    taus = cal["accel"]["allan"]["tau_s"]
    want = [t for t in (1.0, 10.0, 100.0, 1000.0) if t <= hours * 360.0]
    check(all(any(abs(x - t) < 1e-9 for x in taus) for t in want) and abs(taus[0] - 1.0 / rate) < 1e-12
          and taus[-1] <= hours * 360.0 + 1e-9,
          "%s: tau from one sample to a tenth of the record, with %s s" % (label, want))


def main():
    bin_dir = sys.argv[1]
    cases = sys.argv[2].split(",") if len(sys.argv) > 2 else ["1", "2", "3", "f4", "f5"]
    with tempfile.TemporaryDirectory() as tmp:
        for c in cases:
            fl = c.startswith("f")
            case(bin_dir, tmp, int(c.lstrip("f")), 2.0, 100, fl)
    print("%d passed, %d failed" % (passed, failed))
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
