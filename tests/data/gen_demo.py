#!/usr/bin/python3
"""Generates the small demo recording (six static poses) and its true
calibration: tests/data/demo_poses.csv and demo_poses.cal.json.
Used once; the outputs are committed. Run: /usr/bin/python3 gen_demo.py"""
import json
import numpy as np

rng = np.random.default_rng(20261213)
g = 9.80665
rate = 200
acc_lsb_g, gyr_lsb_dps = 4096.0, 16.4
sa_nom, sg_nom = acc_lsb_g / g, gyr_lsb_dps * 180 / np.pi


def tilt(e, deg):
    v = rng.normal(size=3)
    v -= v.dot(e) * e
    v /= np.linalg.norm(v)
    a = np.radians(deg)
    return np.cos(a) * e + np.sin(a) * v


def quad(s_nom, mis_deg, bias_counts):
    K = np.array([tilt(np.eye(3)[i], mis_deg[i]) for i in range(3)])
    Kp = tilt(np.ones(3) / np.sqrt(3), mis_deg[3])
    scale = s_nom * (1 + rng.uniform(-0.03, 0.03, 4))
    bias = rng.uniform(-bias_counts, bias_counts, 4)
    return K, Kp, scale, bias


Ka, Kpa, sa, ba = quad(sa_nom, [1.2, 0.8, 1.5, 2.0], 120)
Kg, Kpg, sg, bg = quad(sg_nom, [0.9, 1.1, 0.7, 1.6], 30)
noise_a, noise_g = 3.0, 2.5
U_a = np.vstack([Ka, Kpa])
U_g = np.vstack([Kg, Kpg])

rows = []
t = 0
for axis in range(3):
    for sign in (1, -1):
        f = np.zeros(3)
        f[axis] = sign * g  # specific force: the up axis reads +g
        for _ in range(2 * rate):
            ma = sa * (U_a @ f) + ba + rng.normal(0, noise_a, 4)
            mg = sg * (U_g @ np.zeros(3)) + bg + rng.normal(0, noise_g, 4)
            rows.append([t] + [int(round(v)) for v in ma] + [int(round(v)) for v in mg])
            t += 1000000 // rate

with open("demo_poses.csv", "w") as fh:
    fh.write("# sins-recording v1\n# rate_hz=%d\n# accel_lsb_per_g=%g\n# gyro_lsb_per_dps=%g\n"
             % (rate, acc_lsb_g, gyr_lsb_dps))
    fh.write("t_us,ax,ay,az,a0,gx,gy,gz,g0\n")
    for r in rows:
        fh.write(",".join(str(v) for v in r) + "\n")


def cal_quad(K, Kp, s, b, noise):
    return {"K": K.tolist(), "Kp": Kp.tolist(), "K0": (Kp @ np.linalg.inv(K)).tolist(),
            "scale": s.tolist(), "bias": b.tolist(), "noise": [noise] * 4}


cal = {"format": "sins-cal/1", "g_mps2": g,
       "accel": cal_quad(Ka, Kpa, sa, ba, noise_a),
       "gyro": cal_quad(Kg, Kpg, sg, bg, noise_g),
       "note": "true parameters of the simulated board of demo_poses.csv"}
with open("demo_poses.cal.json", "w") as fh:
    json.dump(cal, fh, indent=2)
    fh.write("\n")
