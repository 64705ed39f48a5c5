#!/usr/bin/env python3
"""make validate, placement section: how much a body's result depends on
where its faces fall against the fluid's lattice, a choice the case makes to
a fraction of dp without meaning to. Writes docs/validation/placement.md and
its plots in docs/img/.

  validate_placement.py SPHDEM OUT_DIR DATA_DIR FRAGMENT IMG_DIR

The Qiu sinking cube (cases/qiu_sinking.json) is moved by k dp / 4 along x
and along y, k = 0 .. PLACE_QUARTERS - 1 (default 4: an even sample of one
lattice period; k = 0 is where the case puts it), at each dp of PLACE_DPS
(default "0.0067 0.005 0.004"; at 0.004 m a run is 20-40 minutes on 2
cores). At each dp of PLACE_PAIR_DPS (default "0.0033333333", an hour a
run) only two placements are run: faces aligned with the fluid's lattice on
x and y, and 1 dp empty along both; at each of PLACE_EARLY_DPS (default
"0.0025") the same two to t = 0.1 s, for how the fall starts. The targets
are read on every placement.
REUSE as in tools/runs.py; finished runs are archived in docs/runs/placement/
(their summary, bodies.csv and log), so REUSE=only regenerates the page from
a fresh checkout.
"""
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fragment import Fragment, label_axes, subplots  # noqa: E402
from runs import page_case  # noqa: E402
from runs import Runs, added_mass, body_track, face_gaps, fall_at, qiu_data, qiu_track, start_gap, status, summary  # noqa: E402

SD, OUT, DATA, FRAG, IMG = sys.argv[1:6]
DPS = os.environ.get("PLACE_DPS", "0.0067 0.005 0.004").split()
QUARTERS = int(os.environ.get("PLACE_QUARTERS", "4"))
# Finer dp where only the two kinds of placement are run: faces aligned on
# both side axes, and 1 dp empty along both with even gaps (an hour a run at
# 0.0033333333 m on 2 cores: the side is 6 dp, to the 1e-6 dp that
# decides whether fluid exactly dp / 2 out is kept).
PAIR_DPS = os.environ.get("PLACE_PAIR_DPS", "0.0033333333").split()
# Finer still, the pair run only to EARLY_END: how the fall starts (the
# added mass), where the two kinds differ most (an hour a run at 0.0025 m).
EARLY_DPS = os.environ.get("PLACE_EARLY_DPS", "0.0025").split()
EARLY_END = 0.1  # s
ARCHIVE = os.path.join("docs", "runs", "placement")
doc = Fragment()
w = doc.w
runs = Runs(SD, OUT, doc, archive=ARCHIVE)

CASE = json.load(open(page_case("qiu_sinking")))
BODY = CASE["bodies"][0]
POS = BODY["position"]
SIDE = BODY["size"][0]
S_REL = CASE["materials"][BODY["material"]]["density"] / CASE["physics"]["rho0"]
TARGET = 0.003  # m, issue 5's bound on the sinking cube's z(t) RMS
T_EARLY = 0.078  # s, the data's third point: how fast the fall starts
REPEAT_DP = DPS[0]  # the k = 0 run made twice: whether a run repeats itself


def shift(dp, k):
    """The move along x and y of placement k at dp (m)."""
    return k * float(dp) / 4


def empty_layers(g):
    """The empty layer along x and along y (dp) from a run's face gaps, or None."""
    if not g or "-" in g[:4]:
        return None
    return tuple(float(g[i]) + float(g[i + 1]) - 1.0 for i in (0, 2))


def span_of(v):
    """'a - b' for the smallest and largest of v (mm), or the one value."""
    return "%.1f" % v[0] if min(v) == max(v) else "%.1f - %.1f" % (min(v), max(v))


def aligned_axes(dp, k):
    """How many of the side axes (x, y) have their faces aligned (no empty layer)."""
    return sum(e < 0.01 for e in empties[(dp, k)])


def two_kinds(dp):
    """The quarter sweep's runs at dp with both side axes aligned, and with none."""
    keys = [(dp, k) for k in range(QUARTERS) if (dp, k) in empties]
    return [key for key in keys if aligned_axes(*key) == 2], [key for key in keys if aligned_axes(*key) == 0]


def moved_mm(mv):
    """A move along x and y (m) as a table cell in mm (+ 0.0: no "-0.000")."""
    return "%.3f, %.3f" % tuple(round(1e3 * v, 3) + 0.0 for v in mv)


def placement_run(dp, k, name=None):
    """Placement k of the cube at dp: the folder it is read from."""
    s = shift(dp, k)
    pos = "[%.6g,%.6g,%.6g]" % (POS[0] + s, POS[1] + s, POS[2])
    return runs.run("qiu_sinking", name or "qiu_sinking_dp%s_q%d" % (dp, k),
                    ["dp=%s" % dp, "bodies[0].position=%s" % pos])


def start_of(d):
    """A run's start: its face gaps and empty layers, its z(t), and the fall by
    T_EARLY with the added mass that implies (all a run to 0.1 s gives)."""
    t, z = body_track(d, "z")
    fz = fall_at(t, z, T_EARLY)
    g = face_gaps(d)
    empty = empty_layers(g)
    return {"track": (t, z), "fall": fz, "ca": added_mass(2 * fz / T_EARLY ** 2, S_REL), "gaps": g, "empty": empty,
            "faces": "; ".join("%s \\| %s" % tuple(g[i:i + 2]) for i in (0, 2, 4)) if g else "not in the log",
            "empty_cell": "%.2f; %.2f" % empty if empty else ""}


def measure(d):
    """What both tables give of a finished run: its start (start_of), its z(t)
    against the data (all of it and over the fall) and how far it moved
    sideways; "cells" is the tail of a table row, from the RMS on."""
    m = start_of(d)
    rms = qiu_track(d, DATA, "qiu_sinking")
    xy = [body_track(d, a)[1] for a in "xy"]
    side = np.hypot(*(c[-1] - c[0] for c in xy))
    m.update({"rms": float(rms.split()[0]), "sideways": side,
              "cells": "%s | %s | %.1f | %.2f | %.1f" % (rms, qiu_track(d, DATA, "qiu_sinking", until=T_FALL),
                                                         1e3 * m["fall"], m["ca"], 1e3 * side)})
    return m


FLUID_MIN = next(p["min"] for p in CASE["particles"] if p["type"] == "fluid_box")


def aligned_shift(dp, axis):
    """The nearest move (m) along an axis that puts the cube's faces
    half-way between the fluid's planes, which lie at FLUID_MIN + (i + 1/2) dp:
    the lower face on a whole number of dp from FLUID_MIN (a side of a whole
    number of dp brings the upper face there too). The remover keeps fluid
    exactly dp / 2 out to within 1e-6 dp, so the move is computed to more
    digits than a case would give it."""
    q = (POS[axis] - SIDE / 2 - FLUID_MIN[axis]) / float(dp)
    return (np.round(q) - q) * float(dp)


def pair_run(dp, kind, until=None):
    """The cube at dp with its faces aligned on x and y ("aligned"), or moved
    dp / 2 from there on both, 1 dp empty along each with even gaps ("empty");
    with until, a run to that time only."""
    s = [aligned_shift(dp, a) + (0.5 * float(dp) if kind == "empty" else 0.0) for a in (0, 1)]
    pos = "[%.10g,%.10g,%.10g]" % (POS[0] + s[0], POS[1] + s[1], POS[2])
    sets = ["dp=%s" % dp, "bodies[0].position=%s" % pos] + (["time.end=%g" % until] if until else [])
    return runs.run("qiu_sinking", "qiu_sinking_dp%s_%s%s" % (dp, kind, "_early" if until else ""), sets,
                    ["--checkpoint-every", "600"], partial_ok=True), s


def pair_table(dps, until=None):
    """The aligned and the empty run at each dp of dps as a table, the first
    table's columns; with until, runs to that time, of which only the start
    of the fall is shown. Fills pair_rms (whole runs), pair_ca, pair_tracks."""
    if not dps:
        return
    tail = ("fallen at %.3f s (mm) | Ca" if until else
            "z(t) RMS (m) | during the fall (m) | fallen at %.3f s (mm) | Ca | sideways (mm)") % T_EARLY
    ncols = 9 + tail.count("|")
    w("| dp (m) | placement | moved x, y (mm) | fluid starts, x; y; z faces (dp) | empty layer, x; y (dp) | status "
      "| wall s | threads | %s |" % tail)
    w("|" + "---|" * ncols)
    for dp in dps:
        for kind in ("aligned", "empty"):
            d, mv = pair_run(dp, kind, until)
            st, wall, _ = status(d)
            if st != "done":
                w("| %s | %s | %s | | | %s |%s" % (dp, kind, moved_mm(mv), st, " |" * (ncols - 6)))
                missing.append("dp %s %s%s" % (dp, kind, " to %g s" % until if until else ""))
                continue
            m = start_of(d) if until else measure(d)
            w("| %s | %s | %s | %s | %s | %s | %.0f | %s | %s |" % (
                dp, kind, moved_mm(mv), m["faces"], m["empty_cell"], st, wall, summary(d).get("threads", ""),
                "%.1f | %.2f" % (1e3 * m["fall"], m["ca"]) if until else m["cells"]))
            if not until:
                pair_rms[(dp, kind)] = m["rms"]
            pair_ca[(dp, kind)] = m["ca"]
            pair_tracks[(dp, kind)] = m["track"]
    w()


data = np.loadtxt(qiu_data(DATA, "qiu_sinking"), delimiter=",", skiprows=1)
exp_fall = fall_at(data[:, 0], data[:, 1], T_EARLY)
exp_ca = added_mass(2 * exp_fall / T_EARLY ** 2, S_REL)
# Where the data's cube comes to rest, and the last point before: the case's
# floor is at z = 0, so a 20 mm cube resting on it has its centre at SIDE / 2.
at_rest = np.abs(data[:, 1] - data[-1, 1]) < 1e-4
T_REST = data[np.argmax(at_rest), 0]
T_FALL = data[np.argmax(at_rest) - 1, 0]

w("## Placement: where a body's faces fall against the fluid's lattice")
w()
w("Generated by tools/validate_placement.py (`SECTIONS=placement make validate`). Do not edit by hand.")
w()
w("The fluid is laid on a lattice of spacing dp and the fluid inside a body is removed, so where the")
w("body's faces fall between the lattice's planes sets how far from them the fluid starts (the log's")
w("\"the nearest fluid starts ... dp from its surface\"), and with it the discrete flow round the body.")
w("Fluid closer than dp / 2 to a body is removed, so the first fluid starts between 0.5 and 1.5 dp from")
w("its faces; the body's outer particles sit half a cell inside them, so at 0.5 dp the two lattices join")
w("as one and at 1.5 dp a layer of dp is empty between them.")
w("A case fixes a body's place to the millimetre, not to a fraction of dp; moving it by less than dp")
w("changes no physics. The spread of a result over such moves is an error of the discretisation that")
w("one run cannot show and a convergence study over dp alone mixes into its trend.")
w()
w("### The Qiu sinking cube moved by quarters of dp")
w()
w("qiu_sinking.json (a %g m cube of relative density %.2f, mDBC body and wall particles) with the" % (SIDE, S_REL))
w("cube moved by k dp / 4 along both x and y (k = 0 .. %d, an even sample of one lattice period; k = 0" % (
    QUARTERS - 1))
w("is where the case puts it; z is not moved, so every run starts from the data's height). The side is")
w("a whole number of dp, so both x faces lie at one offset from the fluid's planes (as both y faces),")
w("and along the sweep the x faces and the y faces each take four offsets a quarter of dp apart: a")
w("balanced sample of each axis, not all 16 pairs of offsets. At each dp")
w("here the cube's side is a whole number of dp within 0.5 %, so its own particle lattice is the")
w("fluid's and only the placement changes. *RMS*: of z(t) against the data (compare_track.py, the fsi")
w("section's measure); *fallen at %.3f s*: the fall by the data's third point (the experiment's %.1f mm)" % (
    T_EARLY, 1e3 * exp_fall))
w("and the added-mass coefficient a fall from rest at that rate implies, drag aside (the experiment's")
w("%.2f): a figure to compare the runs' start with the experiment's by." % exp_ca)
w()
w("*Fluid starts*: at the faces, - | + side along x, y and z (the log's; \"-\": no fluid), and the mean over")
w("the first shell of fluid round the cube. *Empty layer*: along an axis, the two faces' start gaps less")
w("the dp the two lattices would leave between them joined (0.5 dp at each face): the fluid missing round")
w("the cube. For a side of a whole number of dp the two gaps add up to 2 dp (1 dp empty: moving the")
w("cube shifts it from one face to the other) except where the faces lie exactly half-way between the")
w("fluid's planes (*aligned*), whose fluid at dp / 2 is kept on both sides: 1 dp, none empty.")
w("*During the fall*: the RMS over the data points before")
w("%.3f s, where the data's cube comes to rest at z = %.1f mm: a %g mm cube on the case's floor rests at" % (
    T_REST, 1e3 * data[-1, 1], 1e3 * SIDE))
w("%.1f mm, so a run that has landed by then is %.1f mm off there, however it fell (the data or the case" % (
    1e3 * SIDE / 2, 1e3 * (data[-1, 1] - SIDE / 2)))
w("has its floor elsewhere; not resolved here). *Sideways*: how far the cube's centre has moved in x and y")
w("by the end (the data give z only).")
w()
w("| dp (m) | k | moved (mm) | fluid starts, x; y; z faces (dp) | empty layer, x; y (dp) | mean start (dp) | status "
  "| wall s | z(t) RMS (m) | during the fall (m) | fallen at %.3f s (mm) | Ca | sideways (mm) |" % T_EARLY)
w("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
rms_at, rms_k, tracks, empties, ca_at, drift, missing = {}, {}, {}, {}, {}, {}, []
for dp in DPS:
    for k in range(QUARTERS):
        d = placement_run(dp, k)
        st, wall, _ = status(d)
        if st != "done":
            w("| %s | %d | %.2f | | | | %s | | | | | | |" % (dp, k, 1e3 * shift(dp, k), st))
            missing.append("dp %s k %d" % (dp, k))
            continue
        m = measure(d)
        ca_at[(dp, k)] = m["ca"]
        w("| %s | %d | %.2f | %s | %s | %.2f | %s | %.0f | %s |" % (
            dp, k, 1e3 * shift(dp, k), m["faces"], m["empty_cell"], start_gap(d), st, wall, m["cells"]))
        rms_k[(dp, k)] = m["rms"]
        rms_at.setdefault(dp, []).append(m["rms"])
        if m["empty"]:
            empties[(dp, k)] = m["empty"]
            # uneven: a side axis whose two faces' gaps differ
            drift[(dp, k)] = (max(abs(float(m["gaps"][i]) - float(m["gaps"][i + 1])) for i in (0, 2)) > 0.1,
                              m["sideways"])
        tracks[(dp, k)] = m["track"]
w()

# Whether a run repeats itself: the same command twice (OpenMP's reductions
# may sum in another order); the spread above means nothing if this is not small.
d_rep = placement_run(REPEAT_DP, 0, "qiu_sinking_dp%s_q0_repeat" % REPEAT_DP)
if status(d_rep)[0] == "done" and (REPEAT_DP, 0) in tracks:
    t1, z1 = tracks[(REPEAT_DP, 0)]
    t2, z2 = body_track(d_rep, "z")
    n = min(len(t1), len(t2))
    dz = np.max(np.abs(z1[:n] - z2[:n])) if np.array_equal(t1[:n], t2[:n]) else float("nan")
    w("The k = 0 run at dp %s made a second time, the same command: its z(t) differs from the first's" % REPEAT_DP)
    w("by at most %.2g m over the run (%s), its RMS %s against %.4f m." % (
        dz, "the same output times" if dz == dz else "its output times differ", qiu_track(d_rep, DATA, "qiu_sinking"),
        rms_at[REPEAT_DP][0]))
    w()
else:
    missing.append("the repeat at dp %s" % REPEAT_DP)

full = [dp for dp in DPS if len(rms_at.get(dp, [])) == QUARTERS]
if full:
    w("Over the %d placements at each dp (mean; sample standard deviation; the range), and by how many of" % QUARTERS)
    w("the side axes (x, y) have their faces aligned:")
    w()
    w("| dp (m) | particles across | mean RMS (mm) | standard deviation (mm) | from - to (mm) | k = 0 (the case) (mm) "
      "| both aligned (mm) | one (mm) | none (mm) |")
    w("|---|---|---|---|---|---|---|---|---|")
    for dp in full:
        r = 1e3 * np.array(rms_at[dp])
        cells = []
        for n in (2, 1, 0):
            got = [1e3 * rms_k[(dp, k)] for k in range(QUARTERS) if (dp, k) in empties and aligned_axes(dp, k) == n]
            cells.append(", ".join("%.1f" % v for v in got) or "-")
        w("| %s | %.1f | %.1f | %.1f | %.1f - %.1f | %.1f | %s |" % (
            dp, SIDE / float(dp), r.mean(), r.std(ddof=1), r.min(), r.max(), r[0], " | ".join(cells)))
    w()
    # At each dp, the runs with an aligned face pair against the others (the
    # grouping means something where the side is a whole number of dp).
    contrasts = []
    for dp in full:
        keys = [(dp, k) for k in range(QUARTERS) if (dp, k) in empties]
        none = [key for key in keys if aligned_axes(*key) == 0]
        some = [key for key in keys if aligned_axes(*key) > 0]
        if none and some:
            r_none = [1e3 * rms_k[(dp, k)] for _, k in none]
            r_some = [1e3 * rms_k[(dp, k)] for _, k in some]
            contrasts.append((dp, r_none, r_some, min(r_some) > max(r_none)))
            w("At dp %s the runs with no side axis aligned (1 dp empty along each) give %s mm, Ca %.2f on average;" % (
                dp, span_of(r_none), np.mean([ca_at[key] for key in none])))
            w("with one or both aligned, %s mm, Ca %.2f (the experiment's %.2f)." % (
                span_of(r_some), np.mean([ca_at[key] for key in some]), exp_ca))
    if contrasts:
        if all(c[3] for c in contrasts):
            w("At each of these dp every run with an aligned face pair lies above every other: whether a pair is")
            w("aligned sets the RMS more than where the empty dp lies.")
        uneven = [1e3 * v for key, (u, v) in drift.items() if u and key[0] in full]
        even = [1e3 * v for key, (u, v) in drift.items() if not u and key[0] in full]
        if uneven and even:
            w("Sideways, the runs whose gaps differ between opposite faces (on x or y) drift %s mm by the end," % (
                span_of(uneven)))
            w("the others %s mm." % span_of(even))
        w("The empty layer is 1 dp thick, so it vanishes with dp and the two kinds of placement have to meet as")
        w("dp falls; until they do neither is the converged answer, and the target is read on every placement.")
        w()
    means = [np.mean(rms_at[dp]) for dp in full]
    spreads = [np.ptp(rms_at[dp]) for dp in full]
    if len(full) >= 2:
        steps = [abs(b - a) for a, b in zip(means, means[1:])]
        w("From one dp to the next the mean changes by %s mm; at one dp the placements span %s mm." % (
            ", ".join("%.1f" % (1e3 * s) for s in steps), ", ".join("%.1f" % (1e3 * s) for s in spreads)))
        falling = all(b < a for a, b in zip(means, means[1:]))
        w("The mean %s with dp%s." % ("falls" if falling else "does not fall steadily",
                                     "" if falling else " (%s)" % ", ".join("%.1f mm at %s" % (1e3 * m, dp)
                                                                           for dp, m in zip(full, means))))
        w()
    finest = full[-1]
    doc.target("Qiu sinking z(t) over %d placements (dp %s, the finest with all)" % (QUARTERS, finest),
               "RMS <= %g mm at every placement" % (1e3 * TARGET),
               "; ".join("dp %s: mean %.1f mm, %.1f - %.1f" % (dp, 1e3 * np.mean(rms_at[dp]), 1e3 * min(rms_at[dp]),
                                                             1e3 * max(rms_at[dp])) for dp in full),
               "met" if max(rms_at[finest]) <= TARGET else "NOT met")

# The two kinds of placement at finer dp: does the gap between them close?
pair_rms, pair_ca, pair_tracks = {}, {}, {}
if PAIR_DPS or EARLY_DPS:
    w("### Aligned against 1 dp empty at finer dp")
    w()
    w("Whether the two kinds of placement meet as dp falls, at dp where the quarter sweep is too dear: the")
    w("cube moved the least that puts its x and y faces half-way between the fluid's planes (*aligned*: no")
    w("fluid missing), and that place moved dp / 2 on x and y (*empty*: 1 dp missing along each axis, even")
    w("gaps, so no sideways push). At dp %s the side is %s dp." % (
        ", ".join(PAIR_DPS + EARLY_DPS), ", ".join("%.4f" % (SIDE / float(dp)) for dp in PAIR_DPS + EARLY_DPS)))
    w("Columns as in the first table; *threads*: the OpenMP threads of the run (two 1-thread runs side by")
    w("side take about the wall time of one 2-thread run each).")
    w()
pair_table(PAIR_DPS)
if EARLY_DPS:
    w("At dp %s the same two placements only to t = %g s: how the fall starts (the data's third point is at" % (
        ", ".join(EARLY_DPS), EARLY_END))
    w("%.3f s), which is where the two kinds part (the RMS needs the whole run)." % T_EARLY)
    w()
    pair_table(EARLY_DPS, EARLY_END)
# Ca of the two kinds by dp: the quarter sweep's runs with both axes aligned
# and with none (means), then the pairs.
ca_rows = [(dp, np.mean([ca_at[key] for key in both]), np.mean([ca_at[key] for key in none]))
           for dp, (both, none) in ((dp, two_kinds(dp)) for dp in full) if both and none]
ca_rows += [(dp, pair_ca[(dp, "aligned")], pair_ca[(dp, "empty")]) for dp in PAIR_DPS + EARLY_DPS
            if (dp, "aligned") in pair_ca and (dp, "empty") in pair_ca]
if ca_rows:
    w("The added-mass coefficient the fall to %.3f s implies, aligned against empty, by dp (the experiment's %.2f): %s." % (
        T_EARLY, exp_ca, "; ".join("dp %s: %.2f against %.2f" % r for r in ca_rows)))
    w()
fits = None
if len(ca_rows) >= 2:
    # The empty layer is 1 dp thick, so the two kinds should part by an amount
    # of order dp: a line in dp through each kind's Ca, and where it meets dp = 0.
    h = np.array([float(r[0]) for r in ca_rows])
    fits = [np.polyfit(h, [r[i] for r in ca_rows], 1) for i in (1, 2)]
    w("A line in dp through each kind's Ca (%d dp: a guide, not a convergence proof) meets dp = 0 at %.2f aligned" % (
        len(ca_rows), fits[0][1]))
    w("and %.2f empty (slopes %+.0f and %+.0f per m); the two kinds differ by %s from the coarsest dp to the finest." % (
        fits[1][1], fits[0][0], fits[1][0], " -> ".join("%.2f" % (r[2] - r[1]) for r in ca_rows)))
    if len(ca_rows) >= 3:
        # The finest point against the line through the others: does it hold?
        pre = [np.polyval(np.polyfit(h[:-1], [r[i] for r in ca_rows[:-1]], 1), h[-1]) for i in (1, 2)]
        w("Through the coarser dp alone the lines predict %.2f and %.2f at dp %s; the runs give %.2f and %.2f." % (
            pre[0], pre[1], ca_rows[-1][0], ca_rows[-1][1], ca_rows[-1][2]))
    w()
if PAIR_DPS:
    # The same contrast from the quarter sweep, where a dp has both kinds.
    rms_kinds = [(dp, np.mean([rms_k[key] for key in both]), np.mean([rms_k[key] for key in none]))
                 for dp, (both, none) in ((dp, two_kinds(dp)) for dp in full) if both and none]
    gaps_by_dp = [(dp, a - e) for dp, a, e in rms_kinds]
    gaps_by_dp += [(dp, pair_rms[(dp, "aligned")] - pair_rms[(dp, "empty")]) for dp in PAIR_DPS
                   if (dp, "aligned") in pair_rms and (dp, "empty") in pair_rms]
    if gaps_by_dp:
        w("Aligned less empty, the RMS (mm; from the quarter sweep where a dp has both kinds, means): %s." % (
            ", ".join("%+.1f at dp %s" % (1e3 * v, dp) for dp, v in gaps_by_dp)))
        w()
    done_pairs = [dp for dp in PAIR_DPS if (dp, "aligned") in pair_rms and (dp, "empty") in pair_rms]
    if done_pairs:
        fine = done_pairs[-1]
        pr = [pair_rms[(fine, kind)] for kind in ("aligned", "empty")]
        if pr[1] <= TARGET < pr[0]:
            alike = [dp for dp, a, e in rms_kinds if e <= TARGET < a]
            w("At dp %s%s, the run within the target is the one" % (
                fine, ", as at %s (the quarter sweep)" % ", ".join(alike) if alike else ""))
            w("with a dp of fluid missing round the cube; the start that keeps the fluid's volume is %.1f mm off." % (
                1e3 * pr[0]))
            # Why, from the early fall, where the lines through Ca say so.
            if fits is not None and fits[0][0] < 0 < fits[1][0] and max(fits[0][1], fits[1][1]) < exp_ca:
                w("The early fall says why: the missing layer slows the start (a larger Ca) by an amount that shrinks")
                w("with dp, while the aligned runs' Ca rises with finer dp; the lines meet near Ca %.2f, below the" % (
                    0.5 * (fits[0][1] + fits[1][1])))
                w("experiment's %.2f, so the converged run would start its fall faster than the experiment (the" % exp_ca)
                w("model, or the experiment as the case reads it: its density is unconfirmed), and the empty runs")
                w("agree by an error of order dp offsetting that difference. A finer dp is then not expected to")
                w("bring the start that keeps the fluid's volume within the target.")
            w()
        doc.target("Qiu sinking z(t), aligned and 1 dp empty placements (dp %s)" % fine,
                   "RMS <= %g mm at both" % (1e3 * TARGET),
                   "; ".join("dp %s: aligned %.1f mm, empty %.1f mm" % (
                       dp, 1e3 * pair_rms[(dp, "aligned")], 1e3 * pair_rms[(dp, "empty")]) for dp in done_pairs),
                   "met" if max(pr) <= TARGET else "NOT met")

if rms_at:
    fig, (ax, gx, bx) = subplots(1, 3, figsize=(15, 4))
    for i, dp in enumerate(DPS):
        r = rms_at.get(dp, [])
        ax.plot([float(dp) * 1e3] * len(r), 1e3 * np.array(r), "o", color="C%d" % i, alpha=0.6,
                label="dp %s: %d placements" % (dp, len(r)))
    ax.plot([float(dp) * 1e3 for dp in full], [1e3 * np.mean(rms_at[dp]) for dp in full], "k-", label="mean")
    for kind, mk in (("aligned", "s"), ("empty", "D")):
        pts = [(float(dp) * 1e3, 1e3 * pair_rms[(dp, kind)]) for dp in PAIR_DPS if (dp, kind) in pair_rms]
        if pts:
            ax.plot(*zip(*pts), mk, mfc="none", color="k", label="finer dp, %s" % kind)
    ax.axhline(1e3 * TARGET, color="r", ls="--", lw=1, label="target")
    label_axes(ax, "dp (mm)", "z(t) RMS (mm)", "Qiu sinking cube: RMS by placement")
    for i, dp in enumerate(DPS):
        pts = [(sum(empties[(dp, k)]), rms_k[(dp, k)]) for k in range(QUARTERS) if (dp, k) in empties]
        if pts:
            gx.plot([g for g, _ in pts], [1e3 * r for _, r in pts], "o", color="C%d" % i, alpha=0.7,
                    label="dp %s" % dp)
    for kind, mk, e in (("aligned", "s", 0.0), ("empty", "D", 2.0)):
        pts = [1e3 * pair_rms[(dp, kind)] for dp in PAIR_DPS if (dp, kind) in pair_rms]
        if pts:
            gx.plot([e] * len(pts), pts, mk, mfc="none", color="k", label="finer dp, %s" % kind)
    gx.axhline(1e3 * TARGET, color="r", ls="--", lw=1, label="target")
    label_axes(gx, "empty layer, x + y (dp)", "z(t) RMS (mm)", "RMS against the fluid missing round the cube")
    bx.plot(data[:, 0], data[:, 1], "ko", label="Qiu et al. 2017")
    fine = full[-1] if full else DPS[0]
    for k in range(QUARTERS):
        if (fine, k) in tracks:
            bx.plot(*tracks[(fine, k)], lw=1, label="dp %s, moved %.2f mm" % (fine, 1e3 * shift(fine, k)))
    for (dp, kind), tz in pair_tracks.items():
        bx.plot(*tz, "--", lw=1, label="dp %.4g, %s" % (float(dp), kind))
    label_axes(bx, "t (s)", "z of the cube's centre (m)", "z(t) at dp %s by placement, and finer dp" % fine)
    doc.figure(fig, IMG, "placement_qiu_sinking.png", "the Qiu sinking cube by placement")

if missing:
    w("Not done yet: %s (the commands below; REUSE=1 runs what is missing)." % ", ".join(missing))
    w()
doc.write(FRAG)
