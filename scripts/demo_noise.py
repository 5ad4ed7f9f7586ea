#!/usr/bin/python3 -I
"""make demo, section 4: noise characterisation (docs/calibration.md, "Noise
characterisation"). The demo board (its JSON from scripts/demo.sh) gets the
slow noise of its datasheet (bias instability, random walk), rests for 30
minutes, and sins-calib --method noise --base CAL.json measures its Allan
deviation: the table (fitted against the simulated truth) and
OUT/allan_accel.png, OUT/allan_gyro.png. Then the detector on that
recording with and without the noise model.
  demo_noise.py BIN OUT SEED BOARD_JSON_FRAGMENT BASE_CAL
Prints the section on stdout, progress on stderr."""
import json
import math
import os
import subprocess
import sys

G = 9.80665
DEG = math.pi / 180.0


def main():
    bin_dir, out, seed, board, base = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4], sys.argv[5]
    sc = json.loads("{" + board + "}")
    # the datasheet's slow noise (beside the white noise and the accel bias_rw the board has)
    sc["accel"]["all"].update({"bias_instability": 40.0})
    sc["gyro"]["all"].update({"bias_instability": 8.0, "random_walk": 30.0})
    sc.update({"format": "sins-scenario/1", "name": "demo: 30 minutes at rest", "seed": seed + 3,
               "initial": {"face_up": "+z"},
               "segments": [{"type": "static", "face_up": "+z", "duration_s": 1800}]})
    scn = os.path.join(out, "still.scenario.json")
    rec = os.path.join(out, "still.csv")
    json.dump(sc, open(scn, "w"), indent=1)
    print("demo: simulating 30 minutes at rest (%d Hz, slow noise of the datasheet)" % sc["rate_hz"],
          file=sys.stderr)
    tcal = os.path.join(out, "still.true.cal.json")
    subprocess.run([bin_dir + "/sins-sim", scn, "-o", rec, "--cal-out", tcal], check=True)
    print("demo: sins-calib --method noise (Allan deviation, N, B, K) with --plot", file=sys.stderr)
    ncal = os.path.join(out, "noise.cal.json")
    with open(os.path.join(out, "calib_noise.txt"), "w") as f:
        subprocess.run([bin_dir + "/sins-calib", rec, "--method", "noise", "--base", base, "-o", ncal,
                        "--plot", out], check=True, stdout=f)
    cal = json.load(open(ncal))
    true = json.load(open(tcal))
    rate = sc["rate_hz"]

    print()
    print("4. Noise characterisation (30 minutes at rest, sins-calib --method noise; report in calib_noise.txt)")
    print("   fitted (sim truth): N white noise, B bias instability, K random walk; adev at 1 / 10 / 100 s")
    print("    %-8s %-26s %-22s %-24s %s" % ("sensor", "N", "B", "K", "adev 1 / 10 / 100 s"))
    rep = {s["sensor"]: s for s in cal.get("report", {}).get("sensors", [])}
    unresolved = []
    for tri in ("accel", "gyro"):
        al = cal[tri]["allan"]
        taus = al["tau_s"]
        if tri == "accel":
            fn = fb = fk = 1e6 / G
            un, ub, uk = "ug/rtHz", "ug", "ug/rts"
        else:
            fn, fb, fk = 60.0 / DEG, 3600.0 / DEG, 3600.0 * 60.0 / DEG
            un, ub, uk = "deg/rth", "deg/h", "deg/h/rth"
        for j, s in enumerate("xyz0"):
            spec = dict(sc[tri]["all"])
            spec.update(sc[tri].get(s, {}))
            # the true calibration's noise: white noise and rounding, counts per sample
            n_true = true[tri]["noise"][j] / true[tri]["scale"][j] / math.sqrt(rate)
            if "random_walk" in spec:
                k_true = spec["random_walk"] * (1e-6 * G if tri == "accel" else DEG / 3600.0 / 60.0)
            else:
                k_true = spec.get("bias_rw", 0.0) / true[tri]["scale"][j]
            b_true = spec.get("bias_instability", 0.0) * (1e-6 * G if tri == "accel" else DEG / 3600.0)
            ad = []
            for t in (1.0, 10.0, 100.0):
                k = min(range(len(taus)), key=lambda i: abs(taus[i] - t))
                ad.append(al["adev"][j][k] * fb)
            name = "%s.%s" % (tri, s)
            # K is resolved only where the curve shows its +1/2 slope (the report's random_walk_tau_s)
            k_ok = rep.get(name, {}).get("random_walk_tau_s") is not None
            if not k_ok:
                unresolved.append(name)
            print("    %-8s %7.3g %-9s %-7s %6.3g %-9s %-6s %6.3g%s %-9s %-9s %s %s" % (
                name, al["white"][j] * fn, "(%.3g)" % (n_true * fn), un,
                al["bias_instability"][j] * fb, "(%.3g)" % (b_true * fb), ub, al["random_walk"][j] * fk,
                " " if k_ok else "*", "(%.3g)" % (k_true * fk), uk,
                " / ".join("%.3g" % v for v in ad), ub))
    if unresolved:
        print("   * K not resolved for %s: the curve shows no random-walk slope (+1/2) within the record"
              " (30 minutes); the figure is a bound from the fit, not a measurement: an hour or more"
              " resolves it (calib_noise.txt)" % ", ".join(unresolved))
    print("   plots: allan_accel.png, allan_gyro.png (curves, fitted lines, read-out); noise per sample from N "
          "into noise.cal.json")
    # the detector on this recording: the calibration with and without the noise model
    plain = os.path.join(out, "noise.plain.cal.json")
    p = json.loads(json.dumps(cal))
    for tri in ("accel", "gyro"):
        p[tri].pop("allan", None)
    json.dump(p, open(plain, "w"))
    res = {}
    for name, c in (("with the noise model", ncal), ("white noise only", plain)):
        o = os.path.join(out, "still.out.csv")
        subprocess.run([bin_dir + "/sins-replay", "--cal", c, rec, "-o", o], check=True)
        n, prev = [0, 0], 0
        with open(o) as f:
            next(f)
            for ln in f:
                fl = int(ln.rsplit(",", 1)[1], 16)
                for q in (0, 1):
                    if fl & (1 << q) and not prev & (1 << q):
                        n[q] += 1
                prev = fl
        os.unlink(o)
        res[name] = n
    print("   detector on this recording (parity alarms accel, gyro): with the noise model %d, %d; "
          "white noise only %d, %d" % tuple(res["with the noise model"] + res["white noise only"]))
    os.unlink(rec)
    return 0


if __name__ == "__main__":
    sys.exit(main())
