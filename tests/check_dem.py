#!/usr/bin/env python3
"""Checks of DEM runs read back from bodies.csv, summary.json, contacts.csv.

  check_dem.py momentum DIR TOL        total P and L conserved (relative)
  check_dem.py rest DIR DRIFT ROT      bodies stay put; energy does not grow
  check_dem.py accel DIR A TOL         x(t) of body 0 fits x0 + a t^2/2 (rel.)
  check_dem.py hertz DIR DMAX FMAX TC TOL   first contact: max overlap,
                                       force and duration (relative TOL)
  check_dem.py restitution DIR E TOL   -v_out/v_in of body 0 (relative)
Exit 0 when it holds, 1 with a message when not.
"""
import csv
import json
import math
import sys

import numpy as np


def bodies(d):
    rows = list(csv.DictReader(open(d + "/bodies.csv")))
    out = {}
    for r in rows:
        out.setdefault(int(r["body"]), []).append([float(r[k]) for k in (
            "t", "x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz")])
    return {k: np.array(v) for k, v in out.items()}


def rot(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def momentum(d, tol):
    B = bodies(d)
    S = json.load(open(d + "/summary.json"))["bodies"]
    n = len(B[0])
    P = np.zeros((n, 3))
    L = np.zeros((n, 3))
    for i, s in enumerate(S):
        a = B[i]
        m, Ib = s["mass"], np.array(s["inertia"])
        for k in range(n):
            R = rot(a[k, 4:8])
            Iw = R @ np.diag(Ib) @ R.T
            p = m * a[k, 8:11]
            P[k] += p
            L[k] += np.cross(a[k, 1:4], p) + Iw @ a[k, 11:14]
    ep = np.abs(P - P[0]).max() / np.abs(P[0]).max()
    el = np.abs(L - L[0]).max() / np.abs(L[0]).max()
    print("momentum: linear %.3g, angular %.3g relative (tolerance %g)" % (ep, el, tol))
    if not (ep <= tol and el <= tol):
        fail("momentum not conserved")


def rest(d, drift, rotmax):
    B = bodies(d)
    for i, a in B.items():
        dx = np.abs(a[:, 1:4] - a[0, 1:4]).max()
        # rotation angle from the initial orientation: 2 acos |q0 . q|
        c = np.clip(np.abs((a[:, 4:8] * a[0, 4:8]).sum(axis=1)), 0, 1)
        ang = (2 * np.arccos(c)).max()
        print("body %d: drift %.3g m, rotation %.3g rad" % (i, dx, ang))
        if not (dx < drift and ang < rotmax):
            fail("body %d moved: drift %.3g m (< %g), rotation %.3g rad (< %g)" % (i, dx, drift, ang, rotmax))
    e = np.array([float(r["energy"]) for r in csv.DictReader(open(d + "/probes.csv"))])
    growth = (e[1:] - e[0]).max()
    print("energy: initial %.9g J, largest gain %.3g J" % (e[0], growth))
    if growth > 1e-9 * abs(e[0]):
        fail("energy grew by %.3g J" % growth)


def accel(d, want, tol):
    a = bodies(d)[0]
    t, x = a[:, 0], a[:, 1] - a[0, 1]
    # past the first 0.1 s (the contacts settle), fit x = x1 + v1 t + a t^2/2
    sel = t >= 0.1
    c = np.polyfit(t[sel], x[sel], 2)
    got = 2 * c[0]
    print("acceleration %.6g m/s^2, expected %.6g (rel. error %.3g)" % (got, want, abs(got / want - 1)))
    if abs(got / want - 1) > tol:
        fail("acceleration %.6g vs %.6g" % (got, want))


def hertz(d, dmax, fmax, tc, tol):
    rows = [r for r in csv.DictReader(open(d + "/contacts.csv")) if r["body"] == "0"]
    t = np.array([float(r["t"]) for r in rows])
    h = np.min(np.diff(t))
    got = (max(float(r["overlap"]) for r in rows), max(float(r["fn"]) for r in rows),
           t[-1] - t[0] + h)
    for name, g, w in zip(("max overlap", "max force", "contact time"), got, (dmax, fmax, tc)):
        print("%s %.5g, Hertz %.5g (rel. error %.3g)" % (name, g, w, abs(g / w - 1)))
        if abs(g / w - 1) > tol:
            fail("%s %.5g vs %.5g" % (name, g, w))


def restitution(d, e, tol):
    a = bodies(d)[0]
    got = -a[-1, 10] / a[0, 10]
    print("restitution out %.5g, in %.5g (rel. error %.3g)" % (got, e, abs(got / e - 1)))
    if abs(got / e - 1) > tol:
        fail("restitution %.5g vs %.5g" % (got, e))


if __name__ == "__main__":
    cmd, d, args = sys.argv[1], sys.argv[2], [float(x) for x in sys.argv[3:]]
    {"momentum": momentum, "rest": rest, "accel": accel, "hertz": hertz,
     "restitution": restitution}[cmd](d, *args)
