#!/usr/bin/env python3
"""RMS of body 0's centre track against a digitised experiment, over the
data's time span (points outside the run's span are left out and said so).

  compare_track.py RUN_DIR DATA.csv AXIS [SHIFT] [--lag D] [--since T] [--until T]

AXIS x or z; the data's columns are t_s and x_m or z_m; SHIFT is
subtracted from the simulated coordinate (the Canelas data measure x from
the gate at x = 3.5 m).  Prints the RMS in metres.

--lag D: also the lag, the time by which the run is late in first moving
the body D metres from where it started (the first point at or past it,
in the run and in the data), and the RMS with the run moved earlier by that
lag: how far the track is off once it is set going, apart from when.  A
diagnostic beside the plain RMS, which is the figure a target is checked
on.  Prints the three tab-separated, "-" for the last two when the run or
the data never moves the body D.

--digits N: decimals of the RMS (4).  --until T: only the data points at or before T s (a diagnostic too: e.g.
the fall before the data's body comes to rest); --since T: only those at or
after T s (e.g. once the water can have reached the body).
"""
import argparse
import csv
import math

ap = argparse.ArgumentParser()
ap.add_argument("run")
ap.add_argument("data")
ap.add_argument("axis")
ap.add_argument("shift", nargs="?", type=float, default=0.0)
ap.add_argument("--lag", type=float, default=None)
ap.add_argument("--since", type=float, default=None)
ap.add_argument("--until", type=float, default=None)
ap.add_argument("--png", help="also draw the run's track and the data into this file")
ap.add_argument("--digits", type=int, default=4, help="decimals of the RMS printed (studies compare runs closer than 1e-4 m)")
a = ap.parse_args()
F = "%%.%df" % a.digits
rows = [r for r in csv.DictReader(open(a.run + "/bodies.csv")) if r["body"] == "0"]
t = [float(r["t"]) for r in rows]
x = [float(r[a.axis]) - a.shift for r in rows]
d = [(float(r["t_s"]), float(r[a.axis + "_m"])) for r in csv.DictReader(open(a.data))
     if (a.until is None or float(r["t_s"]) <= a.until) and (a.since is None or float(r["t_s"]) >= a.since)]


def rms(lag):
    """RMS over the data points inside the run's span, the run's times
    moved earlier by lag; the number of points used."""
    err = []
    for td, xd in d:
        ts = td + lag
        if ts < t[0] or ts > t[-1]:
            continue
        k = min(max(i for i in range(len(t)) if t[i] <= ts), len(t) - 2)
        f = (ts - t[k]) / (t[k + 1] - t[k])
        err.append(x[k] + f * (x[k + 1] - x[k]) - xd)
    return (math.sqrt(sum(e * e for e in err) / len(err)) if err else None), len(err)


def first_moved(ts, xs, dist):
    """The first time the track is dist or more from its start; None if never."""
    return next((tk for tk, xk in zip(ts, xs) if abs(xk - xs[0]) >= dist), None)


def span(n):
    """What the RMS is over, when not every data point."""
    return "" if n == len(d) else " (over %d of %d points)" % (n, len(d))


if a.png:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(5, 3.6), dpi=80)
    ax.plot([p[0] for p in d], [p[1] for p in d], "ko", mfc="none", ms=4, label="experiment")
    ax.plot(t, x, "-", label="run")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("%s of the centre (m)%s" % (a.axis, " - %g" % a.shift if a.shift else ""))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.png)
r0, n0 = rms(0.0)
if r0 is None:
    print("no overlap")
    raise SystemExit(0)
note = span(n0)
if a.lag is None:
    print((F + "%s") % (r0, note))
    raise SystemExit(0)
t_run = first_moved(t, x, a.lag)
t_data = first_moved([p[0] for p in d], [p[1] for p in d], a.lag)
if t_run is None or t_data is None:
    print((F + "%s\t-\t-") % (r0, note))
    raise SystemExit(0)
lag = t_run - t_data
r1, n1 = rms(lag)
print((F + "%s\t%.2f\t" + F + "%s") % (r0, note, lag, r1, span(n1)))
