"""Reading an error against resolution: where a straight line through the
figures reaches a target, and the limit a power law through the three
finest implies. Guides through a few points, not proofs of convergence."""
import numpy as np


def line_reaches(pts, target):
    """The dp at which a least-squares line through PTS, (dp, error) pairs,
    reaches TARGET; None when the line does not fall with dp to below it
    (its slope is not positive, or its value at dp = 0 is above TARGET)."""
    slope, icpt = np.polyfit([float(dp) for dp, _ in pts], [e for _, e in pts], 1)
    return (target - icpt) / slope if slope > 0 and icpt < target else None


def power_limit(dps, errs):
    """e = e_inf + C dp^p through three points, dp falling and e falling by
    less each time: (e_inf, p), p from the ratio of the two drops by
    bisection on [0.05, 20]; None when the three do not fall so."""
    (d1, d2, d3), (e1, e2, e3) = [float(d) for d in dps], errs
    if not (d1 > d2 > d3 > 0 and e1 > e2 > e3):
        return None
    ratio = (e1 - e2) / (e2 - e3)

    def f(p):
        return (d1 ** p - d2 ** p) / (d2 ** p - d3 ** p) - ratio
    lo, hi = 0.05, 20.0
    if f(lo) * f(hi) > 0:
        return None
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if f(lo) * f(mid) > 0 else (lo, mid)
    p = 0.5 * (lo + hi)
    return e3 - (e2 - e3) / (d2 ** p - d3 ** p) * d3 ** p, p
