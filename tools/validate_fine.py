#!/usr/bin/env python3
"""make validate, fine section: canelas1 with the settings that converged
best on the stage choices page, carried to a finer dp than that page runs,
with the film's force under the cube recorded. Writes
docs/validation/fine.md and its plots in docs/img/.

  validate_fine.py SPHDEM OUT_DIR DATA_DIR FRAGMENT IMG_DIR

FINE_DPS (default "0.04 0.03 0.02 0.015"): the resolutions; at 0.02 m a run
is about 40 minutes on 2 cores, at 0.015 m about 2 hours (both checkpointed
every 600 s: REUSE=1 goes on from the checkpoint). FORCE_DPS (default
"0.04 0.03", minutes a run): the same settings with the fluid's load on the cube
probed (probe.body_force) every millisecond, for what holds the cube back.
Over walls by summation (boundary.dry_walls): DRY_DPS and DRY_POTENTIAL_DPS
(default "0.04 0.03 0.02") the two couplings, FINE_POTENTIAL_DPS ("0.04
0.03"; 0.02 not run yet) the contact potential over DBC walls beside them, DRY_FLOOR_DPS ("0.03") and
DRY_POTENTIAL_FLOOR_DPS ("": not run yet) with sph.density_floor,
DRY_VISC_DPS ("0.04") with the walls' viscosity, DRY_FORCE_DPS ("0.04") the
cube's torque with and without the film; SPREAD_DPS ("0.04 0.03 0.02": DBC walls)
and SPREAD_DRY_DPS ("0.04": walls by summation) the same runs with
out.probes at other cadences, SPREAD_EVERY ("0.04:0.0013,0.0017
0.03:0.0013 0.02:0.0013,0.0017", dp:seconds): the steps land elsewhere, the physics the same.
REUSE as in
tools/runs.py; finished runs are archived in docs/runs/fine/ (summary,
bodies.csv, probes.csv, log), so REUSE=only regenerates the page from a
fresh checkout.
"""
import json
import os
import re
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from convergence import line_reaches, power_limit  # noqa: E402
from fragment import Fragment, label_axes, subplots  # noqa: E402
from runs import page_case  # noqa: E402
from runs import CANELAS_LAG_D, CANELAS_RMS_TARGET, OPEN_STREAM, REMOVAL_REASONS, SIDE_MARGIN, Runs, body_track, canelas1_creep, \
    canelas1_track, CANELAS_GATE, checkpoint_state, guard_reports, in_walls, lifted, open_stream, status, summary, \
    tipped  # noqa: E402

SD, OUT, DATA, FRAG, IMG = sys.argv[1:6]
DPS = os.environ.get("FINE_DPS", "0.04 0.03 0.02 0.015").split()
FORCE_DPS = os.environ.get("FORCE_DPS", "0.04 0.03").split()
DRY_DPS = os.environ.get("DRY_DPS", "0.04 0.03 0.02").split()
DRY_POTENTIAL_DPS = os.environ.get("DRY_POTENTIAL_DPS", "0.04 0.03 0.02").split()
DRY_FLOOR_DPS = os.environ.get("DRY_FLOOR_DPS", "0.03").split()
DRY_POTENTIAL_FLOOR_DPS = os.environ.get("DRY_POTENTIAL_FLOOR_DPS", "").split()
DRY_VISC_DPS = os.environ.get("DRY_VISC_DPS", "0.04").split()
POTENTIAL_DPS = os.environ.get("FINE_POTENTIAL_DPS", "0.04 0.03").split()
SPREAD_DPS = os.environ.get("SPREAD_DPS", "0.04 0.03 0.02").split()
SPREAD_DRY_DPS = os.environ.get("SPREAD_DRY_DPS", "0.04").split()
SPREAD_EVERY = dict((dp, every.split(",")) for dp, every in (  # dp -> out.probes cadences (s)
    item.split(":") for item in os.environ.get("SPREAD_EVERY", "0.04:0.0013,0.0017 0.03:0.0013 0.02:0.0013,0.0017").split()))
DRY_FORCE_DPS = os.environ.get("DRY_FORCE_DPS", "0.04").split()
ARCHIVE = os.path.join("docs", "runs", "fine")
CHECKPOINTED = 0.02  # m: runs at this dp or finer are checkpointed (an hour or more each)
doc = Fragment()
w = doc.w
runs = Runs(SD, OUT, doc, archive=ARCHIVE)

# The stage choices page's row "the clamp, alpha 0.02, fsi.seepage, rim at h,
# no wall viscosity" with DBC body particles (its --set list, in its order),
# the film named so that its force is written to probes.csv.
SETS = ["pipeline.rates[2].clamp=true", "pipeline.rates[3].alpha=0.02",
        'pipeline.rates[5]={"stage":"fsi.seepage","name":"film"}', "pipeline.rates[3].visc_boundary=0",
        "pipeline.rates[1]=null", "time.end=1.6"]
# The same over walls by summation: the tank's density by boundary.dry_walls
# instead of DBC's continuity (the stand-off off a dry floor gone), and
# boundary.no_penetration after each step for the spray that passes a wall
# all the same. Runs at dp <= DRY_CHECKPOINTED are checkpointed.
SETS_DRY = SETS[:4] + ['pipeline.rates[1]="boundary.dry_walls"', "time.end=1.6",
                       "pipeline.after_step[1]=boundary.no_penetration"]
DRY_CHECKPOINTED = 0.03
# sph.density_floor after the other after-step stages: over walls by
# summation fluid densities run down to 0 (the guard removes them).
DENSITY_FLOOR = "pipeline.after_step[2]=sph.density_floor"
# The artificial viscosity between the fluid and the walls and the cube back
# on (the case's; the settings above turn it off): over walls the stream now
# touches, the one drag the floor puts on the front.
WALL_VISCOSITY = "pipeline.rates[3].visc_boundary=1"
# The force runs: the fluid's load on the cube along x and z probed beside the
# film, the probes and out.probes every FORCE_EVERY (the clock lands on each,
# a few steps apart), the rest of the case's outputs as they are.
FORCE_EVERY = 0.001  # s


def force_output(torque=False):
    """The force runs' pipeline.output: the fluid's load on the cube along x
    and z (and, with torque, its torque about y: what turns the cube over
    the floor) probed every FORCE_EVERY, the case's other outputs kept."""
    probes = [("fx", "x", False), ("fz", "z", False)] + ([("ty", "y", True)] if torque else [])
    return ('pipeline.output=[{"stage":"probe.position","name":"front_x","axis":"x","stat":"max","every":%g},' % FORCE_EVERY
            + "".join('{"stage":"probe.body_force","name":"%s","body":"cube0","axis":"%s",%s"every":%g},' % (
                name, axis, '"torque":true,' if t else "", FORCE_EVERY) for name, axis, t in probes)
            + '{"stage":"out.probes","every":%g},{"stage":"out.bodies","every":0.01},'
              '{"stage":"out.hdf5","every":0.05}]' % FORCE_EVERY)


FORCE_OUTPUT = force_output()
FORCE_WINDOW = 0.1  # s: the balance is read over windows this long
# Its figures there (dp -> x(t) RMS, m), the runs without the film's name:
# whether these runs repeat them is the first check of this page.
CHOICES_RMS = {"0.04": 0.1066, "0.03": 0.0811, "0.02": 0.0684}

CASE = json.load(open(page_case("canelas1")))
BODY = CASE["bodies"][0]
MAT = CASE["materials"][BODY["material"]]
SIDE = BODY["size"][0]
G = -CASE["physics"]["gravity"][2]
WEIGHT = MAT["density"] * SIDE ** 3 * G  # N
BASE = SIDE * SIDE  # m^2, the cube's bottom face
RHO0 = CASE["physics"]["rho0"]
WATER = next(p for p in CASE["particles"] if p["type"] == "fluid_box")
RESERVOIR = float(np.prod(np.subtract(WATER["max"], WATER["min"])))  # m^3, the water behind the gate
MU = 0.5 * (MAT["friction"] + CASE["materials"]["floor"]["friction"])  # the cube-floor pair's (hertz_mindlin.h: the mean)
CUBE = np.loadtxt(os.path.join(DATA, "canelas-single-cube", "cube_x.csv"), delimiter=",", skiprows=1)
DATA_END = CUBE[:, 0].max()
SLIDE = (1.07, 1.51)  # s: where the experiment's cube slides at about 2 m/s (its x(t) nearly a line)
FILM = (0.8, 1.5)  # s: the film's force is averaged over this span, the cube set going to the data's end
V_EXP = float(np.polyfit(*CUBE[(CUBE[:, 0] >= SLIDE[0]) & (CUBE[:, 0] <= SLIDE[1])].T, 1)[0])


def checkpointing(dp, finest):
    """The run's extra arguments: checkpoints every 600 s at dp <= finest
    (runs long enough to be spread over several calls)."""
    return ["--checkpoint-every", "600"] if float(dp) <= finest + 1e-12 else []


def fine_run(dp):
    """canelas1 at dp with the settings: the folder it is read from."""
    return runs.run("canelas1", "canelas1_dp%s" % dp, ["dp=%s" % dp] + SETS, checkpointing(dp, CHECKPOINTED),
                    partial_ok=True)


def windows(P, B, t_from):
    """The force runs' windows of FORCE_WINDOW from t_from to 1.6 s: each
    one's ends, the bodies.csv rows nearest them and the probes.csv rows
    within it."""
    for t0 in np.arange(t_from, 1.6 - 1e-9, FORCE_WINDOW):
        t1 = t0 + FORCE_WINDOW
        yield t0, t1, [np.argmin(abs(B["t"] - t)) for t in (t0, t1)], (P["t"] > t0 + 1e-9) & (P["t"] <= t1 + 1e-9)


_brief = {}


def brief(d):
    """A run's x(t) RMS (m; and as the table writes it), lag (s), RMS with
    the lag removed, slide (m/s; and as the tables write it: "-" where the
    run does not reach the span) and largest turn (deg), read once per run
    folder."""
    if d not in _brief:
        rms, lag, rms_lag = canelas1_track(d, DATA, CANELAS_LAG_D)
        slide = slide_speed(d)
        _brief[d] = {"rms_s": rms, "rms": float(rms.split()[0]), "lag": lag, "rms_lag": rms_lag,
                     "slide": slide, "slide_s": "-" if slide is None else "%.2f" % slide,
                     "tipped": tipped(d, DATA_END)}
    return _brief[d]


def film_force(d):
    """t and the film's force (N) from a run's probes.csv."""
    P = np.genfromtxt(os.path.join(d, "probes.csv"), delimiter=",", names=True)
    return P["t"], np.nan_to_num(P["film"])


def slide_speed(d):
    """The cube's speed over SLIDE, a least-squares line through its x(t) (m/s)."""
    t, x = body_track(d, "x")
    sel = (t >= SLIDE[0]) & (t <= SLIDE[1])
    return float(np.polyfit(t[sel], x[sel], 1)[0]) if sel.sum() > 2 else None


def table(heads, rows):
    """A markdown table: its header's cells, then each row's (strings)."""
    w("| " + " | ".join(heads) + " |")
    w("|" + "---|" * len(heads))
    for r in rows:
        w("| " + " | ".join(r) + " |")
    w()


def stream_table(streams, tag):
    """The table of open_stream's figures, a row per dp (means over the snapshots)."""
    w("| dp (m) | snapshots | depth (m) | depth (dp) | lowest (mm) | lowest (dp) | speed (m/s) "
      "| Ritter's depth (m) | Ritter's speed (m/s) | depth / Ritter's | speed / Ritter's |")
    w("|" + "---|" * 11)
    for dp, r in streams.items():
        t, dep, low, u, ur, hr = r.T
        f = float(dp)
        w("| %s%s | %d (%.2f-%.2f s) | %.4f | %.1f | %.1f | %.2f | %.2f | %.4f | %.2f | %.2f | %.2f |" % (
            dp, tag(dp), len(t), t[0], t[-1], dep.mean(), dep.mean() / f, 1e3 * low.mean(), low.mean() / f,
            u.mean(), hr.mean(), ur.mean(), dep.mean() / hr.mean(), u.mean() / ur.mean()))
    w()


w("## canelas1 to a finer dp: the settings that converged best")
w()
w("Generated by tools/validate_fine.py (`SECTIONS=fine make validate`). Do not edit by hand.")
w("This page: FINE_DPS = `%s`." % " ".join(DPS))
w()
w("Of the settings the stage choices page tries on canelas1, one falls steadily with dp: DBC body")
w("particles, the paper's clamp, alpha 0.02, fsi.seepage (rim at h) and no artificial viscosity")
w("between the fluid and the walls or the cube (there: %s m at dp %s m). A line through" % (
    ", ".join("%.4f" % CHOICES_RMS[k] for k in CHOICES_RMS), ", ".join(CHOICES_RMS)))
w("those three reaches the target (%.2f m) at dp = %.4f m, but the drops shrink (%.4f, then" % (
    CANELAS_RMS_TARGET, line_reaches(list(CHOICES_RMS.items()), CANELAS_RMS_TARGET),
    CHOICES_RMS["0.04"] - CHOICES_RMS["0.03"]))
CHOICES_LIMIT = power_limit(list(CHOICES_RMS), list(CHOICES_RMS.values()))
w("%.4f m): e = e_inf + C dp^p through them tends to e_inf = %.4f m (p = %.1f), above it. Which" % (
    CHOICES_RMS["0.03"] - CHOICES_RMS["0.02"], *CHOICES_LIMIT))
w("reading the next finer dp follows is what a finer run has to say. The same")
w("settings here, `%s`, the film named (its total force to probes.csv; no other change)." % "`, `".join(SETS))
w()
w("*Film*: the force of fsi.seepage's film on the cube (N, along the floor's normal) averaged over")
w("t = %g-%g s, and as a share of the cube's weight (%.1f N): how much of the weight the water under" % (
    FILM[0], FILM[1], WEIGHT))
w("it carries (the rest is on the floor's contact and its friction). *Slide*: the cube's speed over")
w("t = %g-%g s (least-squares line; the experiment's %.2f m/s). *Lifted* and *tipped*: the cube's" % (
    SLIDE[0], SLIDE[1], V_EXP))
w("largest rise and turn over the data's span (to %.2f s)." % DATA_END)
w()
w("| dp (m) | status | simulated to (s) | particles | wall s | threads | x(t) RMS vs data (m) | choices page (m) "
  "| lag (s) | RMS, lag removed (m) | slide (m/s) | film (N) | film / weight | lifted (mm) | tipped (deg) "
  "| in walls / lost |")
w("|" + "---|" * 16)
done = {}
missing = []
partial = {}  # dp -> figures of a run stopped before its end (not read against the target)


def figures(d):
    """A run's figures for its row: the RMS and lag (over the data points its
    span reaches), the slide, the film, the lift and turn."""
    tf, ff = film_force(d)
    return dict(brief(d), d=d, film=float(ff[(tf >= FILM[0]) & (tf <= FILM[1])].mean()), lifted=lifted(d, DATA_END))


def cells(dp, v, d, lost):
    """The row's cells from the RMS on."""
    return "%s | %s | %s | %s | %s | %.1f | %.2f | %.1f | %.0f | %s" % (
        v["rms_s"], "%.4f" % CHOICES_RMS[dp] if dp in CHOICES_RMS else "-", v["lag"], v["rms_lag"],
        v["slide_s"], v["film"], v["film"] / WEIGHT,
        1e3 * v["lifted"], v["tipped"], in_walls(d, lost, archive=ARCHIVE))


for dp in DPS:
    d = fine_run(dp)
    st, wall, npart = status(d)
    s = summary(d)
    ck = checkpoint_state(d)
    if st == "done":
        done[dp] = figures(d)
        w("| %s | %s | %g | %d | %.0f | %s | %s |" % (dp, st, s.get("t_end"), npart, wall, s.get("threads", ""),
                                                   cells(dp, done[dp], d, s.get("n_lost"))))
        continue
    missing.append(dp)
    t_run = body_track(d, "x")[0][-1] if os.path.exists(os.path.join(d, "bodies.csv")) else None
    upto = "%.3f%s" % (t_run, ", checkpoint at %.3f" % ck[0] if ck else "") if t_run is not None else "-"
    head = "| %s | %s | %s | %s | %s | %s |" % (dp, st, upto, npart or "", "%.0f" % wall if wall else "",
                                                s.get("threads", ""))
    if t_run is not None and t_run > SLIDE[0]:  # into the slide: worth reading, over what it reached
        partial[dp] = figures(d)
        w("%s %s |" % (head, cells(dp, partial[dp], d, s.get("n_lost"))))
    else:
        w(head + " |" * 10)
w()
if missing:
    w("Not finished: dp %s m (a checkpointed run goes on from its checkpoint with `REUSE=1`)%s." % (
        ", ".join(missing), "; the figures of %s are over the data points it has reached, not read against the "
        "target" % ", ".join("dp %s m" % dp for dp in partial) if partial else ""))
    w()

# The question the page opens with: which reading of the choices page's
# three figures the finer runs follow (finished ones only).
CHOICES_FINEST = min(CHOICES_RMS, key=float)
finer = [dp for dp in DPS if dp in done and float(dp) < float(CHOICES_FINEST) - 1e-12]
if finer:
    line = np.polyfit([float(k) for k in CHOICES_RMS], list(CHOICES_RMS.values()), 1)
    e_inf, p = CHOICES_LIMIT
    c = (CHOICES_RMS[CHOICES_FINEST] - e_inf) / float(CHOICES_FINEST) ** p  # e = e_inf + c dp^p through the three
    w("Finer than the choices page: %s." % "; ".join(
        "at dp %s m the line through its three figures gives %.4f m, the power law %.4f m, the run %.4f m" % (
            dp, np.polyval(line, float(dp)), e_inf + c * float(dp) ** p, done[dp]["rms"]) for dp in finer))
    w()

same = [dp for dp in done if dp in CHOICES_RMS and abs(done[dp]["rms"] - CHOICES_RMS[dp]) < 5e-5]
differ = [dp for dp in done if dp in CHOICES_RMS and dp not in same]
if same or differ:
    w("Against the choices page's runs of the same settings: the same RMS to its 4 decimals at dp %s m%s." % (
        ", ".join(same) or "none",
        "; different at dp %s m (%s)" % (", ".join(differ), ", ".join(
            "%.4f against %.4f" % (done[dp]["rms"], CHOICES_RMS[dp]) for dp in differ)) if differ else ""))
    w()

# Every run read so far, finished or not (in FINE_DPS order), for the film, the
# data's first points and the plot; the target and the fits read finished ones only.
shown = {dp: done.get(dp, partial.get(dp)) for dp in DPS if dp in done or dp in partial}


def tag(dp):
    return " (not finished)" if dp in partial else ""


# The film's share against what the water beside the cube could carry: a
# film at the hydrostatic pressure of a depth D under the whole base carries
# rho0 g D BASE, so the share says the depth it stands for.
if shown:
    w("The film's mean force is the hydrostatic pressure over the whole base of a depth of water of %s" % ", ".join(
        "%.0f mm at dp %s m%s" % (1e3 * v["film"] / (RHO0 * G * BASE), dp, tag(dp)) for dp, v in shown.items()))
    w("(the film takes its pressure from the water at its rim: a depth like the water's beside the")
    w("cube). The cube would float with %.0f mm of water under it (its weight over rho0 g" % (
        1e3 * WEIGHT / (RHO0 * G * BASE)))
    w("times its base), so the floor carries the rest, and its friction (mu = %.2f, the mean of the cube's" % (
        MU))
    w("and the floor's) acts on %s of the weight." % ", ".join(
        "%.0f %%" % (100 * (1 - min(1.0, v["film"] / WEIGHT))) for v in shown.values()))
    w()

# The stream that meets the cube, where the cube does not back it up: how
# deep it is in particles, and how far off the floor its lowest ones ride
# (a DBC floor that starts dry holds the water off: the choices page's cushion).
streams = {dp: open_stream(v["d"], SLIDE, archive=ARCHIVE) for dp, v in shown.items()}
streams = {dp: np.array(r) for dp, r in streams.items() if r}
STANDOFF_SHARE = 0.1  # the stand-off's share of the depth the sentence below asks for
if streams:
    w("*The stream that meets the cube* (%g-%g m upstream of the cube's upstream face, past the water it" % OPEN_STREAM)
    w("backs up, across the channel less %g m at each side wall; means over the snapshots within t = %g-%g s)." % (
        SIDE_MARGIN, SLIDE[0], SLIDE[1]))
    w("*Depth*: the water's volume over the window's area (a stand-off counts as no water); *lowest*: the")
    w("height of its lowest particle's centre above the floor; Ritter's ideal stream (H = 0.4 m, a dry")
    w("frictionless bed) at the window's middle:")
    w()
    stream_table(streams, tag)
    lows = [r[:, 2].mean() / float(dp) for dp, r in streams.items()]
    deps = [r[:, 1].mean() for r in streams.values()]
    layers = [r[:, 1].mean() / float(dp) for dp, r in streams.items()]
    fine_dp = STANDOFF_SHARE * np.mean(deps) / np.mean(lows)
    w("At every dp the water's lowest particles ride %.1f-%.1f dp above the floor, and the stream is" % (
        min(lows), max(lows)))
    w("%.1f-%.1f dp deep: a sheet of a few particles, held off the floor by a stand-off of the order" % (
        min(layers), max(layers)))
    w("of its own depth, meets the cube and fills the film's rim. The stand-off goes as dp: for it to")
    w("be %.0f %% of the stream's depth (%.3f m) dp would be %.1f mm, some %.0f million particles in" % (
        100 * STANDOFF_SHARE, np.mean(deps), 1e3 * fine_dp, RESERVOIR / fine_dp ** 3 / 1e6))
    w("the reservoir alone.")
    w()

# The data's first points (the data section): the cube has moved some 33 mm
# before any front can reach it. The RMS over the points from then on, the
# run as the case places it and moved on by that creep (were the track's
# start off, not its first points): how much of a run's figure that
# ambiguity of the data can hold.
if shown:
    creep = canelas1_creep(DATA)
    w("*The data's first points* (see the data section: by t = %.2f s, when Ritter's ideal front first" % (
        creep["t_ritter"]))
    w("reaches the cube's face, the data's cube has moved %.1f mm). RMS over the data points from then on" % (
        1e3 * creep["moved"]))
    w("only, with the run as the case places the cube, and with the run moved on by those %.1f mm (as" % (
        1e3 * creep["moved"]))
    w("if the cube had stood that much further on); a diagnostic of the data, not the target's figure:")
    w()
    w("| dp (m) | RMS, all points (m) | from t = %.2f s (m) | from then, the run %.1f mm on (m) |" % (
        creep["t_ritter"], 1e3 * creep["moved"]))
    w("|---|---|---|---|")
    for dp, v in shown.items():
        w("| %s%s | %s | %s | %s |" % (dp, tag(dp), v["rms_s"], canelas1_track(v["d"], DATA, since=creep["t_ritter"]),
                                      canelas1_track(v["d"], DATA, shift=CANELAS_GATE - creep["moved"],
                                                     since=creep["t_ritter"])))
    w()

fin = [dp for dp in DPS if dp in done and float(dp) <= 0.02 + 1e-12]
best = min(fin, key=lambda dp: done[dp]["rms"]) if fin else None
if best:
    ok = done[best]["rms"] <= CANELAS_RMS_TARGET
    w("At dp <= 0.02 m the RMS is %s: %s the target of %.2f m with these settings (DBC body particles;" % (
        ", ".join("%.4f m at dp %s" % (done[dp]["rms"], dp) for dp in fin), "within" if ok else "above",
        CANELAS_RMS_TARGET))
    w("the case's own settings and the other couplings: the coupling and choices pages).")
    w()
    doc.target("canelas1 x(t) RMS, DBC body particles, the choices page's best settings, dp <= 0.02 m",
               "<= %.2f m" % CANELAS_RMS_TARGET, "%.4f m at dp %s m" % (done[best]["rms"], best),
               "met" if ok else "NOT met")
else:
    doc.target("canelas1 x(t) RMS, DBC body particles, the choices page's best settings, dp <= 0.02 m",
               "<= %.2f m" % CANELAS_RMS_TARGET, "; ".join(
                   "%s at dp %s m over the points it reached" % (partial[dp]["rms_s"], dp) for dp in partial) or "-",
               "not finished" if any(float(dp) <= 0.02 + 1e-12 for dp in missing) else "not run")

pts = sorted(((float(dp), v["rms"]) for dp, v in done.items()), reverse=True)
if len(pts) >= 3:
    at = line_reaches(pts, CANELAS_RMS_TARGET)
    w("A straight line through the %d resolutions (least squares) %s." % (
        len(pts), "reaches %.2f m at dp = %.4f m" % (CANELAS_RMS_TARGET, at) if at is not None
        else "does not reach %.2f m at any dp > 0" % CANELAS_RMS_TARGET))
    fit = power_limit(*zip(*pts[-3:]))
    if fit:
        w("Through the three finest, e = e_inf + C dp^p gives p = %.2f and e_inf = %.4f m: the RMS this" % (
            fit[1], fit[0]))
        w("run's model would tend to as dp goes to 0, %s the target (three points: a guide)." % (
            "within" if fit[0] <= CANELAS_RMS_TARGET else "above"))
    else:
        w("The three finest do not fall by less each time, so no e_inf + C dp^p goes through them.")
    w()

# What holds the cube back: the fluid's load against the cube's own momentum.
# Over a window the body's momentum changes by the fluid's impulse, its
# weight's and the contacts' (floor and walls, DEM's): the contacts' is the
# rest, M dV - F dt - M g dt, read with V from bodies.csv at the window's
# ends and F the mean of the probed load (every millisecond) within it.
force_rows, force_runs = {}, {}  # dp -> the windows' balance, the run's folder
for dp in FORCE_DPS:
    d = runs.run("canelas1", "canelas1_forces_dp%s" % dp, ["dp=%s" % dp] + SETS + [FORCE_OUTPUT])
    if status(d)[0] != "done":
        w("The force run at dp %s m: %s." % (dp, status(d)[0]))
        w()
        continue
    P = np.genfromtxt(os.path.join(d, "probes.csv"), delimiter=",", names=True)
    B = np.genfromtxt(os.path.join(d, "bodies.csv"), delimiter=",", names=True)
    M = summary(d)["bodies"][0]["mass"]
    rows = []
    for t0, t1, tb, sel in windows(P, B, 0.7):
        dv = [B["v" + a][tb[1]] - B["v" + a][tb[0]] for a in "xz"]
        fx, fz, film = P["fx"][sel].mean(), P["fz"][sel].mean(), np.nan_to_num(P["film"][sel]).mean()
        max_, maz = (M * v / FORCE_WINDOW for v in dv)  # the cube's momentum change, N
        cx, cz = max_ - fx, maz - fz + M * G
        rows.append((t0, t1, max_, fx, cx, fz, film, cz, np.interp(t0, B["t"], B["vx"]),
                     B["z"][tb[0]:tb[1] + 1].max() - B["z"][0]))
    force_rows[dp] = rows
    force_runs[dp] = d
if force_rows:
    w("*What holds the cube back* (`%s` beside the settings: the fluid's load on the cube," % FORCE_OUTPUT)
    w("probe.body_force, every %g s). Over each %.1f s window: the cube's momentum change M dV/dt," % (
        FORCE_EVERY, FORCE_WINDOW))
    w("the fluid's mean force on it (all couplings' share, the film's within F_z), and the contacts' (floor")
    w("and walls): M dV/dt - F - M g. *Friction ratio*: the contacts' x over their z, the floor's mu while")
    w("the cube slides flat on it (%.2f); off that, the cube rests on an edge or is tumbling (*risen*: its" % (
        MU))
    w("centre's highest rise above its start in the window). Weight %.1f N." % WEIGHT)
    w()
    for dp, rows in force_rows.items():
        w("dp %s m:" % dp)
        w()
        table(["t (s)", "cube's vx at the start (m/s)", "M dVx/dt (N)", "fluid F_x (N)", "contacts x (N)",
               "fluid F_z (N)", "of it the film (N)", "contacts z (N)", "friction ratio", "risen (mm)"],
              [["%.1f-%.1f" % (t0, t1), "%.2f" % vx] + ["%.1f" % f for f in (max_, fx, cx, fz, film, cz)]
               + ["%.2f" % (-cx / cz) if cz > 0.05 * WEIGHT else "-", "%.0f" % (1e3 * rise)]
               for t0, t1, max_, fx, cx, fz, film, cz, vx, rise in rows])
        late = [r for r in rows if r[0] >= 0.9 - 1e-9]
        if late:
            w("From t = 0.9 s on (means over the windows) the fluid pushes the cube on with %.1f N and the" % (
                np.mean([r[3] for r in late])))
            w("contacts hold it back with %.1f N; upwards the contacts push with %.1f N and the fluid with" % (
                -np.mean([r[4] for r in late]), np.mean([r[7] for r in late])))
            w("%.1f N (the film %.1f N of it), against the weight's %.1f N (the rest is the cube's own rise and" % (
                np.mean([r[5] for r in late]), np.mean([r[6] for r in late]), WEIGHT))
            w("fall as it rocks or tumbles).")
            w()

# Over walls by summation: the same settings with the tank's particles
# boundary.dry_walls' (no stand-off) and boundary.no_penetration, with the
# cube's DBC particles and with the contact potential (DRY_COUPLINGS).
WALL_STAGES = ("boundary.dry_walls", "boundary.no_penetration")
PUT_BACK = re.compile(r"t = ([0-9.]+) s: (\d+) fluid particles put back")
POTENTIAL = ["pipeline.rates[4]=fsi.contact_potential"]
DRY_COUPLINGS = {"dbc": ("fsi.boundary_particles (DBC)", [], DRY_DPS, "canelas1_dry_dp%s"),
                 "potential": ("fsi.contact_potential", POTENTIAL, DRY_POTENTIAL_DPS, "canelas1_dry_potential_dp%s"),
                 "dbc_floor": ("fsi.boundary_particles (DBC), sph.density_floor", [DENSITY_FLOOR], DRY_FLOOR_DPS,
                               "canelas1_dry_floor_dp%s"),
                 "potential_floor": ("fsi.contact_potential, sph.density_floor", POTENTIAL + [DENSITY_FLOOR],
                                     DRY_POTENTIAL_FLOOR_DPS, "canelas1_dry_potential_floor_dp%s"),
                 "dbc_visc": ("fsi.boundary_particles (DBC), the walls' viscosity", [WALL_VISCOSITY], DRY_VISC_DPS,
                              "canelas1_dry_visc_dp%s")}
# the variants of a coupling, drawn on its panel: key suffix -> line style,
# legend, what the variant adds
DRY_VARIANTS = {"": ("-", "walls by summation", None),
                "_floor": ("--", "walls by summation, density floor", "sph.density_floor"),
                "_visc": ("-.", "walls by summation, the walls' viscosity", "the walls' viscosity")}
dry, dry_dirs = {}, {}  # (coupling, dp) -> figures, run folder
# The contact potential over the DBC tank with exactly the settings of this
# page's first table: the comparator of its rows over walls by summation.
dbc_walls = {"dbc": done, "potential": {}}  # coupling -> dp -> figures over DBC walls
for dp in POTENTIAL_DPS:
    extra = checkpointing(dp, CHECKPOINTED)
    # the potential in fsi.boundary_particles' place before SETS drop mDBC
    # (rates[1]) and the stages after it move up one
    d = runs.run("canelas1", "canelas1_potential_dp%s" % dp, ["dp=%s" % dp] + SETS[:4] + POTENTIAL + SETS[4:],
                 extra, partial_ok=True)
    if status(d)[0] == "done":
        dbc_walls["potential"][dp] = figures(d)
for key, (label, more, dps, name) in DRY_COUPLINGS.items():
    for dp in dps:
        extra = checkpointing(dp, DRY_CHECKPOINTED)
        d = runs.run("canelas1", name % dp, ["dp=%s" % dp] + SETS_DRY + more, extra, partial_ok=True)
        dry_dirs[key, dp] = d
        if status(d)[0] != "done":
            continue
        v = dry[key, dp] = figures(d)
        back = [int(n) for _, n in PUT_BACK.findall(open(os.path.join(d, "log.txt")).read())]
        # the stage counts from 0 again after a restart: the sum of each leg's last count
        v["put_back"] = sum(n for n, after in zip(back, back[1:] + [0]) if after < n)
        v["summary"] = summary(d)
        v["removals"] = guard_reports(d)
if dry_dirs:
    w("### Over walls by summation")
    w()
    w("The stand-off above has one cause: a DBC wall particle's density follows continuity, so it keeps")
    w("the excess over the fluid's kernel sum it started with; one that starts dry reaches rho0 + its")
    w("whole kernel sum, some rho0/2 above the water's, when a flow covers it, and the flow rides where")
    w("that sum is small. boundary.dry_walls sets each wall particle's density before every evaluation")
    w("from the fluid's kernel sum against the sum of a fluid covering it at rest (the fluid there at the")
    w("start and, where there is none, the fluid's lattice continued), so a covered wall that started dry")
    w("is at rho0 as one that started under water; fluid nearer than dp/2 counts in full, as under DBC, and")
    w("in part out to dp (plugins/boundary/dry_walls.c).")
    w("A lone splash particle can still pass a wall that does not push from afar: boundary.no_penetration")
    w("mirrors any fluid particle found behind a fixed wall's surface back in front of it, its velocity")
    w("into the wall removed (*put back*: particle-steps over the run to its log's last report, one at most")
    w("every 0.1 s, and per step; a wall")
    w("by summation pushes only on fluid within dp of its particles, so water that reaches the surface at")
    w("speed, spray or the stream's lowest particles, can cross it within a step). The settings above")
    w("with `%s`; for the contact potential `%s` as well." % (
        "`, `".join(SETS_DRY[4:]), "`, `".join(DRY_COUPLINGS["potential"][1])))
    w("*Over DBC walls*: the same settings and coupling over the DBC tank (DBC body particles: this page's")
    w("first table; the contact potential: `%s` with its settings, runs canelas1_potential_dp*)." % (
        "`, `".join(POTENTIAL)))
    w("*sph.density_floor* (`%s`, the rows so named): after each step every fluid density below rho0" % (
        DENSITY_FLOOR))
    w("is raised to it (under the clamp a density run down carries no pressure and nothing pulls it back).")
    w("*The walls' viscosity* (`%s`): the artificial viscosity between the fluid and the walls and the" % (
        WALL_VISCOSITY))
    w("cube as the case has it (the settings above turn it off): over walls the stream touches, the drag")
    w("the floor puts on the front's tip.")
    w()
    w("| coupling | dp (m) | status | particles | the two stages' share of the wall time | x(t) RMS vs data (m) "
      "| over DBC walls (m) | lag (s) | RMS, lag removed (m) | slide (m/s) | film (N) | film / weight "
      "| lifted (mm) | tipped (deg) | put back | in walls / lost |")
    w("|" + "---|" * 16)
    for (key, dp), d in dry_dirs.items():
        label = DRY_COUPLINGS[key][0]
        if (key, dp) not in dry:
            w("| %s | %s | %s |%s" % (label, dp, status(d)[0], " |" * 13))
            continue
        v = dry[key, dp]
        sm = v["summary"]
        share = sum(st["wall_s"] for st in sm.get("stages", []) if st["stage"] in WALL_STAGES) / sm["wall_s"]
        over_dbc = dbc_walls[key][dp]["rms"] if dp in dbc_walls.get(key, {}) else None
        w("| %s | %s | done | %d | %.0f %% | %s | %s | %s | %s | %s | %.1f | %.2f | %.1f | %.0f | %d (%.1f a step) "
          "| %s |" % (label, dp, status(d)[2], 100 * share, v["rms_s"], "-" if over_dbc is None else "%.4f" % over_dbc,
                      v["lag"], v["rms_lag"], v["slide_s"], v["film"],
                      v["film"] / WEIGHT, 1e3 * v["lifted"], v["tipped"], v["put_back"],
                      v["put_back"] / max(1, sm.get("steps", 1)), in_walls(d, sm.get("n_lost"), archive=ARCHIVE)))
    w()
    removed = []
    for (key, dp), v in dry.items():
        if v["removals"] and v["summary"].get("n_lost"):
            t0, _, how, x0 = v["removals"][0]
            bt, bx = body_track(v["d"], "x")
            removed.append("%s at dp %s m: %d, the first at t = %.2f s (%s) at x = %.2f m, the cube's centre then at "
                           "%.2f m" % (DRY_COUPLINGS[key][0], dp, v["summary"]["n_lost"], t0,
                                       next(lab for k, lab in REMOVAL_REASONS if how.startswith(k)),
                                       x0[0], np.interp(t0, bt, bx)))
    if removed:
        w("Fluid the guard removed (*lost*): %s." % "; ".join(removed))
        w()
    turned = ["%s at dp %s m" % (DRY_COUPLINGS[k][0], dp) for (k, dp), v in dry.items() if v["tipped"] > 90]
    if turned:
        flat = []  # each coupling's dps where its run over DBC walls stays flat
        for k, over_dbc in dbc_walls.items():
            dps = [dp for dp, v in over_dbc.items() if (k, dp) in dry and v["tipped"] <= 90]
            if dps:
                flat.append("%s at dp %s m" % (DRY_COUPLINGS[k][0], ", ".join(dps)))
        w("The cube turns over (by more than 90 deg within the data's span, rolling on its edges) with %s%s." % (
            ", ".join(turned), "; over DBC walls it does not with %s" % "; ".join(flat) if flat else ""))
        w()
    # The potential against itself over DBC walls, and each variant against
    # the run it varies (the same coupling and dp without it).
    pot = [dp for dp in dbc_walls["potential"] if ("potential", dp) in dry]
    if pot:
        w("The contact potential over DBC walls with these settings: RMS %s; over walls by summation %s." % (
            ", ".join("%.4f m at dp %s" % (dbc_walls["potential"][dp]["rms"], dp) for dp in pot),
            ", ".join("%.4f m" % dry["potential", dp]["rms"] for dp in pot)))
        w()
    for (key, dp), v in dry.items():
        base = key.split("_")[0]
        if key == base or (base, dp) not in dry:
            continue
        b = dry[base, dp]
        w("%s at dp %s m: RMS %.4f m (lag %s s, slide %s m/s, %d fluid particles lost) against %.4f m (lag %s s, "
          "slide %s m/s, %d lost) without %s." % (
              DRY_COUPLINGS[key][0], dp, v["rms"], v["lag"], v["slide_s"],
              v["summary"].get("n_lost", 0), b["rms"], b["lag"], b["slide_s"],
              b["summary"].get("n_lost", 0), DRY_VARIANTS[key[len(base):]][2]))
        w()
    dry_streams = {}
    for (key, dp), v in dry.items():
        if key == "dbc":
            r = open_stream(v["d"], SLIDE, archive=ARCHIVE)
            if r:
                dry_streams[dp] = np.array(r)
    if dry_streams:
        w("The stream that meets the cube over these walls (DBC body particles; as above):")
        w()
        stream_table(dry_streams, lambda dp: "")
        lows = [r[:, 2].mean() / float(dp) for dp, r in dry_streams.items()]
        dbc = [r[:, 2].mean() / float(dp) for dp, r in streams.items()]
        w("Its lowest particles ride %.2f-%.2f dp above the floor%s." % (min(lows), max(lows), (
            " (over DBC walls %.1f-%.1f dp, above)" % (min(dbc), max(dbc))) if dbc else ""))
        w()
    for key, (label, more, dps, name) in DRY_COUPLINGS.items():
        fin = [dp for dp in dps if (key, dp) in dry and float(dp) <= 0.02 + 1e-12]
        if not fin:
            continue
        b = min(fin, key=lambda dp: dry[key, dp]["rms"])
        ok = dry[key, b]["rms"] <= CANELAS_RMS_TARGET
        w("At dp <= 0.02 m over walls by summation, %s: RMS %s, %s the target of %.2f m." % (
            label, ", ".join("%.4f m at dp %s" % (dry[key, dp]["rms"], dp) for dp in fin),
            "within" if ok else "above", CANELAS_RMS_TARGET))
        w()
        doc.target("canelas1 x(t) RMS, %s over walls by summation (boundary.dry_walls, boundary.no_penetration), "
                   "dp <= 0.02 m" % label, "<= %.2f m" % CANELAS_RMS_TARGET,
                   "%.4f m at dp %s m" % (dry[key, b]["rms"], b), "met" if ok else "NOT met")
    if dry:
        # a panel per coupling: over walls by summation (solid), with
        # its variants (DRY_VARIANTS), over DBC walls (dotted); a colour per dp
        bases = [k for k in DRY_COUPLINGS if "_" not in k]
        fig, ax = subplots(1, len(bases), figsize=(6 * len(bases), 4))
        colour = {dp: "C%d" % k for k, dp in enumerate(sorted({dp for _, dp in dry_dirs}, key=float, reverse=True))}
        for axis, key in zip(np.atleast_1d(ax), bases):
            label = DRY_COUPLINGS[key][0]
            axis.plot(CUBE[:, 0], CUBE[:, 1], "k.", label="experiment")
            lines = [(dp, dry[key + var, dp], ls, 1.5 if not var else 1, what)
                     for var, (ls, what, _) in DRY_VARIANTS.items() if key + var in DRY_COUPLINGS
                     for dp in DRY_COUPLINGS[key + var][2] if (key + var, dp) in dry]
            lines += [(dp, v, ":", 1, "DBC walls") for dp, v in dbc_walls[key].items()
                      if (key, dp) in dry_dirs]
            for dp, v, ls, lw, what in lines:
                t, x = body_track(v["d"], "x")
                axis.plot(t, x - CANELAS_GATE, color=colour[dp], ls=ls, lw=lw, label="dp %s m, %s (RMS %.3f m)" % (
                    dp, what, v["rms"]))
            axis.set_xlim(0, 1.6)
            label_axes(axis, "t (s)", "x of the cube's centre from the gate (m)", "%s over walls by summation" % label)
        doc.figure(fig, IMG, "fine_canelas1_dry.png", "canelas1 over walls by summation against DBC walls")

# What turns the cube over walls by summation: the torque about y (positive:
# the top goes downstream, the upstream edge lifts) on the cube over each
# window, the fluid's probed (all couplings' share, the film's within) and
# the contacts' the rest, I dw/dt - T_fluid (a cube's inertia is isotropic:
# dL/dt = I dw/dt, no gyroscopic term). The same run without fsi.seepage says
# what share of the turn the film's pressure under the upstream edge has.
DRY_FORCE_VARIANTS = {"": ("with the film", []), "_nofilm": ("without fsi.seepage", ["pipeline.rates[5]=null"])}
turn_rows = {}  # (variant, dp) -> (figures, rows)
turn_dirs = {}  # dp -> the run with the film (the dry section's settings and the outputs)
for dp in DRY_FORCE_DPS:
    for var, (what, more) in DRY_FORCE_VARIANTS.items():
        d = runs.run("canelas1", "canelas1_dry_forces%s_dp%s" % (var, dp),
                     ["dp=%s" % dp] + SETS_DRY + more + [force_output(torque=True)])
        if status(d)[0] != "done":
            w("The torque run at dp %s m %s: %s." % (dp, what, status(d)[0]))
            w()
            continue
        P = np.genfromtxt(os.path.join(d, "probes.csv"), delimiter=",", names=True)
        B = np.genfromtxt(os.path.join(d, "bodies.csv"), delimiter=",", names=True)
        inertia = summary(d)["bodies"][0]["inertia"][1]
        rows = []
        for t0, t1, tb, sel in windows(P, B, 0.6):
            iw = inertia * (B["wy"][tb[1]] - B["wy"][tb[0]]) / FORCE_WINDOW
            ty = P["ty"][sel].mean()
            turn = np.degrees(2 * np.arccos(min(1.0, abs(B["qw"][tb[0]]))))
            film = np.nan_to_num(P["film"][sel]).mean() if "film" in P.dtype.names else None
            rows.append((t0, t1, B["vx"][tb[0]], B["wy"][tb[0]], turn, iw, ty, iw - ty, P["fx"][sel].mean(),
                         film))
        if not var:
            turn_dirs[dp] = d
        turn_rows[var, dp] = (brief(d), rows)
if turn_rows:
    w("*What turns the cube over* (over walls by summation, DBC body particles; `%s` beside the settings," % (
        force_output(torque=True)))
    w("the fluid's torque on the cube about the y axis through its centre, every %g s). Positive: the" % FORCE_EVERY)
    w("cube's top goes downstream and its upstream edge lifts, the way a cube rolling down the channel turns.")
    w("Over each %.1f s window: the cube's I dw_y/dt (I = the cube's inertia, the same about every axis)," % (
        FORCE_WINDOW))
    w("the fluid's mean torque, and the contacts' (floor and walls), I dw_y/dt - T_fluid; *turned*: the")
    w("cube's whole rotation from its start at the window's start. For scale: tipped onto its")
    w("downstream edge, the cube's weight holds it back with W L/2 = %.2f N m about that edge." % (
        WEIGHT * SIDE / 2))
    w()
    for (var, dp), (fig_, rows) in turn_rows.items():
        w("dp %s m, %s (x(t) RMS %s; tipped %.0f deg within the data's span; slide %s m/s):" % (
            dp, DRY_FORCE_VARIANTS[var][0], fig_["rms_s"], fig_["tipped"],
            fig_["slide_s"]))
        w()
        table(["t (s)", "vx at the start (m/s)", "w_y at the start (rad/s)", "turned (deg)", "I dw_y/dt (N m)",
               "fluid T_y (N m)", "contacts T_y (N m)", "fluid F_x (N)", "film (N)"],
              [["%.1f-%.1f" % (t0, t1), "%.2f" % vx, "%.1f" % wy, "%.0f" % turn, "%.2f" % iw, "%.2f" % ty,
                "%.2f" % tc, "%.1f" % fx, "-" if film is None else "%.1f" % film]
               for t0, t1, vx, wy, turn, iw, ty, tc, fx, film in rows])
    every = [r for _, rows in turn_rows.values() for r in rows]
    hit = [r for _, rows in turn_rows.values() for r in rows if r[0] < 0.9 - 1e-9]  # the front's impact
    w("Over the windows the fluid's mean torque stays within %.2f N m of 0 and the contacts' within %.2f N m," % (
        max(abs(r[6]) for r in every), max(abs(r[7]) for r in every)))
    w("against the %.2f N m that hold back a cube tipped onto its edge. While the front hits (%.1f-0.9 s) the" % (
        WEIGHT * SIDE / 2, min(r[0] for r in hit)))
    w("fluid's torque is %s (mean %.2f N m: %s) and the contacts' %s (mean %.2f N m: %s)." % (
        "negative" if np.mean([r[6] for r in hit]) < 0 else "positive", np.mean([r[6] for r in hit]),
        "the push is low on the upstream face, below the centre" if np.mean([r[6] for r in hit]) < 0
        else "it would turn the cube over", "positive" if np.mean([r[7] for r in hit]) > 0 else "negative",
        np.mean([r[7] for r in hit]), "the floor's friction at the base" if np.mean([r[7] for r in hit]) > 0
        else "the floor's friction does not turn it"))
    w()

# The spread of one run: the same settings with out.probes at other
# cadences (the clock lands on each output time, so the steps fall
# elsewhere and nothing else changes), beside the plain and force runs.
SPREAD_WALLS = {"dry": ("walls by summation", SETS_DRY, "canelas1_spread_dry_dp%s_every%s", SPREAD_DRY_DPS),
                "dbc": ("DBC walls", SETS, "canelas1_spread_dp%s_every%s", SPREAD_DPS)}
spread = {}  # (walls, dp) -> [(what, figures)]
for key, (_, sets, name, dps) in SPREAD_WALLS.items():
    for dp in dps:
        got = []
        plain = done.get(dp) if key == "dbc" else dry.get(("dbc", dp))
        if plain:
            got.append(("the plain run", plain))
        forced = force_runs.get(dp) if key == "dbc" else turn_dirs.get(dp)
        if forced:
            got.append(("outputs every %g s" % FORCE_EVERY, brief(forced)))
        for every in SPREAD_EVERY.get(dp, []):
            d = runs.run("canelas1", name % (dp, every), ["dp=%s" % dp] + sets + [
                'pipeline.output[1]={"stage":"out.probes","every":%s}' % every], checkpointing(dp, CHECKPOINTED),
                partial_ok=True)
            if status(d)[0] == "done":
                got.append(("out.probes every %s s" % every, brief(d)))
        if len(got) >= 2:
            spread[key, dp] = got
if spread:
    w("### The spread of one run")
    w()
    w("The settings of this page's first table (DBC walls) and of its rows over walls by summation (DBC")
    w("body particles both), run again with out.probes at other cadences: the clock lands on every")
    w("output time, so the steps fall elsewhere and the physics is the same (runs made on different")
    w("machines round differently as well: the build is `-march=native`). Beside them the plain run")
    w("and the force run (outputs every %g s) of the same settings. *Tipped*: the cube's largest turn" % FORCE_EVERY)
    w("within the data's span.")
    w()
    rows = []
    for (key, dp), got in spread.items():
        for what, v in got:
            rows.append([SPREAD_WALLS[key][0], dp, what, "%.4f" % v["rms"], "%s" % v["lag"], v["slide_s"],
                         "%.0f" % v["tipped"]])
    table(["walls", "dp (m)", "run", "x(t) RMS vs data (m)", "lag (s)", "slide (m/s)", "tipped (deg)"], rows)
    for (key, dp), got in spread.items():
        r = np.array([v["rms"] for _, v in got])
        over = sum(v["tipped"] > 90 for _, v in got)
        w("Over %s at dp %s m, %d runs: RMS %.4f m on average, standard deviation %.4f m, %.4f-%.4f m; the "
          "cube turns over in %d of them." % (SPREAD_WALLS[key][0], dp, len(got), r.mean(), r.std(ddof=1),
                                                r.min(), r.max(), over))
        w()
    split = ["%s at dp %s m" % (SPREAD_WALLS[key][0], dp) for (key, dp), got in spread.items()
             if 0 < sum(v["tipped"] > 90 for _, v in got) < len(got)]
    if split:
        w("Whether the cube turns over is decided by so little over %s: the turn is a fork in the cube's" % (
            ", ".join(split)))
        w("path, not a property of the settings, and every *tipped* figure on this page is one draw.")
        w()

if shown:
    fig, ax = subplots(1, 2, figsize=(11, 4))
    ax[0].plot(CUBE[:, 0], CUBE[:, 1], "k.", label="experiment")
    for dp, v in shown.items():
        t, x = body_track(v["d"], "x")
        ax[0].plot(t, x - CANELAS_GATE, label="dp %s m (RMS %.3f m)%s" % (dp, v["rms"], tag(dp)))
        tf, ff = film_force(v["d"])
        ax[1].plot(tf, ff, lw=0.8, label="dp %s m%s" % (dp, tag(dp)))
    ax[0].set_xlim(0, 1.6)
    label_axes(ax[0], "t (s)", "x of the cube's centre from the gate (m)", "canelas1, the best-converging settings")
    ax[1].axhline(WEIGHT, color="k", ls="--", lw=0.8, label="the cube's weight")
    ax[1].set_xlim(0.5, 1.6)
    label_axes(ax[1], "t (s)", "film force on the cube (N)", "fsi.seepage's film under the cube")
    doc.figure(fig, IMG, "fine_canelas1.png", "canelas1 at finer dp, and the film's force")

doc.write(FRAG)
