#!/usr/bin/env python3
"""RMS of body 0's centre track against a digitised experiment, over the
data's time span (points outside the run's span are left out and said so).

  compare_track.py RUN_DIR DATA.csv AXIS [SHIFT]

AXIS x or z; the data's columns are t_s and x_m or z_m; SHIFT is
subtracted from the simulated coordinate (the Canelas data measure x from
the gate at x = 3.5 m).  Prints the RMS in metres.
"""
import csv
import math
import sys

run, data, axis = sys.argv[1], sys.argv[2], sys.argv[3]
shift = float(sys.argv[4]) if len(sys.argv) > 4 else 0.0
rows = [r for r in csv.DictReader(open(run + "/bodies.csv")) if r["body"] == "0"]
t = [float(r["t"]) for r in rows]
x = [float(r[axis]) - shift for r in rows]
d = [(float(r["t_s"]), float(r[axis + "_m"])) for r in csv.DictReader(open(data))]
err = []
for td, xd in d:
    if td < t[0] or td > t[-1]:
        continue
    k = min(max(i for i in range(len(t)) if t[i] <= td), len(t) - 2)
    f = (td - t[k]) / (t[k + 1] - t[k])
    err.append(x[k] + f * (x[k + 1] - x[k]) - xd)
if not err:
    print("no overlap")
    sys.exit(0)
note = "" if len(err) == len(d) else " (over %d of %d points)" % (len(err), len(d))
print("%.4f%s" % (math.sqrt(sum(e * e for e in err) / len(err)), note))
