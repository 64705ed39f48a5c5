#!/usr/bin/python3
"""compare_spheric2.py DATA_DIR PNG LABEL=OUT_DIR...: SPHERIC Test 2 runs
against the MARIN measurements (water_level.tsv, pressure.tsv).

For each run prints a JSON line with the RMS error (m) of the gauges H2 and
H4 over the run's span within 0-2 s, and the time and value of the first
P1 peak (the impact on the box face: the maximum of P1 before t = 1 s)
against the experiment's; draws H2, H4 and P1 of all runs and the data, and
P1 again around the impact on the experiment's scale (a spike above it is
cut off there: its value is in the JSON line)."""
import csv
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

data_dir, png = sys.argv[1], sys.argv[2]
runs = [a.split("=", 1) for a in sys.argv[3:]]
wl = np.loadtxt(f"{data_dir}/water_level.tsv", comments="#")
pr = np.loadtxt(f"{data_dir}/pressure.tsv", comments="#")
T_END = 2.0


def first_peak(t, p):
    sel = t < 1.0
    k = int(np.argmax(p[sel]))
    return float(t[sel][k]), float(p[sel][k])


tp_exp, pp_exp = first_peak(pr[:, 0], pr[:, 1])
fig, axs = plt.subplots(1, 4, figsize=(15, 3.2), dpi=80)
zoom = (pr[:, 0] >= 0.3) & (pr[:, 0] <= 1.0)
axs[3].plot(pr[zoom, 0], pr[zoom, 1] / 1000, "k-", lw=1, label="experiment")
sel = wl[:, 0] <= T_END
axs[0].plot(wl[sel, 0], wl[sel, 2], "k-", lw=1, label="experiment")
axs[1].plot(wl[sel, 0], wl[sel, 4], "k-", lw=1, label="experiment")
selp = pr[:, 0] <= T_END
axs[2].plot(pr[selp, 0], pr[selp, 1] / 1000, "k-", lw=1, label="experiment")
for label, out in runs:
    rows = list(csv.DictReader(open(f"{out}/probes.csv")))
    t = np.array([float(r["t"]) for r in rows])
    res = {"run": label, "out": out, "t_end": float(t[-1])}
    for name, col, ax in (("H2", 2, axs[0]), ("H4", 4, axs[1])):
        h = np.array([float(r[name]) for r in rows])
        m = (wl[:, 0] <= min(T_END, t[-1]))
        err = np.interp(wl[m, 0], t, h) - wl[m, col]
        res[f"{name}_rms_m"] = float(np.sqrt(np.mean(err ** 2)))
        ax.plot(t, h, "-", label=f"{label}")
    p1 = np.array([float(r["P1"]) for r in rows])
    tp, pp = first_peak(t, p1)
    res.update({"P1_peak_t": tp, "P1_peak_t_exp": tp_exp, "P1_peak_dt": tp - tp_exp,
                "P1_peak_Pa": pp, "P1_peak_Pa_exp": pp_exp, "P1_peak_rel": pp / pp_exp - 1})
    axs[2].plot(t, p1 / 1000, "-", label=label)
    z = (t >= 0.3) & (t <= 1.0)
    axs[3].plot(t[z], p1[z] / 1000, "-", lw=0.8, label=label)
    print(json.dumps(res))
for ax, title, yl in ((axs[0], "H2 (x = 0.992 m)", "h (m)"), (axs[1], "H4 (x = 2.638 m)", "h (m)"),
                      (axs[2], "P1 (box face, z = 0.021 m)", "p (kPa)"),
                      (axs[3], "P1, 0.3-1 s, experiment's scale", "p (kPa)")):
    ax.set_title(title)
    ax.set_xlabel("t (s)")
    ax.set_ylabel(yl)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
axs[3].set_ylim(0, 2.5 * pp_exp / 1000)
fig.tight_layout()
fig.savefig(png)
