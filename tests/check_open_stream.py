#!/usr/bin/env python3
"""tools/runs.py's open_stream on a made-up run whose answer is known: a
sheet of water N_LAYERS particles deep on a dp lattice, its lowest layer
LOW above the floor, moving at U, in front of a cube whose centre moves;
fluid outside the window (behind the cube, beside the side walls, too far
upstream) moving at another speed must not count.  The depth read is the
sheet's volume over the window (N_LAYERS dp at rho0, less at a higher
density), the lowest centre LOW, the speed U, and Ritter's stream the
closed form at the window's middle.  check_open_stream.py TMP."""
import csv
import json
import os
import sys

import h5py
import numpy as np

sys.path.insert(0, "tools")
import runs  # noqa: E402

tmp = sys.argv[1]
d = os.path.join(tmp, "run")
os.makedirs(d, exist_ok=True)
dp, N_LAYERS, LOW, U = 0.02, 3, 0.035, 2.1
json.dump({"status": "done", "dp": dp}, open(os.path.join(d, "summary.json"), "w"))
cube_x = {0.0: 5.275, 1.0: 5.275, 2.0: 7.275}  # t -> the cube's centre x (moves 2 m/s after t = 1)
with open(os.path.join(d, "bodies.csv"), "w", newline="") as f:
    wr = csv.writer(f)
    wr.writerow(["t", "body", "x", "y", "z"])
    for t, x in cube_x.items():
        wr.writerow([t, 0, x, 0.35, 0.075])


def sheet(x0, x1, y0, y1, u, rho):
    """Lattice particles filling [x0, x1] x [y0, y1] x N_LAYERS layers from LOW (x off the cells' edges)."""
    xs = np.arange(x0 + dp / 2, x1, dp)
    ys = np.arange(y0, y1, dp)  # on y = k dp: none on the side margins' lines (y = 0.05, 0.65)
    zs = LOW + dp * np.arange(N_LAYERS)
    p = np.array(np.meshgrid(xs, ys, zs, indexing="ij")).reshape(3, -1).T
    return p, np.tile([u, 0.0, 0.0], (len(p), 1)), np.full(len(p), rho)


with h5py.File(os.path.join(d, "particles.h5"), "w") as f:
    for k, (t, rho) in enumerate(((1.0, 1000.0), (1.5, 1010.0), (1.9, 1000.0))):
        face = np.interp(t, list(cube_x), list(cube_x.values())) - 0.075
        # the window's water, fluid around it that must not count, and a wall particle in it
        # (the window's water just fills it along x: a window moved by a particle's spacing reads -9 m/s)
        parts = [sheet(face - 0.6, face - 0.3, 0.0, 0.7, U, rho), sheet(face - 0.3, face + 0.5, 0.0, 0.7, -9.0, 1000.0),
                 sheet(face - 2.0, face - 0.6, 0.0, 0.7, -9.0, 1000.0)]
        pos, vel, den = (np.concatenate(a) for a in zip(*parts))
        pos = np.vstack([pos, [face - 0.45, 0.35, 0.0]])
        vel = np.vstack([vel, [0.0, 0.0, 0.0]])
        den = np.append(den, 1000.0)
        kind = np.zeros(len(pos), dtype=np.int8)
        kind[-1] = 1
        # sheet() fills the whole width: the particles beside the side walls (y < 0.05 or > 0.65)
        # must be left out by the window itself
        g = f.create_group("step_%06d" % k)
        g.attrs["time"] = t
        for name, a in (("position", pos), ("velocity", vel), ("density", den), ("kind", kind)):
            g.create_dataset(name, data=a)

rows = runs.open_stream(d, (0.9, 1.6))
assert rows is not None and [r[0] for r in rows] == [1.0, 1.5], rows  # 1.9 s is outside the span
for t, depth, low, u, ur, hr in rows:
    rho = 1000.0 if t == 1.0 else 1010.0
    face = np.interp(t, list(cube_x), list(cube_x.values())) - 0.075
    # the window holds whole lattice cells: its 0.3 m x 0.6 m at dp 0.02 m are 15 x 30 of them
    want = N_LAYERS * dp * 1000.0 / rho
    assert abs(depth - want) < 1e-12, (t, depth, want)
    assert abs(low - LOW) < 1e-12, (t, low)
    assert abs(u - U) < 1e-12, (t, u)
    s = (face - 0.45 - runs.CANELAS_GATE) / t
    c = (9.81 * 0.4) ** 0.5
    assert abs(ur - 2 / 3 * (c + s)) < 1e-12 and abs(hr - (2 * c - s) ** 2 / (9 * 9.81)) < 1e-12, (ur, hr)
print("open_stream: depth, lowest, speed and Ritter's stream as built")
