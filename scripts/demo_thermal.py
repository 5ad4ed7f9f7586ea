#!/usr/bin/python3 -I
"""The demo's thermal report (scripts/demo_thermal.sh): the warm-up's
parity residuals (ra, rg) and output error, mean per 5 C of the site x
temperature, before and after the thermal compensation; residual_vs_temp.png
and thermal_fit.png (the fit's data from sins-calib --plot).
  demo_thermal.py THERMAL_DIR OUT_DIR"""
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# run with -I (the one interpreter, isolated): this folder is not on sys.path
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_sidecar  # noqa: E402  (scripts/plot_sidecar.py: what each plot drew)

G = 9.80665


def load_rec(path):
    with open(path) as f:
        lines = [ln for ln in f if not ln.startswith("#")]
    head = lines[0].strip().split(",")
    a = np.loadtxt(lines[1:], delimiter=",", dtype=np.int64)
    return a[:, head.index("temp_x")] / 100.0


def load_out(path):
    a = np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding=None)
    return a


d, out = sys.argv[1], sys.argv[2]
temp = load_rec(d + "/warm.csv")
res = {}
for k in ("before", "after"):
    o = load_out(d + "/" + k + ".csv")
    res[k] = o
bins = np.arange(np.floor(temp.min() / 5) * 5, temp.max() + 5, 5)
print("warm-up -10 -> +50 C at rest, 1 kHz: mean per 5 C of temp_x, before / after compensation")
print("   T (C)    ra before (mg)  ra after (mg)   rg before (dps)  rg after (dps)   |az-g| before (mg)  after (mg)")
rows = []
for lo in bins[:-1]:
    m = (temp >= lo) & (temp < lo + 5)
    if m.sum() < 1000:
        continue
    v = []
    for k in ("before", "after"):
        o = res[k]
        ra = o["ra"][m]
        ra = ra[~np.isnan(ra)]  # empty while a sensor is isolated (reconfigured)
        v.append((ra.mean() / G * 1e3 if ra.size else np.nan, np.nanmean(o["rg"][m]) * 180 / np.pi,
                  (o["az"][m].mean() - G) / G * 1e3))
    rows.append((lo + 2.5, v))
    rb = "%14.3f" % v[0][0] if not np.isnan(v[0][0]) else "%14s" % "(isolated)"
    print("   %5.1f   %s  %13.3f   %15.4f  %14.4f   %18.3f  %10.3f" % (
        lo + 2.5, rb, v[1][0], v[0][1], v[1][1], abs(v[0][2]), abs(v[1][2])))
after = np.array([[abs(r[1][1][0]), abs(r[1][1][1]), abs(r[1][1][2])] for r in rows])
before = np.array([[abs(r[1][0][0]), abs(r[1][0][1]), abs(r[1][0][2])] for r in rows])
for k in ("before", "after"):
    with open(d + "/" + k + ".csv") as fh:
        next(fh)
        fl = np.array([int(ln.rsplit(",", 1)[1], 16) for ln in fh])
    print("%s: parity flagged on %.1f %% of samples, a sensor isolated on %.1f %%" % (
        "without the model" if k == "before" else "compensated      ", 100.0 * np.mean((fl & 3) != 0),
        100.0 * np.mean((fl & 0xFF0) != 0)))
print("largest mean per 5 C: ra %.3f -> %.3f mg, rg %.4f -> %.4f deg/s, az - g %.3f -> %.3f mg" % (
    np.nanmax(before[:, 0]), after[:, 0].max(), before[:, 1].max(), after[:, 1].max(), before[:, 2].max(),
    after[:, 2].max()))
fig, ax = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
t = [r[0] for r in rows]
for k, i, lab in (("before", 0, "without the thermal model"), ("after", 1, "compensated (fitted model)")):
    ax[0].plot(t, [r[1][i][0] for r in rows], "o-", label=lab)
    ax[1].plot(t, [r[1][i][1] for r in rows], "o-", label=lab)
ax[0].set_ylabel("accel parity residual ra (mg)")
ax[1].set_ylabel("gyro parity residual rg (deg/s)")
ax[1].set_xlabel("site temperature (C)")
for a in ax:
    a.grid(True)
    a.legend()
fig.suptitle("Parity residual mean per 5 C, warm-up -10 -> +50 C")
fig.tight_layout()
fig.savefig(out + "/residual_vs_temp.png", dpi=100)
# the fit: bias change against temperature per sensor, data and fit
f = np.genfromtxt(d + "/thermal_fit.csv", delimiter=",", names=True, dtype=None, encoding=None)
fig, ax = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
for i, s in enumerate(sorted(set(f["sensor"]))):
    m = f["sensor"] == s
    a = ax[0] if s.startswith("accel") else ax[1]
    c = "C%d" % (i % 4)  # one colour per sensor: its dots, its fit line and its legend entry
    a.plot(f["temp_c"][m], f["bias_change_counts"][m], ".", ms=2, alpha=0.4, color=c, label="_data " + s)
    o = np.argsort(f["temp_c"][m])
    a.plot(f["temp_c"][m][o], f["fit_counts"][m][o], "-", color=c, label=s)
ax[0].set_ylabel("accel bias change (counts)")
ax[1].set_ylabel("gyro bias change (counts)")
ax[1].set_xlabel("site temperature (C)")
for a in ax:
    a.grid(True)
    a.legend(fontsize=7)
fig.suptitle("sins-calib --method thermal: data (dots) and fit")
fig.tight_layout()
fig.savefig(out + "/thermal_fit.png", dpi=100)
plot_sidecar.write(fig, out + "/thermal_fit.png")
print("plots: residual_vs_temp.png, thermal_fit.png")
