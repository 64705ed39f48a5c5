#!/usr/bin/python3
"""body_support.py RUN_DIR [--body NAME] [--at T]: what holds a body up in
the snapshot nearest T s (default: the last): the body's lowest surface
sphere, the water beneath it and the gap between them.

The body is NAME, or the one that starts highest (a column's top cube).
Beneath it: the fluid particles inside the body's footprint (its surface
spheres' x-y extent) and below its lowest point. Prints one JSON object: bottom_z (m, the lowest sphere's centre
less its radius), water_top_z (the highest of those fluid particles, m;
null when none: the depth of the sheet on the floor z = 0), gap_h (bottom_z - water_top_z over h: about 1 where the body rides on the
boundary particles' repulsion, a smoothing length above the water, as
DBC body particles hold fluid), and t."""
import argparse
import csv
import json
import os

import h5py
import numpy as np

ap = argparse.ArgumentParser()
ap.add_argument("run")
ap.add_argument("--body")
ap.add_argument("--at", type=float)
a = ap.parse_args()
summ = json.load(open(os.path.join(a.run, "summary.json")))
h = summ["h"]
names = {b["name"]: b["id"] for b in summ.get("bodies", [])}
if a.body:
    bid = names[a.body]
else:
    first = {}
    for r in csv.DictReader(open(os.path.join(a.run, "bodies.csv"))):
        first.setdefault(int(r["body"]), float(r["z"]))
    bid = max(first, key=first.get)
f = h5py.File(os.path.join(a.run, "particles.h5"), "r")
steps = sorted((k for k in f if k.startswith("step_")), key=lambda k: int(k.split("_")[1]))
times = np.array([f[k].attrs["time"] for k in steps])
g = f[steps[-1] if a.at is None else steps[int(np.argmin(abs(times - a.at)))]]
b = g["bodies"]
mine = b["body"][:] == bid
sp, rad = b["position"][:][mine], b["radius"][:][mine]
bottom = float((sp[:, 2] - rad).min())
lo, hi = sp[:, :2].min(axis=0), sp[:, :2].max(axis=0)
pos, kind = g["position"][:], g["kind"][:]
under = (kind == 0) & np.all(pos[:, :2] >= lo, axis=1) & np.all(pos[:, :2] <= hi, axis=1) & (pos[:, 2] < bottom)
top = float(pos[under, 2].max()) if under.any() else None
print(json.dumps({"t": float(g.attrs["time"]), "body": bid, "bottom_z": bottom, "water_top_z": top,
                  "gap_h": (bottom - top) / h if top is not None else None, "h": h}))
