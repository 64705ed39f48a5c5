#!/usr/bin/env python3
"""peer_front.py PEER_OUT DST LINE: keep what a page reads of a run of the
peer (DualSPHysics) on Koshizuka & Oka's column, in the form sphdem's runs
have, so that compare_front.py reads both alike.

PEER_OUT is the folder ../shared/peers/dualsphysics/run.sh wrote, LINE the
line it printed (peer=... dp=... particles=... steps=... wall_s=...). DST
gets probes.csv (t, front_x: the gauge Swl_z003's swlx, the front 0.03 m
above the floor, measured from the wall behind the column as the data
are) and summary.json (the line's figures, status done)."""
import csv
import json
import os
import sys

src, dst, line = sys.argv[1], sys.argv[2], sys.argv[3]
fields = dict(kv.split("=", 1) for kv in line.split())
os.makedirs(dst, exist_ok=True)
with open(os.path.join(src, "GaugesSWL_Swl_z003.csv")) as f, open(os.path.join(dst, "probes.csv"), "w") as g:
    rows = csv.reader(f, delimiter=";")
    next(rows)
    g.write("t,front_x\n")
    for r in rows:
        g.write("%s,%s\n" % (r[0], r[1]))
summ = {"status": "done", "solver": fields["peer"], "case": fields["case"], "dp": float(fields["dp"]),
        "n_fluid": int(fields["particles"]), "n_boundary": 0, "steps": int(fields["steps"]),
        "wall_s": float(fields["wall_s"]), "threads": int(fields.get("threads", 0)),
        "note": "n_fluid counts every particle GenCase made (fluid and walls)"}
json.dump(summ, open(os.path.join(dst, "summary.json"), "w"), indent=1)
print("kept %s -> %s" % (src, dst))
