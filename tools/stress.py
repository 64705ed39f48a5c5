#!/usr/bin/python3
"""stress.py [SUITE.json] [--threads N] [--only TEXT] [--report]: run the
hard cases of a stress suite (studies/stress.json) and write its page
(docs/stability.md).

Each entry runs one case (its file and --set overrides) and says what it
pushes, the outcome it must have ("done", or "unphysical": the guard must
stop it with exit 3 and a message matching the regular expression
"message") and the bounds its
outputs must hold.  A bound reads one column of probes.csv or bodies.csv
(or "speed": |v| of a body from vx, vy, vz; or a summary.json key with
"summary", dotted into an object: "n_lost_by.speed") and takes a statistic of it:

  max, min, first, last    over the rows (those from t >= "after" on)
  rise                     the largest value less the first (a gain)
  drift                    the largest distance from the first value
  maxdev                   the largest distance from "ref" (an exact value)

then checks it against "max" and "min", each times |first value of the
column "of"| where "of" is given (a bound relative to the scene's own
scale, e.g. an energy gain against the potential energy at the start), or
of summary.json's key K for "of": "summary.K" (e.g. summary.c0).
A bound with "report" (its text: why it may not hold) is the physics'
answer where the case is past the method's resolution: its value is shown,
and not meeting it is stated as a finding, not counted as a miss.  The page
has one row per entry: what it pushes, the outcome (each bound's value
against its limit, or the guard's message) and the cost; the exit status is
1 if any entry missed its outcome or a bound.

The suite's "intro" opens the page and its "outro" (lines) closes it: what
the rows found, in words.  Runs go to out/stress/NAME and are reused while their command is the same
(tools/study.py's run_case); --report rewrites the page from them.
"""
import csv
import json
import math
import os
import re
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from study import run_case, summary  # noqa: E402

ROOT = os.path.dirname(HERE)


def rows(path, after):
    """The rows of a CSV (dicts of floats) with t >= after."""
    if not os.path.exists(path):
        return []
    with open(path) as f:
        out = []
        for r in csv.DictReader(f):
            row = {}
            for k, v in r.items():
                try:
                    row[k] = float(v)
                except (TypeError, ValueError):
                    row[k] = v
            if row.get("t", 0) >= after:
                out.append(row)
        return out


def series(d, b):
    """The values the bound b reads, in time order (a list of floats)."""
    if "summary" in b:  # a key, or a dotted path into an object
        v = summary(d)
        for k in b["summary"].split("."):
            v = v.get(k) if isinstance(v, dict) else None
        return [] if v is None else [float(v)]
    rs = rows(os.path.join(d, b.get("file", "probes.csv")), b.get("after", -1e300))
    if "body" in b:
        rs = [r for r in rs if r.get("body") == b["body"]]
    if b["column"] == "speed":
        return [math.sqrt(r["vx"] ** 2 + r["vy"] ** 2 + r["vz"] ** 2) for r in rs]
    return [r[b["column"]] for r in rs if b["column"] in r]


STATS = {
    "max": max,
    "min": min,
    "first": lambda s: s[0],
    "last": lambda s: s[-1],
    "rise": lambda s: max(s) - s[0],
    "drift": lambda s: max(abs(x - s[0]) for x in s),
}


def check_bound(d, b):
    """(value, limit text, held) for bound b of the run in d."""
    s = series(d, b)
    if not s or any(not math.isfinite(x) for x in s):
        return None, "", False
    stat = b.get("stat", "max")
    v = max(abs(x - b["ref"]) for x in s) if stat == "maxdev" else STATS[stat](s)
    scale = 1.0
    if "of" in b:
        key = b["of"]
        if key.startswith("summary."):
            ref = [summary(d).get(key[8:], float("nan"))]
        else:
            ref = series(d, {"column": key, "file": b.get("file", "probes.csv")})
        scale = abs(ref[0]) if ref else float("nan")
    held, lim = True, []
    if "max" in b:
        held &= v <= b["max"] * scale
        lim.append("<= %.3g" % (b["max"] * scale))
    if "min" in b:
        held &= v >= b["min"] * scale
        lim.append(">= %.3g" % (b["min"] * scale))
    return v, " and ".join(lim), held


def outcome(e, d, s):
    """(text, held) for entry e whose run in d ended with summary s."""
    status = s.get("status", "missing")
    parts, held = [], True
    want = e.get("expect", "done")
    if status != want:
        held = False
        parts.append("**%s, expected %s**: %s" % (status, want, s.get("message", "")))
    elif want == "unphysical":
        msg = s.get("message", "")
        held &= re.search(e.get("message", ""), msg) is not None
        parts.append("stopped by the guard as expected: " + msg.split(";")[0])
    for b in e.get("bounds", []):
        v, lim, ok = check_bound(d, b)
        if b.get("report"):  # the physics' answer, measured: a finding
            mark = "" if ok else " (not met: %s)" % b["report"]
        else:
            held &= ok
            mark = "" if ok else " **MISSED**"
        vt = "none" if v is None else "%.3g" % v
        parts.append("%s %s (%s)%s" % (b["what"], vt, lim, mark))
    return "; ".join(parts), held


def cost(s):
    n = s.get("n_fluid", 0) + s.get("n_boundary", 0)
    return "%s particles, %s steps, %.0f s on %s threads" % (
        f"{int(n):,}", f"{int(s.get('steps', 0)):,}", s.get("wall_s_total") or s.get("wall_s", 0),
        s.get("threads", "?"))


def main():
    args = sys.argv[1:]
    suite_path = args[0] if args and not args[0].startswith("--") else os.path.join(ROOT, "studies/stress.json")
    threads = int(args[args.index("--threads") + 1]) if "--threads" in args else 2
    only = args[args.index("--only") + 1] if "--only" in args else None
    report = "--report" in args
    suite = json.load(open(suite_path))
    out = os.path.join(ROOT, suite.get("out", "out/stress"))
    lines = ["# Stability: the hard cases", "",
             "Generated by `make stress` (`%s`) from `%s`; do not edit." % (
                 "python3 tools/stress.py", os.path.relpath(suite_path, ROOT)), "",
             suite["intro"], "",
             "| case | what it pushes | outcome and bounds | held | cost |", "|---|---|---|---|---|"]
    missed = []
    for e in suite["cases"]:
        d = os.path.join(out, e["name"])
        if only and only not in e["name"]:
            s = summary(d)
        elif report:
            s = summary(d)
        else:
            case = {"name": e["name"], "case": os.path.join(ROOT, e["case"]), "set": e.get("set", [])}
            s = run_case(case, "stress", [], d, threads)
        text, held = outcome(e, d, s) if s else ("not run", False)
        if not held:
            missed.append(e["name"])
        lines.append("| `%s` | %s | %s | %s | %s |" % (
            e["name"], e["pushes"], text, "yes" if held else "**no**", cost(s) if s else ""))
        print("%s: %s" % (e["name"], "held" if held else "MISSED: " + text), flush=True)
    lines += [""] + suite.get("outro", [])
    lines += ["", "Each case's file is in `cases/stress/` (the shipped cases with `--set` where the entry "
              "names one); the bounds, their reasons and the overrides are in `%s`. Wall times are as the runs went, on %s (a shared machine: other work may have run beside them)." % (
                  os.path.relpath(suite_path, ROOT), cpu_name()), ""]
    page = os.path.join(ROOT, suite["page"])
    open(page, "w").write("\n".join(lines))
    print("wrote %s: %d of %d cases held" % (page, len(suite["cases"]) - len(missed), len(suite["cases"])))
    return 1 if missed else 0


def cpu_name():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return "%s, %d cores" % (line.split(":", 1)[1].strip(), os.cpu_count())
    except OSError:
        pass
    return "unknown"


if __name__ == "__main__":
    sys.exit(main())
