#!/usr/bin/python3 -I
"""make demo: the report (stdout) and the plots (poses.png, residual.png)
from the files scripts/demo.sh wrote into OUT.
   demo_report.py OUT FAULT_T_S FAULT_SENSOR FAULT_WHAT CAL_SOURCE"""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# run with -I (the one interpreter, isolated): this folder is not on sys.path
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_sidecar  # noqa: E402  (scripts/plot_sidecar.py: what each plot drew)

out, fault_t, fault_sensor, fault_what, cal_source = sys.argv[1:6]
fault_t = float(fault_t)
K_SIGMA = 5.36  # the FDI threshold: k * sigma_r (docs/fdi.md, 8.3e-8 false alarms per sample)
NAMES = ["x", "y", "z", "0"]


def read_csv(path):
    with open(path) as fh:
        lines = [ln for ln in fh if not ln.startswith("#")]
    head = lines[0].strip().split(",")
    cols = {h: [] for h in head}
    for ln in lines[1:]:
        for h, v in zip(head, ln.rstrip("\n").split(",")):
            cols[h].append(v)
    return cols


def num(col):
    return np.array([float(v) if v != "" else np.nan for v in col])


def load_cal(path):
    with open(path) as fh:
        return json.load(fh)


true_cal = load_cal(f"{out}/true.cal.json")
found_cal = load_cal(f"{out}/found.cal.json")
lsq_cal = load_cal(f"{out}/lsq.cal.json")
g = true_cal["g_mps2"]

print("sins-imu demo")
print("=============")
print("Board: 4 accelerometers + 4 gyros (x, y, z, diagonal 0), each with its own axis error")
print("(up to 1.3 deg), scale error (up to 2 %), bias, white noise 120 ug/sqrt(Hz) and")
print("5 mdps/sqrt(Hz), accel bias random walk, accelerometers 2 cm off centre; 500 Hz.")
print("Scenarios: build/demo/poses.scenario.json (six level poses), hand.scenario.json (24 poses")
print("turned by hand), flight.scenario.json (flight, fault, tilted rest); all by sins-sim.")
print()

# --- 1. calibration found against the truth
print("1. Calibration")
print(f"   source: {cal_source}")
print("   sensor      scale found    scale true    err[ppm]   bias found  bias true   axis err[deg]")
for triad, unit in (("accel", "cnt/(m/s^2)"), ("gyro", "cnt/(rad/s)")):
    if triad not in found_cal:
        print(f"   {triad}: absent from the calibration")
        continue
    f, t = found_cal[triad], true_cal[triad]
    for i in range(4):
        uf = np.array(f["K"][i] if i < 3 else f["Kp"])
        ut = np.array(t["K"][i] if i < 3 else t["Kp"])
        ang = np.degrees(np.arccos(np.clip(uf @ ut / np.linalg.norm(uf) / np.linalg.norm(ut), -1, 1)))
        ppm = (f["scale"][i] / t["scale"][i] - 1) * 1e6
        print(f"   {triad}.{NAMES[i]:<5} {f['scale'][i]:12.4f}  {t['scale'][i]:12.4f}  {ppm:10.1f}"
              f"  {f['bias'][i]:10.2f} {t['bias'][i]:10.2f}   {ang:10.5f}")
    print(f"   ({triad} scale unit: {unit}; bias: counts)")
print("   (the six-position method sees the gyro biases only: their axes and scales stay as they")
print("   were, nominal here, and their errors would show in the gyro residual rg in rotation)")
print()
print("   sins-calib --method lsq on 24 hand-turned poses (report in calib_lsq.txt): frame-free")
print("   figures against the truth (lsq's frame: x along A_x, y in the A_x-A_y plane)")
print("   sensor          scale err[ppm]   bias err [counts]")
for i in range(3):
    f, t = lsq_cal["accel"], true_cal["accel"]
    print(f"   lsq accel.{NAMES[i]:<5} {(f['scale'][i] / t['scale'][i] - 1) * 1e6:14.1f}   {f['bias'][i] - t['bias'][i]:14.2f}")
def k0_err(cal, q):
    return max(abs(a - b) for a, b in zip(cal[q]["K0"], true_cal[q]["K0"]))
print(f"   max |K0 - K0 true|: accel {k0_err(lsq_cal, 'accel'):.2e}, gyro {k0_err(lsq_cal, 'gyro'):.2e}"
      f" (six-position: gyro {k0_err(found_cal, 'gyro'):.2e}, the nominal row)")
print("   The flight below is replayed with the lsq calibration: its gyro K0 makes the gyro parity")
print("   check consistent in rotation, which the six-position result cannot.")
print()

# --- 2. |a| - g per pose, before and after
truth = read_csv(f"{out}/poses.truth.csv")
tw = np.sqrt(num(truth["wx"]) ** 2 + num(truth["wy"]) ** 2 + num(truth["wz"]) ** 2)
tf = np.stack([num(truth["fx"]), num(truth["fy"]), num(truth["fz"])], axis=1)
still = tw == 0.0
pose_names = ["+x", "-x", "+y", "-y", "+z", "-z"]
ax_i = np.argmax(np.abs(tf), axis=1)
pose = np.array([pose_names[2 * a + (0 if tf[k, a] > 0 else 1)] for k, a in enumerate(ax_i)])
res = {}
for label, fname in (("before", "poses.uncal.out.csv"), ("after", "poses.cal.out.csv")):
    r = read_csv(f"{out}/{fname}")
    a = np.sqrt(num(r["ax"]) ** 2 + num(r["ay"]) ** 2 + num(r["az"]) ** 2) - g
    res[label] = {p: a[still & (pose == p)] for p in pose_names}
print("2. |a| - g per pose (still samples only), m/s^2")
print("   pose   before: mean      rms      after: mean      rms     samples")
for p in pose_names:
    b, a = res["before"][p], res["after"][p]
    print(f"   {p:<4}  {b.mean():+12.5f} {np.sqrt((b ** 2).mean()):9.5f}   {a.mean():+12.5f}"
          f" {np.sqrt((a ** 2).mean()):9.5f}   {len(a):6d}")
worst_b = max(abs(res["before"][p].mean()) for p in pose_names)
worst_a = max(abs(res["after"][p].mean()) for p in pose_names)
print(f"   worst |mean|: before {worst_b:.5f}, after {worst_a:.5f} m/s^2")
print()

# --- 3. the flight: residuals, threshold, the fault and its flagging
r = read_csv(f"{out}/flight.out.csv")
t = num(r["t_us"]) * 1e-6
ra, rg = num(r["ra"]), num(r["rg"])
flags = np.array([int(v, 16) for v in r["flags"]])


def sigma_r(cal):
    """One-sample noise of the parity residual from the calibration's noise:
    r = m0/s0 - K0 D^-1 m, independent sensor noises."""
    if "noise" not in cal:
        return None
    n, s, k0 = cal["noise"], cal["scale"], cal["K0"]
    return float(np.sqrt((n[3] / s[3]) ** 2 + sum((k0[j] * n[j] / s[j]) ** 2 for j in range(3))))


thr = {q: (K_SIGMA * sigma_r(lsq_cal[q]) if q in lsq_cal and sigma_r(lsq_cal[q]) else None)
       for q in ("accel", "gyro")}
pre, post = t < fault_t, t >= fault_t
print("3. Flight (32 s: 2 s still, 20 s flight-like rotation and acceleration, 2 s turn, 8 s at rest")
print("   tilted 35 deg roll, 30 deg pitch), calibration in force: lsq")
print(f"   fault: {fault_sensor} {fault_what} from t = {fault_t:.3f} s (truth: flight.truth.csv)")
tc = lsq_cal["accel"]
idx = NAMES.index(fault_sensor.split(".")[1])
if fault_sensor.startswith("accel"):
    k0 = [*tc["K0"], -1.0]
    expect = -(k0[idx] if idx < 3 else -1.0) * 150.0 / tc["scale"][idx]
    print(f"   expected shift of ra from the fault: {expect:+.5f} m/s^2")
print("   residual   segment       mean         std       max|.|   beyond k*sigma")
for name, x, unit, q in (("ra", ra, "m/s^2", "accel"), ("rg", rg, "rad/s", "gyro")):
    for seg, m in (("before", pre), ("after", post)):
        y = x[m]
        y = y[np.isfinite(y)]  # no residual once the quad is reconfigured (three sensors left)
        beyond = "-" if thr[q] is None else f"{int((np.abs(y) > thr[q]).sum())}/{len(y)}"
        print(f"   {name} [{unit}] {seg:<7} {y.mean():+11.6f} {y.std():11.6f} {np.abs(y).max():11.6f}   {beyond}")
for q in ("accel", "gyro"):
    if thr[q] is None:
        print(f"   {q} threshold: none (no noise in the calibration)")
    else:
        print(f"   {q} threshold k*sigma = {K_SIGMA:g} * {thr[q] / K_SIGMA:.6f} = {thr[q]:.6f}"
              " (sigma_r from the calibration's noise, as the firmware's detector; docs/fdi.md)")
det = (flags & 0x3) != 0
for q, bit in (("accel", 0x1), ("gyro", 0x2)):
    print(f"   {q} parity flag (bit {bit >> 1}): {int(((flags & bit) != 0)[pre].sum())} rows before the fault"
          f" (false alarms), {int(((flags & bit) != 0)[post].sum())} after")
if not det.any():
    print("   flagged: NOT THERE YET - no row carries flag bit 0 or 1 (fault detection, issue 7)")
else:
    first = np.argmax(det & post) if (det & post).any() else None
    false_pre = int((det & pre).sum())
    if first is None:
        print(f"   flagged: never after the fault; {false_pre} flagged rows before it")
    else:
        print(f"   flagged: first at t = {t[first]:.3f} s, {1e3 * (t[first] - fault_t):.1f} ms after the"
              f" fault; {false_pre} flagged rows before it (false alarms)")
iso = (flags >> 4) & 0xFF
if iso.any():
    k = np.argmax(iso != 0)
    bits = [f"{'accel' if b < 4 else 'gyro'}.{NAMES[b % 4]}" for b in range(8) if (iso[k] >> b) & 1]
    print(f"   isolated: {', '.join(bits)} first at t = {t[k]:.3f} s (the gravity test needs the board at"
          " rest with the sensor's axis off the horizontal: the tilted rest)")
    rec = (flags & 0x1000) != 0
    if rec.any():
        tr = read_csv(f"{out}/flight.truth.csv")
        ttrue = num(tr["t_us"]) * 1e-6
        ftrue = np.stack([num(tr["fx"]), num(tr["fy"]), num(tr["fz"])], axis=1)
        fout = np.stack([num(r["ax"]), num(r["ay"]), num(r["az"])], axis=1)
        idx_t = np.searchsorted(ttrue, t)
        # |f| against |f_true|: frame-free (the lsq frame is not the body frame)
        err = np.linalg.norm(fout, axis=1) - np.linalg.norm(ftrue[idx_t], axis=1)
        rest = (t >= t[-1] - 6.0) & rec
        healthy = np.concatenate([res["after"][p] for p in pose_names])
        print(f"   reconfigured (bit 12) from t = {t[np.argmax(rec)]:.3f} s: output from the other three;"
              f" over the last 6 s at rest |f| - |f_true|: mean {err[rest].mean():+.5f},"
              f" rms {np.sqrt((err[rest] ** 2).mean()):.5f} m/s^2 (healthy board in the poses:"
              f" rms {np.sqrt((healthy ** 2).mean()):.5f})")
else:
    print("   isolated: NOT THERE YET - no isolation bit (4-11) is set (issue 7)")
sat = int(((flags >> 2) & 0x3).astype(bool).sum())
print(f"   saturated rows (flag 2/3): {sat}")
print()
print("Plots: poses.png (|a| - g per pose), residual.png (parity residuals over time; each panel's"
      " flagged marks from its own flag bit).")

# --- plots
fig, axs = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
xs = np.arange(6)
for a_, lab in ((axs[0], "before (nominal scale, ideal axes)"), (axs[1], "after calibration")):
    key = "before" if a_ is axs[0] else "after"
    means = [res[key][p].mean() * 1e3 for p in pose_names]
    rms = [res[key][p].std() * 1e3 for p in pose_names]
    a_.bar(xs, means, yerr=rms, color="tab:red" if key == "before" else "tab:green", capsize=4)
    a_.set_xticks(xs, pose_names)
    a_.axhline(0, color="k", lw=0.8)
    a_.set_title(f"|a| - g, {lab}")
    a_.set_ylabel("mm/s^2 (bar: mean, whisker: 1 sigma)")
    a_.set_xlabel("pose (axis up)")
fig.tight_layout()
fig.savefig(f"{out}/poses.png", dpi=110)

fig, axs = plt.subplots(2, 1, figsize=(11, 6.5), sharex=True)
# each panel's flagged marks from its own parity flag: accel bit 0, gyro bit 1
for a_, x, name, unit, q, bit in ((axs[0], ra, "accel residual ra", "m/s^2", "accel", 0),
                                  (axs[1], rg, "gyro residual rg", "rad/s", "gyro", 1)):
    det = (flags & (1 << bit)) != 0
    a_.plot(t, x, lw=0.5, color="tab:blue", label=name)
    if thr[q] is not None:
        a_.axhline(thr[q], color="tab:orange", ls="--", lw=1, label=f"+-{K_SIGMA:g} sigma")
        a_.axhline(-thr[q], color="tab:orange", ls="--", lw=1)
    a_.axvline(fault_t, color="tab:red", lw=1.5, label=f"fault: {fault_sensor} {fault_what}")
    if det.any():
        a_.plot(t[det], np.zeros(det.sum()), "|", color="k", ms=6, label=f"flagged ({q} parity flag, bit {bit})")
    a_.set_ylabel(unit)
    a_.set_title(name)
    a_.legend(loc="upper left", fontsize=8)
axs[1].set_xlabel("time [s]")
fig.tight_layout()
fig.savefig(f"{out}/residual.png", dpi=110)
plot_sidecar.write(fig, f"{out}/residual.png", keep_x=("flagged",))
