#!/usr/bin/env python3
"""What a sinking body's measured fall says about its density: the fall of a
cube of side L and relative density s from rest, with added mass and
quadratic (steady) drag,

    (s + Ca) dv/dt = (s - 1) g - (Cd / 2) v^2 / L,

that is dv/dt = A - B v^2, A = g (s - 1) / (s + Ca), B = Cd / (2 L (s + Ca)),
whose solution from rest is v = vt tanh(t / tau), z = z0 - vt tau ln cosh(t / tau)
with vt = sqrt(A / B) (the terminal speed) and tau = 1 / sqrt(A B).

The data fix A and B only, so every s fits equally well with its own Ca and
Cd: what tells densities apart is how far from a cube's textbook values
(potential-flow added mass Ca = 0.7, face-on drag Cd = 1.05: e.g. Hoerner,
Fluid-Dynamic Drag, ch. 3) the coefficients it needs lie. Printed for each
density the source gives: the fitted Ca and Cd, the RMS of that fit, and the
RMS of the textbook fall; last, the s the textbook coefficients fit best.
Steady drag is a model: a body starting from rest also feels the history
(Basset) force, which the fitted Ca and Cd take up.

  fall_model.py DATA.csv L S [S...]   (one JSON line per S, then the textbook s)

DATA.csv: t_s, z_m of the body's centre (the Qiu sinking cube's file), which
ends with the body at rest on the floor. Points from the first within L/4 of
that resting height on are left out (the landing)."""
import json
import sys

import numpy as np

G = 9.81
TEXTBOOK = {"Ca": 0.7, "Cd": 1.05}


def log_cosh(x):
    """ln cosh x, without overflow for large |x|."""
    return np.abs(x) + np.log1p(np.exp(-2 * np.abs(x))) - np.log(2)


def fall_ab(t, z0, A, B):
    """z(t) from rest at z0 for dv/dt = A - B v^2 (B = 0: uniform acceleration)."""
    if B <= 0:
        return z0 - A * t ** 2 / 2
    vt, tau = np.sqrt(A / B), 1 / np.sqrt(A * B)
    return z0 - vt * tau * log_cosh(t / tau)


def fall(t, z0, s, L, Ca, Cd):
    """z(t) of a cube of side L, relative density s, with coefficients Ca, Cd."""
    return fall_ab(t, z0, G * (s - 1) / (s + Ca), Cd / (2 * L * (s + Ca)))


def minimise_1d(f, lo, hi, n=400, refine=60):
    """The x in [lo, hi] (log-spaced scan, then golden-section) minimising f."""
    xs = np.geomspace(lo, hi, n)
    i = int(np.argmin([f(x) for x in xs]))
    a, b = xs[max(i - 1, 0)], xs[min(i + 1, n - 1)]
    r = (np.sqrt(5) - 1) / 2
    for _ in range(refine):
        c, d = b - r * (b - a), a + r * (b - a)
        if f(c) < f(d):
            b = d
        else:
            a = c
    return (a + b) / 2


def fit_ab(t, z):
    """Least-squares (A, B) of a fall from rest at z[0]: for a given tau the
    depth is linear in c = vt tau, so only tau is searched."""
    t0, dz = t - t[0], z[0] - z

    def shape(tau):
        return tau ** 2 * log_cosh(t0 / tau)

    def best_c(tau):
        f = shape(tau)
        return float(f @ dz / (f @ f))

    def sse(tau):
        return float(((best_c(tau) * shape(tau) - dz) ** 2).sum())

    tau = minimise_1d(sse, 1e-3, 1e3)
    A = best_c(tau)  # dz = (vt / tau) tau^2 ln cosh = A tau^2 ln cosh(t / tau), A = vt / tau
    return A, 1 / (A * tau ** 2)


def fit(t, z, s, L):
    """Ca, Cd that fit the fall best for relative density s, the RMS (m) then,
    and the RMS with the textbook coefficients."""
    A, B = fit_ab(t, z)
    Ca = G * (s - 1) / A - s
    Cd = 2 * L * B * (s + Ca)
    rms = float(np.sqrt(np.mean((fall_ab(t - t[0], z[0], A, B) - z) ** 2)))
    tb = fall(t - t[0], z[0], s, L, TEXTBOOK["Ca"], TEXTBOOK["Cd"]) - z
    return {"s": s, "Ca": float(Ca), "Cd": float(Cd), "rms_m": rms,
            "textbook_rms_m": float(np.sqrt(np.mean(tb ** 2))), "points": len(t)}


def textbook_density(t, z, L):
    """The relative density the textbook coefficients fit best, and the RMS (m)."""
    def sse(s):
        return float(((fall(t - t[0], z[0], s, L, TEXTBOOK["Ca"], TEXTBOOK["Cd"]) - z) ** 2).sum())
    s = minimise_1d(lambda x: sse(1 + x), 1e-4, 1e2) + 1
    return {"textbook_s": float(s), "rms_m": float(np.sqrt(sse(s) / len(t)))}


def analyse(path, L, densities):
    """fit() for each relative density and textbook_density(), on the fall in
    PATH before the landing."""
    d = np.loadtxt(path, delimiter=",", skiprows=1)
    t, z = d[:, 0], d[:, 1]
    landed = np.nonzero(z < z[-1] + L / 4)[0]
    n = landed[0] if len(landed) else len(t)
    return [fit(t[:n], z[:n], s, L) for s in densities], textbook_density(t[:n], z[:n], L)


def main(argv):
    if len(argv) < 4:
        sys.exit(__doc__)
    fits, tb = analyse(argv[1], float(argv[2]), [float(s) for s in argv[3:]])
    for f in fits + [tb]:
        print(json.dumps(f))


if __name__ == "__main__":
    main(sys.argv)
