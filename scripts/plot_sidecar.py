"""What a demo plot drew, read back from its matplotlib artists (not from
what the script meant to draw): PNG.json beside PNG, for the test that
checks each plot against the data (tests/sim/test_plots.py).
  {"axes": [{"title", "ylabel", "lines": [{"label", "color", "marker",
  "linestyle", "n", "x"?}], "legend": [{"text", "color"}]}]}
x is kept for the lines whose label starts with one of keep_x."""
import json

from matplotlib.colors import to_hex


def write(fig, png, keep_x=()):
    axes = []
    for ax in fig.axes:
        lines = []
        for ln in ax.get_lines():
            d = {"label": ln.get_label(), "color": to_hex(ln.get_color()), "marker": str(ln.get_marker()),
                 "linestyle": str(ln.get_linestyle()), "n": len(ln.get_xdata())}
            if any(d["label"].startswith(k) for k in keep_x):
                d["x"] = [float(v) for v in ln.get_xdata()]
            lines.append(d)
        leg = []
        lg = ax.get_legend()
        if lg is not None:
            for h, tx in zip(lg.legend_handles if hasattr(lg, "legend_handles") else lg.legendHandles,
                             lg.get_texts()):
                c = h.get_color() if hasattr(h, "get_color") else h.get_facecolor()
                leg.append({"text": tx.get_text(), "color": to_hex(c)})
        axes.append({"title": ax.get_title(), "ylabel": ax.get_ylabel(), "lines": lines, "legend": leg})
    with open(png + ".json", "w") as f:
        json.dump({"png": png, "axes": axes}, f)
