#!/usr/bin/python3
"""What the demo's plots claim, read back against the data (issue 22 item 5).
Each plot script writes PNG.json beside its PNG, taken from the figure's
matplotlib artists (scripts/plot_sidecar.py); this checks it against the
demo's own data files, computed here independently of the plot scripts:
  residual.png     each panel's "flagged" marks exactly at the rows whose own
                   parity flag is set (accel: bit 0, gyro: bit 1), none where
                   it is clear (a panel without a set flag has no marks)
  thermal_fit.png  each sensor's dots and fit line in one colour, its legend
                   entry in that colour
  every legend     each entry's colour is the colour of the line it names
Prints ok/FAIL lines; exit 1 on a failure.
  test_plots.py DEMO_OUT_DIR"""
import csv
import json
import sys

out = sys.argv[1]
fails = 0


def ok(msg):
    print("ok   " + msg)


def ko(msg):
    global fails
    fails += 1
    print("FAIL " + msg)


def load(png):
    try:
        with open("%s/%s.json" % (out, png)) as f:
            return json.load(f)
    except (OSError, ValueError) as e:
        ko("%s: no sidecar of what it drew: %s" % (png, e))
        return None


def legends_match(png, side):
    for ax in side["axes"]:
        drawn = {ln["label"]: ln["color"] for ln in ax["lines"]}
        for e in ax["legend"]:
            if e["text"] not in drawn:
                ko("%s '%s': legend entry '%s' names no drawn line" % (png, ax["title"] or ax["ylabel"], e["text"]))
            elif drawn[e["text"]] != e["color"]:
                ko("%s '%s': legend '%s' in %s, its line in %s" % (png, ax["title"] or ax["ylabel"], e["text"],
                                                                  e["color"], drawn[e["text"]]))
            else:
                ok("%s '%s': legend '%s' in the colour of its line (%s)" % (png, ax["title"] or ax["ylabel"],
                                                                           e["text"], e["color"]))


# --- residual.png against flight.out.csv's flags
side = load("residual.png")
if side:
    with open(out + "/flight.out.csv") as f:
        rows = list(csv.DictReader(f))
    t = [int(r["t_us"]) * 1e-6 for r in rows]
    fl = [int(r["flags"], 16) for r in rows]
    for ax, q, bit in zip(side["axes"], ("accel", "gyro"), (0, 1)):
        want = [t[i] for i in range(len(t)) if fl[i] >> bit & 1]
        marks = [ln for ln in ax["lines"] if ln["label"].startswith("flagged")]
        got = marks[0]["x"] if marks else []
        if len(marks) > 1:
            ko("residual.png %s: %d flagged mark sets" % (q, len(marks)))
        elif got == want:
            ok("residual.png %s panel: %d flagged marks, exactly the rows with flag bit %d set%s" % (
                q, len(got), bit, "" if got else " (none set: no marks)"))
        else:
            extra = sorted(set(got) - set(want))
            ko("residual.png %s panel: %d marks, %d rows with bit %d; marks where it is clear: %d (first %s)" % (
                q, len(got), len(want), bit, len(extra), extra[:1]))
        if marks and ("bit %d" % bit) not in marks[0]["label"]:
            ko("residual.png %s: the marks' label '%s' names another bit" % (q, marks[0]["label"]))
    legends_match("residual.png", side)

# --- thermal_fit.png: one colour per sensor
side = load("thermal_fit.png")
if side:
    n = 0
    for ax in side["axes"]:
        lines = {ln["label"]: ln for ln in ax["lines"]}
        for name, ln in lines.items():
            if name.startswith("_"):
                continue
            dots = lines.get("_data " + name)
            n += 1
            if dots is None:
                ko("thermal_fit.png %s: no data dots drawn" % name)
            elif dots["color"] != ln["color"]:
                ko("thermal_fit.png %s: dots in %s, fit line in %s" % (name, dots["color"], ln["color"]))
            else:
                ok("thermal_fit.png %s: dots and fit line in %s" % (name, ln["color"]))
    if n != 8:
        ko("thermal_fit.png: %d sensors drawn, not 8" % n)
    legends_match("thermal_fit.png", side)
print("plots: %d failed" % fails)
sys.exit(1 if fails else 0)
