#!/usr/bin/env python3
"""tools/fall_model.py against answers it does not compute itself: its
closed-form fall against a Runge-Kutta integration of the equation of
motion, the drag-free limit z0 - a t^2 / 2 with a = g (s - 1) / (s + Ca),
the terminal speed sqrt(2 (s - 1) g L / Cd); a fall made with given
(s, Ca, Cd) fitted back to its Ca and Cd, and to its s with the textbook's."""
import sys

import numpy as np

sys.path.insert(0, "tools")
import fall_model as fm  # noqa: E402

L, z0, g = 0.02, 0.13, fm.G
t = np.linspace(0.0, 0.3, 31)


def rk4(s, Ca, Cd, T, n):
    """z at T of (s + Ca) dv/dt = (s - 1) g - Cd v^2 / (2 L), from rest at z0."""
    def f(y):
        return np.array([-y[1], ((s - 1) * g - 0.5 * Cd * y[1] ** 2 / L) / (s + Ca)])
    y, h = np.array([z0, 0.0]), T / n
    for _ in range(n):
        k1 = f(y)
        k2 = f(y + h / 2 * k1)
        k3 = f(y + h / 2 * k2)
        k4 = f(y + h * k3)
        y = y + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return y


y = rk4(2.12, 0.7, 1.05, 0.3, 3000)
assert abs(fm.fall(np.array([0.3]), z0, 2.12, L, 0.7, 1.05)[0] - y[0]) < 1e-9, y

# No drag: uniform acceleration.
a = g * (2.12 - 1) / (2.12 + 0.7)
assert np.max(np.abs(fm.fall(t, z0, 2.12, L, 0.7, 0.0) - (z0 - a * t ** 2 / 2))) < 1e-12

# Long fall: the speed settles at the terminal one (and ln cosh does not overflow).
tl = np.array([29.999, 30.0])
zl = fm.fall(tl, 10.0, 2.12, L, 0.7, 1.05)
v = -(zl[1] - zl[0]) / (tl[1] - tl[0])
vt = np.sqrt(2 * (2.12 - 1) * g * L / 1.05)
assert np.all(np.isfinite(zl)) and abs(v / vt - 1) < 1e-6, (v, vt)

# A fall of known coefficients is fitted back to them.
z = fm.fall(t, z0, 2.7, L, 1.3, 1.6)
r = fm.fit(t, z, 2.7, L)
assert abs(r["Ca"] - 1.3) < 1e-3 and abs(r["Cd"] - 1.6) < 1e-3 and r["rms_m"] < 1e-7, r
assert r["textbook_rms_m"] > 1e-3, r  # the textbook's coefficients are not these

# Made with the textbook's coefficients: its density comes back.
z = fm.fall(t, z0, 1.9, L, fm.TEXTBOOK["Ca"], fm.TEXTBOOK["Cd"])
r = fm.textbook_density(t, z, L)
assert abs(r["textbook_s"] - 1.9) < 1e-4 and r["rms_m"] < 1e-8, r
print("fall model ok")
