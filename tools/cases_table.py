#!/usr/bin/python3
"""cases_table.py SPHDEM README.md: write the table of the shipped cases
(cases/*.json and cases/dem/*.json) into README.md between the markers
<!-- cases:begin --> and <!-- cases:end -->: what each case is (its
description), its dimension and dp, and what `sphdem check` counts of it:
particles, and the steps to its end time at the first dt (an estimate: the
time step moves with the flow)."""
import glob
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from runs import check_info  # noqa: E402

sd, readme = sys.argv[1], sys.argv[2]
rows = ["| case | what it is | dim | dp (m) | particles | steps (estimate) |", "|---|---|---|---|---|---|"]
for path in sorted(glob.glob("cases/*.json")) + sorted(glob.glob("cases/dem/*.json")):
    case = json.load(open(path))
    info = check_info(sd, path)
    if "error" in info:
        sys.exit("cases_table.py: %s: check failed: %s" % (path, info["error"]))
    parts = info["particles"]
    steps = "%.2g" % (info["end"] / info["first_dt"]) if info["first_dt"] and info["end"] else "-"
    count = "{:,}".format(parts) if parts else "none (%d bodies)" % info["bodies"]
    what = case.get("description", "").split("; data:")[0].replace("|", "/")
    rows.append("| `%s` | %s | %s | %s | %s | %s |" % (
        os.path.relpath(path, "cases")[:-5], what, case.get("dim", 3), case.get("dp", "-"), count, steps))
text = open(readme).read()
a, b = text.index("<!-- cases:begin -->"), text.index("<!-- cases:end -->")
text = text[:a] + "<!-- cases:begin -->\n" + "\n".join(rows) + "\n" + text[b:]
open(readme, "w").write(text)
print("wrote %d cases into %s" % (len(rows) - 2, readme))
