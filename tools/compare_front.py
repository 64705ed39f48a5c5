#!/usr/bin/python3
"""compare_front.py DATA SCALE_X SCALE_T PNG LABEL=OUT_DIR...: surge front of
runs (probe front_x in probes.csv) against measured data.

DATA has columns (t or T, x or Z); the simulation's t and x are mapped onto
them as T = t / SCALE_T, Z = x / SCALE_X (1 1 for data in seconds and
metres).  For each run prints a JSON line with the RMS of (x_sim - x_exp) /
x_exp over the data points inside the run's time span, and draws all runs
and the data into PNG.

late=T (before the runs): also the front once it is away, for data whose
release time is not known (Koshizuka & Oka's gate): "speed", a line's
slope through the run's front from T to the data's end, beside the data's
own ("speed_data"), and "shift", the delay of the experiment's clock
against the run's (-0.1 to 0.2 s, 1 ms steps) that fits best, with the
RMS then ("rms_shifted"): one free parameter fitted, stated as such."""
import csv
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

data, sx, st, png = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), sys.argv[4]
runs = [a.split("=", 1) for a in sys.argv[5:]]
late = float(runs.pop(0)[1]) if runs and runs[0][0] == "late" else None
SHIFTS = np.arange(-0.1, 0.2 + 1e-9, 0.001)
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
    row = {"run": label, "out": out, "n_points": int(sel.sum()), "rms_rel": rms}
    if late is not None:
        fit, fit_e = (t >= late) & (t <= te[-1]), te >= late
        row["speed"] = float(np.polyfit(t[fit], x[fit], 1)[0])
        row["speed_data"] = float(np.polyfit(te[fit_e], xe[fit_e], 1)[0])
        shifted = [np.sqrt(np.mean(((np.interp(te[sel] - sh, t, x) - xe[sel]) / xe[sel]) ** 2)) for sh in SHIFTS]
        k = int(np.argmin(shifted))
        row["shift"], row["rms_shifted"] = float(SHIFTS[k]), float(shifted[k])
    print(json.dumps(row))
    ax.plot(t, x, "-", label=f"{label} (RMS {100 * rms:.1f}%)")
ax.set_xlabel(head[0])
ax.set_ylabel(head[1])
ax.legend(fontsize=8)
ax.grid(alpha=0.3)
fig.tight_layout()
fig.savefig(png)
