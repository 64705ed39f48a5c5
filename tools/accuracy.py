#!/usr/bin/python3
"""accuracy.py SPEC.json [--report] [--only TEXT] [--threads N]: the
accuracy page (docs/accuracy.md): every benchmark of the shipped cases,
run as shipped, its figures at each dp against their target, the peer's
on the same metric where it was run, and the cost.

SPEC (studies/accuracy.json) lists the benchmarks: the case (cases/NAME.json,
as shipped), the dps, --set overrides that only cut a run short or add
outputs (never physics), the metric command and its figures, the target,
the peer's runs and a plot command.

A run is looked for, in this order, in the archive (SPEC's "archive",
committed: ARCHIVE/CASE_dpDP), in the folder a benchmark's "from" names
(another page's archive) and in out/accuracy/CASE_dpDP; it counts only
while the hash it kept is the shipped case file's, or that of the
case's earlier version in studies/base/ where the two differ in their
description alone. A run missing is made (unless --report) and its small
outputs archived with the figures its metric gave (figures.json: the
metrics that read snapshots, which the archive does not keep, are read
from there). --only runs the benchmarks whose name holds TEXT (the page
still shows them all); --report runs nothing.
"""
import json
import os
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from runs import archive_run, file_hash, page_case, summary  # noqa: E402
from study import command_line, figures, run_case, slug  # noqa: E402

ROOT = os.path.dirname(HERE)
PICTURES = tempfile.mkdtemp(prefix="sphdem-accuracy-")  # what metrics draw beside their figures: not kept


def physics(path):
    """A case file's JSON less its description: what a run depends on."""
    j = json.load(open(os.path.join(ROOT, path)))
    j.pop("description", None)
    return j


def same_case(d, case):
    """Whether run folder d was made with case NAME as shipped (see above)."""
    try:
        kept = open(os.path.join(d, "case.sha256")).read().strip()
    except OSError:
        return False
    shipped, base = "cases/%s.json" % case, page_case(case)
    if kept == file_hash(os.path.join(ROOT, shipped)):
        return True
    return base != shipped and kept == file_hash(os.path.join(ROOT, base)) and physics(base) == physics(shipped)


def done(d, b=None):
    """A finished run, or one stopped at a checkpoint at or past the
    benchmark's "enough_t" (s: what its figures need; the rest of the
    case's span is taken on from the checkpoint later)."""
    s = summary(d)
    return s.get("status") == "done" or (
        b is not None and s.get("status") == "interrupted" and s.get("t_end", 0) >= b.get("enough_t", float("inf")))


def find_run(spec, b, dp, report, threads):
    """The folder holding benchmark b's run at dp, or None."""
    name = "%s_dp%s" % (b["case"], dp)
    arch = os.path.join(ROOT, spec["archive"], name)
    out = os.path.join(ROOT, spec["out"], name)
    case_file = os.path.join(ROOT, "cases/%s.json" % b["case"])

    def fresh():  # made in out/ since the case file last changed
        return done(out, b) and os.path.getmtime(os.path.join(out, "summary.json")) > os.path.getmtime(case_file)

    if fresh():  # with its snapshots, which metrics may read
        archive_run(out, arch, case_file)
        return out
    cands = [arch] + ([os.path.join(ROOT, b["from"].format(dp=dp))] if b.get("from") else [])
    for d in cands:
        if done(d, b) and same_case(d, b["case"]):
            return d
    if report:
        return None
    if done(out, b):  # a run of the case as it was: made again
        os.remove(os.path.join(out, "summary.json"))
    case = {"name": b["name"], "case": "cases/%s.json" % b["case"], "set": ["dp=%s" % dp] + b.get("set", [])}
    run_case(case, "as shipped", [], out, threads)
    if fresh():
        archive_run(out, arch, case_file)
        return out
    return None


def metric(b, d, arch):
    """Benchmark b's figures for the run in d, cached in arch/figures.json."""
    key = json.dumps(b["metric"])
    cache_f = os.path.join(arch, "figures.json") if arch else None
    cache = json.load(open(cache_f)) if cache_f and os.path.exists(cache_f) else {}
    if key in cache:
        return cache[key]
    f, whole = metric_run(b, d)
    if cache_f and whole:
        cache[key] = f
        json.dump(cache, open(cache_f, "w"), indent=1)
    return f


def metric_figures(b, d):
    """The figures of b's metric command, or of each of its commands (a list
    of them), merged, for the run in d."""
    return metric_run(b, d)[0]


def metric_run(b, d):
    """metric_figures' figures, and whether every command gave its answer
    (a figure may still be None: the metric's "never")."""
    cmds = b["metric"] if isinstance(b["metric"][0], list) else [b["metric"]]
    f, whole = {}, True
    for cmd in cmds:
        got = figures({"case": "cases/%s.json" % b["case"], "metric": cmd, "keys": b["figures"]}, d, PICTURES)
        whole = whole and bool(got)
        f.update({k: v for k, v in got.items() if v is not None or k not in f})
    return f, whole


def show(b, k, v):
    spec = b["figures"][k]
    if v is None:
        return spec.get("none", "-")  # what no figure means for this metric (e.g. "never")
    return spec.get("fmt", "%.4g") % (v * spec.get("scale", 1))


def verdict(b, figs):
    """Each target of b: (text, True/False/None when its run is missing)."""
    out = []
    for t in b.get("targets", []):
        v = figs.get(t["dp"], {}).get(t["key"])
        if v is None:
            out.append((t["text"], None))
            continue
        ok = True
        if "max" in t:
            ok = ok and v <= t["max"]
        if "min" in t:
            ok = ok and v >= t["min"]
        if "abs_max" in t:
            ok = ok and abs(v) <= t["abs_max"]
        out.append((t["text"], ok))
    return out


def cost(s):
    n = s.get("n_fluid", 0) + s.get("n_boundary", 0)
    return "%.3g particle-steps, %.0f s on %s threads%s" % (
        s.get("steps", 0) * n, s.get("wall_s_total", s.get("wall_s", 0)), s.get("threads", "?"),
        "" if s.get("status") == "done" else " (stopped at t = %.2f s, checkpointed)" % s.get("t_end", 0))


def cpu():
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown CPU"


def plot(b, runs, png):
    if not b.get("plot") or not runs:
        return False
    finest = runs[-1][1]
    os.makedirs(os.path.dirname(png), exist_ok=True)
    cmd = []
    for c in b["plot"]:
        if c == "{runs}":
            cmd += ["dp%s=%s" % (dp, d) for dp, d in runs]
        else:
            cmd.append(c.replace("{png}", png).replace("{finest}", finest).replace("{dp}", runs[-1][0]))
    r = subprocess.run([sys.executable, os.path.join(ROOT, cmd[0])] + cmd[1:], cwd=ROOT, capture_output=True, text=True)
    if r.returncode:
        print("accuracy: %s: plot failed: %s" % (b["name"], r.stderr.strip()[-300:]), file=sys.stderr)
    return r.returncode == 0


def main():
    spec_path, opt, flags = command_line(("--threads", "--only"), __doc__)
    report = "--report" in flags
    spec = json.load(open(spec_path))
    threads = int(opt.get("--threads", os.cpu_count() or 1))
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                            text=True).stdout.strip() or "unknown"
    L = ["# Accuracy: what the shipped cases get, and at what cost", "",
         "Generated by `python3 tools/accuracy.py %s` on %s, commit %s, %s (do not edit by hand;"
         % (os.path.relpath(spec_path, ROOT), time.strftime("%Y-%m-%d", time.gmtime()), commit, cpu()),
         "the benchmarks, their metrics and targets are data in that file).", "", spec["intro"], "",
         "| benchmark | case | metric | at each dp (m) | target | met | the peer, same metric | cost at the finest dp |",
         "|---|---|---|---|---|---|---|---|"]
    sections = []
    for b in spec["benchmarks"]:
        skip = report or (opt.get("--only") is not None and opt["--only"] not in b["name"])
        runs, figs, sums, shown = [], {}, {}, []
        for dp in b["dps"]:
            d = find_run(spec, b, dp, skip, threads)
            if d:
                arch = os.path.join(ROOT, spec["archive"], "%s_dp%s" % (b["case"], dp))
                runs.append((dp, d))
                shown.append(arch if os.path.isdir(arch) else d)
                figs[dp] = metric(b, d, arch if os.path.isdir(arch) else None)
                sums[dp] = summary(d)
        peer = {}
        for dp, d in b.get("peer", {}).get("runs", {}).items():
            peer[dp] = metric_figures(b, os.path.join(ROOT, d))
        k0 = b["headline"]
        at = "; ".join("%s: %s" % (dp, show(b, k0, figs[dp].get(k0)) if dp in figs else "not run") for dp in b["dps"])
        v = verdict(b, figs)
        met = ", ".join("?" if ok is None else ("yes" if ok else "**no**") for _, ok in v) or "stated"
        tgt = "; ".join(t for t, _ in v) or "none set"
        pr = "; ".join("%s at dp %s: %s" % (b["peer"]["name"], dp, show(b, k0, f.get(k0))) for dp, f in peer.items()) or "-"
        L.append("| %s | %s | %s | %s | %s | %s | %s | %s |" % (
            b["name"], b["case"], b["figures"][k0]["label"], at, tgt, met, pr,
            cost(sums[runs[-1][0]]) if runs else "-"))
        S = ["## %s (cases/%s.json)" % (b["name"], b["case"]), "", b["about"], ""]
        keys = list(b["figures"])
        S += ["| dp (m) | " + " | ".join(b["figures"][k]["label"] for k in keys) + " | cost |",
              "|---|" + "---|" * (len(keys) + 1)]
        for dp in b["dps"]:
            if dp in figs:
                S.append("| %s | %s | %s |" % (dp, " | ".join(show(b, k, figs[dp].get(k)) for k in keys), cost(sums[dp])))
            else:
                S.append("| %s | not run |%s" % (dp, " |" * len(keys)))
        for dp, f in peer.items():
            S.append("| %s, %s | %s | %s |" % (dp, b["peer"]["name"], " | ".join(show(b, k, f.get(k)) for k in keys),
                                              cost(summary(os.path.join(ROOT, b["peer"]["runs"][dp])))))
        S.append("")
        for t, ok in v:
            S.append("- Target: %s: %s." % (t, "not run" if ok is None else ("met" if ok else "**not met**")))
        if b.get("finding"):
            S += ["", b["finding"]]
        png = "img/accuracy_%s.png" % slug(b["case"])
        png_path = os.path.join(os.path.dirname(os.path.join(ROOT, spec["page"])), png)
        if plot(b, runs, png_path):
            S += ["", "![%s](%s)" % (b["name"], png)]
        elif runs and os.path.exists(png_path):  # a plot that reads snapshots: drawn when the run was made
            S += ["", "![%s](%s) (drawn from the run's snapshots when it was made)" % (b["name"], png)]
        S += ["", "Runs: " + ", ".join("`%s`" % os.path.relpath(d, ROOT) for d in shown) + " (command: "
              "`build/sphdem run cases/%s.json --set dp=DP%s`)." % (
                  b["case"], "".join(" --set '%s'" % s for s in b.get("set", []))), ""]
        sections += S
    for extra in spec.get("tables", []):  # benchmarks with no dp, as their own pages state them
        sections += ["## %s" % extra["title"], "", extra["about"], "", "| benchmark | target | figure | met |",
                     "|---|---|---|---|"]
        for line in open(os.path.join(ROOT, extra["tsv"])):
            f = line.rstrip("\n").split("\t")
            if len(f) == 4:
                sections.append("| %s | %s | %s | %s |" % tuple(f))
        sections.append("")
    L += [""] + spec.get("outro", []) + [""] + sections
    dest = os.path.join(ROOT, spec["page"])
    open(dest, "w").write("\n".join(L))
    print("wrote " + dest)


if __name__ == "__main__":
    main()
