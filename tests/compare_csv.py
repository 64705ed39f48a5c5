#!/usr/bin/python3
"""compare_csv.py A B TOL: two runs' CSV files (bodies.csv, probes.csv)
have the same rows and columns and every number within TOL of the other
(absolute).  For runs whose physics is the same and whose sums are taken
in another order: they differ by round-off, grown by the dynamics."""
import csv
import sys

a, b, tol = sys.argv[1], sys.argv[2], float(sys.argv[3])
ra, rb = list(csv.reader(open(a))), list(csv.reader(open(b)))
if len(ra) != len(rb) or ra[0] != rb[0]:
    print(f"FAIL: {len(ra)} rows against {len(rb)}, or other columns")
    sys.exit(1)
worst, where = 0.0, ""
for k, (x, y) in enumerate(zip(ra[1:], rb[1:]), start=2):
    for name, u, v in zip(ra[0], x, y):
        d = abs(float(u) - float(v))
        if d > worst:
            worst, where = d, f"row {k}, {name}"
print(f"max |diff| {worst:.3g} ({where or 'none'}); tolerance {tol:g}")
sys.exit(0 if worst <= tol else 1)
