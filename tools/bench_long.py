#!/usr/bin/env python3
"""Wall time of long runs (hours, with restarts), for docs/benchmarks.md:
one Markdown table row per run folder given.

  bench_long.py [--archive DIR] RUN_DIR... [--archive DIR2 RUN_DIR...]

With --archive, a RUN_DIR after it that holds no run (out/ of a fresh checkout) is
read from DIR/<its name>, the copy of its summary and log that
`tools/runs.py archive` (or the page that ran it) kept, and the row says
so, and whether the case file has changed since the run.

Whole run: summary.json's wall_s_total (across restarts).  Where an older
checkpoint on the way did not record it, the run's own part scaled to all
its steps (an estimate, and said so).  The log's step lines carry the wall
time so far: the median cost of 100 steps times the steps is given too,
being robust to pauses and to other jobs on a shared machine.
"""
import json
import os
import re
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from runs import archived_case_changed, archived_copy  # noqa: E402

# "wall" is the time since the run's first start; "wall+" (after a checkpoint
# that did not record it) since this part's start: usable for rates only.
STEP = re.compile(r"^step (\d+) t = (\S+) s dt = \S+ s \([^)]*\)(?: wall(\+?) (\S+) s)?$")


def log_rate(d):
    """Median wall seconds per step over the log's 100-step stretches
    (None where the log has no wall times), and the last (step, t, wall)
    it shows (wall -1 if not recorded; None: no step line)."""
    pts = []
    try:
        for line in open(os.path.join(d, "log.txt")):
            m = STEP.match(line.strip())
            if m:
                pts.append((int(m.group(1)), float(m.group(2)), float(m.group(4) or -1), m.group(3) == "+"))
    except OSError:
        return None, None
    # Consecutive lines of one part only (a restart resets "wall+").
    per = [(b[2] - a[2]) / (b[0] - a[0]) for a, b in zip(pts, pts[1:])
           if b[0] > a[0] and b[2] > a[2] and a[2] >= 0 and a[3] == b[3]]
    if pts and pts[-1][3]:  # the whole run's wall time is not known
        pts[-1] = (pts[-1][0], pts[-1][1], -1, True)
    return (statistics.median(per) if per else None), (pts[-1][:3] if pts else None)


def row(d, name=None):
    try:
        s = json.load(open(os.path.join(d, "summary.json")))
    except (OSError, ValueError):
        s = None
    med, last = log_rate(d)
    name = name or os.path.basename(os.path.normpath(d))
    if s is None:
        if last is None:
            return "| %s | not run | | | | | | |" % name
        return "| %s | running or killed at t = %.3f s | %d | | | %s | %s | |" % (
            name, last[1], last[0], "%.0f so far" % last[2] if last[2] >= 0 else "not recorded",
            "%.0f so far" % (med * last[0]) if med else "-")
    n = s["n_fluid"] + s["n_boundary"]
    steps = s["steps"]
    if s.get("wall_s_total") is not None or s["steps_this_run"] == steps:
        total, how = s.get("wall_s_total") or s["wall_s"], "measured"
    else:
        total = s["wall_s"] * steps / max(s["steps_this_run"], 1)
        start = "t = %.3f s" % s["t_start"] if "t_start" in s else "its restart"
        how = "estimate: the part from %s (%.0f s, %d steps) at its rate" % (start, s["wall_s"], s["steps_this_run"])
    return "| %s | %s, t = %.3g s | %d | %d | %d | %.0f (%s) | %s | %.3g |" % (
        name, s["status"], s["t_end"], steps, n, s["threads"], total, how,
        "%.0f" % (med * steps) if med else "-", n * steps / total)


if __name__ == "__main__":
    print("| run | status | steps | particles | threads | wall, whole run (s) | median rate x steps (s) "
          "| particle-steps/s |")
    print("|---|---|---|---|---|---|---|---|")
    args, archive, runs = sys.argv[1:], None, []
    while args:  # --archive DIR applies to the run folders after it
        if args[0] == "--archive":
            archive, args = args[1], args[2:]
        else:
            runs.append((args[0], archive))
            args = args[1:]
    for d, archive in runs:
        # the folder under out/ (validate/fsi/..., speed/...): runs of one
        # case in two places are told apart
        name = os.path.relpath(os.path.normpath(d), "out") if os.path.normpath(d).startswith("out" + os.sep) \
            else os.path.basename(os.path.normpath(d))
        kept = archived_copy(archive, d) if archive else None
        if kept and not os.path.exists(os.path.join(d, "log.txt")) and os.path.exists(os.path.join(kept, "log.txt")):
            changed = archived_case_changed(kept)
            print(row(kept, "%s (archived in %s%s)" % (
                name, kept, {True: "; its case file has changed since", None: "; case file unknown"}.get(changed, ""))))
        else:
            print(row(d, name))
