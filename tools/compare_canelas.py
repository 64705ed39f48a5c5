#!/usr/bin/env python3
"""RMS of the cube's x(t) (centre, from the gate at x = 3.5 m) against the
Canelas et al. 2016 data, over the data's time span (the run must cover
it).  Prints the RMS in metres.

  compare_canelas.py RUN_DIR cube_x.csv
"""
import csv
import math
import sys

run, data = sys.argv[1], sys.argv[2]
rows = [r for r in csv.DictReader(open(run + "/bodies.csv")) if r["body"] == "0"]
t = [float(r["t"]) for r in rows]
x = [float(r["x"]) - 3.5 for r in rows]
d = [(float(r["t_s"]), float(r["x_m"])) for r in csv.DictReader(open(data))]
err = []
for td, xd in d:
    if td < t[0] or td > t[-1]:
        continue
    k = max(i for i in range(len(t)) if t[i] <= td)
    k = min(k, len(t) - 2)
    f = (td - t[k]) / (t[k + 1] - t[k])
    err.append(x[k] + f * (x[k + 1] - x[k]) - xd)
covered = len(err) == len(d)
print("%.3f%s" % (math.sqrt(sum(e * e for e in err) / len(err)), "" if covered else " (over %d of %d points)" % (len(err), len(d))))
