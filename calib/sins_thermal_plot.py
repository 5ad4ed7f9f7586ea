#!/usr/bin/python3 -I
"""sins-thermal-plot FIT.csv DIR: the plots of `sins-calib --method thermal
--plot DIR` (docs/calibration.md, "Thermal calibration"). FIT.csv is the
DIR/thermal_fit.csv sins-calib wrote: per still block and sensor its site
temperature, the bias change it shows and the fitted bias polynomial there
(counts), and, where the scale was fitted, the relative scale change it shows
and the fitted scale polynomial. One PNG per triad, DIR/thermal_accel.png and
DIR/thermal_gyro.png: bias (top) and scale (bottom) against temperature, the
data as points and the fit as a line, the four sensors in their colours (a
sensor fitted bias only has no scale points; its panel says so).
Exit 0, or 2 with "FILE: reason" on stderr."""
import csv
import os
import sys

SENS = ["x", "y", "z", "0"]
COLORS = ["tab:blue", "tab:orange", "tab:green", "tab:red"]


def main(argv):
    if len(argv) != 3:
        print("usage: sins-thermal-plot FIT.csv DIR", file=sys.stderr)
        return 2
    path, out = argv[1], argv[2]
    rows = {}
    try:
        with open(path, newline="") as f:
            rd = csv.DictReader(f)
            need = {"sensor", "temp_c", "bias_change_counts", "fit_counts", "scale_change", "scale_fit"}
            if rd.fieldnames is None or not need <= set(rd.fieldnames):
                print("%s: not a thermal fit table (columns %s)" % (path, ",".join(sorted(need))),
                      file=sys.stderr)
                return 2
            for r in rd:
                rows.setdefault(r["sensor"], []).append(r)
    except (OSError, ValueError, csv.Error) as e:
        print("%s: %s" % (path, e), file=sys.stderr)
        return 2
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        print("%s: --plot needs python3-matplotlib: %s" % (path, e), file=sys.stderr)
        return 2
    if not os.path.isdir(out):
        print("%s: not a directory" % out, file=sys.stderr)
        return 2
    made = 0
    for triad, unit in (("accel", "counts"), ("gyro", "counts")):
        names = ["%s.%s" % (triad, s) for s in SENS if "%s.%s" % (triad, s) in rows]
        if not names:
            continue
        fig, (ab, asc) = plt.subplots(2, 1, figsize=(10, 8), dpi=100, sharex=True)
        no_scale = []
        for name in names:
            c = COLORS[SENS.index(name.split(".")[1])]
            rs = sorted(rows[name], key=lambda r: float(r["temp_c"]))
            t = [float(r["temp_c"]) for r in rs]
            ab.plot(t, [float(r["bias_change_counts"]) for r in rs], ".", ms=3, color=c, alpha=0.5)
            ab.plot(t, [float(r["fit_counts"]) for r in rs], "-", lw=1.5, color=c, label=name)
            sr = [r for r in rs if r["scale_change"] != ""]
            if sr:
                ts = [float(r["temp_c"]) for r in sr]
                asc.plot(ts, [1e6 * float(r["scale_change"]) for r in sr], ".", ms=3, color=c, alpha=0.5)
                asc.plot(ts, [1e6 * float(r["scale_fit"]) for r in sr], "-", lw=1.5, color=c, label=name)
            else:
                no_scale.append(name)
        ab.set_ylabel("bias change (%s)" % unit)
        ab.set_title("%s: thermal fit (points: still blocks; lines: the fitted polynomials)" % triad)
        ab.grid(True, alpha=0.3)
        ab.legend(loc="best", fontsize=8)
        asc.set_ylabel("scale change (ppm)")
        asc.set_xlabel("site temperature (C)")
        asc.grid(True, alpha=0.3)
        if no_scale:
            asc.text(0.01, 0.97, "bias only (scale not observable): " + ", ".join(no_scale),
                     transform=asc.transAxes, va="top", fontsize=8)
        if len(no_scale) < len(names):
            asc.legend(loc="lower right", fontsize=8)
        png = os.path.join(out, "thermal_%s.png" % triad)
        try:
            fig.savefig(png + ".tmp.png")
            os.replace(png + ".tmp.png", png)
        except OSError as e:
            print("%s: %s" % (png, e), file=sys.stderr)
            return 2
        plt.close(fig)
        made += 1
    if made == 0:
        print("%s: no sensor in the table" % path, file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
