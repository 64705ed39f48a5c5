#!/usr/bin/env python3
"""Checks of coupled (fluid + body) runs.

  fsi_check.py momentum DIR TOL      total momentum of fluid and bodies
                                     (probes px, py, pz) changes by at most
                                     TOL |M V0| (exit 1 if not)
  fsi_check.py load DIR TOL          probe.body_force columns fx, fy, fz of
                                     body 0 against M dV/dt from bodies.csv,
                                     in a run without gravity whose body
                                     touches nothing and that outputs after
                                     every step: largest difference over
                                     the largest |F| at most TOL (exit 1 if
                                     not)
  fsi_check.py apart DIR_A DIR_B    two runs of one case: for each body,
                                     the largest distance between its
                                     centres at the times both wrote
                                     (bodies.csv), and when
  fsi_check.py draft DIR L S T0      floating box of height L, relative
                                     density S: mean draft (level probe minus
                                     the bottom of the box) after T0 s
                                     against S L, and over the last 0.5 s;
                                     drift and spin over the run;
                                     the fluid's stand-off from the bottom
                                     face in the last snapshot
"""
import csv
import json
import os
import sys

import numpy as np


def bodies(d):
    rows = list(csv.DictReader(open(d + "/bodies.csv")))
    return np.array([[float(r[k]) for k in ("t", "x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz")]
                     for r in rows if r["body"] == "0"])


def apart(a, b):
    """Per body: (largest centre distance (m), its time (s)) over the times
    both runs' bodies.csv hold (to 1e-9 s)."""
    def rows(d):
        out = {}
        for r in csv.DictReader(open(d + "/bodies.csv")):
            out[(int(r["body"]), round(float(r["t"]), 9))] = np.array([float(r[k]) for k in ("x", "y", "z")])
        return out
    ra, rb = rows(a), rows(b)
    worst = {}
    for key in sorted(set(ra) & set(rb)):
        d = float(np.linalg.norm(ra[key] - rb[key]))
        if key[0] not in worst or d > worst[key[0]][0]:
            worst[key[0]] = (d, key[1])
    return worst


def momentum(d):
    """Largest change of the total momentum (probes px, py, pz) over the
    run, relative to the body's initial momentum |M V0|."""
    P = list(csv.DictReader(open(d + "/probes.csv")))
    p = np.array([[float(r[k]) for k in ("px", "py", "pz")] for r in P])
    B = bodies(d)
    M = json.load(open(d + "/summary.json"))["bodies"][0]["mass"]
    scale = M * np.sqrt((B[0, 8:11] ** 2).sum())
    err = np.abs(p - p[0]).max() / scale
    print(json.dumps({"rel_change": err, "body_dv": float(np.abs(B[-1, 8:11] - B[0, 8:11]).max())}))
    return err


def load(d):
    """The largest difference between the probed fluid force on body 0 (fx,
    fy, fz) and M (V[k+1] - V[k]) / (t[k+1] - t[k]), over the largest |F|:
    with one step between outputs and no other force on the body, the DEM
    moves it by exactly the probed force over that step."""
    P = list(csv.DictReader(open(d + "/probes.csv")))
    F = np.array([[float(r[k]) for k in ("fx", "fy", "fz")] for r in P])
    tp = np.array([float(r["t"]) for r in P])
    B = bodies(d)
    assert np.array_equal(tp, B[:, 0]), "probes.csv and bodies.csv must share their output times"
    M = json.load(open(d + "/summary.json"))["bodies"][0]["mass"]
    acc = M * np.diff(B[:, 8:11], axis=0) / np.diff(B[:, 0])[:, None]
    err = np.abs(acc - F[1:]).max() / np.abs(F[1:]).max()
    print(json.dumps({"rel_diff": err, "max_force": float(np.abs(F[1:]).max()), "outputs": len(tp)}))
    return err


def draft_track(d, L):
    """Times of bodies.csv and the draft at each: the level probe minus the
    bottom of the box (height L); with the body rows."""
    B = bodies(d)
    P = list(csv.DictReader(open(d + "/probes.csv")))
    tp = np.array([float(r["t"]) for r in P])
    lev = np.array([float(r["level"]) for r in P])
    return B[:, 0], np.interp(B[:, 0], tp, lev) - (B[:, 3] - L / 2), B


def draft(d, L, s, t0):
    t, zb_all, B = draft_track(d, L)
    sel = t >= t0
    zb = zb_all[sel]
    d_mean = zb.mean()
    drift = np.sqrt(((B[sel, 1:3] - B[sel, 1:3][0]) ** 2).sum(axis=1)).max()
    c = np.clip(np.abs((B[sel, 4:8] * B[sel, 4:8][0]).sum(axis=1)), 0, 1)
    spin = (2 * np.arccos(c)).max()
    late = B[sel, 0] >= B[-1, 0] - 0.5  # the last 0.5 s: still settling?
    r = {"draft": d_mean, "draft_exact": s * L, "draft_err": d_mean / (s * L) - 1,
         "draft_last": float(zb[late].mean()), "draft_last_err": float(zb[late].mean() / (s * L) - 1),
         "heave_amp": float(zb.max() - zb.min()) / 2, "drift": drift, "spin": spin,
         # Still sinking or rising? The trend of the draft error over t >= t0 (per second).
         "draft_trend": float(np.polyfit(t[sel], zb / (s * L) - 1, 1)[0]) if sel.sum() > 2 else None,
         }
    r["standoff_dp"], r["p_face"] = standoff(d, B[-1], L)
    r["p_face_ratio"] = r["p_face"] / (9.81 * 1000 * s * L) if r["p_face"] is not None else None
    print(json.dumps(r))


def last_snapshot(d):
    """The last snapshot group of a run's particles.h5, and the run's dp
    (None when summary.json is not there yet); (None, None) without
    snapshots."""
    try:
        import h5py
        f = h5py.File(d + "/particles.h5", "r")
    except (ImportError, OSError):
        return None, None
    steps = sorted((k for k in f if k.startswith("step_")), key=lambda k: int(k.split("_")[1]))
    dp = json.load(open(d + "/summary.json"))["dp"] if os.path.exists(d + "/summary.json") else None
    return f[steps[-1]], dp


def standoff(d, last, L):
    """Distance from the box's bottom face down to the mean height of the
    top fluid layer beneath it (fluid under the box's surface spheres, more
    than one dp in from their edge), in dp, in the last snapshot (dp/2 is a
    fluid that meets the face), and that layer's mean pressure carried up
    to the face hydrostatically (Pa): what the fluid would put on the face
    (rho0 = 1000, g = 9.81).  (None, None) without snapshots."""
    g, dp = last_snapshot(d)
    if g is None:
        return None, None
    pos, kind, p = g["position"][:], g["kind"][:], g["pressure"][:]
    b, fl, pf = g["bodies"]["position"][:], pos[kind == 0], p[kind == 0]  # b: the clump's surface spheres
    lo, hi = b[:, :2].min(axis=0) + dp, b[:, :2].max(axis=0) - dp
    bottom = last[3] - L / 2
    sel = (fl[:, 0] > lo[0]) & (fl[:, 0] < hi[0]) & (fl[:, 1] > lo[1]) & (fl[:, 1] < hi[1]) & (fl[:, 2] < bottom)
    under, pu = fl[sel], pf[sel]
    if len(under) == 0:
        return None, None
    top = under[:, 2] > under[:, 2].max() - dp / 2
    gap = bottom - under[top, 2].mean()
    return float(gap / dp), float(pu[top].mean() - 1000 * 9.81 * gap)


def tunnel(d, L, lo, hi):
    """Cubes of edge L in the box [lo, hi]: a centre closer than L/2 to a
    wall, or two centres closer than L, means one went into the other
    (whatever the rotation).  Prints the worst margins (m)."""
    rows = list(csv.DictReader(open(d + "/bodies.csv")))
    by_t = {}
    for r in rows:
        by_t.setdefault(r["t"], []).append(np.array([float(r[k]) for k in ("x", "y", "z")]))
    wall, pair = np.inf, np.inf
    for xs in by_t.values():
        for i, x in enumerate(xs):
            wall = min(wall, (x - lo - L / 2).min(), (hi - L / 2 - x).min())
            for y in xs[i + 1:]:
                pair = min(pair, np.sqrt(((x - y) ** 2).sum()) - L)
    return wall, pair


def outside(d, lo, hi):
    """Fluid particles past the first layer of a tank's wall particles
    (more than dp/2 outside its inner box [lo, hi]: into or through the
    wall, a leak) in the last snapshot, and that snapshot's time; (None,
    None) without snapshots.  2D runs (y = 0) are checked in x and z."""
    g, dp = last_snapshot(d)
    if g is None:
        return None, None
    x = g["position"][:][g["kind"][:] == 0]
    m = dp / 2 if dp is not None else 0
    axes = [d_ for d_ in range(3) if hi[d_] > lo[d_]]
    out = np.zeros(len(x), bool)
    for a in axes:
        out |= (x[:, a] < lo[a] - m) | (x[:, a] > hi[a] + m)
    return int(out.sum()), float(g.attrs["time"])


if __name__ == "__main__":
    if sys.argv[1] == "apart":
        w = apart(sys.argv[2], sys.argv[3])
        for k in sorted(w):
            print("body %d: largest distance %.4g m at t = %.4g s" % (k, w[k][0], w[k][1]))
        print(json.dumps({"apart_max_m": max(v[0] for v in w.values()) if w else None,
                          "bodies": {str(k): {"m": v[0], "t": v[1]} for k, v in w.items()}}))
        sys.exit(0 if w else 1)
    if sys.argv[1] == "momentum":
        sys.exit(int(momentum(sys.argv[2]) > float(sys.argv[3])))
    if sys.argv[1] == "load":
        sys.exit(int(load(sys.argv[2]) > float(sys.argv[3])))
    if sys.argv[1] == "tunnel":
        L = float(sys.argv[3])
        lo = np.array([float(x) for x in sys.argv[4].split(",")])
        hi = np.array([float(x) for x in sys.argv[5].split(",")])
        wall, pair = tunnel(sys.argv[2], L, lo, hi)
        print(json.dumps({"wall_margin": wall, "pair_margin": pair if np.isfinite(pair) else None}))
    if sys.argv[1] == "outside":
        lo = np.array([float(x) for x in sys.argv[3].split(",")])
        hi = np.array([float(x) for x in sys.argv[4].split(",")])
        n, t = outside(sys.argv[2], lo, hi)
        print(json.dumps({"outside": n, "t": t}))
    if sys.argv[1] == "draft":
        draft(sys.argv[2], *[float(x) for x in sys.argv[3:6]])
