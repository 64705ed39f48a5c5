#!/usr/bin/env python3
"""make validate, coupling section: floating box (Archimedes) and the
Canelas dam breaks with cubes, for both coupling stages; writes the
Markdown fragment docs/validation/fsi.md and plots in docs/img/.

  validate_fsi.py SPHDEM OUT_DIR DATA_DIR FRAGMENT IMG_DIR

A run whose summary.json says done and is newer than its case file is
reused (REUSE=1 in the environment; REUSE=only runs nothing and shows what
is there); a finished run is archived in docs/runs/fsi/ (no snapshots) and
read from there, under REUSE, where OUT_DIR lacks it; FSI_DPS, CANELAS_DPS, QIU_DPS choose
the resolutions (defaults "0.03 0.02 0.015 0.01", "0.04", "0.0067 0.005"),
FSI_DPS_OTHERS those of the floating box with DBC (default "0.03 0.02"),
FSI_DPS_POTENTIAL those with the potential (default "0.03 0.02 0.015
0.01"), FRONT_DPS those of the 2D front study (default
"0.04 0.02 0.01"), CANELAS_CASES the dam-break cases (default
"canelas1 canelas3 canelas6"), CANELAS_LONG the long runs to 2.5 s as
case:dp (default "canelas3:0.02 canelas6:0.02"; with REUSE=1 one that has
a checkpoint and is not done goes on from it, so that a run of hours can
be spread over several calls; with REUSE=only it is shown as it stands;
the CANELAS_DPS runs at dp <= 0.02 m are checkpointed and go on the same
way).

Three couplings: the cases' own (fsi.boundary_particles with mDBC body
particles, boundary.mdbc at rates[1]), the same with DBC body particles
(boundary.mdbc removed) and fsi.contact_potential (no body particles).
"""
import csv
import math
import os
import re
import shutil
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fragment import Fragment, label_axes, subplots  # noqa: E402
from runs import C_DAM, CANELAS_LAG_D, CANELAS_RMS_TARGET, CANELAS_TANK, COUPLINGS, HERE, QIU_DATA, Runs, \
    body_track, canelas1_track as track, checkpoint_state, front, fsi_check, in_walls, measured_once, qiu_data, qiu_track, \
    status, summary  # noqa: E402

SD, OUT, DATA, FRAG, IMG = sys.argv[1:6]
# What this page runs: each selection from the environment, or its default.
SEL = {k: os.environ.get(k, dflt) for k, dflt in (
    ("FSI_DPS", "0.03 0.02 0.015 0.01"), ("FSI_DPS_OTHERS", "0.03 0.02"),
    ("FSI_DPS_POTENTIAL", "0.03 0.02 0.015 0.01"), ("CANELAS_DPS", "0.04"),
    ("CANELAS_CASES", "canelas1 canelas3 canelas6"), ("CANELAS_LONG", "canelas3:0.02 canelas6:0.02"),
    ("QIU_DPS", "0.0067 0.005"),
    ("FRONT_DPS", "0.04 0.02 0.01"))}
# key: (label, --set list turning the case's coupling into this one)
VARIANTS = {
    **COUPLINGS,
    # The paper's form, pair distances from the spheres' centres: the floating box at one dp.
    "potential_centres": ("fsi.contact_potential, from the centres (paper)",
                          ['pipeline.rates[4]={"stage":"fsi.contact_potential","from_surface":false}',
                           "pipeline.rates[1]=null"]),
}
CANELAS_VARIANTS = ("mdbc", "dbc", "potential")
VERLET_SET = ['integrator={"type":"verlet","corrective_every":40}']  # the canelas cases' integrator
doc = Fragment()
w = doc.w
# Every finished run keeps its summary, log, bodies.csv and probes in the archive, so that
# benchmarks.md and this page still have them when out/ is gone (a fresh checkout, under
# REUSE): no snapshots there, so what the page reads of those (the leak count, the box's
# stand-off) is taken once from the run's last snapshot and kept beside it (measured_once).
ARCHIVE = os.path.join("docs", "runs", "fsi")
RUNS = Runs(SD, OUT, doc, archive=ARCHIVE)  # REUSE in the environment: see tools/runs.py
run_dirs = {}  # run name -> the folder it was read from (out/ or the archive)


def run(case, name, sets, extra=(), partial_ok=False):
    run_dirs[name] = RUNS.run(case, name, sets, extra, partial_ok)
    return run_dirs[name]


def ran(name):
    """The folder of a run the page made further up."""
    return run_dirs.get(name, os.path.join(OUT, name))


def draft(d):
    """fsi_check.py draft of a floating-box run; its stand-off and face pressure,
    which need the last snapshot, taken once and kept with the archived run."""
    r = fsi_check("draft", d, str(BOX_L), str(BOX_S), "1.0")
    keys = ("standoff_dp", "p_face", "p_face_ratio")
    kept = measured_once(d, ARCHIVE, "standoff",
                         lambda _: [r[k] for k in keys] if r["standoff_dp"] is not None else None)
    r.update(zip(keys, kept or (None,) * 3))
    return r


def fmt(spec, v):
    """v formatted, or "-" where there is no figure (None)."""
    return "-" if v is None else spec % v


def margins(d):
    """'wall / pair' tunnelling margins of a Canelas run's cubes (m)."""
    t = fsi_check("tunnel", d, "0.15", *CANELAS_TANK)
    return "%.4f / %s" % (t["wall_margin"], "%.4f" % t["pair_margin"] if t["pair_margin"] is not None else "-")


def travel(d):
    """Each body's x displacement from its start to the last row of bodies.csv
    (m), in body order, as 'a, b, c'."""
    first, last = {}, {}
    for r in csv.DictReader(open(os.path.join(d, "bodies.csv"))):
        first.setdefault(r["body"], float(r["x"]))
        last[r["body"]] = float(r["x"])
    return ", ".join("%.2f" % (last[b] - first[b]) for b in sorted(first, key=int))


w("## Coupling: floating and carried bodies (issue 5)")
w()
w("Generated by `tools/validate_fsi.py` (part of `make validate`); commands at the end. This page:")
w(", ".join("%s = `%s`" % kv for kv in SEL.items()) + ".")
w()
w("### Floating box (floating_box.json): draft against Archimedes")
w()
w("A 0.18 x 0.18 x 0.12 m box of relative density s = 0.5 released at rest at its floating")
w("position (bottom 0.06 m below the still water's surface, on the fluid's lattice at every dp of")
w("the table) in a 0.42 x 0.42 m tank of water 0.18 m deep; draft = level probe (in a corner, more")
w("than 2h from the wall particles and the box for dp <= 0.02 m) minus the box's bottom, averaged over t >= 1 s and")
w("over the last 0.5 s. Exact: s L = 0.06 m. Targets: within 2 % over the last 0.5 s, after settling;")
w("drift < 1e-3 m, spin < 0.01 rad over 5 s (runs at dp < 0.015 m stop at 2 s: the cost). *Trend*:")
w("the slope of a straight line fitted to the draft error over t >= 1 s; settled means it would")
w("carry the draft less than the 2 % band over the test's 5 s (|trend| <= 0.4 % per s), so that a")
w("box still sinking through the band is not counted. The row \"dropped\" starts the box 0.02 m")
w("above its floating position instead.")
w()
w("Stand-off: from the box's bottom face down to the top fluid layer under it, last snapshot, in dp")
w("(a fluid that meets the face: 0.5). *p face / (Mg/A)*: that layer's mean pressure carried up to")
w("the face hydrostatically, over the box's weight per bottom area: 1 when the fluid's pressure at")
w("the face is what the coupling passes to the box; above 1 the pair forces pass the box less than")
w("p A (it sinks deeper until they carry its weight), below 1 more.")
w()
w("| coupling | dp (m) | start | t end (s) | draft (m) | error | error, last 0.5 s | trend per s | stand-off (dp) | p face / (Mg/A) | heave amplitude (m) | drift (m) | spin (rad) | wall s | targets |")
w("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")
fsi_dps, other_dps = SEL["FSI_DPS"].split(), SEL["FSI_DPS_OTHERS"].split()
box_dps = {"mdbc": fsi_dps, "dbc": other_dps, "potential": SEL["FSI_DPS_POTENTIAL"].split(),
           "potential_centres": other_dps[-1:]}
BOX_L, BOX_S = 0.12, 0.5  # floating_box.json: the box's height, its relative density
BOX_BAND, BOX_TEST_S = 0.02, 5.0  # the target: draft within 2 % of s L, over a test of 5 s


def box_verdict(r):
    """(settled, all targets met) of one floating-box run's draft figures:
    within the band at the end, and not still moving out of it (a trend that
    would carry the draft across the band within the test's 5 s is not an
    equilibrium), no drift or spin."""
    settled = r["draft_trend"] is not None and abs(r["draft_trend"]) * BOX_TEST_S <= BOX_BAND
    return settled, (abs(r["draft_last_err"]) <= BOX_BAND and settled and r["drift"] < 1e-3
                     and r["spin"] < 0.01)


rows = [(key, dp, False) for key in VARIANTS for dp in box_dps[key]]
rows.insert(len(fsi_dps), ("mdbc", "0.02", True))
tracks = []  # (label, run dir): the draft against time, plotted below the table
box_figs = {}  # coupling -> ["dp: error (met?)", ...] and whether any run at rest met all
trends = {}  # coupling -> [(dp, trend %/s, error over the last 0.5 s %, settled)] of the runs at rest
for key, dp, dropped in rows:
    label, sets = VARIANTS[key]
    short = float(dp) < 0.015
    extra = (["time.end=2"] if short else []) + (["bodies[0].position=[0.21,0.21,0.20]"] if dropped else [])
    d = run("floating_box", "floating_%s_dp%s%s" % (key, dp, "_dropped" if dropped else ""),
            ["dp=%s" % dp] + extra + sets)
    st, wall, _ = status(d)
    if key == "mdbc" and st == "done":
        tracks.append(("dp = %s m%s" % (dp, ", dropped" if dropped else ""), d))
    start = "dropped" if dropped else "at rest"
    if st != "done":
        w("| %s | %s | %s | | run %s | | | | | | | | | | |" % (label, dp, start, st))
        continue
    t_end = "%g" % summary(d)["t_end"]
    r = draft(d)
    settled, good = box_verdict(r)
    so, pr = fmt("%.2f", r["standoff_dp"]), fmt("%.3f", r["p_face_ratio"])
    w("| %s | %s | %s | %s | %.4f | %+.1f%% | %+.1f%% | %+.2f%% | %s | %s | %.4f | %.1e | %.1e | %.0f | %s |" % (
        label, dp, start, t_end, r["draft"], 100 * r["draft_err"], 100 * r["draft_last_err"],
        100 * r["draft_trend"], so, pr,
        r["heave_amp"], r["drift"], r["spin"], wall, "met" if good else "**NOT met**"))
    if not dropped:
        trends.setdefault(key, []).append((float(dp), 100 * r["draft_trend"], 100 * r["draft_last_err"], settled))
    if key in ("mdbc", "dbc", "potential") and not dropped:
        figs, met = box_figs.setdefault(key, ([], [False]))
        figs.append("dp %s: %+.1f%%" % (dp, 100 * r["draft_last_err"]))
        met[0] |= good
w()
for key in ("mdbc", "dbc", "potential"):
    figs, met = box_figs.get(key, ([], [False]))
    doc.target("Floating box draft, %s" % VARIANTS[key][0],
               "within 2 % of Archimedes, drift < 1e-3 m, spin < 0.01 rad", "; ".join(figs) or "-",
               ("met" if met[0] else "NOT met") if figs else "not run")


def draft_plot(tracks, title, png):
    """The draft error against time of each (label, run dir), into IMG/png,
    and its line on the page."""
    from fsi_check import draft_track
    fig, ax = subplots(figsize=(8, 3.6))
    ax.axhspan(-100 * BOX_BAND, 100 * BOX_BAND, color="0.9", label="target +-%g %%" % (100 * BOX_BAND))
    for label, d in tracks:
        t, dr, _ = draft_track(d, BOX_L)
        ax.plot(t, 100 * (dr / (BOX_S * BOX_L) - 1), lw=1, label=label)
    label_axes(ax, "t (s)", "draft / (s L) - 1 (%)", title, 7, ncol=2)
    doc.figure(fig, IMG, png, title)


if tracks:
    draft_plot(tracks, "floating box, fsi.boundary_particles + boundary.mdbc", "floating_box_draft.png")
w("Released at rest at its floating position, with its faces on the fluid's lattice, the box's")
w("draft converges to Archimedes with mDBC body particles as dp falls (L/dp = 4, 6, 8, 12 down")
w("the table) and is within the 2 % target from dp = 0.015 m. What is left at coarse dp is the")
w("kernel's reach round the bottom edges: where the fluid wraps round a convex edge the pair")
w("sums carry more than p A (a lattice sum with a hydrostatic pressure field, by hand: +9 %,")
w("+2.7 %, +0.2 % at dp 0.04, 0.02, 0.01 for a 0.2 x 0.2 x 0.1 m box), so the box rides a little")
w("high. Dropped 0.02 m, it settles where the box at rest does. The earlier version of this case")
w("(a 0.2 x 0.2 x 0.1 m box dropped with its bottom off the lattice) read 9-36 % short: there")
w("the fluid under the box started 1-1.3 dp from it and closed only to 0.7 dp, and with the")
w("fluid that much further from the body's particles the pair sums carry less force for the")
w("same pressure (hydrostatic pressures on that run's particles give 0.94 of rho g d A), so the")
w("fluid under the box held an over-pressure and the box rode high (see docs/case-format.md,")
w("bodies). DBC body particles, started the same way, keep the fluid near dp/2 here and come")
w("within the target at dp = 0.02 m.")
w()
w("The contact potential acts from the clump's surface spheres, whose centres lie a sphere")
w("radius inside the faces (here r_s = 0.02 m: dp at dp = 0.02 m), not dp/2 as the fluid's")
w("lattice would put them, while its default K is matched at a pair distance of dp. Measured from")
w("the centres, as in the paper, the fluid has to come to about 0.2 dp of the face before the")
w("potential holds it, the box displaces less than its volume and sinks far too deep (the row")
w("*from the centres*). The stage now measures each pair")
w("from the sphere's surface plus dp/2 (`from_surface`, default; a unit test checks that a")
w("sphere of any radius then acts as one of the fluid's size at the same gap): the table's rows.")
w("The box still sinks a little too deep, less at finer dp. No fluid gets into it; what the")
w("p face column shows is that the fluid under it holds more pressure at the face than the")
w("box's weight per area (0.9-1 with the boundary particles): the fluid, which does not see")
w("the body in its own sums, is over-pressured there against the far field's level, and")
w("stands further off (the potential's stand-off is set by K and the local pressure, not by")
w("the geometry: docs/method.md §6a).")
pot, bp = trends.get("potential", []), trends.get("mdbc", []) + trends.get("dbc", [])
if pot and bp and not any(x[3] for x in pot):  # none settled (the targets' rule above)
    fin = min(pot)  # the finest dp
    lo_t, hi_t = min(x[1] for x in pot), max(x[1] for x in pot)
    w("And it does not settle: its draft %s at %.1f-%.1f %% per s over t >= 1 s at every dp," % (
        "deepens" if lo_t > 0 else "moves", lo_t, hi_t))
    w("where the boundary particles' stays within %.2f %% per s (the *trend* column). The run at" % (
        max(abs(x[1]) for x in bp)))
    if abs(fin[2]) <= 100 * BOX_BAND:
        w("dp = %g m ends %+.1f %% from Archimedes, inside the band, but still sinking at %.1f %% per s," % (
            fin[0], fin[2], fin[1]))
        w("so the table does not count it as met.")
    else:
        w("dp = %g m, the finest, ends %+.1f %% from Archimedes." % (fin[0], fin[2]))
w()
w("How much the draft owes to the potential's stiffness: the same box at dp = 0.03 m with K a")
w("multiple of the stage's default K0 (Verlet integrator: it gives the symplectic draft to")
w("1e-5, below). Archimedes does not fix the draft here: K does, through the stand-off and the")
w("over-pressure it leaves under the box.")
w()
w("| K / K0 | K (Pa/m^3) | draft error, last 0.5 s | stand-off (dp) | p face / (Mg/A) |")
w("|---|---|---|---|---|")
K_FACTORS = (0.25, 1, 4)
d0 = run("floating_box", "floating_potential_verlet_dp0.03", ["dp=0.03"] + VERLET_SET + VARIANTS["potential"][1])
st0 = status(d0)[0]
m = re.search(r"fsi\.contact_potential: K = (\S+) Pa/m\^3", open(os.path.join(d0, "log.txt")).read()) \
    if st0 == "done" else None
for f in K_FACTORS if m else ():
    K = float(m.group(1)) * f
    d = d0 if f == 1 else run("floating_box", "floating_potential_verlet_K%g_dp0.03" % f, ["dp=0.03"] + VERLET_SET + [
        'pipeline.rates[4]={"stage":"fsi.contact_potential","K":%.6g}' % K, "pipeline.rates[1]=null"])
    st = status(d)[0]
    if st != "done":
        w("| %g | %.6g | run %s | | |" % (f, K, st))
        continue
    r = draft(d)
    w("| %g | %.6g | %+.1f%% | %s | %s |" % (f, K, 100 * r["draft_last_err"], fmt("%.2f", r["standoff_dp"]),
                                            fmt("%.3f", r["p_face_ratio"])))
if not m:
    w("| | | run %s | | |" % st0)
w()

# The creep, traced: the fluid's density diffusion (sph.forces "diffusion", the case's Fourtakas)
# against Molteni's form and none at all, the potential otherwise as in the rows above.
# kind: (label, run name's tag, --set list); the paper's own smoothing is a Shepard filter
DIFFUSIONS = {
    "fourtakas": ("Fourtakas, delta 0.1 (the case's)", "", []),
    "molteni": ("Molteni-Colagrossi, delta 0.1", "molteni_", ["pipeline.rates[3].diffusion=molteni"]),
    "none": ("none", "nodiff_", ["pipeline.rates[3].diffusion=none"]),
    "shepard": ("none; Shepard filter every 30 steps (the paper's)", "shepard_",
                ["pipeline.rates[3].diffusion=none",
                 'pipeline.after_step=["dem.bodies",{"stage":"sph.shepard","every":30}]']),
}
DIFF_RUNS = (("0.03", ("fourtakas", "molteni", "none", "shepard")), ("0.02", ("fourtakas", "none")),
             ("0.015", ("fourtakas", "none")))
nodiff = []  # (dp, error over the last 0.5 s %, settled, all targets) of the runs without diffusion
w("Where the offset and the creep come from: the same potential runs with the fluid's density")
w("diffusion changed (`--set 'pipeline.rates[3].diffusion=...'`; some of these ran on one thread")
w("beside a long run, so no wall times); the last column is the level probe's change from t = 1 s")
w("to the end. With the potential the fluid does not see the body in its own sums: the layer next")
w("to the box is a free surface to them, and holds the box up only through an excess density of")
w("its own, about twice the box's weight per area in pressure (the p face column without")
w("diffusion). A density diffusion evens out density differences that are not hydrostatic, and")
w("the Shepard filter the paper used evens out all of them, so either keeps bleeding that excess")
w("into the fluid below: the layer carries less than it must, and the box rides deeper and goes on")
w("sinking (the trend). Without either the excess stays where the potential put it.")
w()
w("| diffusion | dp (m) | draft error, last 0.5 s | trend per s | settled | stand-off (dp) | p face / (Mg/A) | level change, t >= 1 s (mm) |")
w("|---|---|---|---|---|---|---|---|")
diff_tracks = []
for dp, kinds in DIFF_RUNS:
    for kind in kinds:
        label, tag, sets = DIFFUSIONS[kind]
        name = "floating_potential_%sdp%s" % (tag, dp)
        # the case's own (Fourtakas) runs are the table's above
        d = run("floating_box", name, ["dp=%s" % dp] + sets + VARIANTS["potential"][1]) if sets \
            else ran(name)
        st = status(d)[0]
        if st != "done":
            w("| %s | %s | run %s | | | | | |" % (label, dp, st))
            continue
        r = draft(d)
        settled, good = box_verdict(r)
        P = list(csv.DictReader(open(os.path.join(d, "probes.csv"))))
        lev = [float(x["level"]) for x in P if float(x["t"]) >= 1.0]
        w("| %s | %s | %+.2f%% | %+.2f%% | %s | %s | %s | %+.1f |" % (
            label, dp, 100 * r["draft_last_err"], 100 * r["draft_trend"], "yes" if settled else "no",
            fmt("%.2f", r["standoff_dp"]), fmt("%.3f", r["p_face_ratio"]), 1e3 * (lev[-1] - lev[0])))
        short = {"fourtakas": "Fourtakas", "molteni": "Molteni", "none": "no diffusion",
                 "shepard": "Shepard every 30"}[kind]
        diff_tracks.append(("%s, dp = %s m" % (short, dp), d))
        if kind == "none":
            nodiff.append((dp, 100 * r["draft_last_err"], settled, good))
w()
ok_dps = [dp for dp, _, _, good in nodiff if good]
if nodiff:
    w("Without density diffusion the potential's box %s (the targets of the first table: within the" % (
        "meets the target at dp = %s m" % " and ".join(ok_dps) if ok_dps else "meets the target at no dp run"))
    w("band over the last 0.5 s, settled, no drift or spin); this is the coupling's own target row at")
    w("the top of the page, *without density diffusion*. The row with the case's diffusion stays as it")
    w("is: the case is shared with the boundary-particle couplings, which hold their draft with it.")
    w()
doc.target("Floating box draft, fsi.contact_potential without density diffusion",
           "within 2 % of Archimedes, drift < 1e-3 m, spin < 0.01 rad",
           "; ".join("dp %s: %+.2f%%%s" % (dp, e, "" if st else " (not settled)") for dp, e, st, _ in nodiff)
           or "-", ("met" if any(x[3] for x in nodiff) else "NOT met") if nodiff else "not run")
if diff_tracks:
    draft_plot(diff_tracks, "floating box, fsi.contact_potential: the fluid's density diffusion",
               "floating_box_potential_diffusion.png")

w("### Dam break with cubes (Canelas et al. 2016 tank)")
w()
w("No tunnelling: a cube's centre closer than L/2 to a wall or two centres closer than L would mean")
w("one went into the other, whatever the rotation; the margins below are the worst over the run")
w("(negative: a few mm of contact overlap or edge-on contact are allowed, not more).")
w()
plots = []
w("Leaks: fluid particles past the first layer of wall particles at the end (into or through a")
w("wall; the domain removes those that go further, counted as lost).")
w()
w("*Lag*: how late the run first moves the cube %g m, against the data; *RMS, lag removed*: the" % CANELAS_LAG_D)
w("RMS with the run's times moved earlier by that lag (a diagnostic: how far the track is off once")
w("the flow has set the cube going; the target is on the plain RMS).")
w()
w("| case | coupling | dp (m) | particles | status | wall s | x(t) RMS vs data (m) | lag (s) | RMS, lag removed (m) | wall / pair margin (m) | fluid in or through the walls / lost |")
w("|---|---|---|---|---|---|---|---|---|---|---|")


canelas1_rms = {}  # coupling -> [(dp, RMS, fluid particles)]
canelas1_open = {}  # coupling -> (dp, t of its checkpoint): a run at dp <= 0.02 m not finished
for dp in SEL["CANELAS_DPS"].split():
    for case in SEL["CANELAS_CASES"].split():
        for key in CANELAS_VARIANTS:
            stage, sets = VARIANTS[key]
            if case != "canelas1" and key != "mdbc":
                continue
            name = "%s_%s_dp%s" % (case, key, dp)
            # From dp = 0.02 m a run takes over an hour: checkpointed, and with REUSE=1 it goes
            # on from its checkpoint, as the long runs below do.
            long_run = float(dp) <= 0.02
            d = run(case, name, ["dp=%s" % dp] + sets, ["--checkpoint-every", "600"] if long_run else [],
                    partial_ok=long_run)
            st, wall, n = status(d)
            rms = lag = rms_lag = ""
            if st == "done" and case == "canelas1":
                rms, lag, rms_lag = track(d, DATA, CANELAS_LAG_D)
            if st in ("done", "interrupted"):
                png = os.path.join(IMG, "%s.png" % name)
                plots.append(name)
                subprocess.run([sys.executable, os.path.join(HERE, "plot_bodies.py"), d, png, "--x0", "3.5",
                                "--title", "%s, %s, dp = %s m" % (case, stage, dp)]
                               + (["--data", os.path.join(DATA, "canelas-single-cube", "cube_x.csv")]
                                  if case == "canelas1" else []), stdout=subprocess.DEVNULL)
            marg = ""
            if st in ("done", "interrupted"):
                marg = margins(d)
            shown = st
            ck = checkpoint_state(d) if long_run and st != "done" else None
            if ck:  # an hour-long run not finished yet: how far it has come
                shown = "%s (checkpoint at t = %.2f s)" % ("running or stopped" if st == "missing" else st, ck[0])
                n = ck[1]
                if case == "canelas1":
                    canelas1_open[key] = (dp, ck[0])
            w("| %s | %s | %s | %d | %s | %.0f | %s | %s | %s | %s | %s |" % (
                case, stage, dp, n, shown, wall, rms, lag, rms_lag, marg,
                in_walls(d, summary(d).get("n_lost"), archive=ARCHIVE) if st != "missing" else ""))
            if case == "canelas1" and rms:
                canelas1_rms.setdefault(key, []).append((float(dp), float(rms.split()[0]),
                                                         summary(d).get("n_fluid", 0)))
w()
w("How fast the canelas1 RMS falls with dp: a power law RMS = C dp^p fitted (least squares, log-log)")
w("to each coupling's runs above, and the dp at which that law would reach the %g m target. That" % CANELAS_RMS_TARGET)
w("dp is an extrapolation far past the runs, and an optimistic one: a model error that does not")
w("vanish with dp (an RMS levelling off) would put the target further away or out of reach. The")
w("particle count there scales the finest run's fluid particles by dp^-3.")
w()
w("| coupling | runs (dp, m) | order p | dp for RMS %g m, extrapolated (m) | fluid particles there |" % CANELAS_RMS_TARGET)
w("|---|---|---|---|---|")
for key in CANELAS_VARIANTS:
    got = sorted(canelas1_rms.get(key, []))
    dps = ", ".join("%g" % x[0] for x in got)
    if len(got) < 2:
        w("| %s | %s | fewer than two runs | | |" % (VARIANTS[key][0], dps or "-"))
        continue
    p, lc = np.polyfit(np.log([x[0] for x in got]), np.log([x[1] for x in got]), 1)
    if p <= 0:
        w("| %s | %s | %.2f (not falling) | | |" % (VARIANTS[key][0], dps, p))
        continue
    dp_t = math.exp((math.log(CANELAS_RMS_TARGET) - lc) / p)
    w("| %s | %s | %.2f | %.2g | %.2g |" % (VARIANTS[key][0], dps, p, dp_t, got[0][2] * (got[0][0] / dp_t) ** 3))
w()
w("The potential without density diffusion, as the floating box wants it (above): canelas1 at")
w("dp = 0.03 m, the potential's row of the table against the same run with `--set")
w("'pipeline.rates[3].diffusion=none'`.")
w()
w("| diffusion | status | x(t) RMS vs data (m) | lag (s) | RMS, lag removed (m) | wall s |")
w("|---|---|---|---|---|---|")
for kind, name in (("Fourtakas, delta 0.1 (the case's)", "canelas1_potential_dp0.03"),
                   ("none", "canelas1_potential_nodiff_dp0.03")):
    d = ran(name) if kind != "none" else run(
        "canelas1", name, ["dp=0.03", "pipeline.rates[3].diffusion=none"] + VARIANTS["potential"][1])
    st, wall, _ = status(d)
    w("| %s | %s | %s | %.0f |" % (kind, st, " | ".join(track(d, DATA, CANELAS_LAG_D)) if st == "done" else " |  | ", wall))
for key in CANELAS_VARIANTS:
    got = sorted(((dp, r) for dp, r, _ in canelas1_rms.get(key, [])), reverse=True)
    fine = [r for dp, r in got if dp <= 0.02 + 1e-12]
    doc.target("canelas1 cube x(t), %s" % VARIANTS[key][0],
               "RMS <= %g m at dp <= 0.02 m; convergence at three resolutions" % CANELAS_RMS_TARGET,
               "; ".join("dp %g: %.3f m" % x for x in got) or "-",
               ("met" if min(fine) <= CANELAS_RMS_TARGET and len(got) >= 3 else "NOT met") if fine
               else "dp %s m run at t = %.2f of 2.5 s" % canelas1_open[key] if key in canelas1_open
               else "not run at dp <= 0.02 m")
w()
w("### canelas3 and canelas6 at dp = 0.02 m to t = 2.5 s")
w()
w("The cases as shipped (DBC walls of two layers, mDBC body particles, Verlet). Without instability: the")
w("run ends done, every step having passed the guard (finite state, no fluid lost in bulk, no")
w("time-step collapse), no fluid through the walls, no tunnelling by the margins (defined above). Each run's bodies.csv is in docs/runs/")
w("and its plots below; its wall time on 2 threads is in docs/benchmarks.md. A run not yet at")
w("its end (it takes hours) is shown as far as its last checkpoint.")
w()
w("| case | dp (m) | particles | status | t reached (s) | fluid in or through the walls / lost | smallest dt (s) | wall / pair margin (m) | travel in x by then, cube by cube (m) | bodies.csv |")
w("|---|---|---|---|---|---|---|---|---|---|")
os.makedirs(os.path.join(os.path.dirname(IMG), "runs"), exist_ok=True)
for case, dp in (x.split(":") for x in SEL["CANELAS_LONG"].split()):
    name = "%s_mdbc_dp%s" % (case, dp)
    d = run(case, name, ["dp=%s" % dp], ["--checkpoint-every", "600"], partial_ok=True)
    s_, ck = summary(d), checkpoint_state(d)
    st = s_.get("status", "running or killed" if os.path.exists(os.path.join(d, "log.txt")) else "not run")
    what = ("%s at dp = %s m to t = 2.5 s" % (case, dp), "no instability; bodies.csv, plots, wall time")
    if st == "done":
        t_reach, n, lost, dtmin = s_["t_end"], s_["n_fluid"] + s_["n_boundary"], s_["n_lost"], "%.3g" % s_["dt_min"]
    elif ck:
        (t_reach, n, lost), dtmin = ck, ""
        st += " (checkpoint)"
    else:
        doc.target(*what, "-", st)
        w("| %s | %s | | %s | | | | | | |" % (case, dp, st))
        continue
    doc.target(*what, "%s, t = %.3f s" % (st, t_reach),
               "met" if st == "done" and t_reach >= 2.5 - 1e-9 else "not yet (%s)" % st)
    csv_doc = os.path.join(os.path.dirname(IMG), "runs", "%s_bodies.csv" % name)
    shutil.copyfile(os.path.join(d, "bodies.csv"), csv_doc)
    subprocess.run([sys.executable, os.path.join(HERE, "plot_bodies.py"), d, os.path.join(IMG, "%s.png" % name),
                    "--x0", "3.5", "--title", "%s, dp = %s m, %s" % (case, dp, st)],
                   stdout=subprocess.DEVNULL)
    w("| %s | %s | %d | %s | %.3f | %s | %s | %s | %s | [runs/%s](runs/%s) |" % (
        case, dp, n, st, t_reach, in_walls(d, lost, with_t=True, archive=ARCHIVE), dtmin, margins(d), travel(d),
        os.path.basename(csv_doc), os.path.basename(csv_doc)))
    plots.append(name)
w()
w("canelas1: the digitised cube starts to move at about t = 0.5 s, so the front has come 1.7 m")
w("by then: about 3.4 m/s, 0.86 of Ritter's 2 sqrt(gH) = 3.96 m/s for H = 0.4 m. Every run's")
w("front above reaches the cube about 0.4 s later (the lag column; the data's cube creeps some 33")
w("mm before any water can reach it, see the section on the data on their own; the runs' cube")
w("starts at once). With the lag removed the RMS falls by about half: the rest is")
w("a cube carried more slowly than in the experiment, by the same slow, thin front. mDBC gives the")
w("cube its true size (DBC's cushion enlarges it by about one dp on every face), so it is pushed")
w("less and both errors grow. The paper's own simulation (1.2 million particles, h = 0.021 m;")
w("shared/seed/README.md) has its flow reach the cubes of its three-cube case, 1.7 m from the")
w("gate like this one, at t = 0.98 s: as late as these runs.")
w()
w("Why the front is late, measured on a 2D section of the tank without the cube")
w("(canelas2d_front.json, the canelas cases' fluid settings): its speed, fitted over 0.4-1 s,")
w("against the speed at which Ritter's depth profile h = (2 sqrt(gH) - x/t)^2 / (9 g) falls to")
w("one dp, sqrt(gH) (2 - 3 sqrt(dp/H)): a particle front is no thinner than about a particle.")
w()
w("| dp (m) | front speed (m/s) | Ritter's, where h = dp (m/s) | front at the cube (x = 5.2 m) at t (s) | wall s |")
w("|---|---|---|---|---|")
for dp in SEL["FRONT_DPS"].split():
    d = run("canelas2d_front", "canelas2d_front_dp%s" % dp, ["dp=%s" % dp])
    st, wall, _ = status(d)
    if st != "done":
        w("| %s | run %s | | | |" % (dp, st))
        continue
    speed, hit = front(d)
    w("| %s | %.2f | %.2f | %s | %.0f |" % (dp, speed, C_DAM * (2 - 3 * (float(dp) / 0.4) ** 0.5), hit, wall))
w()
U_EXP = 1.7 / 0.5  # m/s: the experiment's front, from the cube's first motion (above)
dp_exp = 0.4 * ((2 - U_EXP / C_DAM) / 3) ** 2
w("The front's speed follows that estimate, so it reaches the cube well after the experiment's")
w("(about t = 0.5 s, above) at every dp of the table; the canelas1 target (RMS 0.05 m at")
w("dp <= 0.02 m) needs a front on time, which this fluid and wall treatment does not give there.")
w("By the same estimate a front of the experiment's %.1f m/s needs dp = %.4f m (H/dp = %.0f):" % (
    U_EXP, dp_exp, 0.4 / dp_exp))
w("a spacing %.1f times finer than 0.02 m, some %.0f times the particles in 3D." % (
    0.02 / dp_exp, (0.02 / dp_exp) ** 3))
w()
w("### Integrator: Verlet against symplectic")
w()
w("The canelas cases use Verlet with a corrective step every 40 (one force evaluation a step)")
w("rather than the symplectic scheme (two), at the same CFL time step. The same runs with the")
w("symplectic integrator (`--set 'integrator={\"type\":\"symplectic\"}'`), and the floating")
w("box (symplectic as shipped) with Verlet: *difference* is Verlet's figure minus symplectic's,")
w("or for canelas3 the largest distance between the two runs' cube centres over the run.")
w()
w("| case | dp (m) | figure | symplectic | Verlet | difference | steps (sympl. / Verlet) | wall s (sympl. / Verlet) |")
w("|---|---|---|---|---|---|---|---|")
SYMPL = ['integrator={"type":"symplectic"}']


def pair(case, name_s, name_v, sets, sets_s, sets_v):
    """The two runs (symplectic, Verlet) of one comparison row, or None
    where either did not end done; with their steps and wall times."""
    ds = run(case, name_s, sets + sets_s)
    dv = run(case, name_v, sets + sets_v)
    (st_s, w_s, _), (st_v, w_v, _) = status(ds), status(dv)
    if st_s != "done" or st_v != "done":
        return None
    return ds, dv, "%d / %d" % (summary(ds)["steps"], summary(dv)["steps"]), "%.0f / %.0f" % (w_s, w_v)


for dp in SEL["FRONT_DPS"].split():
    r = pair("canelas2d_front", "canelas2d_front_symplectic_dp%s" % dp, "canelas2d_front_dp%s" % dp,
             ["dp=%s" % dp], SYMPL, [])
    if r:
        (vs, hs), (vv, hv) = front(r[0]), front(r[1])
        w("| canelas2d_front | %s | front speed (m/s), at the cube (s) | %.3f, %s | %.3f, %s | %+.3f | %s | %s |" % (
            dp, vs, hs, vv, hv, vv - vs, r[2], r[3]))
r = pair("floating_box", "floating_mdbc_dp0.03", "floating_mdbc_verlet_dp0.03", ["dp=0.03"], [], VERLET_SET)
if r:
    es, ev = (draft(d)["draft_last_err"] for d in r[:2])
    w("| floating_box (mDBC) | 0.03 | draft error, last 0.5 s | %+.4f%% | %+.4f%% | %+.4f%% | %s | %s |" % (
        100 * es, 100 * ev, 100 * (ev - es), r[2], r[3]))
r = pair("canelas3", "canelas3_mdbc_symplectic_dp0.04", "canelas3_mdbc_dp0.04", ["dp=0.04"], SYMPL, [])
if r:
    def centres(d):
        rows = list(csv.DictReader(open(os.path.join(d, "bodies.csv"))))
        return {(r_["t"], r_["body"]): np.array([float(r_[k]) for k in "xyz"]) for r_ in rows}
    cs, cv = centres(r[0]), centres(r[1])
    gaps = [np.linalg.norm(cs[k] - cv[k]) for k in cs if k in cv]
    w("| canelas3 | 0.04 | cube centres apart, largest (m) | | | %s | %s | %s |" % (
        "%.4f" % max(gaps) if gaps else "no common output times", r[2], r[3]))
w()
w("Verlet makes one force evaluation a step where the symplectic scheme makes two; the")
w("difference column is what that costs in the answer. (Some of these runs shared the machine")
w("with a long one: read the wall times within a row, as a rough ratio.)")
w()
for name in dict.fromkeys(plots):  # once each: a long run can also be a resolution run
    w("![%s](img/%s.png)" % (name, name))
w()
w("### Qiu et al. 2017: a block rising and bobbing, a cube sinking")
w()
w("z of the centre against the digitised data (target for the sinking cube: RMS <= 3 mm; its")
w("density, 2120 or 2700 kg/m^3 in the source, is unconfirmed: 2120 used).")
w()
w("| case | coupling | dp (m) | status | wall s | z(t) RMS vs data (m) |")
w("|---|---|---|---|---|---|")
qiu_dps = SEL["QIU_DPS"].split()
if not qiu_dps:
    w("| qiu_sinking, qiu_floating | | | not run (QIU_DPS empty) | | |")
# (case, coupling, dp, start): DBC body particles at the first dp only (they float the sinking
# cube); the floating block also started one dp above the floor, a layer of water under it.
QIU_BLOCK_Z = 0.012  # qiu_floating.json: the block's centre resting on the floor
qiu_rows = [(case, key, dp, "floor") for case in ("qiu_sinking", "qiu_floating") for dp in qiu_dps
            for key in ("mdbc", "dbc") if key == "mdbc" or dp == qiu_dps[0]]
if qiu_dps:
    qiu_rows.append(("qiu_floating", "mdbc", qiu_dps[0], "lifted"))
qiu_figs = {}  # case -> [(dp, RMS in m or None)] of the mDBC runs from the floor
qiu_tracks = {}  # case -> [(label, run dir)] of the runs that have a track
for case, key, dp, start in qiu_rows:
    label, sets = VARIANTS[key]
    if start == "lifted":
        label += ", one dp of water under the block"
        sets = sets + ["bodies[0].position=[0.075,0.07,%.6g]" % (QIU_BLOCK_Z + float(dp))]
    d = run(case, "%s_%s_dp%s%s" % (case, key, dp, "_lifted" if start == "lifted" else ""),
            ["dp=%s" % dp] + sets)
    st, wall, _ = status(d)
    rms = ""
    if st in ("done", "interrupted"):
        rms = qiu_track(d, DATA, case)
    w("| %s | %s | %s | %s | %.0f | %s |" % (case, label, dp, st, wall, rms))
    if rms:
        qiu_tracks.setdefault(case, []).append(("%s, dp %s" % (label, dp), d))
    if key == "mdbc" and start == "floor":
        qiu_figs.setdefault(case, []).append((dp, float(rms.split()[0]) if rms and rms != "no overlap" else None))
w()


def qiu_plot(png):
    """z(t) of each Qiu run against its data, one panel per case, into IMG/png."""
    cases = [c for c in QIU_DATA if c in qiu_tracks]
    fig, axs = subplots(1, len(cases), figsize=(5.5 * len(cases), 3.6), squeeze=False)
    for ax, case in zip(axs[0], cases):
        rows = list(csv.DictReader(open(qiu_data(DATA, case))))
        ax.plot([float(r["t_s"]) for r in rows], [1e3 * float(r["z_m"]) for r in rows], "ko",
                ms=4, label="experiment")
        for label, d in qiu_tracks[case]:
            t, z = body_track(d, "z")
            ax.plot(t, 1e3 * z, lw=1, label=label)
        label_axes(ax, "t (s)", "z of the centre (mm)", case, 6)
    doc.figure(fig, IMG, png, "Qiu et al. 2017, z(t)")


if qiu_tracks:
    qiu_plot("qiu.png")
for case, goal in (("qiu_sinking", "RMS <= 3 mm (mDBC body particles), at two resolutions"),
                   ("qiu_floating", "RMS stated at two resolutions (no bound)")):
    figs = qiu_figs.get(case, [])
    done = [r for _, r in figs if r is not None]
    fig = "; ".join("dp %s: %s" % (dp, "no run" if r is None else "%.1f mm" % (1e3 * r)) for dp, r in figs) or "-"
    if case == "qiu_sinking":
        stat = ("met" if min(done) <= 0.003 else "NOT met") if done else "not run"
    else:
        stat = "stated" if len(done) >= 2 else "not run"
    doc.target("Qiu et al. 2017, %s, z(t)" % case.split("_")[1], goal, fig, stat)
w("The sinking cube (3 body particles a side at dp = 0.0067 m, 4 at 0.005) floated with DBC: the")
w("cushion of about h around it trebles its apparent volume. With mDBC it sinks, ahead of the")
w("experiment (RMS in the table). The floating block starts resting flat on the floor and never")
w("leaves it with either treatment: no fluid gets under it (the floor's DBC stand-off and the")
w("block's leave no room for a layer), so nothing pushes it up; the experiment's block rises at")
w("once. Started one dp above the floor, with a layer of water under it, it settles back onto")
w("the floor within about 0.25 s: the layer is squeezed out from under it. A body resting on a")
w("wall and lifted off it by the water is beyond these wall treatments at these resolutions.")
w()
w("What the sinking cube's own fall says about its density (2120 is the nearer of the two):")
w("the section on the data on their own, below.")
w()
doc.write(FRAG)
print("wrote " + FRAG, file=sys.stderr)
