#!/usr/bin/env python3
"""Measurements and checks of DEM runs read back from bodies.csv,
summary.json, contacts.csv, probes.csv (used by make test and make validate).

  dem_check.py momentum DIR TOL        total P and L conserved (relative)
  dem_check.py rest DIR DRIFT ROT      bodies stay put; energy does not grow
  dem_check.py accel DIR A TOL         x(t) of body 0 fits x0 + a t^2/2 (rel.)
  dem_check.py hertz DIR DMAX FMAX TC TOL   first contact: max overlap,
                                       force and duration (relative TOL)
  dem_check.py restitution DIR E TOL   -v_out/v_in of body 0 (relative)
  dem_check.py energy DIR TOL          the energy probe never rises between
                                       outputs by more than TOL * |E0|
  dem_check.py stops DIR DIST TOL      body 0 comes to rest (< 1e-6 m/s)
                                       after sliding DIST (relative TOL)
  dem_check.py nohop DIR BODY DZ       body BODY never rises more than DZ
Exit 0 when it holds, 1 with a message when not.
"""
import csv
import json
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


def momentum_err(d):
    """Largest relative change of total linear and angular momentum."""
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
    return ep, el


def momentum(d, tol):
    ep, el = momentum_err(d)
    print("momentum: linear %.3g, angular %.3g relative (tolerance %g)" % (ep, el, tol))
    if not (ep <= tol and el <= tol):
        fail("momentum not conserved")


def rest_motion(d):
    """Per body: largest displacement (m) and rotation (rad) from the start;
    the energy series' initial value and largest gain over it (J)."""
    out = []
    for i, a in bodies(d).items():
        dx = np.sqrt(((a[:, 1:4] - a[0, 1:4]) ** 2).sum(axis=1)).max()
        # rotation angle from the initial orientation: 2 acos |q0 . q|
        c = np.clip(np.abs((a[:, 4:8] * a[0, 4:8]).sum(axis=1)), 0, 1)
        out.append((dx, (2 * np.arccos(c)).max()))
    e = np.array([float(r["energy"]) for r in csv.DictReader(open(d + "/probes.csv"))])
    return out, e[0], (e[1:] - e[0]).max()


def rest(d, drift, rotmax):
    motion, e0, growth = rest_motion(d)
    for i, (dx, ang) in enumerate(motion):
        print("body %d: drift %.3g m, rotation %.3g rad" % (i, dx, ang))
        if not (dx < drift and ang < rotmax):
            fail("body %d moved: drift %.3g m (< %g), rotation %.3g rad (< %g)" % (i, dx, drift, ang, rotmax))
    print("energy: initial %.9g J, largest gain %.3g J" % (e0, growth))
    if growth > 1e-9 * abs(e0):
        fail("energy grew by %.3g J" % growth)


def accel_of(d):
    """Acceleration of body 0 along x: past the first 0.1 s (the contacts
    settle), a least-squares fit x = x1 + v1 t + a t^2/2."""
    a = bodies(d)[0]
    t, x = a[:, 0], a[:, 1] - a[0, 1]
    sel = t >= 0.1
    return 2 * np.polyfit(t[sel], x[sel], 2)[0]


def accel(d, want, tol):
    got = accel_of(d)
    print("acceleration %.6g m/s^2, expected %.6g (rel. error %.3g)" % (got, want, abs(got / want - 1)))
    if abs(got / want - 1) > tol:
        fail("acceleration %.6g vs %.6g" % (got, want))


def hertz_of(d):
    """First body's contact: max overlap (m), max normal force (N) and
    duration (s: sub-steps with the contact open, times the sub-step)."""
    rows = [r for r in csv.DictReader(open(d + "/contacts.csv")) if r["body"] == "0"]
    t = np.array([float(r["t"]) for r in rows])
    h = np.min(np.diff(t))
    return (max(float(r["overlap"]) for r in rows), max(float(r["fn"]) for r in rows),
            t[-1] - t[0] + h)


def hertz(d, dmax, fmax, tc, tol):
    got = hertz_of(d)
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


def energy_series(d):
    return np.array([float(r["energy"]) for r in csv.DictReader(open(d + "/probes.csv"))])


def energy(d, tol):
    e = energy_series(d)
    gain = np.diff(e).max()
    print("energy %.9g -> %.9g J, largest rise between outputs %.3g J" % (e[0], e[-1], gain))
    if gain > tol * abs(e[0]):
        fail("energy rose by %.3g J (> %g |E0|)" % (gain, tol))


def stops(d, dist, tol):
    a = bodies(d)[0]
    moved = np.sqrt(((a[-1, 1:4] - a[0, 1:4]) ** 2).sum())
    v = np.sqrt((a[-1, 8:11] ** 2).sum())
    print("slid %.6g m (expected %.6g, rel. error %.3g), final speed %.3g m/s" % (moved, dist, abs(moved / dist - 1), v))
    if not (v < 1e-6 and abs(moved / dist - 1) <= tol):
        fail("did not stop where expected")


def nohop(d, body, dz):
    a = bodies(d)[int(body)]
    rise = (a[:, 3] - a[0, 3]).max()
    print("body %d rose at most %.3g m" % (int(body), rise))
    if rise > dz:
        fail("body %d rose %.3g m (> %g)" % (int(body), rise, dz))


if __name__ == "__main__":
    cmd, d, args = sys.argv[1], sys.argv[2], [float(x) for x in sys.argv[3:]]
    {"momentum": momentum, "rest": rest, "accel": accel, "hertz": hertz,
     "restitution": restitution, "energy": energy, "stops": stops,
     "nohop": nohop}[cmd](d, *args)
