#!/usr/bin/python3
"""check_pages.py SPHDEM TMP: the page tools on answers known beforehand.

- compare_front.py late=T: a made-up front that leads made-up data by
  0.05 s at the same 5 m/s: speed 5, the data's 5, shift +0.05, RMS with it 0;
- plot_bodies.py: made-up bodies, the top one reaching z < 0.1 m at 1.2 s
  and turned 90 degrees: top_down_t 1.2, top_down_by 1 (by 1.6 s),
  top_down_err 0.2 (against 1.4 s), tilt_max 90;
- fsi_check.py apart: the same bodies moved by a known offset at one time;
- report.pareto on points whose front is known;
- accuracy.py end to end on a short Koshizuka & Oka run: it is made,
  archived with its case's hash and figures, its targets judged (one met,
  one not), and with the run gone from out/ the page is made again from
  the archive alone; an archive with another case's hash is not taken;
- report.py end to end: a run made once (KEY in out/), then read from its
  archive with --report (nothing made), a missing run listed as such;
- quicklook.py on a made-up particles.h5: a frame per snapshot, the last kept.
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, "tools"))
import accuracy  # noqa: E402
import report  # noqa: E402

sd, tmp = sys.argv[1], sys.argv[2]
env = dict(os.environ, SPHDEM=sd)


def tool(*args, ok=True):
    r = subprocess.run([sys.executable] + list(args), cwd=ROOT, capture_output=True, text=True, env=env)
    assert (r.returncode == 0) == ok, (args, r.stdout[-500:], r.stderr[-500:])
    return r


# compare_front.py late=T
d = os.path.join(tmp, "front")
os.makedirs(d, exist_ok=True)
with open(os.path.join(tmp, "front_data.csv"), "w") as f:
    f.write("t,x\n" + "".join("%.2f,%.6f\n" % (t / 100, 1 + 5 * (t / 100 - 0.05)) for t in range(10, 75, 5)))
with open(os.path.join(d, "probes.csv"), "w") as f:
    f.write("t,front_x\n" + "".join("%.3f,%.6f\n" % (k / 1000, 1 + 5 * k / 1000) for k in range(0, 1001)))
out = tool("tools/compare_front.py", os.path.join(tmp, "front_data.csv"), "1", "1", os.path.join(tmp, "f.png"),
           "late=0.3", "run=" + d).stdout.strip().splitlines()[-1]
f = json.loads(out)
assert abs(f["speed"] - 5) < 1e-6 and abs(f["speed_data"] - 5) < 1e-6, f
assert abs(f["shift"] - 0.05) < 1e-9 and f["rms_shifted"] < 1e-6 and f["rms_rel"] > 0.05, f

# plot_bodies.py: body 0 stays at 0.075 m, body 1 (the top) falls and turns
d = os.path.join(tmp, "bodies")
os.makedirs(d, exist_ok=True)
with open(os.path.join(d, "bodies.csv"), "w") as f:
    w = csv.writer(f)
    w.writerow(["t", "body", "x", "y", "z", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx", "wy", "wz"])
    for k in range(0, 201):
        t = k / 100
        z1 = 0.3 if t < 1.0 else max(0.075, 0.3 - (t - 1.0))  # below 0.1 m from t = 1.2 s (z = 0.1 at t = 1.2)
        ang = math.radians(90) * min(1, t / 2)
        w.writerow([t, 0, 3.6, 0.35, 0.075, 1, 0, 0, 0] + [0] * 6)
        w.writerow([t, 1, 3.6 + t, 0.35, z1, math.cos(ang / 2), 0, math.sin(ang / 2), 0] + [0] * 6)
f = json.loads(tool("tools/plot_bodies.py", d, os.path.join(tmp, "b.png"), "--x0", "3.5", "--by", "1.6",
                    "--expect", "1.4").stdout.strip().splitlines()[-1])
assert f["top"] == "1" and abs(f["top_down_t"] - 1.21) < 1e-9, f  # first sample strictly below 0.1 m
assert f["top_down_by"] == 1 and abs(f["top_down_err"] - 0.19) < 1e-9, f
assert abs(f["bodies"]["1"]["tilt_max"] - 90) < 1e-6 and f["bodies"]["0"]["tilt_max"] == 0, f
f = json.loads(tool("tools/plot_bodies.py", d, os.path.join(tmp, "b.png"), "--by", "1.1").stdout.strip().splitlines()[-1])
assert f["top_down_by"] == 0 and "top_down_err" not in f, f

# fsi_check.py apart: a copy of those bodies with body 1 moved 0.03 m in y
# at t = 1.5 s only (and a time the other run lacks)
d2 = os.path.join(tmp, "bodies2")
os.makedirs(d2, exist_ok=True)
with open(os.path.join(d, "bodies.csv")) as fi, open(os.path.join(d2, "bodies.csv"), "w") as fo:
    rows = list(csv.reader(fi))
    w = csv.writer(fo)
    w.writerow(rows[0])
    for r in rows[1:]:
        if r[1] == "1" and abs(float(r[0]) - 1.5) < 1e-9:
            r[3] = str(float(r[3]) + 0.03)
        w.writerow(r)
    w.writerow(["2.5", "0", "9", "9", "9", 1, 0, 0, 0] + [0] * 6)
f = json.loads(tool("tools/fsi_check.py", "apart", d, d2).stdout.strip().splitlines()[-1])
assert abs(f["apart_max_m"] - 0.03) < 1e-12 and abs(f["bodies"]["1"]["t"] - 1.5) < 1e-9, f
assert f["bodies"]["0"]["m"] == 0, f

# report.pareto: (setting, dp, cost, error, status); b is beaten by a on both, d has no figure
pts = [("a", "1", 10, 0.5, "done"), ("b", "2", 20, 0.6, "done"), ("c", "3", 30, 0.1, "done"),
       ("d", "4", 5, None, "unphysical")]
assert [p[0] for p in report.pareto(pts)] == ["a", "c"], report.pareto(pts)

# accuracy.py end to end
KO = ["tools/compare_front.py", "tests/data/dambreak-2d/koshizuka_oka_1996_front.csv", "1", "1", "{dir}/front.png",
      "run={out}"]
acc = {"page": os.path.join(tmp, "acc", "accuracy.md"), "out": os.path.join(tmp, "acc", "out"),
       "archive": os.path.join(tmp, "acc", "archive"), "intro": "test", "benchmarks": [{
           "name": "K&O short", "case": "dambreak2d_koshizuka", "dps": ["0.04"], "set": ["time.end=0.2"],
           "about": "a short run", "metric": KO, "figures": {"rms_rel": {"label": "front RMS", "fmt": "%.4f"}},
           "headline": "rms_rel",
           "targets": [{"text": "loose", "dp": "0.04", "key": "rms_rel", "max": 0.5},
                       {"text": "impossible", "dp": "0.04", "key": "rms_rel", "max": 0}]}]}
spec = os.path.join(tmp, "acc.json")
json.dump(acc, open(spec, "w"))
tool("tools/accuracy.py", spec, "--threads", "1")
page = open(acc["page"]).read()
assert "| K&O short | dambreak2d_koshizuka | front RMS | 0.04: 0." in page and "| yes, **no** |" in page, page
arch = os.path.join(acc["archive"], "dambreak2d_koshizuka_dp0.04")
assert accuracy.same_case(arch, "dambreak2d_koshizuka"), "archived run not taken as the shipped case's"
assert json.load(open(os.path.join(arch, "figures.json"))), "no figures kept"
shutil.rmtree(acc["out"])
tool("tools/accuracy.py", spec, "--report")
assert open(acc["page"]).read().split("\n", 3)[3] == page.split("\n", 3)[3], "page from the archive differs"
with open(os.path.join(arch, "case.sha256"), "w") as f:
    f.write("0" * 64 + "\n")
assert not accuracy.same_case(arch, "dambreak2d_koshizuka"), "an archive of another case was taken"

# report.py end to end
rep = {"page": os.path.join(tmp, "rep", "speed.md"), "out": os.path.join(tmp, "rep", "out"),
       "archive": os.path.join(tmp, "rep", "archive"), "intro": "test", "cases": [{
           "name": "K&O short", "case": "dambreak2d_koshizuka", "about": "a short run", "metric": KO,
           "key": "rms_rel", "error_label": "front RMS",
           "settings": [{"label": "as shipped", "recommended": True, "set": ["time.end=0.2"], "make": ["0.04"]},
                        {"label": "not there", "runs": {"0.04": os.path.join(tmp, "rep", "nothing")}}]}]}
spec = os.path.join(tmp, "rep.json")
json.dump(rep, open(spec, "w"))
r = tool("tools/report.py", spec, "--quick")
assert "report: " in r.stderr, r.stderr
page = open(rep["page"]).read()
assert "| as shipped (shipped) | 0.04 |" in page and "| not there | 0.04 | - | missing |" in page, page
shutil.rmtree(rep["out"])
r = tool("tools/report.py", spec, "--report")
assert "report: " not in r.stderr, r.stderr
assert open(rep["page"]).read().split("\n", 3)[3] == page.split("\n", 3)[3], "page from the archive differs"
# quicklook.py: a made-up particles.h5 of two snapshots (fluid, walls, one
# body's spheres): a frame each, the last copied to RUN/quicklook.png
import h5py  # noqa: E402
import numpy as np  # noqa: E402
d = os.path.join(tmp, "look")
os.makedirs(d, exist_ok=True)
with h5py.File(os.path.join(d, "particles.h5"), "w") as f:
    rng = np.random.default_rng(1)
    for k in range(2):
        g = f.create_group("step_%06d" % k)
        g.attrs["time"] = 0.1 * k
        pos = rng.random((200, 3))
        g["position"], g["velocity"] = pos, rng.random((200, 3))
        g["pressure"], g["kind"] = rng.random(200), np.array([0] * 150 + [1] * 50, dtype=np.int8)
        b = g.create_group("bodies")
        b["position"], b["radius"] = rng.random((8, 3)), np.full(8, 0.05)
        b["body"] = np.zeros(8, dtype=np.int32)
tool("tools/quicklook.py", d, "--color", "pressure")
frames = sorted(os.listdir(os.path.join(d, "quicklook")))
assert frames == ["frame_0000.png", "frame_0001.png"], frames
assert os.path.getsize(os.path.join(d, "quicklook.png")) > 1000
print("ok: compare_front late, plot_bodies, pareto, accuracy.py, report.py end to end, quicklook")
