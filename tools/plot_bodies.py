#!/usr/bin/env python3
"""Every body's centre x(t), z(t) and tilt from a run's bodies.csv: a plot,
and on its last line one JSON object of figures.

  plot_bodies.py RUN_DIR OUT.png [--x0 X0] [--data CSV] [--title T] [--below Z] [--by T]

--x0 shifts x (e.g. the gate position: the Canelas data measure x from the
gate); --data overlays a reference x(t) (columns t_s, x_m) on the x plot.
The JSON: for each body its largest tilt (degrees from its start: twice
the angle of q0* q) and where it ends; x_spread, how far apart the bodies
end along x (a column that slid as one block: near 0); "top", the body
that starts highest (and top_tilt_max, its largest tilt),
and "top_down_t", the first time its centre is below Z m (--below, 0.1:
a 0.15 m cube knocked off a column to the floor), null if never; with --by
T, "top_down_by" is 1 when that happened at or before T s, else 0 (the
paper's canelas cubes: by 1.6 s); with --expect T, "top_down_err", how
far from T s it happened (absent when it never did).
"""
import argparse
import csv
import json
import os

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

p = argparse.ArgumentParser()
p.add_argument("run")
p.add_argument("png")
p.add_argument("--x0", type=float, default=0.0)
p.add_argument("--data")
p.add_argument("--title", default="")
p.add_argument("--below", type=float, default=0.1)
p.add_argument("--by", type=float)
p.add_argument("--expect", type=float, help="the experiment's time for the fall: top_down_err = |top_down_t - T|")
a = p.parse_args()
rows = list(csv.DictReader(open(os.path.join(a.run, "bodies.csv"))))
# Names from summary.json; a run still going (or killed) has none yet.
try:
    names = {b["id"]: b["name"] for b in json.load(open(os.path.join(a.run, "summary.json")))["bodies"]}
except (OSError, KeyError, ValueError):
    names = {}
cols = ("t", "x", "z", "qw", "qx", "qy", "qz")
series = {}
for r in rows:
    series.setdefault(int(r["body"]), []).append([float(r[c]) for c in cols])
series = {b: np.array(s) for b, s in sorted(series.items())}


def tilt(s):
    """Degrees turned from the first orientation: 2 acos |q0 . q|."""
    dot = np.abs(s[:, 3:7] @ s[0, 3:7])
    return np.degrees(2 * np.arccos(np.minimum(1.0, dot)))


fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
figs = {"bodies": {}}
for b, s in series.items():
    name = names.get(b, str(b))
    ax[0].plot(s[:, 0], s[:, 1] - a.x0, label=name)
    ax[1].plot(s[:, 0], s[:, 2], label=name)
    ax[2].plot(s[:, 0], tilt(s), label=name)
    figs["bodies"][name] = {"x_end": s[-1, 1] - a.x0, "z_end": s[-1, 2], "tilt_max": float(tilt(s).max())}
if series:
    top = max(series, key=lambda b: series[b][0, 2])
    s = series[top]
    down = s[s[:, 2] < a.below, 0]
    figs["top"] = names.get(top, str(top))
    figs["top_tilt_max"] = figs["bodies"][figs["top"]]["tilt_max"]
    ends = [v["x_end"] for v in figs["bodies"].values()]
    figs["x_spread"] = max(ends) - min(ends)  # 0: the bodies end where they went as one block
    figs["top_down_t"] = float(down[0]) if len(down) else None
    if a.expect is not None and len(down):
        figs["top_down_err"] = abs(float(down[0]) - a.expect)
    if a.by is not None:  # null: the run stopped before T with the body still up
        early = not len(down) and s[-1, 0] < a.by
        figs["top_down_by"] = None if early else int(len(down) > 0 and down[0] <= a.by)
    ax[1].axhline(a.below, color="0.6", lw=0.8, ls=":")
    figs["t_end"] = float(s[-1, 0])
if a.data:
    d = list(csv.DictReader(open(a.data)))
    ax[0].plot([float(r["t_s"]) for r in d], [float(r["x_m"]) for r in d], "ko", ms=3, label="experiment")
ax[0].set_ylabel("x of the centre%s (m)" % (" from the gate" if a.x0 else ""))
ax[1].set_ylabel("z of the centre (m)")
ax[2].set_ylabel("tilt from the start (degrees)")
for x in ax:
    x.set_xlabel("t (s)")
    x.grid(alpha=0.3)
    x.legend(fontsize=7)
if a.title:
    fig.suptitle(a.title, fontsize=10)
fig.tight_layout()
fig.savefig(a.png, dpi=80)
print("wrote " + a.png)
print(json.dumps(figs))
