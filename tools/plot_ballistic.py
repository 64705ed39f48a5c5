#!/usr/bin/python3
"""plot_ballistic.py OUT_DIR CASE PNG: the probe z_mean of a ballistic run
against the exact z0 + vz t + gz t^2/2, and its error, as a PNG.
Prints the maximum error."""
import csv
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

out, case_path, png = sys.argv[1:4]
case = json.load(open(case_path))
g = case.get("physics", {}).get("gravity", [0, 0, -9.81])[2]
vz = case["particles"][0].get("velocity", [0, 0, 0])[2]
rows = list(csv.DictReader(open(f"{out}/probes.csv")))
t = np.array([float(r["t"]) for r in rows])
z = np.array([float(r["z_mean"]) for r in rows])
exact = z[0] + vz * t + 0.5 * g * t * t
err = np.abs(z - exact)
fig, (a, b) = plt.subplots(1, 2, figsize=(8, 3), dpi=80)
a.plot(t, exact, "k-", lw=3, alpha=0.3, label="exact")
a.plot(t, z, "r.", ms=3, label="sphdem (probe z_mean)")
a.set_xlabel("t (s)")
a.set_ylabel("z (m)")
a.legend()
b.semilogy(t[1:], np.maximum(err[1:], 1e-17), "b.", ms=3)
b.set_xlabel("t (s)")
b.set_ylabel("|z - exact| (m)")
b.set_title("error (round-off)")
fig.suptitle(f"{case['name']}: centroid height under gravity")
fig.tight_layout()
fig.savefig(png)
print(f"{err.max():.3e}")
