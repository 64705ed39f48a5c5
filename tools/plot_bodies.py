#!/usr/bin/env python3
"""Plot every body's centre x(t) and z(t) from a run's bodies.csv.

  plot_bodies.py RUN_DIR OUT.png [--x0 X0] [--data CSV] [--title T]

--x0 shifts x (e.g. the gate position: the Canelas data measure x from the
gate); --data overlays a reference x(t) (columns t_s, x_m) on the x plot.
"""
import argparse
import csv
import json
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

p = argparse.ArgumentParser()
p.add_argument("run")
p.add_argument("png")
p.add_argument("--x0", type=float, default=0.0)
p.add_argument("--data")
p.add_argument("--title", default="")
a = p.parse_args()
rows = list(csv.DictReader(open(os.path.join(a.run, "bodies.csv"))))
# Names from summary.json; a run still going (or killed) has none yet.
try:
    names = {b["id"]: b["name"] for b in json.load(open(os.path.join(a.run, "summary.json")))["bodies"]}
except OSError:
    names = {}
series = {}
for r in rows:
    series.setdefault(int(r["body"]), []).append((float(r["t"]), float(r["x"]) - a.x0, float(r["z"])))
fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
for b, s in sorted(series.items()):
    t, x, z = zip(*s)
    ax[0].plot(t, x, label=names.get(b, str(b)))
    ax[1].plot(t, z, label=names.get(b, str(b)))
if a.data:
    d = list(csv.DictReader(open(a.data)))
    ax[0].plot([float(r["t_s"]) for r in d], [float(r["x_m"]) for r in d], "ko", ms=3, label="experiment")
ax[0].set_xlabel("t (s)")
ax[0].set_ylabel("x of the centre%s (m)" % (" from the gate" if a.x0 else ""))
ax[1].set_xlabel("t (s)")
ax[1].set_ylabel("z of the centre (m)")
for x in ax:
    x.grid(alpha=0.3)
    x.legend(fontsize=7)
if a.title:
    fig.suptitle(a.title, fontsize=10)
fig.tight_layout()
fig.savefig(a.png, dpi=80)
print("wrote " + a.png)
