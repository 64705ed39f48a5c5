#!/usr/bin/python3
"""check_hydrostatic.py OUT_DIR CASE [PNG] [--frame-velocity UX,UY,UZ]: the
last snapshot of a tank at rest against hydrostatics; with a frame velocity
U, of a tank carried at constant velocity U (boundary.motion) with its
water, seen in the tank's frame (positions x - U t, velocities v - U).
Prints one JSON line:

  p_layer_err   max over horizontal layers (dp thick, more than 2h from the
                free surface and the walls) of |mean p - rho0 g (H - z)| over
                the pressure scale rho0 g H, H the initial surface
  p_deep_err    the same relative to the local rho0 g (H - z), for layers in
                the lower half (near the surface the local value goes to 0
                and any offset of a few Pa, e.g. from the surface settling by
                a fraction of dp, becomes a large fraction of it)
  p_rms_err     RMS over the interior particles of (p - exact)/(rho0 g H)
  surface_err   |highest fluid particle + dp/2 - H|, in units of dp
  escaped       fluid particles outside the tank's inner box
  ke_ratio      kinetic energy per unit mass over g H
and, with PNG, plots p(z) of every fluid particle against the exact line.
"""
import json
import sys

import h5py
import numpy as np

args = sys.argv[1:]
U = np.zeros(3)
if "--frame-velocity" in args:
    k = args.index("--frame-velocity")
    U = np.array([float(c) for c in args[k + 1].split(",")])
    del args[k:k + 2]
out, case_path = args[0], args[1]
case = json.load(open(case_path))
summary = json.load(open(f"{out}/summary.json"))  # the run's dp, after --set
dim, dp, h = case["dim"], summary["dp"], summary["h"]
g = abs(case.get("physics", {}).get("gravity", [0, 0, -9.81])[2])
rho0 = case.get("physics", {}).get("rho0", 1000.0)
tank = next(p for p in case["particles"] if p["type"] == "tank")
water = next(p for p in case["particles"] if p["type"] == "fluid_box")
H = water["max"][2]
lo, hi = np.array(tank["min"], float), np.array(tank["max"], float)
with h5py.File(f"{out}/particles.h5", "r") as f:
    last = sorted(k for k in f if k.startswith("step_"))[-1]
    t = f[last].attrs["time"]
    kind = f[last]["kind"][:]
    fl = kind == 0
    x = f[last]["position"][:][fl]
    v = f[last]["velocity"][:][fl]
    p = f[last]["pressure"][:][fl]
x = x - U * t  # the tank's frame
v = v - U
axes = [0, 2] if dim == 2 else [0, 1, 2]
inside = np.ones(len(x), bool)
for d in axes:
    inside &= (x[:, d] >= lo[d]) & (x[:, d] <= hi[d] if d != 2 else True)
escaped = int((~inside).sum())
depth = H - x[:, 2]
interior = depth > 2 * h
for d in axes[:-1] if dim == 3 else [0]:
    interior &= (x[:, d] > lo[d] + 2 * h) & (x[:, d] < hi[d] - 2 * h)
interior &= x[:, 2] > lo[2] + 2 * h
pe = rho0 * g * depth
pscale = rho0 * g * H
rel = (p - pe)[interior] / pscale
layers = np.floor(x[interior, 2] / dp)
worst = deep = 0.0
for L in np.unique(layers):
    sel = layers == L
    err = abs((p[interior][sel] - pe[interior][sel]).mean())
    worst = max(worst, err / pscale)
    if depth[interior][sel].mean() > H / 2:
        deep = max(deep, err / pe[interior][sel].mean())
res = {
    "t": float(t),
    "n_interior": int(interior.sum()),
    "p_layer_err": float(worst),
    "p_deep_err": float(deep),
    "p_rms_err": float(np.sqrt(np.mean(rel ** 2))),
    "surface_err": float(abs(x[:, 2].max() + dp / 2 - H) / dp),
    "escaped": escaped,
    "ke_ratio": float(0.5 * (v ** 2).sum(axis=1).mean() / (g * H)),
}
print(json.dumps(res))
if len(args) > 2:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(4, 4), dpi=80)
    ax.plot(p / 1000, x[:, 2], ".", ms=1, alpha=0.4, label="fluid particles")
    zz = np.linspace(0, H, 50)
    ax.plot(rho0 * g * (H - zz) / 1000, zz, "k-", label="rho0 g (H - z)")
    ax.set_xlabel("p (kPa)")
    ax.set_ylabel("z (m)")
    ax.set_title(f"{case['name']} at t = {t:.2f} s")
    ax.legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    fig.savefig(args[2])
