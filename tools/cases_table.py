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
import re
import subprocess
import sys

sd, readme = sys.argv[1], sys.argv[2]
rows = ["| case | what it is | dim | dp (m) | particles | steps (estimate) |", "|---|---|---|---|---|---|"]
for path in sorted(glob.glob("cases/*.json")) + sorted(glob.glob("cases/dem/*.json")):
    case = json.load(open(path))
    out = subprocess.run([sd, "check", path], capture_output=True, text=True)
    if out.returncode:
        sys.exit("cases_table.py: %s: check failed: %s" % (path, out.stderr.strip()))
    info = dict(re.split(r"\s{2,}", line.strip(), maxsplit=1) for line in out.stdout.splitlines() if "  " in line.strip())
    n = re.search(r"\((\d+) in all\)", info.get("particles", ""))
    parts = int(n.group(1)) if n else int(re.match(r"\d+", info.get("particles", "0")).group(0) or 0)
    dt = re.match(r"([0-9.e+-]+) s", info.get("first dt", ""))
    end = re.match(r"([0-9.e+-]+) s", info.get("end time", ""))
    steps = "%.2g" % (float(end.group(1)) / float(dt.group(1))) if dt and end else "-"
    bodies = re.match(r"(\d+)", info.get("bodies", "0"))
    count = "{:,}".format(parts) if parts else "none (%s bodies)" % (bodies.group(1) if bodies else "0")
    what = case.get("description", "").split("; data:")[0].replace("|", "/")
    rows.append("| `%s` | %s | %s | %s | %s | %s |" % (
        os.path.relpath(path, "cases")[:-5], what, case.get("dim", 3), case.get("dp", "-"), count, steps))
text = open(readme).read()
a, b = text.index("<!-- cases:begin -->"), text.index("<!-- cases:end -->")
text = text[:a] + "<!-- cases:begin -->\n" + "\n".join(rows) + "\n" + text[b:]
open(readme, "w").write(text)
print("wrote %d cases into %s" % (len(rows) - 2, readme))
