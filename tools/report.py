#!/usr/bin/python3
"""report.py SPEC.json [--quick] [--report]: speed against error
(docs/speed-vs-error.md): for each case, the error of every setting x dp
studied against its cost, log-log, with the Pareto front (the points no
other point beats on both), the shipped settings and the paper's marked,
and which setting to use for a budget.

SPEC (studies/report.json): per case a metric (as in studies/accuracy.json),
the figure that is its error, and the settings, each with its runs: a
folder (an archived run of a page) per dp, or for runs the report makes
itself "set" (the --set overrides on the shipped case) and "make" (the
dps). A made run is kept in out/report/KEY, KEY the hash of the binary,
the case file and the overrides, so an unchanged run is never made twice;
its small outputs are archived in docs/runs/report/ (SPEC's "out" and
"archive" may name other folders) with the hash of the
case and the overrides (a fresh clone reads them from there while those
are unchanged). --quick makes only the runs under 1e8 particle-steps
(estimated from a finished archive or `sphdem check`); --report makes
none. A run that failed or was stopped by the guard is drawn as such.
"""
import hashlib
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from accuracy import cpu  # noqa: E402
from runs import ARCHIVED, check_info, summary  # noqa: E402
from study import command_line, figures, slug  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

ROOT = os.path.dirname(HERE)
SD = os.environ.get("SPHDEM", os.path.join(ROOT, "build", "sphdem"))
QUICK_COST = 1e8  # particle-steps: what --quick makes (a few minutes on 2 cores)
SPEC = {"out": "out/report", "archive": "docs/runs/report"}
PICTURES = tempfile.mkdtemp(prefix="sphdem-report-")  # what metrics draw beside their figures: not kept  # where made runs go (the spec may say)


def sha(*parts):
    h = hashlib.sha256()
    for p in parts:
        h.update(p if isinstance(p, bytes) else p.encode())
    return h.hexdigest()


def cost_of(s):
    return s.get("steps", 0) * (s.get("n_fluid", 0) + s.get("n_boundary", 0))


def estimate(case_file, sets):
    """particle-steps of a run not made, from `sphdem check` (end / first dt)."""
    info = check_info(SD, case_file, sets, cwd=ROOT)
    if "error" in info or not info["first_dt"] or info["end"] is None:
        return float("inf")
    return info["particles"] * info["end"] / info["first_dt"]


def made_run(c, st, dp, mode):
    """The folder of a run the report makes (setting st at dp), or None."""
    case_file = "cases/%s.json" % c["case"]
    sets = ["dp=%s" % dp] + st.get("set", [])
    case_bytes = open(os.path.join(ROOT, case_file), "rb").read()
    arch = os.path.join(ROOT, SPEC["archive"], "%s_%s_dp%s" % (c["case"], slug(st["label"]), dp))
    key_arch = sha(case_bytes, json.dumps(sets))
    if summary(arch).get("status") and open(os.path.join(arch, "key")).read().strip() == key_arch:
        return arch
    out = os.path.join(ROOT, SPEC["out"], sha(open(SD, "rb").read(), case_bytes, json.dumps(sets))[:16])
    if not summary(out).get("status"):
        if mode == "report" or (mode == "quick" and estimate(case_file, sets) > QUICK_COST):
            return None
        cmd = [SD, "run", case_file, "--out", out, "--quiet"] + sum((["--set", s] for s in sets), [])
        print("report: " + " ".join(cmd), file=sys.stderr, flush=True)
        subprocess.run(cmd + ["--overwrite"], cwd=ROOT)  # a run left unfinished there
    os.makedirs(arch, exist_ok=True)
    for f in ARCHIVED:
        if os.path.exists(os.path.join(out, f)):
            shutil.copyfile(os.path.join(out, f), os.path.join(arch, f))
    open(os.path.join(arch, "key"), "w").write(key_arch + "\n")
    return out


def points(c, mode):
    """(setting, dp, cost, error or None, status) for every run of case c."""
    pts = []
    for st in c["settings"]:
        runs = dict(st.get("runs", {}))
        for dp in st.get("make", []):
            runs[dp] = made_run(c, st, dp, mode)
        for dp, d in runs.items():
            if d is None:
                pts.append((st, dp, None, None, "not made"))
                continue
            d = os.path.join(ROOT, d)
            s = summary(d)
            if s.get("status") not in ("done", "interrupted"):  # interrupted: stopped at a checkpoint
                pts.append((st, dp, cost_of(s) or None, None, s.get("status", "missing")))
                continue
            f = figures({"case": "cases/%s.json" % c["case"], "metric": c["metric"], "keys": {c["key"]: ""}}, d,
                        PICTURES)
            e = f.get(c["key"])
            if e is not None and c.get("exact") is not None:
                e = abs(e - c["exact"]) / abs(c["exact"])
            elif e is not None:
                e = abs(e)
            pts.append((st, dp, cost_of(s), e, (c.get("no_figure", "no figure") if e is None else "done")
                        + ("" if s["status"] == "done" else ", stopped at t = %.2f s" % s.get("t_end", 0))))
    return pts


def pareto(pts):
    """The points no other beats on both cost and error (both smaller or equal, one smaller)."""
    ok = [p for p in pts if p[3] is not None and p[2]]
    return sorted([p for p in ok if not any(q[2] <= p[2] and q[3] <= p[3] and (q[2] < p[2] or q[3] < p[3])
                                            for q in ok)], key=lambda p: p[2])


def draw(c, pts, front, png):
    fig, ax = plt.subplots(figsize=(6, 4.2), dpi=80)
    for i, st in enumerate(c["settings"]):
        mine = [p for p in pts if p[0] is st and p[3] is not None and p[2]]
        mark = "*" if st.get("recommended") else ("s" if st.get("paper") else "o")
        if mine:
            ax.plot([p[2] for p in mine], [p[3] for p in mine], "-" + mark, ms=10 if mark == "*" else 6,
                    label=st["label"] + (" (shipped)" if st.get("recommended") else "")
                    + (" (the paper's)" if st.get("paper") else ""))
            for p in mine:
                ax.annotate(p[1], (p[2], p[3]), fontsize=7, xytext=(3, 3), textcoords="offset points")
        for p in pts:
            if p[0] is st and p[3] is None and p[2]:
                ax.plot([p[2]], [ax.get_ylim()[1] if ax.lines else 1], "rx", ms=8)
                ax.annotate("%s %s: %s" % (st["label"][:20], p[1], p[4]), (p[2], ax.get_ylim()[1]), fontsize=6,
                            color="r")
    if front:
        ax.plot([p[2] for p in front], [p[3] for p in front], ":", color="k", lw=1.5, label="Pareto front")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("cost (particle-steps)")
    ax.set_ylabel(c["error_label"])
    ax.set_title(c["name"], fontsize=10)
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=7)
    fig.tight_layout()
    os.makedirs(os.path.dirname(png), exist_ok=True)
    fig.savefig(png)
    plt.close(fig)


def main():
    spec_path, _, flags = command_line((), __doc__, ("--report", "--quick"))
    mode = "report" if "--report" in flags else ("quick" if "--quick" in flags else "all")
    spec = json.load(open(spec_path))
    SPEC.update({k: spec[k] for k in ("out", "archive") if k in spec})
    commit = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=ROOT, capture_output=True,
                            text=True).stdout.strip() or "unknown"
    L = ["# Speed against error", "",
         "Generated by `python3 tools/report.py %s` (`make report`) on %s, commit %s, %s. Do not edit"
         % (os.path.relpath(spec_path, ROOT), time.strftime("%Y-%m-%d", time.gmtime()), commit, cpu()),
         "by hand: the cases, settings and runs are data in that file.", "", spec["intro"], ""]
    for c in spec["cases"]:
        pts = points(c, mode)
        front = pareto(pts)
        png = "img/speed_error_%s.png" % slug(c["name"])
        draw(c, pts, front, os.path.join(os.path.dirname(os.path.join(ROOT, spec["page"])), png))
        L += ["## %s (cases/%s.json)" % (c["name"], c["case"]), "", c["about"], "",
              "| setting | dp (m) | cost (particle-steps) | %s | on the front |" % c["error_label"], "|---|---|---|---|---|"]
        for p in sorted(pts, key=lambda p: (p[2] or float("inf"))):
            L.append("| %s%s | %s | %s | %s | %s |" % (
                p[0]["label"], " (shipped)" if p[0].get("recommended") else (" (the paper's)" if p[0].get("paper") else ""),
                p[1], "%.3g" % p[2] if p[2] else "-",
                ("%.4g" % p[3] + ("" if p[4] == "done" else " (%s)" % p[4].split(", ", 1)[-1])) if p[3] is not None
                else p[4],
                "yes" if p in front else ""))
        L.append("")
        if front:
            L.append("For a budget: " + "; ".join("from %.2g particle-steps, %s at dp %s (%s %.3g)" % (
                p[2], p[0]["label"], p[1], c["error_label"], p[3]) for p in front) + ".")
            L.append("")
        L += ["![%s](%s)" % (c["name"], png), ""]
    open(os.path.join(ROOT, spec["page"]), "w").write("\n".join(L))
    print("wrote " + spec["page"])


if __name__ == "__main__":
    main()
