#!/usr/bin/python3
"""compare_front.py DATA SCALE_X SCALE_T PNG LABEL=OUT_DIR...: surge front of
runs (probe front_x in probes.csv) against measured data.

DATA has columns (t or T, x or Z); the simulation's t and x are mapped onto
them as T = t / SCALE_T, Z = x / SCALE_X (1 1 for data in seconds and
metres).  For each run prints a JSON line with the RMS of (x_sim - x_exp) /
x_exp over the data points inside the run's time span, and draws all runs
and the data into PNG."""
import csv
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

data, sx, st, png = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
runs = [a.split("=", 1) for a in sys.argv[5:]]
rows = list(csv.reader(open(data)))
head, rows = rows[0], np.array([[float(v) for v in r] for r in rows[1:] if r])
te, xe = rows[:, 0], rows[:, 1]
fig, ax = plt.subplots(figsize=(5, 3.6), dpi=80)
ax.plot(te, xe, "ko", mfc="none", label="experiment")
for label, out in runs:
    pr = list(csv.DictReader(open(f"{out}/probes.csv")))
    t = np.array([float(r["t"]) for r in pr]) / st
    x = np.array([float(r["front_x"]) for r in pr]) / sx
    sel = te <= t[-1] + 1e-12
    xs = np.interp(te[sel], t, x)
    rms = float(np.sqrt(np.mean(((xs - xe[sel]) / xe[sel]) ** 2)))
    print(json.dumps({"run": label, "out": out, "n_points": int(sel.sum()), "rms_rel": rms}))
    ax.plot(t, x, "-", label=f"{label} (RMS {100 * rms:.1f}%)")
ax.set_xlabel(head[0])
ax.set_ylabel(head[1])
ax.legend(fontsize=8)
ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(png)
