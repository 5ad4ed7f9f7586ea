#!/usr/bin/python3
"""make demo, while sins-calib (issue 4) is not there: the six-position
calibration computed on the demo side from the pose means, with the formulas
of firmware/include/sins/cal_six.h (axis sensors: scale, bias, axis from the
+-pose differences; diagonal: w = half differences, s0 = |w|, u0 = w/|w|,
b0 = mean over the poses; gyros: bias = mean over the still periods, axes and
scale nominal). Still samples and poses come from the sins-sim truth file.
   demo_six.py REC.csv TRUTH.csv OUT.cal.json"""
import json
import sys

import numpy as np

rec_path, truth_path, out_path = sys.argv[1:4]


def read(path):
    meta, rows, head = {}, [], None
    with open(path) as fh:
        for ln in fh:
            ln = ln.strip()
            if ln.startswith("#"):
                if "=" in ln:
                    k, v = ln[1:].strip().split("=", 1)
                    meta[k] = v
            elif head is None:
                head = ln.split(",")
            elif ln:
                rows.append(ln.split(","))
    return meta, head, rows


meta, head, rows = read(rec_path)
_, thead, trows = read(truth_path)
g = float(meta.get("g_mps2", 9.80665))
sa_nom = float(meta["accel_lsb_per_g"]) / g
sg_nom = float(meta["gyro_lsb_per_dps"]) * 180.0 / np.pi
m = np.array([[int(r[head.index(c)]) for c in ("ax", "ay", "az", "a0", "gx", "gy", "gz", "g0")]
              for r in rows], dtype=float)
tt = {int(r[0]): r for r in trows}
f = np.array([[float(tt[int(r[0])][thead.index(c)]) for c in ("fx", "fy", "fz")] for r in rows])
w = np.array([[float(tt[int(r[0])][thead.index(c)]) for c in ("wx", "wy", "wz")] for r in rows])
still = np.all(w == 0.0, axis=1)
axis = np.argmax(np.abs(f), axis=1)
sign = np.sign(f[np.arange(len(f)), axis])
mean, var = {}, []
for j in range(3):
    for sgn in (1, -1):
        sel = still & (axis == j) & (sign == sgn)
        mean[(j, sgn)] = m[sel].mean(axis=0)
        var.append(m[sel].var(axis=0, ddof=1))
var = np.mean(var, axis=0)

K = np.zeros((3, 3))
scale, bias = np.zeros(4), np.zeros(4)
for i in range(3):
    scale[i] = (mean[(i, 1)][i] - mean[(i, -1)][i]) / (2 * g)
    bias[i] = (mean[(i, 1)][i] + mean[(i, -1)][i]) / 2
    for j in range(3):
        if j != i:
            K[i, j] = (mean[(j, 1)][i] - mean[(j, -1)][i]) / (2 * g * scale[i])
    K[i, i] = np.sqrt(1 - sum(K[i, j] ** 2 for j in range(3) if j != i))
wv = np.array([(mean[(j, 1)][3] - mean[(j, -1)][3]) / (2 * g) for j in range(3)])
scale[3] = np.linalg.norm(wv)
Kp = wv / scale[3]
bias[3] = np.mean([mean[k][3] for k in mean])
gbias = np.mean([mean[k][4:8] for k in mean], axis=0)
ideal_p = np.ones(3) / np.sqrt(3)
cal = {
    "format": "sins-cal/1",
    "g_mps2": g,
    "accel": {"K": K.tolist(), "Kp": Kp.tolist(), "K0": (Kp @ np.linalg.inv(K)).tolist(),
              "scale": scale.tolist(), "bias": bias.tolist(), "noise": np.sqrt(var[:4]).tolist()},
    "gyro": {"K": np.eye(3).tolist(), "Kp": ideal_p.tolist(), "K0": ideal_p.tolist(),
             "scale": [sg_nom] * 4, "bias": gbias.tolist(), "noise": np.sqrt(var[4:]).tolist()},
    "note": "six-position calibration computed by scripts/demo_six.py (formulas of cal_six.h)",
}
with open(out_path, "w") as fh:
    json.dump(cal, fh, indent=2)
    fh.write("\n")
