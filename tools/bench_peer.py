#!/usr/bin/python3
"""Side by side with the peer: DualSPHysics 5.4 (CPU) on its own CaseDambreak
and sphdem on cases/bench_dambreak3d.json (the same tank, column, water and
settings), alternated run for run so that a shared machine's drift hits both
alike; medians of the pairs.  Peak resident memory of each solver process is
sampled from /proc every 0.1 s (its VmHWM, the kernel's own high-water mark,
so the last sample is the peak) and divided by its particles.

usage: bench_peer.py SPHDEM PEER_DIR OUT_DIR PAIRS DP TMAX THREADS
Prints one line per run and, last, one JSON line with the medians; when
PEER_DIR/run.sh is missing it says so and runs sphdem alone.
       bench_peer.py --memory SPHDEM PEER_DIR OUT_DIR DP1 DP2 TMAX
prints one JSON line: each solver's peak RSS at two resolutions and the
slope, bytes per added particle (the per-particle storage, the fixed part
of the process taken out);
       bench_peer.py --shares RUN_DIR...
prints the stage shares of the median (by wall time) of those runs;
       bench_peer.py --page JSON_LINE WALL_1_THREAD [MEMORY_JSON_LINE]
writes the section of docs/benchmarks.md those figures make (tools/bench.sh).
"""
import functools
import json
import os
import re
import statistics
import subprocess
import sys
import time


print = functools.partial(print, flush=True)  # lines as they come, through tee


def vmhwm_kib(pid):
    try:
        with open("/proc/%d/status" % pid) as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except OSError:
        pass
    return 0


def watch(cmd, name_re=None, **kw):
    """Run cmd; return (rc, stdout, peak KiB of the process whose command
    line matches name_re among cmd's descendants, or of cmd itself)."""
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                         text=True, **kw)
    peak = 0
    while p.poll() is None:
        pids = [p.pid]
        if name_re:  # the solver the script starts, not the script
            pids = []
            for d in os.listdir("/proc"):
                if d.isdigit():
                    try:
                        cl = open("/proc/%s/cmdline" % d, "rb").read()
                    except OSError:
                        continue
                    if re.search(name_re, cl.decode(errors="replace")):
                        pids.append(int(d))
        for q in pids:
            peak = max(peak, vmhwm_kib(q))
        time.sleep(0.1)
    return p.returncode, p.stdout.read(), peak


def stage_shares(s):
    """Each stage's share of the wall time, the cell sort's and the rest."""
    t = {st["stage"]: st["wall_s"] for st in s.get("stages", [])}
    t["cell sort"] = s.get("sort_wall_s", 0)
    t["other"] = s.get("other_wall_s", 0)
    return {k: v / s["wall_s"] for k, v in t.items()}


def main():
    sd, peer, out, pairs, dp, tmax, threads = sys.argv[1:8]
    pairs = int(pairs)
    run_sh = os.path.join(peer, "run.sh")
    have_peer = os.path.isfile(run_sh)
    if not have_peer:
        print("peer: %s not found: sphdem runs alone, no ratio" % run_sh)
    os.makedirs(out, exist_ok=True)
    rows = {"peer": [], "sphdem": []}
    for k in range(1, pairs + 1):
        if have_peer:
            d = os.path.abspath(os.path.join(out, "peer_%d" % k))
            rc, text, kib = watch(["sh", run_sh, os.path.join(peer, "CaseDambreak_Def.xml"),
                                   dp, tmax, threads, d], name_re=r"DualSPHysics5\.4CPU")
            m = re.search(r"particles=(\d+) steps=(\d+) wall_s=([0-9.]+)", text)
            if rc or not m:
                print("peer run %d failed: %s" % (k, text.strip()[-300:]))
                have_peer = False
            else:
                n, st, w = int(m.group(1)), int(m.group(2)), float(m.group(3))
                rows["peer"].append({"wall_s": w, "steps": st, "particles": n,
                                     "bytes_per_particle": 1024.0 * kib / n})
                print("  peer run %d: %.1f s wall, %d steps, %d particles, %.0f B/particle peak RSS"
                      % (k, w, st, n, 1024.0 * kib / n))
        d = os.path.join(out, "sphdem_%d" % k)
        cmd = [sd, "run", "cases/bench_dambreak3d.json", "--set", "dp=" + dp, "--set",
               "time.end=" + tmax, "--threads", threads, "--quiet", "--overwrite", "--out", d]
        rc, text, kib = watch(cmd)
        if rc:
            sys.exit("sphdem run %d failed: %s" % (k, text.strip()[-300:]))
        s = json.load(open(os.path.join(d, "summary.json")))
        n = s["n_fluid"] + s["n_boundary"]
        rows["sphdem"].append({"wall_s": s["wall_s"], "steps": s["steps"], "particles": n,
                               "bytes_per_particle": 1024.0 * kib / n,
                               "shares": stage_shares(s)})
        print("  sphdem run %d: %.1f s wall, %d steps, %d particles, %.0f B/particle peak RSS"
              % (k, s["wall_s"], s["steps"], n, 1024.0 * kib / n))
    res = {}
    for who, rs in rows.items():
        if rs:
            res[who] = {key: statistics.median(r[key] for r in rs)
                        for key in ("wall_s", "steps", "particles", "bytes_per_particle")}
            res[who]["runs"] = [r["wall_s"] for r in rs]
    if rows["sphdem"]:  # the shares of the median run
        med = sorted(rows["sphdem"], key=lambda r: r["wall_s"])[len(rows["sphdem"]) // 2]
        res["sphdem"]["shares"] = med["shares"]
    if "peer" in res and len(rows["peer"]) == pairs:
        res["ratio"] = res["peer"]["wall_s"] / res["sphdem"]["wall_s"]
        # the same pairs, each pair's own ratio: drift within a pair cancels
        res["pair_ratios"] = [p["wall_s"] / q["wall_s"] for p, q in zip(rows["peer"], rows["sphdem"])]
    res["sphdem_cmd"] = " ".join(cmd[:-1] + ["DIR"])
    res["peer_cmd"] = "sh %s CaseDambreak_Def.xml %s %s %s DIR" % (run_sh, dp, tmax, threads)
    print(json.dumps(res))


def memory(sd, peer, out, dp1, dp2, tmax):
    """Peak RSS of short runs of both solvers at two dp: the slope."""
    res = {}
    run_sh = os.path.join(peer, "run.sh")
    for dp in (dp1, dp2):
        d = os.path.join(out, "mem_sphdem_%s" % dp)
        rc, text, kib = watch([sd, "run", "cases/bench_dambreak3d.json", "--set", "dp=" + dp, "--set",
                               "time.end=" + tmax, "--quiet", "--overwrite", "--out", d])
        s = json.load(open(os.path.join(d, "summary.json")))
        res.setdefault("sphdem", []).append((s["n_fluid"] + s["n_boundary"], 1024.0 * kib))
        if os.path.isfile(run_sh):
            d = os.path.abspath(os.path.join(out, "mem_peer_%s" % dp))
            rc, text, kib = watch(["sh", run_sh, os.path.join(peer, "CaseDambreak_Def.xml"), dp, tmax,
                                   "2", d], name_re=r"DualSPHysics5\.4CPU")
            m = re.search(r"particles=(\d+)", text)
            if not rc and m:
                res.setdefault("peer", []).append((int(m.group(1)), 1024.0 * kib))
    out_res = {"dp": [dp1, dp2]}
    for who, pts in res.items():
        if len(pts) == 2:
            (n1, b1), (n2, b2) = pts
            out_res[who] = {"particles": [n1, n2], "peak_bytes": [b1, b2],
                            "bytes_per_added_particle": (b2 - b1) / (n2 - n1)}
    print(json.dumps(out_res))


def page(res, w1, mem=None, w2=None):
    sd = res["sphdem"]
    w = print
    w("## Dam break 3D beside the peer")
    w()
    w("`cases/bench_dambreak3d.json` against DualSPHysics 5.4's CPU solver on its own `CaseDambreak`")
    w("(../shared/peers/dualsphysics: tank 1.6 x 0.67 x 0.4 m, water 0.4 x 0.67 x 0.3 m, a square column;")
    w("cubic spline, h = sqrt(3) dp, CFL 0.2, alpha 0.1, Fourtakas delta 0.1, Verlet 40, DBC; the pair arithmetic")
    w("in single precision on both sides: sph.forces' `precision` single, its error measured in")
    w("[studies/precision.md](studies/precision.md)), dp = 0.02 m")
    w("to t = 0.5 s on 2 threads, the two runs alternated three times (tools/bench_peer.py); medians.")
    w("Bytes per particle: the solver process's peak resident memory (VmHWM) over its particles, which")
    w("at this size is mostly the process's fixed part (libraries, buffers), not per-particle storage.")
    w()
    w("| solver | wall (s), median | runs (s) | steps | particles | particle-steps/s | bytes/particle | command |")
    w("|---|---|---|---|---|---|---|---|")
    rows = [("sphdem", sd, res["sphdem_cmd"])]
    if "peer" in res:
        rows.append(("DualSPHysics 5.4 CPU", res["peer"], res["peer_cmd"]))
    for name, r, cmd in rows:
        w("| %s | %.1f | %s | %d | %d | %.3g | %.0f | `%s` |" % (
            name, r["wall_s"], ", ".join("%.1f" % x for x in r["runs"]), r["steps"],
            r["particles"], r["steps"] * r["particles"] / r["wall_s"], r["bytes_per_particle"], cmd))
    w()
    if "ratio" in res:
        w("**Speed ratio (peer wall / sphdem wall, medians): %.2f** (pair by pair: %s; the target is 6)."
          % (res["ratio"], ", ".join("%.2f" % x for x in res["pair_ratios"])))
    else:
        w("The peer was not found (../shared/peers/dualsphysics): no ratio.")
    w()
    if mem:
        w("Per-particle storage: the slope of peak resident memory between dp = %s and %s m (short runs"
          % tuple(mem["dp"]))
        w("of the same cases, to the same time), bytes per added particle:")
        w()
        w("| solver | particles | peak RSS (MiB) | bytes per added particle |")
        w("|---|---|---|---|")
        for who, name in (("sphdem", "sphdem"), ("peer", "DualSPHysics 5.4 CPU")):
            if who in mem:
                r = mem[who]
                w("| %s | %d, %d | %.1f, %.1f | %.0f |" % (
                    name, r["particles"][0], r["particles"][1], r["peak_bytes"][0] / 2**20,
                    r["peak_bytes"][1] / 2**20, r["bytes_per_added_particle"]))
        w()
    # on 2 threads: the runs alternated with the 1-thread ones (the next
    # sections'), else this section's
    w2 = w2 or sd["wall_s"]
    w("1 to 2 threads: %.1f s on 1 thread (median of 3, alternated with the 2-thread runs of the next"
      " sections) against %.1f s, the median of those 2-thread runs: speed-up %.2f (target 1.85)."
      % (w1, w2, w1 / w2))
    w()
    w("Where sphdem's time goes (the median run): " + ", ".join(
        "%s %.1f %%" % (k, 100 * v) for k, v in sorted(sd["shares"].items(), key=lambda kv: -kv[1])
        if v >= 0.001) + ".")


if __name__ == "__main__":
    if sys.argv[1] == "--page":
        page(json.loads(sys.argv[2]), float(sys.argv[3]),
             json.loads(sys.argv[4]) if len(sys.argv) > 4 else None,
             float(sys.argv[5]) if len(sys.argv) > 5 and sys.argv[5] else None)
    elif sys.argv[1] == "--shares":  # the stage shares of the median of some runs
        ss = [json.load(open(os.path.join(d, "summary.json"))) for d in sys.argv[2:]]
        med = sorted(ss, key=lambda s: s["wall_s"])[len(ss) // 2]
        print(", ".join("%s %.1f %%" % (k, 100 * v) for k, v in
                        sorted(stage_shares(med).items(), key=lambda kv: -kv[1]) if v >= 0.001))
    elif sys.argv[1] == "--memory":
        memory(*sys.argv[2:8])
    else:
        main()
