#!/usr/bin/python3 -I
"""sins-allan-plot OUT.json DIR: the Allan deviation plots of a calibration
written by `sins-calib --method noise` (docs/calibration.md, "Reading the
plot"). One PNG per triad, DIR/allan_accel.png and DIR/allan_gyro.png: the
four sensors' overlapping Allan deviations, the fitted lines (white noise,
slope -1/2, read at tau = 1 s: N; the flat floor 0.664 B; random walk, slope
+1/2, read at tau = 3 s: K) and the datasheet-style read-out.
Exit 0, or 2 with "FILE: reason" on stderr."""
import json
import math
import os
import re
import sys

FLOOR = 0.66435
SENS = ["x", "y", "z", "0"]
COLORS = ["tab:blue", "tab:orange", "tab:green", "tab:red"]
G = 9.80665


def units(triad):
    if triad == "gyro":  # deg/sqrt(h), deg/h, deg/h/sqrt(h); curve in deg/h
        d = 180.0 / math.pi
        return dict(curve=d * 3600.0, cu="deg/h", n=d * 60.0, nu="deg/sqrt(h)", b=d * 3600.0,
                    bu="deg/h", k=d * 3600.0 * 60.0, ku="deg/h/sqrt(h)")
    u = 1e6 / G
    return dict(curve=u, cu="ug", n=u, nu="ug/sqrt(Hz)", b=u, bu="ug", k=u, ku="ug/sqrt(s)")


def main(argv):
    if len(argv) != 3:
        print("usage: sins-allan-plot OUT.json DIR", file=sys.stderr)
        return 2
    path, out = argv[1], argv[2]
    try:
        with open(path) as f:
            cal = json.load(f)
    except (OSError, ValueError) as e:
        print("%s: %s" % (path, e), file=sys.stderr)
        return 2
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        print("%s: --plot needs python3-matplotlib: %s" % (path, e), file=sys.stderr)
        return 2
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        print("%s: cannot create: %s" % (out, e), file=sys.stderr)
        return 2
    rep = {s.get("sensor"): s for s in cal.get("report", {}).get("sensors", [])}
    made = []  # (temporary, PNG): renamed only when every plot was drawn
    rc = 2
    try:
        rc = draw(cal, path, out, rep, plt, made)
    finally:
        if rc != 0:  # an error or an interrupt: no temporary left
            for tmp, _ in made:
                try:
                    os.unlink(tmp)
                except OSError:
                    pass
    if rc != 0:
        return rc
    for tmp, dst in made:
        try:
            os.replace(tmp, dst)
        except OSError as e:
            print("%s: cannot write: %s" % (dst, e), file=sys.stderr)
            return 2
        print("wrote %s" % dst)
    return 0


def draw(cal, path, out, rep, plt, made):
    for triad in ("accel", "gyro"):
        al = cal.get(triad, {}).get("allan")
        if not al or "tau_s" not in al:
            continue
        u = units(triad)
        tau = al["tau_s"]
        fig, ax = plt.subplots(figsize=(10, 7), dpi=100)
        lines = []
        ys = []
        for j, s in enumerate(SENS):
            ad = al["adev"][j] if j < len(al["adev"]) else []
            if not ad:
                continue
            name = "%s.%s" % (triad, s)
            c = COLORS[j]
            ax.loglog(tau[:len(ad)], [v * u["curve"] for v in ad], "o-", ms=3, lw=1.2, color=c,
                      label=name)
            ys += [v * u["curve"] for v in ad if v > 0]
            N, B, K = al["white"][j], al["bias_instability"][j], al["random_walk"][j]
            r = rep.get(name, {})
            t0, t1 = tau[0], tau[len(ad) - 1]
            ts = [t0 * (t1 / t0) ** (i / 60.0) for i in range(61)]
            if N > 0:
                ax.loglog(ts, [N / math.sqrt(t) * u["curve"] for t in ts], ":", color=c, lw=0.9)
                ax.plot([1.0], [N * u["curve"]], "s", color=c, ms=6, mfc="none")
            if B > 0:
                ax.loglog(ts, [FLOOR * B * u["curve"]] * len(ts), "--", color=c, lw=0.9)
            if K > 0:
                ax.loglog(ts, [K * math.sqrt(t / 3.0) * u["curve"] for t in ts], "-.", color=c, lw=0.9)
                ax.plot([3.0], [K * u["curve"]], "^", color=c, ms=6, mfc="none")
            model = [math.sqrt(N * N / t + (FLOOR * B) ** 2 + K * K * t / 3.0) * u["curve"] for t in ts]
            ax.loglog(ts, model, "-", color=c, lw=3, alpha=0.25)

            def rng(key):
                v = r.get(key)
                return "%.3g-%.3g s" % (v[0], v[1]) if v else "not seen"

            lines.append("%-8s N %8.4g %s [%s]   B %8.4g %s [%s]   K %8.4g %s [%s]" % (
                name, N * u["n"], u["nu"], rng("white_tau_s"), B * u["b"], u["bu"],
                rng("bias_instability_tau_s"), K * u["k"], u["ku"], rng("random_walk_tau_s")))
        if ys:
            ax.set_ylim(min(ys) / 4.0, max(ys) * 2.0)
        ax.set_xlabel("cluster time tau (s)")
        ax.set_ylabel("Allan deviation (%s)" % u["cu"])
        ax.grid(True, which="both", alpha=0.3)
        ax.set_title("%s: overlapping Allan deviation (%s)\n"
                     "dotted: N/sqrt(tau) (square: N at 1 s); dashed: 0.664 B; dash-dot: K sqrt(tau/3) "
                     "(triangle: K at 3 s); wide: the fit" % (
                         triad, re.sub(r"\.tmp\.\d+$", "", os.path.basename(path))), fontsize=9)
        ax.legend(loc="upper right", fontsize=8)
        fig.text(0.01, 0.005, "\n".join(lines), family="monospace", fontsize=7.5, va="bottom")
        fig.subplots_adjust(bottom=0.1 + 0.022 * len(lines), top=0.9, left=0.1, right=0.97)
        dst = os.path.join(out, "allan_%s.png" % triad)
        tmp = "%s.tmp.%d.png" % (dst, os.getpid())
        made.append((tmp, dst))
        try:
            fig.savefig(tmp)
        except OSError as e:
            print("%s: cannot write: %s" % (dst, e), file=sys.stderr)
            return 2
        plt.close(fig)
    if not made:
        print("%s: no \"allan\" block with curves (written by sins-calib --method noise)" % path,
              file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
