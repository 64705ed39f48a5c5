#!/usr/bin/env python3
"""make validate, stage-choices section: what the fluid's settings, not
only dp, do to a thin dam-break front, and what that does to the canelas1
cube; speed against error. Writes docs/validation/choices.md and plots in
docs/img/.

  validate_choices.py SPHDEM OUT_DIR DATA_DIR FRAGMENT IMG_DIR

REUSE as in tools/runs.py. CHOICE_FRONT_DPS: the 2D front's resolutions
(default "0.04 0.02 0.01"); CHOICE_FRONT_REF: the dp of the reference run,
with the chosen settings (default "0.01", the table's own; a finer one, e.g.
0.005, is a run of its own, half an hour on 2 cores); CHOICE_CANELAS_DPS: canelas1's with the
chosen settings (default "0.04 0.03 0.02"; from 0.02 m an hour or more on
2 cores, checkpointed, going on from its checkpoint with REUSE=1);
CHOICE_SPHERIC_DP: SPHERIC Test 2's, with and without the clamp (default
"0.04"); CHOICE_QIU_DPS: the Qiu floating block's, with and without
fsi.seepage (default "0.0067 0.005"); CHOICE_ARRIVAL_DPS: SPHERIC Test 2's short runs to
the first impact (default "0.04 0.02 0.015"; the finest about an hour);
CHOICE_SINK_DPS: the Qiu sinking cube's (default "0.0067 0.005 0.0045 0.0044 0.004 0.0033 0.003
0.002857"; the target reads the last done; the finest 1.5 hours on 2 cores);
CHOICE_SPHERIC_VB0_DP: SPHERIC Test 2's without the wall viscosity over 0-2 s
(default "0.02", an hour or more on 2 cores, checkpointed).
"""
import csv
import functools
import json
import math
import os
import re
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fragment import Fragment, label_axes, subplots  # noqa: E402
from runs import page_case  # noqa: E402
from runs import C_DAM, CANELAS_LAG_D, CANELAS_RMS_TARGET, COUPLINGS, CUBE_FACE_X, HERE, REMOVAL_REASONS, Runs, \
    added_mass, body_track, canelas1_track, checkpoint_state, fall_at, front, front_track, guard_reports, in_walls, qiu_data, qiu_track, \
    ritter, snapshot, snapshot_times, start_gap, status, summary  # noqa: E402
from runs import lifted as lifted_until, tipped as tipped_until  # noqa: E402
from convergence import line_reaches  # noqa: E402

SD, OUT, DATA, FRAG, IMG = sys.argv[1:6]
SEL = {k: os.environ.get(k, dflt) for k, dflt in (
    ("CHOICE_FRONT_DPS", "0.04 0.02 0.01"), ("CHOICE_FRONT_REF", "0.01"),
    ("CHOICE_CANELAS_DPS", "0.04 0.03 0.02"), ("CHOICE_SPHERIC_DP", "0.04"),
    ("CHOICE_QIU_DPS", "0.0067 0.005"), ("CHOICE_ARRIVAL_DPS", "0.04 0.02 0.015"),
    ("CHOICE_SINK_DPS", "0.0067 0.005 0.0045 0.0044 0.004 0.0033 0.003 0.002857"), ("CHOICE_SPHERIC_VB0_DP", "0.02"))}
ref_dp = SEL["CHOICE_FRONT_REF"]  # the 2D front's reference run
dp0 = SEL["CHOICE_CANELAS_DPS"].split()[0]  # canelas1's coarsest: where the settings are compared
doc = Fragment()
w = doc.w
run = Runs(SD, OUT, doc).run

# The settings compared: key -> (label, --set list on canelas2d_front.json,
# whose sph.eos is rates[1] and sph.forces rates[2]). The case's own first.
FRONT_SETTINGS = {
    "case": ("as the case: Tait unclamped, alpha 0.1", []),
    "clamp": ("p = 0 for rho <= rho0 (the paper's)", ["pipeline.rates[1].clamp=true"]),
    "a02": ("alpha 0.02", ["pipeline.rates[2].alpha=0.02"]),
    "clamp_a02": ("the paper's clamp, alpha 0.02", ["pipeline.rates[1].clamp=true", "pipeline.rates[2].alpha=0.02"]),
    "clamp_a01": ("the paper's clamp, alpha 0.01", ["pipeline.rates[1].clamp=true", "pipeline.rates[2].alpha=0.01"]),
    "clamp_a02_wendland": ("the paper's clamp, alpha 0.02, Wendland",
                           ["pipeline.rates[1].clamp=true", "pipeline.rates[2].alpha=0.02",
                            "physics.kernel=wendland"]),
    # sph.density_floor after each step: no density deficit stored under the clamp's p = 0
    "clamp_a02_floor": ("the paper's clamp, alpha 0.02, sph.density_floor",
                        ["pipeline.rates[1].clamp=true", "pipeline.rates[2].alpha=0.02",
                         "pipeline.after_step=[\"sph.density_floor\"]"]),
}
REF_KEY = "clamp_a02"  # the setting the reference run (finest dp) is made with
# canelas1.json with DBC body particles (boundary.mdbc at rates[1] removed last,
# so sph.eos is rates[2] and sph.forces rates[3] when the others are set).
CANELAS_CHOSEN = ["pipeline.rates[2].clamp=true", "pipeline.rates[3].alpha=0.02"]
CUBE_DATA = [(float(r["t_s"]), float(r["x_m"]))
             for r in csv.DictReader(open(os.path.join(DATA, "canelas-single-cube", "cube_x.csv")))]
DATA_END = max(t for t, _ in CUBE_DATA)
CUBE_L, CUBE_M = 0.15, 800 * 0.15 ** 3  # m, kg (canelas1.json)
H_OVER_DP_3D = json.load(open(page_case("canelas1")))["physics"]["h_over_dp"]
CANELAS_SETTINGS = {
    "case": ("as the case (unclamped, alpha 0.1)", []),
    "clamp": ("the paper's clamp, alpha 0.1", CANELAS_CHOSEN[:1]),
    "clamp_a02": ("the paper's clamp, alpha 0.02", CANELAS_CHOSEN),
    # fsi.seepage appended as rates[5], before the coupling's own --set move the stages up
    "clamp_a02_seep": ("the clamp, alpha 0.02, fsi.seepage, rim at dp/2", CANELAS_CHOSEN + [
        "pipeline.rates[5]={\"stage\":\"fsi.seepage\",\"rim_offset\":0.5}"]),
    # the film's rim sampled h off the wall and the face, where DBC particles hold the fluid
    "clamp_a02_seep_h": ("the clamp, alpha 0.02, fsi.seepage, rim at h", CANELAS_CHOSEN + [
        "pipeline.rates[5]={\"stage\":\"fsi.seepage\",\"rim_offset\":%r}" % H_OVER_DP_3D]),
}
# and without the artificial viscosity on fluid-boundary pairs (walls and the cube), run past the data only
CANELAS_SETTINGS["clamp_a02_seep_h_vb0"] = (
    "the clamp, alpha 0.02, fsi.seepage, rim at h, no wall viscosity",
    CANELAS_SETTINGS["clamp_a02_seep_h"][1] + ["pipeline.rates[3].visc_boundary=0"])
STOP_PAST_DATA = "time.end=%g" % (math.ceil(DATA_END * 10) / 10)  # a run stopped just past the data's span
# and with sph.density_floor after dem.bodies (fluid rho >= rho0 after each step; set last)
DENSITY_FLOOR = "pipeline.after_step[1]=sph.density_floor"
CANELAS_SETTINGS["clamp_a02_seep_h_vb0_floor"] = (
    "the clamp, alpha 0.02, fsi.seepage, rim at h, no wall viscosity, sph.density_floor",
    CANELAS_SETTINGS["clamp_a02_seep_h_vb0"][1])
# the same without fsi.seepage: whether the film lifts the cube the floored front strikes
CANELAS_SETTINGS["clamp_a02_vb0_floor"] = (
    "the clamp, alpha 0.02, no wall viscosity, sph.density_floor",
    CANELAS_CHOSEN + ["pipeline.rates[3].visc_boundary=0"])
CANELAS_EXTRA = {"clamp_a02_seep_h_vb0": ["--set", STOP_PAST_DATA],  # settings -> extra arguments, after the coupling's
                "clamp_a02_seep_h_vb0_floor": ["--set", STOP_PAST_DATA, "--set", DENSITY_FLOOR],
                "clamp_a02_vb0_floor": ["--set", STOP_PAST_DATA, "--set", DENSITY_FLOOR]}
# the film filling from the cube's dry start (fsi.seepage's fill_gap, the gap's height in m),
# without and with the density floor: settings key -> (gap, floor)
FILL_GAPS = (1e-4, 1e-3)
FILLING = {}
for _g in FILL_GAPS:
    for _floor in (False, True):
        _key = "clamp_a02_seep_h_vb0%s_fill%r" % ("_floor" if _floor else "", _g)
        FILLING[_key] = (_g, _floor)
        CANELAS_SETTINGS[_key] = (
            "the clamp, alpha 0.02, fsi.seepage, rim at h, filling through %g mm, no wall viscosity%s" % (
                1e3 * _g, ", sph.density_floor" if _floor else ""),
            CANELAS_CHOSEN + ["pipeline.rates[5]={\"stage\":\"fsi.seepage\",\"rim_offset\":%r,\"fill_gap\":%r}" % (
                H_OVER_DP_3D, _g), "pipeline.rates[3].visc_boundary=0"])
        CANELAS_EXTRA[_key] = ["--set", STOP_PAST_DATA] + (["--set", DENSITY_FLOOR] if _floor else [])
# tools/runs.py's couplings, and mDBC body particles with boundary.mdbc's hydrostatic extrapolation
CANELAS_COUPLINGS = dict(COUPLINGS, mdbc_hyd=("fsi.boundary_particles + boundary.mdbc, hydrostatic",
                                              ["pipeline.rates[1].extrapolate=\"hydrostatic\""]))
_tracks_done = {}  # run dir -> canelas1_track's three strings


def cube_track(d):
    """canelas1_track(d) against the data with the page's lag, made once per run."""
    if d not in _tracks_done:
        _tracks_done[d] = canelas1_track(d, DATA, CANELAS_LAG_D)
    return _tracks_done[d]

w("## Stage choices: a thin front, speed against error")
w()
w("Generated by `tools/validate_choices.py` (part of `make validate`); commands at the end. This page:")
w(", ".join("%s = `%s`" % kv for kv in SEL.items()) + ".")
w()
FRONT_CASE = json.load(open("cases/canelas2d_front.json"))["physics"]
H_OVER_DP, C0 = FRONT_CASE["h_over_dp"], FRONT_CASE["coef_sound"] * C_DAM


def nu_av(alpha, dp):
    """The artificial viscosity's kinematic viscosity in 2D, alpha h c0 / 8 (Monaghan 2005)."""
    return alpha * H_OVER_DP * dp * C0 / 8


w("The coupling section finds the canelas fronts late and puts it down to resolution alone (its")
w("2D front study, run with the cases' settings). This section asks what the fluid's settings do")
w("to the same front at the same dp. Two of them act on a layer a few particles thick: the")
w("artificial viscosity, whose kinematic viscosity is about alpha h c0 / 8 in 2D (alpha 0.1 at")
w("dp = 0.02 m: %.3f m^2/s, so a layer three particles deep moving at 2.5 m/s has a Reynolds" % nu_av(0.1, 0.02))
w("number of %.0f: a viscous film, not water; alpha 0.02: %.0f), and the equation of state's" % (
    2.5 * 0.06 / nu_av(0.1, 0.02), 2.5 * 0.06 / nu_av(0.02, 0.02)))
w("suction: a stretching front falls below rho0, and the unclamped Tait law pulls it back where")
w("the paper's clamp (p = 0 for rho <= rho0) does not.")
w()
w("### The front on a 2D section of the tank (canelas2d_front.json)")
w()
w("Front speed: a line fitted to the largest fluid x over 0.4-1 s; *at the cube*: when it reaches")
w("x = %.1f m, the canelas1 cube's face. *Error*: the speed against the reference run (%s at" % (
    CUBE_FACE_X, FRONT_SETTINGS[REF_KEY][0]))
w("dp = %s m, the finest here), as that run's figures are the nearest to converged this page has;" % ref_dp)
w("an error at that dp itself says only how the settings differ there.")
w("For scale: Ritter's ideal front, 2 sqrt(gH) = %.2f m/s, and the experiment's, about 3.4 m/s" % (2 * C_DAM))
w("(the cube first moves at about 0.5 s, 1.7 m from the gate).")
w()

front_runs = []  # (key, dp, run dir)
for dp in SEL["CHOICE_FRONT_DPS"].split():
    for key, (label, sets) in FRONT_SETTINGS.items():
        front_runs.append((key, dp, run("canelas2d_front", "canelas2d_front_%s_dp%s" % (key, dp),
                                        ["dp=%s" % dp] + sets)))
# The reference: a run of its own when finer than the table's, else the table's run at that dp.
ref_dir = run("canelas2d_front", "canelas2d_front_%s_dp%s" % (REF_KEY, ref_dp),
              ["dp=%s" % ref_dp] + FRONT_SETTINGS[REF_KEY][1])
ref_speed = front(ref_dir)[0] if status(ref_dir)[0] == "done" else None
if ref_dp not in SEL["CHOICE_FRONT_DPS"].split():
    front_runs.append((REF_KEY, ref_dp, ref_dir))

w("Cost: particles times steps, the work of a run whatever the machine is doing beside it (the")
w("wall time, with its threads, is beside it; some of these ran beside a long run).")
w()
w("| settings | dp (m) | front speed (m/s) | error against the reference | at the cube (s) | particle-steps | wall s (threads) |")
w("|---|---|---|---|---|---|---|")
speed_err = {}  # key -> [(particle-steps, |error|, dp)] for the plot
speeds = {}  # (key, dp) -> front speed of the runs done
failed = []  # the runs stopped before their end, for the prose
for key, dp, d in front_runs:
    st, wall, _ = status(d)
    if st != "done":
        w("| %s | %s | run %s | | | | |" % (FRONT_SETTINGS[key][0], dp, st))
        if st != "missing":
            failed.append("%s at dp = %s m (%s)" % (FRONT_SETTINGS[key][0], dp, st))
        continue
    speed, hit = front(d)
    speeds[(key, dp)] = speed
    s = summary(d)
    work = (s["n_fluid"] + s["n_boundary"]) * s["steps"]
    err = "" if ref_speed is None else "%+.1f %%" % (100 * (speed / ref_speed - 1))
    if ref_speed is not None and d != ref_dir:
        speed_err.setdefault(key, []).append((work, abs(speed / ref_speed - 1), dp))
    w("| %s | %s | %.2f | %s | %s | %.3g | %.0f (%d) |" % (
        FRONT_SETTINGS[key][0], dp, speed, err if d != ref_dir else "reference", hit, work, wall, s["threads"]))
w()


def speed_error_plot(png):
    """Cost (particle-steps) against the front-speed error, one line per setting across dp."""
    fig, ax = subplots(figsize=(6.5, 4))
    for key, pts in speed_err.items():
        pts.sort()
        ax.plot([p[0] for p in pts], [100 * p[1] for p in pts], "o-", lw=1, ms=4, label=FRONT_SETTINGS[key][0])
        for work, e, dp in pts:
            ax.annotate(dp, (work, 100 * e), fontsize=6, xytext=(3, 3), textcoords="offset points")
    ax.set_xscale("log")
    label_axes(ax, "cost: particles x steps", "|front speed error| against the reference (%)",
               "2D canelas front: speed against error (labels: dp in m)")
    doc.figure(fig, IMG, png, "speed against error, 2D front")


if speed_err:
    speed_error_plot("choices_front_speed_error.png")

for dp in SEL["CHOICE_FRONT_DPS"].split():
    case_v, chosen_v, a01_v = (speeds.get((k, dp)) for k in ("case", "clamp_a02", "clamp_a01"))
    if case_v and chosen_v:
        line = "At dp = %s m the paper's clamp with alpha 0.02 moves the front at %.2f m/s against %.2f with" % (
            dp, chosen_v, case_v)
        line += " the case's settings (%+.0f %%)" % (100 * (chosen_v / case_v - 1))
        if a01_v:
            line += "; alpha 0.01 instead of 0.02 changes it by %+.1f %%" % (100 * (a01_v / chosen_v - 1))
        w(line + ".")
fdps = SEL["CHOICE_FRONT_DPS"].split()
halving = []  # True where the chosen settings at dp are as fast as the case's at the next finer dp
for coarse_dp, fine_dp in zip(fdps, fdps[1:]):
    if ("clamp_a02", coarse_dp) in speeds and ("case", fine_dp) in speeds:
        vc, vf = speeds[("clamp_a02", coarse_dp)], speeds[("case", fine_dp)]
        halving.append(vc >= vf)
        w("The chosen settings at dp = %s m give %.2f m/s, the case's at %s m %.2f m/s: %s." % (
            coarse_dp, vc, fine_dp, vf, "the settings are worth at least that refinement here (8 times the"
            " particles in 3D)" if vc >= vf else "the settings are worth less than that refinement"))
if failed:
    w("Stopped by the guard (particles thrown out of the domain): %s. Why is not measured here;" % "; ".join(failed))
    w("low viscosity at the coarsest dp is where a stability suite should look.")
if halving and all(halving):
    w("The coupling section's 2D front study, with the cases' settings only, puts the whole delay down")
    w("to the front's thickness and extrapolates the dp a front on time would need; with the settings")
    w("here that dp is at least twice as coarse, and that study should be read with this table beside it.")
w()

w("### canelas1 with the paper's clamp and alpha = 0.02")
w()
w("canelas1.json as shipped but for `%s` (the clamp is the paper's equation of" % "`, `".join(CANELAS_CHOSEN))
w("state; alpha 0.02: halving it again moves the 2D front above by the percentage stated there).")
w("Columns as in the coupling section's canelas table; *in walls / lost*: fluid past the first")
w("wall layer at the end / removed by the domain. The case's own settings and the clamp alone")
w("at dp = %s m in the first rows, for comparison (the coupling section has the case's at every dp)." % dp0)
w()
w("*Lifted*: the cube's centre's highest rise above its start over the data's span: water under it.")
w("*Tipped*: its largest rotation from its start over that span (degrees).")
w()
w("*fsi.seepage* (the rows so named; `%s` before the coupling's own `--set`):" % CANELAS_SETTINGS["clamp_a02_seep_h"][1][-1])
w("the pressure of the water in the film under a body resting on a wall, which none of the")
w("couplings resolves (the cube's and the floor's particles leave no room for a fluid particle")
w("between them): Laplace's equation over the contact patch with the fluid's pressure at the")
w("patch's rim, and the air's 0 where the rim is dry (plugins/fsi/fsi_seepage.c). It acts between")
w("the body and the wall only, and fades out as the body lifts off. *Rim at h* and *at dp/2*: where")
w("the rim's pressure is sampled (`rim_offset`), that far off the wall and past the face. DBC floors")
w("and bodies hold the fluid about h off their particles (the front flies 2-3 dp above a DBC floor),")
w("so at dp/2 a DBC rim can read wet water as dry; dp/2 is where the fluid sits against mDBC ones.")
w("h is the stage's default (it was dp/2 when the dp/2 rows were run: the same runs).")
w()
w("*No wall viscosity* (`%s`, the rows so named): sph.forces' artificial viscosity off on" % (
    CANELAS_SETTINGS["clamp_a02_seep_h_vb0"][1][-1]))
w("fluid-boundary pairs, the tank's and the cube's particles (on SPHERIC Test 2, below, that viscosity holds the")
w("front's tip back and the run-up on the back wall down). These runs stop at t = %s s, past the data." % (
    STOP_PAST_DATA.split("=")[1]))
w()
w("*sph.density_floor* (`%s`, last; the rows so named): after each step every fluid density" % DENSITY_FLOOR)
w("below rho0 is raised to rho0. Under the clamp p = 0 for every rho <= rho0, so the floor changes no")
w("pressure when it acts; what it removes is the expansion continuity stores in a stretching tip and")
w("in spray (their kernels half empty), which the clamp never pulls back. Without it such a particle")
w("must be compressed by its whole deficit before it pushes on anything, a neighbour in the front or a")
w("wall, and the tip spreads as a loose cloud rather than as water (the 2D front above, and SPHERIC")
w("Test 2 and an mDBC floor below).")
w()
w("| settings | coupling | dp (m) | status | wall s | threads | x(t) RMS vs data (m) | lag (s) | RMS, lag removed (m) | lifted (mm) | tipped (deg) | in walls / lost |")
w("|---|---|---|---|---|---|---|---|---|---|---|---|")


lifted = functools.partial(lifted_until, t_end=DATA_END)  # over the data's span
tipped = functools.partial(tipped_until, t_end=DATA_END)


# (settings, coupling, dp): the case's own and the paper's clamp alone at the
# first dp, beside the chosen settings with each coupling there and at every dp with DBC.
rows = [("case", "dbc", dp0), ("clamp", "dbc", dp0)] + [("clamp_a02", c, dp0) for c in ("mdbc", "potential")] \
    + [("clamp_a02", "dbc", dp) for dp in SEL["CHOICE_CANELAS_DPS"].split()] \
    + [("clamp_a02_seep", "dbc", dp) for dp in SEL["CHOICE_CANELAS_DPS"].split()] \
    + [("clamp_a02_seep", c, dp0) for c in ("mdbc", "potential")] \
    + [("clamp_a02_seep_h", "dbc", dp) for dp in SEL["CHOICE_CANELAS_DPS"].split()] \
    + [("clamp_a02_seep_h", c, dp) for c in ("mdbc", "potential") for dp in SEL["CHOICE_CANELAS_DPS"].split()] \
    + [("clamp_a02_seep_h_vb0", "dbc", dp) for dp in SEL["CHOICE_CANELAS_DPS"].split()] \
    + [("clamp_a02_seep_h_vb0_floor", "dbc", dp) for dp in SEL["CHOICE_CANELAS_DPS"].split()] \
    + [("clamp_a02_seep_h_vb0_floor", c, dp0) for c in ("mdbc", "potential")] \
    + [("clamp_a02_seep_h_vb0_floor", "potential", dp) for dp in SEL["CHOICE_CANELAS_DPS"].split()[1:2]] \
    + [("clamp_a02_vb0_floor", "dbc", dp) for dp in SEL["CHOICE_CANELAS_DPS"].split()[:2]] \
    + [("clamp_a02_seep_h", "mdbc_hyd", dp) for dp in SEL["CHOICE_CANELAS_DPS"].split()[:2]] \
    + [(which, "dbc", dp0) for which in FILLING] \
    + [(which, "dbc", dp) for which in FILLING if FILLING[which][0] == min(FILL_GAPS)
       for dp in SEL["CHOICE_CANELAS_DPS"].split()[1:2]] \
    + [("clamp_a02_seep_h_vb0_floor_fill%r" % min(FILL_GAPS), "dbc", dp)
       for dp in SEL["CHOICE_CANELAS_DPS"].split()[2:]]
tracks = []  # (settings, label, run dir) of the DBC runs, for the plot
chosen_by_coupling = {}  # coupling -> [(dp, RMS)] of its runs with the chosen settings
partial_at = {}  # (settings, coupling) -> t (s) of the checkpoint of its dp <= 0.02 m run not yet done
for which, key, dp in rows:
    label, sets = CANELAS_COUPLINGS[key]
    slabel, ssets = CANELAS_SETTINGS[which]
    name = "canelas1_%s_%s_dp%s" % (key, which, dp)
    long_run = float(dp) <= 0.02
    d = run("canelas1", name, ["dp=%s" % dp] + ssets + sets,
            (["--checkpoint-every", "600"] if long_run else []) + CANELAS_EXTRA.get(which, []), partial_ok=long_run)
    st, wall, _ = status(d)
    rms = lag = rms_lag = ""
    t_reached = summary(d).get("t_end", 0)
    if st == "interrupted" and t_reached >= DATA_END:
        # stopped at a checkpoint past the data's span: compared over all of it, and shown as stopped
        st = "stopped at t = %.2f s, past the data (%.2f s); checkpointed" % (t_reached, DATA_END)
    if st == "done" or st.startswith("stopped"):
        rms, lag, rms_lag = cube_track(d)
        if key == "dbc":
            tracks.append((which, "%s, dp %s" % (slabel, dp), d))
        if which.startswith("clamp_a02"):
            chosen_by_coupling.setdefault((which, key), []).append((dp, float(rms.split()[0])))
    elif long_run and (ck := checkpoint_state(d)):  # an hour-long run not finished: how far it has come
        st = "%s (checkpoint at t = %.2f s)" % ("running or stopped" if st == "missing" else st, ck[0])
        partial_at[(which, key)] = ck[0]
    w("| %s | %s | %s | %s | %.0f | %s | %s | %s | %s | %s | %s | %s |" % (
        slabel, label, dp, st, wall, summary(d).get("threads", ""), rms, lag, rms_lag, "%.1f" % (1e3 * lifted(d)) if rms else "",
        "%.0f" % tipped(d) if rms else "", in_walls(d, summary(d).get("n_lost")) if rms else ""))
w()


def track_plot(png):
    """Every DBC track over the data's span: a colour per setting, a line style per dp
    (solid the finest), so the settings stay apart where the tracks crowd."""
    fig, ax = subplots(figsize=(8, 4.5))
    ax.plot([t for t, _ in CUBE_DATA], [x for _, x in CUBE_DATA], "ko", ms=3, label="experiment")
    order = list(dict.fromkeys(which for which, _, _ in tracks))
    dps = sorted({summary(d)["dp"] for _, _, d in tracks})
    styles = {dp: st for dp, st in zip(dps, ["-", "--", ":", "-."])}
    for which, label, d in tracks:
        t, x = body_track(d, "x")
        ax.plot(t, x - 3.5, styles.get(summary(d)["dp"], "-"), color="C%d" % order.index(which), lw=1.2,
                label=label)
    ax.set_xlim(0, DATA_END + 0.25)
    ax.set_ylim(min(x for _, x in CUBE_DATA) - 0.1, max(x for _, x in CUBE_DATA) + 0.3)
    label_axes(ax, "t (s)", "x of the cube's centre from the gate (m)",
               "canelas1, DBC body particles: the fluid's settings and fsi.seepage", 6)
    doc.figure(fig, IMG, png, "canelas1 with the chosen settings")


if tracks:
    track_plot("choices_canelas1.png")


def case_rms_by_dp(key):
    """The coupling section's canelas1 figures for a coupling with the case's settings,
    {dp: RMS}, from its targets file (empty when that section has not been generated)."""
    try:
        rows = [r.split("\t") for r in open(os.path.join(os.path.dirname(FRAG), "fsi.targets.tsv"))]
    except OSError:
        return {}
    row = next((r for r in rows if r[0] == "canelas1 cube x(t), %s" % CANELAS_COUPLINGS[key][0]), None)
    return dict(re.findall(r"dp ([0-9.]+): ([0-9.]+) m", row[2])) if row else {}


for (which, key), rms_at in chosen_by_coupling.items():
    if which != "clamp_a02":
        continue
    case_rms = case_rms_by_dp(key)
    both = [(dp, r, float(case_rms[dp])) for dp, r in rms_at if dp in case_rms]
    if both:
        w("%s, against the case's settings (the coupling section's row): %s." % (
            CANELAS_COUPLINGS[key][0], "; ".join("dp %s m: %.3f m against %.3f (%+.0f %%)" % (
                dp, r, c, 100 * (r / c - 1)) for dp, r, c in both)))
        w()
# (settings, the same but for one thing, that thing, the settings compared with)
for which, base, what, against in (
        ("clamp_a02_seep", "clamp_a02", "fsi.seepage, rim at dp/2", "the same settings without it"),
        ("clamp_a02_seep_h", "clamp_a02", "fsi.seepage, rim at h", "the same settings without it"),
        ("clamp_a02_seep_h_vb0", "clamp_a02_seep_h", "no artificial viscosity with the walls and the cube",
         "the same settings with it"),
        ("clamp_a02_seep_h_vb0_floor", "clamp_a02_seep_h_vb0", "sph.density_floor",
         "the same settings without it")):
    for key in CANELAS_COUPLINGS:
        without = dict(chosen_by_coupling.get((base, key), []))
        both = [(dp, r, without[dp]) for dp, r in chosen_by_coupling.get((which, key), []) if dp in without]
        if both:
            w("%s with %s, against %s: %s." % (
                CANELAS_COUPLINGS[key][0], what, against,
                "; ".join("dp %s m: %.3f m against %.3f (%+.0f %%)" % (dp, r, c, 100 * (r / c - 1))
                          for dp, r, c in both)))
            w()
# mDBC body particles: boundary.mdbc's two extrapolations, with the same settings
for which in CANELAS_SETTINGS:
    hyd = dict(chosen_by_coupling.get((which, "mdbc_hyd"), []))
    grad = dict(chosen_by_coupling.get((which, "mdbc"), []))
    both = [(dp, hyd[dp], grad[dp]) for dp in hyd if dp in grad]
    if both:
        w("%s with the hydrostatic extrapolation, against the gradient's (%s): %s." % (
            CANELAS_COUPLINGS["mdbc"][0], CANELAS_SETTINGS[which][0],
            "; ".join("dp %s m: %.3f m against %.3f" % x for x in both)))
        w()
# What the density floor does to the cube's motion besides x: its lift and turn, DBC runs by dp.
by_dp = {(which, summary(d)["dp"]): d for which, _, d in tracks}
lift_pairs = [(dp, by_dp[("clamp_a02_seep_h_vb0_floor", dp)], by_dp[("clamp_a02_seep_h_vb0", dp)])
              for dp in sorted({dp for _, dp in by_dp}, reverse=True)
              if ("clamp_a02_seep_h_vb0_floor", dp) in by_dp and ("clamp_a02_seep_h_vb0", dp) in by_dp]
if lift_pairs:
    w("The cube's largest lift and turn over the data's span, with sph.density_floor against without it")
    w("(DBC, no wall viscosity): %s." % "; ".join(
        "dp %g m: %.0f mm and %.0f deg against %.0f mm and %.0f deg" % (
            dp, 1e3 * lifted(a), tipped(a), 1e3 * lifted(b), tipped(b)) for dp, a, b in lift_pairs))
    w()
    no_film = by_dp.get(("clamp_a02_vb0_floor", float(dp0)))
    if no_film and ("clamp_a02_seep_h_vb0_floor", float(dp0)) in by_dp:
        rms_nf = cube_track(no_film)[0]
        both = by_dp[("clamp_a02_seep_h_vb0_floor", float(dp0))]
        film_only = by_dp.get(("clamp_a02_seep_h_vb0", float(dp0)))
        w("Without fsi.seepage (the row '%s', dp %s m) the floored front lifts the cube %.0f mm at" % (
            CANELAS_SETTINGS["clamp_a02_vb0_floor"][0], dp0, 1e3 * lifted(no_film)))
        w("most (RMS %s m)%s, against %.0f mm with both. It is the film and the floor together that throw the" % (
            rms_nf, ", the film without the floor %.0f mm" % (1e3 * lifted(film_only)) if film_only else "",
            1e3 * lifted(both)))
        w("cube up. A reading, not measured (the film's force is not recorded): the steady film's pressure is")
        w("the solution for the rim's (Laplace's equation has no time in it), so the impact's pressure")
        w("on the upstream rim acts under the whole base the moment it arrives, where a real film fills")
        w("through a thin gap at a rate its viscosity sets; the floor's faster front strikes harder. The")
        w("film's filling, below, puts that time in.")
        nf_pairs = [(dp, by_dp[("clamp_a02_vb0_floor", dp)], by_dp[("clamp_a02_seep_h_vb0", dp)])
                    for dp in sorted({dp for _, dp in by_dp}, reverse=True)
                    if ("clamp_a02_vb0_floor", dp) in by_dp and ("clamp_a02_seep_h_vb0", dp) in by_dp]
        if nf_pairs:
            w("The floor without the film against the film without the floor (both without the wall viscosity): %s." % (
                "; ".join("dp %g m: %s m against %s m" % (dp, cube_track(a)[0], cube_track(b)[0])
                          for dp, a, b in nf_pairs)))
        w()
# The film filling from the dry start, against the steady film (full from t = 0) at the same dp.
FILL_P = 1000.0  # Pa: 0.1 m of water, about the flow's depth where it meets the cube
MU_WATER = 1e-3  # Pa s, fsi.seepage's default viscosity


def fill_time(gap):
    """When a front from one edge reaches the middle of the cube's base through a gap of that
    height (m) under FILL_P: x^2 = delta^2 p t / (6 mu) at x = L/2 (one-dimensional filling)."""
    return 6 * MU_WATER * (CUBE_L / 2) ** 2 / (gap * gap * FILL_P)


def rms_of(d):
    """A canelas1 run's x(t) RMS (m) against the data, as its table writes it."""
    return cube_track(d)[0].split()[0]


fill_pairs = sorted(((which, dp, d, by_dp[(which.split("_fill")[0], dp)]) for (which, dp), d in by_dp.items()
                     if which in FILLING and (which.split("_fill")[0], dp) in by_dp),
                    key=lambda r: (FILLING[r[0]][1], -r[1], FILLING[r[0]][0]))
if fill_pairs:
    w("*The film's filling* (the rows 'filling through ...'; fsi.seepage's `fill_gap`, the gap's height delta):")
    w("the cube starts on a dry floor, so its film starts as air and fills as lubrication flow from the")
    w("wet rim (plugins/fsi/fsi_seepage.c). A front from one edge reaches the middle of the %.2f m base" % CUBE_L)
    w("after 6 mu (L/2)^2 / (delta^2 p): %s at p = %.0f Pa (the film's four edges fill it sooner). A sphere" % (
        ", ".join("%.2g s for %g mm" % (fill_time(g), 1e3 * g) for g in FILL_GAPS),
        FILL_P))
    w("of the patch lifted past half the film's gap counts as full (the fluid reaches under it directly), so")
    w("a cube that rocks fills its film under the lifted side at once. Against the steady film (full from")
    w("t = 0), the settings otherwise the same (DBC, the clamp, alpha 0.02, no wall viscosity):")
    w()
    w("| sph.density_floor | dp (m) | delta (mm) | x(t) RMS (m) | lifted (mm) | tipped (deg) | steady film: RMS (m), lifted (mm), tipped (deg) |")
    w("|---|---|---|---|---|---|---|")
    for which, dp, d, s0 in fill_pairs:
        w("| %s | %g | %g | %s | %.0f | %.0f | %s, %.0f, %.0f |" % (
            "yes" if FILLING[which][1] else "no", dp, 1e3 * FILLING[which][0], cube_track(d)[0], 1e3 * lifted(d),
            tipped(d), cube_track(s0)[0], 1e3 * lifted(s0), tipped(s0)))
    w()
    worse = [(which, dp) for which, dp, d, s0 in fill_pairs if float(rms_of(d)) > float(rms_of(s0))]
    w("In %d of the %d pairs the filling film leaves the cube farther from the data than the steady one." % (
        len(worse), len(fill_pairs)))
    floored_fill = [(dp, d, s0) for which, dp, d, s0 in fill_pairs
                    if FILLING[which][1] and FILLING[which][0] == min(FILL_GAPS)]
    if floored_fill:
        w("With the density floor the film filling through %g mm keeps the impact from throwing the cube up:" % (
            1e3 * min(FILL_GAPS)))
        w("%s. The cube still rises later, and turns over (a cube of 800 kg/m^3 floats once the water" % "; ".join(
            "dp %g m: highest %.0f mm against the steady film's %.0f, RMS %s m against %s" % (
                dp, 1e3 * lifted(d), 1e3 * lifted(s0), rms_of(d), rms_of(s0))
            for dp, d, s0 in floored_fill))
        w("around it is deeper than 0.8 of its side, 0.12 m, with water under it); the data give its x only,")
        w("so whether the experiment's cube rose or turned is not known from them.")
        w()
    down = [(dp, d, s0) for which, dp, d, s0 in fill_pairs
            if not FILLING[which][1] and lifted(d) < 0.01 and lifted(s0) < 0.01]
    for dp, d, s0 in down:
        w("At dp %g m the cube stays down with either film (lifted %.0f and %.0f mm), and the film filling through" % (
            dp, 1e3 * lifted(d), 1e3 * lifted(s0)))
        w("%g mm (%.2g s to its middle by the estimate above) leaves it at RMS %s m against the steady film's %s:" % (
            1e3 * min(FILL_GAPS), fill_time(min(FILL_GAPS)), rms_of(d), rms_of(s0)))
        w("a reading: without the film's lift the floor's friction holds the cube back. The steady film's lower figures")
        w("rest on water under the cube from the start, which a cube standing on a dry floor has only if the")
        w("gap under it is wide enough to fill within the impact (about a millimetre by the estimate) or the")
        w("cube rocks.")
    w()
# Where a straight line through each setting's three resolutions (least squares) reaches the target.
line_at, no_trend = [], []
for which in ("clamp_a02_seep_h", "clamp_a02_seep_h_vb0", "clamp_a02_seep_h_vb0_floor",
              "clamp_a02_seep_h_vb0_floor_fill%r" % min(FILL_GAPS)):
    pts = chosen_by_coupling.get((which, "dbc"), [])
    if len(pts) >= 3:
        at = line_reaches(pts, CANELAS_RMS_TARGET)
        if at is not None:
            line_at.append("%s: dp = %.4f m" % (CANELAS_SETTINGS[which][0], at))
        else:  # the RMS does not fall with dp: no line to follow
            no_trend.append("%s (%s m at dp %s)" % (CANELAS_SETTINGS[which][0], ", ".join(
                "%.3f" % r for _, r in pts), ", ".join(dp for dp, _ in pts)))
if line_at:
    w("A straight line through each DBC setting's three resolutions (least squares; three points, so a")
    w("guide, not a convergence study) reaches the target's %g m at %s." % (CANELAS_RMS_TARGET, "; ".join(line_at)))
if no_trend:
    w("With %s the RMS does not fall as dp does: no line through it reaches the target, and the" % "; ".join(no_trend))
    w("figure at any one dp says little about a finer one (how high the impact lifts the cube, and so")
    w("how far the stream carries it, changes from one resolution to the next: the table's *lifted*).")
if line_at or no_trend:
    w()
# What holds the cube back once it slides: the flow in its lane against its own speed.
MU_FLOOR = (0.45 + 0.35) / 2  # the cube-floor pair's friction (the mean of the two materials')
CD_CUBE = 2.0  # drag coefficient of a cube face-on in a shallow stream, the order of magnitude only


def flow_in(d, t, window):
    """On the snapshot at t: the fluid's mean x velocity and depth (95th percentile of z) over the
    particles window(x) picks (x: the positions); None if there is no snapshot at t or fewer than
    10 fluid particles there."""
    snap = snapshot(d, t, ("position", "kind", "velocity"))
    if snap is None:
        return None
    x, kind, v = snap
    m = (kind == 0) & window(x)
    return (v[m, 0].mean(), np.percentile(x[m, 2], 95)) if m.sum() >= 10 else None


def cube_lane(d, times):
    """At each snapshot time: the cube's speed, and the fluid's mean x velocity and depth over
    0.1-0.4 m upstream of the cube's centre, across the channel (m/s, m; flow_in)."""
    bt, bx = body_track(d, "x")
    out = []
    for t in times:
        cx = np.interp(t, bt, bx)
        flow = flow_in(d, t, lambda x: (x[:, 0] > cx - 0.4) & (x[:, 0] < cx - 0.1))
        if flow:
            out.append((t, np.gradient(bx, bt)[np.argmin(abs(bt - t))]) + flow)
    return out


# the finest DBC run with the chosen settings, without and with the film under the cube
lane_runs = [[(label, d) for which, label, d in tracks if which == k][-1:]
             for k in ("clamp_a02", "clamp_a02_seep", "clamp_a02_seep_h")]
lane_runs = [r[0] for r in lane_runs if r]
if lane_runs:
    w("The cube once it slides: the flow in its lane, 0.1-0.4 m upstream of its centre, against its")
    w("own speed; the experiment's cube reaches about 2 m/s by t = 1.3 s (the data's slope).")
    w("*Slip if dry underneath*: the relative speed at which a drag 0.5 rho Cd L d u^2 (Cd = %g, the" % CD_CUBE)
    w("order of a bluff body's) balances the floor's friction mu M g (mu = %.2f) with no water under" % MU_FLOOR)
    w("the cube (it rests on the floor; the floor's and the cube's particles leave no room for any);")
    w("*with water under it*: the same with the buoyancy of the lane's depth taken off the weight, as")
    w("water seeping under a real cube would give, and as fsi.seepage models.")
    w()
lanes = {d: cube_lane(d, (1.0, 1.2, 1.4)) for _, d in lane_runs}  # run dir -> its lane's rows
for label, d in lane_runs:
    lane = lanes[d]
    if not lane:
        continue
    w("%s:" % label)
    w()
    w("| t (s) | cube speed (m/s) | flow speed (m/s) | flow depth d (m) | slip (m/s) | slip if dry underneath | with water under it |")
    w("|---|---|---|---|---|---|---|")
    nearer = []  # per time: True where the slip is nearer (in ratio) the dry estimate
    for t, uc, uf, dep in lane:
        drag = 0.5 * 1000 * CD_CUBE * CUBE_L * dep  # N per (m/s)^2
        dry = (MU_FLOOR * CUBE_M * 9.81 / drag) ** 0.5
        wet_w = max(CUBE_M * 9.81 - 1000 * 9.81 * CUBE_L ** 2 * min(dep, CUBE_L), 0)
        wet = (MU_FLOOR * wet_w / drag) ** 0.5
        slip = uf - uc
        if slip > 0 and wet > 0:
            nearer.append(abs(math.log(slip / dry)) < abs(math.log(slip / wet)))
        w("| %.1f | %.2f | %.2f | %.3f | %.2f | %.2f | %.2f |" % (t, uc, uf, dep, slip, dry, wet))
    w()
    w("The slip is nearer the %s estimate at %d of %d times: %s" % (
        "dry" if sum(nearer) * 2 >= len(nearer) else "wet", max(sum(nearer), len(nearer) - sum(nearer)),
        len(nearer), "the cube is held by friction on most of its weight, as if no water were under it."
        if sum(nearer) * 2 >= len(nearer) else "the friction holding it is less than its weight's."))
    w()
if lane_runs:
    w("Cd is known to a factor of about 2, which moves both estimates by a factor of 1.4: the")
    w("estimates can tell the two apart, not more.")
    w()

# A diagnostic, not a setting: what the fluid alone does to the cube. With no friction between
# the cube and the floor, whatever holds it back is the water's drag.
MU0 = ["materials.cube.friction=0", "materials.floor.friction=0"]
d_mu0 = run("canelas1", "canelas1_dbc_clamp_a02_seep_mu0_dp%s" % dp0,
            ["dp=%s" % dp0] + CANELAS_CHOSEN + ["pipeline.rates[5]=fsi.seepage"] + CANELAS_COUPLINGS["dbc"][1] + MU0)
if status(d_mu0)[0] in ("done", "interrupted") and summary(d_mu0).get("t_end", 0) >= DATA_END:
    rms0, lag0, _ = cube_track(d_mu0)
    bt, bx = body_track(d_mu0, "x")
    late = (bt >= 1.07) & (bt <= 1.51)  # where the experiment's cube slides at about 2 m/s
    slope = float(np.polyfit(bt[late], bx[late], 1)[0])
    dt_, dx_ = zip(*[(t, x) for t, x in CUBE_DATA if 1.07 <= t <= 1.51])
    w("*Without friction* (a diagnostic: the DBC run at dp = %s m with the film, the cube's and the" % dp0)
    w("floor's friction set to 0, `%s`): RMS %s m, lag %s s; between t = 1.07 and 1.51 s the cube" % (
        "`, `".join(MU0), rms0, lag0))
    w("runs at %.2f m/s, the experiment's at %.2f m/s (least-squares slopes). The water alone" % (
        slope, float(np.polyfit(dt_, dx_, 1)[0])))
    w("carries the cube as fast as the experiment's once it slides. That does not say the real")
    w("cube slides without friction: its stream may be faster than the runs'. Ritter's ideal dam")
    w("break (H = 0.4 m, no friction; an upper bound) at the experiment's cube, against the stream")
    w("in the cube's lane in the finest run with friction (the lane table's flow speed and depth):")
    w()
    w("| t (s) | experiment's cube from the gate (m) | Ritter's u (m/s) | Ritter's depth (m) | run's flow speed (m/s) | run's flow depth (m) |")
    w("|---|---|---|---|---|---|")
    lane_h = lanes[lane_runs[-1][1]] if lane_runs else []
    for t, _, uf, dep in lane_h:
        xe = float(np.interp(t, [p[0] for p in CUBE_DATA], [p[1] for p in CUBE_DATA]))
        w("| %.1f | %.2f | %.2f | %.3f | %.2f | %.3f |" % ((t, xe) + ritter(xe / t) + (uf, dep)))
    w()
    w("The lane is just upstream of the cube, where the cube backs the water up (deeper and slower")
    w("than the open stream Ritter's solution describes), so the two tell the size of the gap, not")
    w("which of a faster stream and a lighter contact the runs lack.")
    w()


# Which of the two: the runs' stream where no cube backs it up (the cube's start, once it has
# moved on) against Ritter's there; and the experiment's cube against Ritter's stream at its face.
rows_s = []  # (t, (speed, depth)) of the open stream within 1.5 dp of x = CUBE_FACE_X
if lane_runs:
    lab_s, d_s = lane_runs[-1]
    dp_s = summary(d_s)["dp"]
    for t in (0.9, 1.0, 1.1, 1.2):
        flow = flow_in(d_s, t, lambda x: (abs(x[:, 0] - CUBE_FACE_X) < 1.5 * dp_s) & (x[:, 1] > 0.05)
                       & (x[:, 1] < 0.65))
        if flow:
            rows_s.append((t, flow))
if rows_s:
    w("*The open stream* where the cube started (x = %.1f m, the cube gone downstream; %s)," % (
        CUBE_FACE_X, lab_s))
    w("across the channel (0.05-0.65 m), against Ritter's there. The run's depth is to the top")
    w("particles' centres, over the DBC floor's stand-off; Ritter's to the free surface:")
    w()
    w("| t (s) | run's speed (m/s) | Ritter's u (m/s) | run / Ritter | run's depth (m) | Ritter's depth (m) |")
    w("|---|---|---|---|---|---|")
    ratios = []
    for t, (u, dep) in rows_s:
        ur, hr = ritter((CUBE_FACE_X - 3.5) / t)
        ratios.append(u / ur)
        w("| %.1f | %.2f | %.2f | %.3f | %.3f | %.3f |" % (t, u, ur, u / ur, dep, hr))
    w()
    # the experiment's cube while it slides fastest, against Ritter's stream at its upstream face
    te, xe = (np.array(a) for a in zip(*[(t, x) for t, x in CUBE_DATA if 1.05 <= t <= 1.34]))
    v_exp = float(np.polyfit(te, xe, 1)[0])
    u_face, h_face = (float(np.mean(a)) for a in ritter((xe - CUBE_L / 2) / te))
    slip = u_face - v_exp
    # the drag on the upstream face wet to the stream's depth, and to the cube's top (run-up)
    drag_lo, drag_hi = (0.5 * 1000 * CD_CUBE * CUBE_L * wet * slip ** 2 for wet in (h_face, CUBE_L))
    weight = CUBE_M * 9.81
    bt_s, bx_s = body_track(d_s, "x")
    behind = [float(np.interp(t, bt_s, bx_s)) - CUBE_L / 2 - CUBE_FACE_X for t, _ in rows_s]
    w("The run's open stream is within %.0f %% of Ritter's (%.3f-%.3f): at this dp the stream, %.1f-%.1f m" % (
        100 * max(abs(r - 1) for r in ratios), min(ratios), max(ratios), min(behind), max(behind)))
    w("behind the cube's upstream face, is the ideal one: a slower stream is not what holds the runs'")
    w("cube back. The experiment's cube, from t = 1.05 to 1.34 s, slides at")
    w("%.2f m/s (least-squares slope), %.0f %% of the speed of Ritter's stream at its upstream face" % (
        v_exp, 100 * v_exp / u_face))
    w("(%.2f m/s, %.3f m deep; an upper bound for a real stream): a slip of %.2f m/s, whose drag" % (
        u_face, h_face, slip))
    w("(Cd = %g) is %.1f N with the face wet to the stream's depth, %.1f N wet to the cube's top" % (
        CD_CUBE, drag_lo, drag_hi))
    w("(the water runs up it). Sliding steadily, the floor's friction (mu = %.2f) can then take" % MU_FLOOR)
    w("%.0f-%.0f N: the floor carries at most %.0f-%.0f %% of the cube's %.1f N weight, the water the rest" % (
        drag_lo / MU_FLOOR, drag_hi / MU_FLOOR, 100 * drag_lo / MU_FLOOR / weight,
        100 * drag_hi / MU_FLOOR / weight, weight))
    w("(or the cube is not sliding but tumbling, which x(t) alone does not tell). That is the contact")
    w("the runs have to reproduce; the film under the cube (fsi.seepage) is the stage for it.")
    w()


def floor_cushion(d, t):
    """On the snapshot at t: over 0.3-0.6 m upstream of the cube, across the channel, the top
    layer of floor particles' mean density and pressure, the lowest fluid particle above the
    floor (in dp) and the flow's depth (95th percentile of z) with its hydrostatic pressure."""
    dp = summary(d)["dp"]
    bt, bx = body_track(d, "x")
    x, kind, p, rho = snapshot(d, t, ("position", "kind", "pressure", "density"))
    cx = np.interp(t, bt, bx)
    lane = (x[:, 0] > cx - 0.6) & (x[:, 0] < cx - 0.3)
    top = lane & (kind == 1) & (abs(x[:, 2] + 0.5 * dp) < 0.25 * dp) & (x[:, 1] > 0) & (x[:, 1] < 0.7)
    fl = lane & (kind == 0)
    depth = np.percentile(x[fl, 2], 95)
    return rho[top].mean(), p[top].mean(), x[fl, 2].min() / dp, depth, 1000 * 9.81 * depth


cushion_runs = [(lab, d) for which, lab, d in tracks if which == "clamp_a02_seep_h"][-1:]
for lab, d in cushion_runs:
    t_c = 1.5
    rho_b, p_b, zmin, depth, p_h = floor_cushion(d, t_c)
    w("*The DBC floor's cushion* (%s, dp = %s m, t = %.1f s, 0.3-0.6 m upstream of the cube): the" % (
        CANELAS_SETTINGS["clamp_a02_seep_h"][0], summary(d)["dp"], t_c))
    w("floor's top layer of particles has density %.2f kg/m^3 and pressure %.0f Pa, the water over it is" % (
        rho_b, p_b))
    w("%.3f m deep (hydrostatic pressure at the floor %.0f Pa), and its lowest particle is %.1f dp above" % (
        depth, p_h, zmin))
    w("the floor (%.0f %% of the depth). A floor particle that starts dry, at rho0, gains by continuity" % (
        100 * zmin * summary(d)["dp"] / depth))
    w("the fluid's kernel sum sum m W once the flow covers it (d rho_b/dt = sum m_j (u_b - u_j) . grad W is the time")
    w("derivative of that sum for a particle at rest): so the flow stands off where that sum is small,")
    w("a layer of the flow's depth with no water in it, under the stream that meets the cube.")
    w()

# An mDBC floor has no such cushion (the fluid sits dp/2 off it): boundary.mdbc moved from the
# cube's particles to the walls' (the cube DBC), the tank given the layers mDBC needs, each run
# stopped past the data. With the chosen settings, and unclamped (the mDBC walls of spheric2.json).
MDBC_FLOOR = ["pipeline.rates[1].on=\"walls\"", "particles[0].layers=3", STOP_PAST_DATA]
# key -> (label, --set before MDBC_FLOOR, --set after it)
FLOOR_SETS = [("clamp_a02_seep_h", CANELAS_SETTINGS["clamp_a02_seep_h"] + ([],)),
              ("a02_seep_h", ("unclamped, alpha 0.02, fsi.seepage, rim at h",
                              CANELAS_SETTINGS["clamp_a02_seep_h"][1][1:], [])),
              ("clamp_a02_seep_h_floor", ("the clamp, alpha 0.02, fsi.seepage, rim at h, sph.density_floor",
                                          CANELAS_SETTINGS["clamp_a02_seep_h"][1], [DENSITY_FLOOR])),
              ("clamp_a02_seep_h_vb0_floor", (CANELAS_SETTINGS["clamp_a02_seep_h_vb0_floor"][0],
                                              CANELAS_SETTINGS["clamp_a02_seep_h_vb0_floor"][1], [DENSITY_FLOOR]))]
# the same with the walls' density cloned from the ghost node plus the hydrostatic difference
# (boundary.mdbc's extrapolate "hydrostatic") in place of the gradient's extrapolation
MDBC_HYDROSTATIC = "pipeline.rates[1].extrapolate=\"hydrostatic\""
FLOOR_SETS += [(which + "_hyd", (lab + ", mDBC hydrostatic", sets + [MDBC_HYDROSTATIC], after))
               for which, (lab, sets, after) in FLOOR_SETS]


def removals(d):
    """Each 'left the domain' report in a run's log: (t, z of the first particle it names)."""
    return [(t, x[2]) for t, _, how, x in guard_reports(d) if how.startswith(REMOVAL_REASONS[0][0])]


def removed_by_reason(d):
    """The guard's removals in a run's log, summed by reason: [(reason, count)] of those with any."""
    reports = guard_reports(d)
    counts = [(label, sum(n for _, n, how, _ in reports if how.startswith(key))) for key, label in REMOVAL_REASONS]
    return [(label, c) for label, c in counts if c]


def removals_under_floor(d):
    """Of a run's removal reports, how many name a first particle under z = 0, and how many there are."""
    zs = [z for _, z in removals(d)]
    return sum(z < 0 for z in zs), len(zs)


def first_loss(d):
    """The time (s) of the first removal report in a run's log, or None."""
    r = removals(d)
    return r[0][0] if r else None


def fluid_at(d, t):
    """Positions, velocities and densities of the fluid in the run's snapshot at t."""
    kind, pos, vel, rho = snapshot(d, t, ("kind", "position", "velocity", "density"))
    fl = kind == 0
    return pos[fl], vel[fl], rho[fl]


def below_floor_motion(pos, vel):
    """Median z velocity (m/s) of the fluid under z = 0 among pos, vel (one snapshot's fluid),
    and its median distance (m) behind the front (the largest fluid x)."""
    under = pos[:, 2] < 0
    return float(np.median(vel[under, 2])), float(np.median(pos[:, 0].max() - pos[under, 0]))


def seepers_back(d, t_late, t_early):
    """The fluid particles more than 5 mm under z = 0 at snapshot t_late, as they were at
    t_early: their count and median z, z velocity, fluid neighbours within 2h and pressure,
    and the mean pressure of the wall particles within 2h of them; None if there are none."""
    r2h = 2 * summary(d)["h"]
    lid, lkind, lpos = snapshot(d, t_late, ("id", "kind", "position"))
    ids = lid[(lkind == 0) & (lpos[:, 2] < -0.005)]
    if not len(ids):
        return None
    eid, kind, pos, vel, prs = snapshot(d, t_early, ("id", "kind", "position", "velocity", "pressure"))
    rows = []
    for i in np.flatnonzero(np.isin(eid, ids)):
        near = np.linalg.norm(pos - pos[i], axis=1) < r2h
        near[i] = False
        wall = near & (kind == 1)
        rows.append((pos[i, 2], vel[i, 2], (near & (kind == 0)).sum(), prs[i],
                     prs[wall].mean() if wall.any() else 0.0))
    a = np.array(rows)
    return {"n": len(rows), "z": np.median(a[:, 0]), "vz": np.median(a[:, 1]), "nf": np.median(a[:, 2]),
            "p": np.median(a[:, 3]), "pw": a[:, 4].mean()}


def stage_share(d, name):
    """A stage's share of the run's wall time (from summary.json)."""
    s = summary(d)
    return sum(st["wall_s"] for st in s.get("stages", []) if st["stage"] == name) / s["wall_s"]


floor_runs = [(which, lab, run("canelas1", "canelas1_dbc_mdbcw_%s_dp%s" % (which, dp0),
                               ["dp=%s" % dp0] + sets + MDBC_FLOOR + after))
              for which, (lab, sets, after) in FLOOR_SETS]
floor_runs = [(which, lab, d) for which, lab, d in floor_runs if status(d)[0] != "missing"]


def under_floor(z):
    """Fluid under the floor's surface z = 0, and past its first particle
    layer (z = -dp/2: through the wall, not only pressed onto it)."""
    return int((z < 0).sum()), int((z < -0.5 * float(dp0)).sum())


if floor_runs:
    dbc_floor = next((d for which, _, d in tracks
                      if which == "clamp_a02_seep_h" and summary(d)["dp"] == float(dp0)), None)
    w("*An mDBC floor* (no cushion: the fluid sits dp/2 off it): the cube's particles DBC, boundary.mdbc")
    w("on the walls' instead, `%s`, at dp = %s m. *First lost*: when fluid first" % ("`, `".join(MDBC_FLOOR), dp0))
    w("left the domain (through the floor: the domain ends 0.2 m below it).")
    w()
    w("*Fluid rho min*: the smallest fluid density in the snapshot before the first loss (the last")
    w("snapshot when none is lost); *below the floor*: fluid under z = 0 in the last snapshot, and of it")
    w("past the floor's first particle layer (z = -dp/2), through the wall rather than pressed onto it.")
    w()
    w("| settings | status | simulated to (s) | x(t) RMS vs data (m) | lag (s) | fluid lost | first lost (s) | fluid rho min (kg/m^3) | below the floor / past its first layer | boundary.mdbc's share of the wall time | wall s |")
    w("|---|---|---|---|---|---|---|---|---|---|---|")
    last_fluid = {}  # run dir -> its last snapshot's fluid (positions, velocities, densities)
    for _, lab, d in floor_runs:
        st, wall, _ = status(d)
        rms, lag, _ = cube_track(d)
        t0 = first_loss(d)
        times = snapshot_times(d)
        t_rho = max(t for t in times if t0 is None or t < t0)
        last_fluid[d] = fluid_at(d, times[-1])
        rho_min = float((last_fluid[d] if t_rho == times[-1] else fluid_at(d, t_rho))[2].min())
        below = "%d / %d" % under_floor(last_fluid[d][0][:, 2])
        w("| %s | %s | %.2f | %s | %s | %d | %s | %.0f (t = %.2f s) | %s | %.0f %% | %.0f |" % (
            lab, st, summary(d)["t_end"], rms, lag, summary(d).get("n_lost", 0),
            "-" if t0 is None else "%.2f" % t0, rho_min, t_rho, below, 100 * stage_share(d, "boundary.mdbc"), wall))
    w()
    for _, lab, d in floor_runs:
        ck = os.path.join(d, "checkpoint.h5")  # the guard's last good state
        if status(d)[0] == "unphysical" and os.path.exists(ck):
            import h5py
            with h5py.File(ck, "r") as f:
                fl = f["fields/kind/c0"][:] == 0
                rho_min = float(f["fields/density/c0"][:][fl].min())
                below = int((f["fields/position/c2"][:][fl] < 0).sum())
                t_ck = float(f.attrs["t"])
            msg = summary(d).get("message", "")
            why = ("more fluid lost than guard.max_lost_fraction allows: %s" % ", ".join(
                "%d %s" % (c, label) for label, c in removed_by_reason(d))
                   if "max_lost_fraction" in msg else
                   "the time step fell below its floor" if "time step" in msg else msg.split(";")[0])
            w("With %s the run was stopped at t = %.2f s (%s); in its" % (lab, summary(d)["t_end"], why))
            w("last good state (t = %.3f s) %d fluid particles are below the floor and the smallest fluid" % (
                t_ck, below))
            w("density is %.0f kg/m^3. The clamp gives a wall particle p = 0 wherever the fluid at its ghost" % rho_min)
            w("node is at or below rho0, and a stretched tongue is far below it (the table's smallest density")
            w("before the first loss), so nothing pushes back a tongue falling onto the floor, where a DBC")
            w("floor's density rises by continuity as the fluid comes near.")
            w()
    floored = [(lab, d) for which, lab, d in floor_runs if which.endswith("_floor") and status(d)[0] == "done"]
    if floored:
        w("With sph.density_floor (the rows so named) the clamped runs reach t = %s s: the stored" % (
            " and ".join("%.2f" % summary(d)["t_end"] for _, d in floored)))
        w("deficit is what brought the run above to a halt. Fluid still goes through the floor (%s lost):" % (
            " and ".join("%d" % summary(d).get("n_lost", 0) for _, d in floored)))
        w("the deficit is not the whole of the leak. In the last snapshot the fluid under the floor")
        for lab, d in floored:
            vz, behind = below_floor_motion(*last_fluid[d][:2])
            w("(%s) sinks at %.2f m/s (median) and lies %.2f m (median) behind the front," % (lab, vz, behind))
        w("a slow seepage into the wall's lattice, not a tongue falling through it.")
        lab0, d0 = floored[0]
        tr = seepers_back(d0, 0.7, 0.45)
        if tr:
            w("Followed back (%s): the %d fluid particles more than 5 mm under the floor at t = 0.70 s" % (lab0, tr["n"]))
            w("were, at 0.45 s, %.1f mm above it (median: the first layer is at dp/2 = %.0f mm), sinking" % (
                1e3 * tr["z"], 500 * summary(d0)["dp"]))
            w("at %.2f m/s, under water: %.0f fluid neighbours within 2h (median), pressure %.0f Pa, and the" % (
                tr["vz"], tr["nf"], tr["p"]))
            w("wall particles within 2h of them at %.0f Pa (mean), %s the fluid's own: the mDBC wall, whose" % (
                tr["pw"], "below" if tr["pw"] < tr["p"] else "not far above"))
            w("density is extrapolated from that water, does not rise to stop the lowest layer's fall (a DBC")
            w("wall's would, by its own continuity).")
        w()
    unclamped = [d for which, _, d in floor_runs if which == "a02_seep_h" and status(d)[0] == "done"]
    if unclamped and dbc_floor:
        (rms_u, lag_u, _), (rms_d, lag_d, _) = (cube_track(d) for d in (unclamped[0], dbc_floor))
        w("Unclamped over the mDBC floor nothing is lost, but the cube is %s s late (RMS %s m) where over the" % (
            lag_u, rms_u))
        w("DBC floor with the clamp it is %s s late (RMS %s m): at this dp the mDBC floor does not bring the cube nearer the data." % (
            lag_d, rms_d))
        w()
    # boundary.mdbc's two extrapolations side by side, setting by setting
    by_key = {which: (lab, d) for which, lab, d in floor_runs}
    hyd_pairs = [(by_key[k[:-4]][0], by_key[k][1], by_key[k[:-4]][1]) for k in by_key
                 if k.endswith("_hyd") and k[:-4] in by_key and status(by_key[k][1])[0] in ("done", "unphysical")]

    def how_far(d):
        """A run's status and end, for the sentence below."""
        return "%s at %.2f s" % (status(d)[0], summary(d)["t_end"])
    if hyd_pairs:
        w("*mDBC hydrostatic* (the rows so named, `%s`): each wall particle's density is the" % MDBC_HYDROSTATIC)
        w("ghost node's plus the hydrostatic difference rho0 g . n / c0^2, where the case's extrapolates along")
        w("the fluid's density gradient. Fluid lost, and under the floor at the end (of it past the first")
        w("particle layer), against the gradient's:")
        w("%s." % "; ".join("%s: %d and %d (%d) against %d and %d (%d) (%s against %s)" % (
            lab, summary(dh).get("n_lost", 0), *under_floor(last_fluid[dh][0][:, 2]),
            summary(dg).get("n_lost", 0), *under_floor(last_fluid[dg][0][:, 2]),
            how_far(dh), how_far(dg)) for lab, dh, dg in hyd_pairs))
        w()

# The Qiu block starts on the floor under 52 mm of water: lifted off by the film or not at all.
QIU_SEEP = ["pipeline.rates[5]={\"stage\":\"fsi.seepage\",\"rim_offset\":0.5}"]
QIU_SEEP_H = ["pipeline.rates[5]={\"stage\":\"fsi.seepage\",\"rim_offset\":%r}" % (
    json.load(open(page_case("qiu_floating")))["physics"]["h_over_dp"])]
w("### Water under a resting body: the Qiu floating block with fsi.seepage")
w()
w("qiu_floating.json (mDBC body particles, Wendland) as shipped and with `%s` (rim at h), or" % QIU_SEEP_H[0])
w("`rim_offset` 0.5 (rim at dp/2): the block")
w("(relative density 0.8) starts on the floor of a tank with 52 mm of water and, in the")
w("experiment, rises to float. Its centre's z(t) against the data (compare_track.py).")
w()
w("| settings | dp (m) | status | wall s | threads | z(t) RMS vs data (m) | highest z (m) |")
w("|---|---|---|---|---|---|---|")
qiu_tracks, qiu_rms = [], {}
for dp in SEL["CHOICE_QIU_DPS"].split():
    for lab, key, sets in (("as the case", "case", []), ("fsi.seepage, rim at dp/2", "seep", QIU_SEEP),
                           ("fsi.seepage, rim at h", "seep_h", QIU_SEEP_H)):
        d = run("qiu_floating", "qiu_floating_%s_dp%s" % (key, dp), ["dp=%s" % dp] + sets)
        st, wall, _ = status(d)
        rms, top = "", ""
        if st == "done":
            rms = qiu_track(d, DATA, "qiu_floating")
            top = "%.4f" % body_track(d, "z")[1].max()
            qiu_tracks.append(("%s, dp %s" % (lab, dp), d))
            qiu_rms[(lab, dp)] = float(rms.split()[0])
        w("| %s | %s | %s | %.0f | %s | %s | %s |" % (lab, dp, st, wall, summary(d).get("threads", ""), rms, top))
w()


def qiu_plot(png):
    fig, ax = subplots(figsize=(7, 3.6))
    rows = list(csv.DictReader(open(qiu_data(DATA, "qiu_floating"))))
    ax.plot([float(r["t_s"]) for r in rows], [float(r["z_m"]) for r in rows], "ko", ms=3, label="experiment")
    for label, d in qiu_tracks:
        t, z = body_track(d, "z")
        ax.plot(t, z, lw=1, label=label)
    label_axes(ax, "t (s)", "z of the block's centre (m)", "Qiu floating block released from the floor", 7)
    doc.figure(fig, IMG, png, "the Qiu block with and without fsi.seepage")


if qiu_tracks:
    qiu_plot("choices_qiu.png")
    w("Without the film the block stays on the floor: the water above it presses it down and")
    w("nothing presses up on its bottom face. With it the block rises as in the experiment.")
    w()

# The Qiu sinking cube at three dp: how its error goes with the number of
# body particles across it, and how fast it starts falling.
SINK = json.load(open(page_case("qiu_sinking")))
SINK_RHO = SINK["materials"][SINK["bodies"][0]["material"]]["density"] / SINK["physics"]["rho0"]
SINK_L = SINK["bodies"][0]["size"][0]
SINK_T = 0.078  # s: the data's third point, early in the fall
SINK_TARGET = 0.003  # m, issue 5's bound on the sinking cube's RMS
SINK_MOVE_DP = "0.004"  # the dp of the moved-cube runs (the case's own; its lattice matched)
SINK_MOVES = [(1, 1), (-1, 0)]  # mm along x and y
LATTICE_TOL = 0.02  # body spacing within 2 % of dp: matched to the fluid's (dem_case.c LATTICE_TOLERANCE)


def body_lattice(dp):
    """The sinking cube's particles along a side (clump.c rounds to the
    nearest whole number) and their spacing over dp."""
    n = max(1, math.floor(SINK_L / dp + 0.5))  # as lround, which rounds halves up
    return n, SINK_L / n / dp


def lattice_matched(dp):
    """Whether the sinking cube's lattice at dp is the fluid's, within LATTICE_TOL."""
    return abs(body_lattice(dp)[1] - 1) <= LATTICE_TOL


w("### The Qiu sinking cube against dp")
w()
w("qiu_sinking.json as shipped (mDBC body and wall particles, relative density %.2f, unconfirmed) at" % SINK_RHO)
w("several dp: z(t) RMS against the data (compare_track.py, the fsi section's measure); *lag*: by how")
w("much the run is late (negative: early) in first falling 10 mm, and the RMS with the run moved by")
w("it. *Fallen at %.3f s*: the fall by the data's third point, and the acceleration that would give" % SINK_T)
w("it from rest, 2 dz / t^2; *Ca*: the added-mass coefficient that acceleration would imply, a = g (s - 1)")
w("/ (s + Ca), s the relative density, were there no drag (0: a fluid with no inertia). The drag is not")
w("small by then (the cube has about half its final speed), so Ca lumps the two: a figure to compare")
w("the runs with the experiment by, not the cube's added mass. *Particles across*: the cube's side over")
w("dp, and the body's own lattice: the clump fills the side with a whole number of particles (the")
w("nearest), so where the side is no whole multiple of dp its spacing is not the fluid's (the run's log")
w("gives it, and the dp that would match where it is more than %g %% off: docs/case-format.md, bodies)." % (
    100 * LATTICE_TOL))
w("*Fluid starts*: the mean distance")
w("from the cube's faces of the first fluid particles outside it at t = 0 (the log's; 0.5 dp when its faces")
w("lie half-way between the fluid's lattice planes): the gap the removal of the fluid inside leaves,")
w("which also changes with dp and which the fluid closes as the cube starts to fall.")
w()
w("| dp (m) | particles across (body lattice: n, spacing / dp) | fluid starts (dp, mm) | status | wall s | z(t) RMS (m) | lag (s) "
  "| RMS with the lag removed (m) | fallen at %.3f s (mm) | 2 dz / t^2 (m/s^2) | Ca |" % SINK_T)
w("|---|---|---|---|---|---|---|---|---|---|---|")
sink_d = np.array([[float(r["t_s"]), float(r["z_m"])] for r in csv.DictReader(open(qiu_data(DATA, "qiu_sinking")))])


def ca_of(acc):
    return added_mass(acc, SINK_RHO)


dz = fall_at(sink_d[:, 0], sink_d[:, 1], SINK_T)
exp_ca = ca_of(2 * dz / SINK_T ** 2)
w("| experiment | | | | | | | | %.1f | %.2f | %.2f |" % (1e3 * dz, 2 * dz / SINK_T ** 2, exp_ca))


def sink_run(label, name, dp, sets, long_run):
    """One sinking-cube run's row; its (RMS, Ca) when done, else its status."""
    d = run("qiu_sinking", name, ["dp=%s" % dp] + sets,
            ["--checkpoint-every", "600"] if long_run else [], partial_ok=long_run)
    st, wall, _ = status(d)
    lattice = "%.1f (%d, %.3f)" % (SINK_L / float(dp), *body_lattice(float(dp)))
    if st != "done":
        if long_run and (ck := checkpoint_state(d)):  # not finished: how far it has come
            st = "%s (checkpoint at t = %.2f s)" % ("running or stopped" if st == "missing" else st, ck[0])
        w("| %s | %s | | %s | | | | | | | |" % (label, lattice, st))
        return st
    rms, lag, rms_lag = qiu_track(d, DATA, "qiu_sinking", lag_d=0.01)
    t, z = body_track(d, "z")
    fz = fall_at(t, z, SINK_T)
    acc = 2 * fz / SINK_T ** 2
    gap = start_gap(d)
    w("| %s | %s | %.2f, %.1f | %s | %.0f | %s | %s | %s | %.1f | %.2f | %.2f |" % (
        label, lattice, gap, 1e3 * gap * float(dp), st, wall, rms, lag, rms_lag, 1e3 * fz, acc, ca_of(acc)))
    return float(rms.split()[0]), ca_of(acc)


sink_rms, sink_ca, sink_missing = [], [], []
for dp in SEL["CHOICE_SINK_DPS"].split():
    # most of an hour or more below 0.004: checkpointed, continued with REUSE
    r = sink_run(dp, "qiu_sinking_case_dp%s" % dp, dp, [], float(dp) < 0.004)
    if isinstance(r, str):
        sink_missing.append("dp %s: %s" % (dp, r))
    else:
        sink_rms.append((float(dp), r[0]))
        sink_ca.append(r[1])
# The same dp with the cube moved sideways by a fraction of dp: the body's lattice is unchanged, the
# fluid's planes fall elsewhere against its faces (the start gap changes): how much that alone moves
# the RMS. (1, 1) mm puts its x and y faces on the fluid's planes, (-1, 0) half-way between them.
sink_pos = SINK["bodies"][0]["position"]
moved = []
for mx, my in SINK_MOVES:
    r = sink_run("%s, the cube moved (%g, %g) mm in (x, y)" % (SINK_MOVE_DP, mx, my),
                 "qiu_sinking_dx%gdy%gmm_dp%s" % (mx, my, SINK_MOVE_DP), SINK_MOVE_DP,
                 ["bodies[0].position=[%g,%g,%g]" % (sink_pos[0] + 1e-3 * mx, sink_pos[1] + 1e-3 * my, sink_pos[2])],
                 False)
    if not isinstance(r, str):
        moved.append(((mx, my), r[0]))
w()
base = dict(sink_rms).get(float(SINK_MOVE_DP))
if moved and base is not None:
    w("Moving the cube sideways at dp %s, its lattice the same and the fluid's planes elsewhere against its" % (
        SINK_MOVE_DP))
    ms = sorted((d, r) for d, r in sink_rms if lattice_matched(d))
    steps = [1e3 * abs(r2 - r1) for (_, r1), (_, r2) in zip(ms, ms[1:])]
    w("faces, moves the RMS from %.1f mm to %s%s." % (1e3 * base, ", ".join(
        "%.1f (%g, %g mm; %+.1f)" % (1e3 * r, mx, my, 1e3 * (r - base)) for (mx, my), r in moved),
        "; from one matched dp to the next it changes by %.1f-%.1f mm" % (min(steps), max(steps)) if steps else ""))
    fine = [r for d, r in sink_rms if d <= float(SINK_MOVE_DP)] + [r for _, r in moved]
    w("From dp %s down the %d runs, placements included, lie between %.1f and %.1f mm: at these dp where the" % (
        SINK_MOVE_DP, len(fine), 1e3 * min(fine), 1e3 * max(fine)))
    w("cube's faces fall against the fluid's lattice sets the RMS as much as dp does, and one run's figure")
    w("does not tell whether the %g mm target is met." % (1e3 * SINK_TARGET))
    w()
if sink_rms:  # the target on the finest run done, and what is not done yet beside it
    doc.target("qiu_sinking z(t), mDBC (dp %g m, the finest done of %s)" % (sink_rms[-1][0], SEL["CHOICE_SINK_DPS"]),
               "RMS <= %g mm" % (1e3 * SINK_TARGET),
               "; ".join(["dp %g: %.4f m" % r for r in sink_rms] + sink_missing),
               "met" if sink_rms[-1][1] <= SINK_TARGET else "NOT met")
if len(sink_rms) >= 2:
    by_dp = sorted(sink_rms, reverse=True)  # coarsest first
    if all(r2 < r1 for (_, r1), (_, r2) in zip(by_dp, by_dp[1:])):
        w("The RMS falls with dp.")
    else:
        w("The RMS does not fall steadily with dp: %s." % ", ".join("%.1f mm at %g" % (1e3 * r, dp) for dp, r in by_dp))
    # the line through the runs whose body lattice is the fluid's: the others differ in more than dp
    matched = [(dp, r) for dp, r in by_dp if lattice_matched(dp)]
    odd = [dp for dp, _ in by_dp if not lattice_matched(dp)]
    if len(matched) >= 2:
        b, a = np.polyfit([x for x, _ in matched], [y for _, y in matched], 1)
        w("A straight line through the runs whose body lattice is the fluid's (spacing within %g %% of dp; %s)" % (
            100 * LATTICE_TOL, "two points" if len(matched) == 2 else "%d points, least squares" % len(matched)))
        w("reaches the %g mm target at %s.%s" % (
            1e3 * SINK_TARGET, "dp = %.4f m, %.1f particles across the cube" % (
                (SINK_TARGET - a) / b, SINK_L * b / (SINK_TARGET - a)) if b > 0 and SINK_TARGET > a else "no dp",
            " Left out: %s." % ", ".join("dp %g (the body's spacing %.3f dp)" % (dp, body_lattice(dp)[1])
                                        for dp in odd) if odd else ""))
        # How far a run whose lattice is off lies from the matched runs either side of it, against
        # how far the matched runs themselves lie from their line (the start gap differs too)
        resid = [abs(r - (a + b * dp)) for dp, r in matched]
        up = sorted(matched)  # finest first, for np.interp
        inside = [(dp, r) for dp, r in by_dp if dp in odd and up[0][0] < dp < up[-1][0]]
        if inside:
            w("The matched runs lie within %.1f mm of that line. Against the matched runs either side (interpolated" % (
                1e3 * max(resid)))
            w("linearly in dp): %s." % "; ".join(
                "dp %g, the body's spacing %.3f dp: %.1f mm where they give %.1f (%+.1f)" % (
                    dp, body_lattice(dp)[1], 1e3 * r, 1e3 * np.interp(dp, *zip(*up)),
                    1e3 * (r - np.interp(dp, *zip(*up)))) for dp, r in inside))
    by_n = {}
    for dp, r in by_dp:
        by_n.setdefault(body_lattice(dp)[0], []).append("%.1f mm at dp %g" % (1e3 * r, dp))
    if any(len(v) > 1 for v in by_n.values()):
        w("By the body's particles across (the lattice's n): %s." % "; ".join(
            "%d: %s" % (n, ", ".join(v)) for n, v in sorted(by_n.items())))
    if all(c < exp_ca for c in sink_ca):
        w("Every run with the cube where the case puts it starts falling faster than the cube in the")
        w("experiment (its Ca below the data's): the fluid holds the cube back less, with a few particles")
        w("across it, than water holds the real one.")
    w()

# SPHERIC Test 2's front is late too (the fluid section: P1 peaks late); it already runs
# alpha 0.02 (Wendland, mDBC walls), so the clamp is what is left to try. sph.eos is rates[2].
SPHERIC_DP = SEL["CHOICE_SPHERIC_DP"]
w("### SPHERIC Test 2 with the paper's clamp, or without the wall viscosity")
w()
w("spheric2.json (Wendland, alpha 0.02, mDBC walls, unclamped) at dp = %s m as shipped and with" % SPHERIC_DP)
w("`pipeline.rates[2].clamp=true` (and with it `pipeline.after_step=[\"sph.density_floor\"]`), or with")
w("`pipeline.rates[3].visc_boundary=0` (below: what it does to the front); figures as in the fluid section (compare_spheric2.py), over 0-2 s. A coarse")
w("test: the targets are at dp <= 0.02 m. The peak is the largest P1 before 1 s (as in the fluid")
w("section); *first above 3 kPa*: when the impact arrives, whatever spike follows.")
w()
exp_pr = [ln.split() for ln in open(os.path.join(DATA, "spheric-test2", "pressure.tsv")) if not ln.startswith("#")]
exp_t = np.array([float(c[0]) for c in exp_pr if len(c) > 1])
exp_p1 = np.array([float(c[1]) for c in exp_pr if len(c) > 1])


def first_above(t, p, level=3000.0):
    """When p first exceeds level (Pa): the impact's arrival, whatever the peak does; nan if never."""
    above = np.flatnonzero(p > level)
    return float(t[above[0]]) if len(above) else float("nan")


exp_rise = first_above(exp_t, exp_p1)
# key -> (table label, the run as the prose names it, --set list)
SPHERIC_SETS = {"case": ("as the case", "case's", []),
                "clamp": ("the paper's clamp", "clamped", ["pipeline.rates[2].clamp=true"]),
                "vb0": ("no artificial viscosity with the walls", "no-wall-viscosity",
                        ["pipeline.rates[3].visc_boundary=0"]),
                "clamp_floor": ("the paper's clamp, sph.density_floor", "clamped run with the density floor",
                                ["pipeline.rates[2].clamp=true", "pipeline.after_step=[\"sph.density_floor\"]"])}
# the same with the mDBC walls' densities cloned from the ghost nodes (boundary.mdbc, extrapolate "hydrostatic")
for _k in ("case", "clamp_floor"):
    SPHERIC_SETS[_k + "_hyd"] = (SPHERIC_SETS[_k][0] + ", mDBC hydrostatic", SPHERIC_SETS[_k][1] + " hydrostatic-mDBC",
                                 SPHERIC_SETS[_k][2] + [MDBC_HYDROSTATIC])
sph = [(lab, run("spheric2", "spheric2_%s_dp%s" % (lab, SPHERIC_DP), ["dp=%s" % SPHERIC_DP] + sets))
       for lab, (_, _, sets) in SPHERIC_SETS.items()]
sph_done = [(lab, d) for lab, d in sph if status(d)[0] != "missing"]  # a run the guard stopped: over its span
w("| settings | status | simulated to (s) | H2 RMS (m) | H4 RMS (m) | P1 peak time - exp (s) | P1 peak (kPa) / exp | P1 first above 3 kPa (s) | wall s |")
w("|---|---|---|---|---|---|---|---|---|")


def probes(d):
    """A run's probes.csv as arrays by column."""
    rows = list(csv.DictReader(open(os.path.join(d, "probes.csv"))))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def p1_rise(d):
    """When the run's P1 first exceeds 3 kPa (first_above)."""
    P = probes(d)
    return first_above(P["t"], P["P1"])


if sph_done:
    rise = {lab: p1_rise(d) for lab, d in sph_done}
    out = subprocess.check_output([sys.executable, os.path.join(HERE, "compare_spheric2.py"),
                                   os.path.join(DATA, "spheric-test2"), os.path.join(IMG, "choices_spheric2.png")]
                                  + ["%s=%s" % (lab, d) for lab, d in sph_done]).decode()
    rms_by = {}  # key -> (H2 RMS, H4 RMS)
    for line in out.splitlines():
        r = json.loads(line)
        rms_by[r["run"]] = (r["H2_rms_m"], r["H4_rms_m"])
        d = dict(sph_done)[r["run"]]
        st, wall, _ = status(d)
        w("| %s | %s | %.3g | %.4f | %.4f | %+.3f | %.3g / %.3g | %.3f | %.0f |" % (
            SPHERIC_SETS[r["run"]][0], st, r["t_end"],
            r["H2_rms_m"], r["H4_rms_m"], r["P1_peak_dt"], r["P1_peak_Pa"] / 1e3, r["P1_peak_Pa_exp"] / 1e3,
            rise[r["run"]], wall))
    w()
    w("The experiment's P1 first exceeds 3 kPa at t = %.3f s." % exp_rise)
    if "case" in rms_by and "vb0" in rms_by:
        w("Without the wall viscosity, over 0-2 s: H2's RMS %.4f m against the case's %.4f, H4's %.4f against %.4f." % (
            rms_by["vb0"][0], rms_by["case"][0], rms_by["vb0"][1], rms_by["case"][1]))
    if "case" in rise and "clamp" in rise:
        w("The clamp moves the impact's arrival by %+.3f s." % (rise["clamp"] - rise["case"]))
    if "clamp_floor" in rms_by and "case" in rms_by:
        d_cf = dict(sph_done)["clamp_floor"]
        w("With sph.density_floor (see canelas1 above) the clamped run reaches t = %.2f s%s, with %d fluid" % (
            summary(d_cf)["t_end"], " (without it: %.2f s)" % summary(dict(sph_done)["clamp"])["t_end"]
            if "clamp" in rms_by else "", summary(d_cf).get("n_lost", 0)))
        n_under, n_rep = removals_under_floor(d_cf)
        w("particles lost (in %d of the log's %d removals under the floor: through the mDBC floor, as over" % (
            n_under, n_rep))
        w("canelas1's mDBC floor below): H2's RMS %.4f m" % rms_by["clamp_floor"][0])
        w("against the case's %.4f, H4's %.4f against %.4f." % (
            rms_by["case"][0], rms_by["clamp_floor"][1], rms_by["case"][1]))
    for lab in [k for k in rms_by if k.endswith("_hyd") and k[:-4] in rms_by]:
        dh, dg = dict(sph_done)[lab], dict(sph_done)[lab[:-4]]
        w("With the mDBC walls' hydrostatic extrapolation (%s): H2's RMS %.4f m against %.4f, H4's %.4f" % (
            SPHERIC_SETS[lab][0], rms_by[lab][0], rms_by[lab[:-4]][0], rms_by[lab][1]))
        w("against %.4f, %d fluid particles lost against %d." % (
            rms_by[lab[:-4]][1], summary(dh).get("n_lost", 0), summary(dg).get("n_lost", 0)))
    for lab, d in sph_done:
        if status(d)[0] not in ("done", "interrupted"):
            w("The %s run was stopped (%s) at t = %.2f s: its RMS figures are over that span only, and" % (
                SPHERIC_SETS[lab][1], status(d)[0], summary(d).get("t_end", 0)))
            w("its peak is whatever spike came before; a hard case for the stability suite.")
    w()
    w("![SPHERIC Test 2, the clamp](img/choices_spheric2.png)")
else:
    w("| not run | | | | | | | | |")
w()

BOX_X0 = json.load(open(page_case("spheric2")))["particles"][1]["min"][0]  # the box's face towards the back wall
BORE_H = 0.28  # m: H2 above it after t = 1 s is the bore reflected from the back wall (the data stay under 0.25 m over 0.6-1.5 s)
wl_exp = np.loadtxt(os.path.join(DATA, "spheric-test2", "water_level.tsv"), comments="#")


RUNUP_NTH = 5  # the run-up's top: the 5th highest particle, not moved by a stray droplet or two


def runup(d, t_max=2.0):
    """From a spheric2 run's snapshots: (t, the z of the RUNUP_NTH-th highest fluid particle behind
    the box, x < BOX_X0, between it and the back wall at x = 0) while t <= t_max; 0 where fewer
    are there."""
    import h5py
    out = []
    with h5py.File(os.path.join(d, "particles.h5"), "r") as f:
        for g in sorted((f[k] for k in f if k.startswith("step")), key=lambda g: g.attrs["time"]):
            if g.attrs["time"] <= t_max + 1e-9:
                x = g["position"][:][g["kind"][:] == 0]
                z = np.sort(x[x[:, 0] < BOX_X0, 2])
                out.append((float(g.attrs["time"]), float(z[-RUNUP_NTH]) if len(z) >= RUNUP_NTH else 0.0))
    return out


def bore_at_h2(t, h):
    """When H2 first exceeds BORE_H after t = 1 s (the reflected bore's arrival), or None."""
    i = np.flatnonzero((h > BORE_H) & (t > 1.0))
    return float(t[i[0]]) if len(i) else None


bore_exp = bore_at_h2(wl_exp[:, 0], wl_exp[:, 2])
RUNUP_RUNS = [(lab, d) for lab, d in sph_done if lab in ("case", "vb0") and status(d)[0] == "done"]
if RUNUP_RUNS:
    ups = {lab: runup(d) for lab, d in RUNUP_RUNS}
    runup_probes = {lab: probes(d) for lab, d in RUNUP_RUNS}
    w("*The run-up on the back wall* (dp = %s m): the z of the %dth highest fluid particle between the" % (
        SPHERIC_DP, RUNUP_NTH))
    w("box and the back wall (x < %g m; the few highest can be droplets) at each snapshot, and when H2" % BOX_X0)
    w("first reads more than %g m after t = 1 s: the bore" % BORE_H)
    w("reflected from that wall (the experiment's H2 stays below 0.25 m from 0.6 to 1.5 s).")
    w()
    w("| t (s) | %s |" % " | ".join(SPHERIC_SETS[lab][0] for lab, _ in RUNUP_RUNS))
    w("|---|%s" % ("---|" * len(RUNUP_RUNS)))
    for k, (t, _) in enumerate(ups[RUNUP_RUNS[0][0]]):
        if 0.5 <= t <= 1.45:
            w("| %.1f | %s |" % (t, " | ".join("%.2f" % ups[lab][k][1] for lab, _ in RUNUP_RUNS)))
    bores = {lab: bore_at_h2(P["t"], P["H2"]) for lab, P in runup_probes.items()}
    w("| H2 > %g m at (s; the experiment's %.2f) | %s |" % (BORE_H, bore_exp, " | ".join(
        "not before 2 s" if bores[lab] is None else "%.2f" % bores[lab] for lab, _ in RUNUP_RUNS)))
    w()
    if "case" in ups and "vb0" in ups:
        w("The wall viscosity holds the run-up on the back wall to %.2f m; without it the water climbs" % max(
            z for _, z in ups["case"]))
        w("%.2f m of the tank's 1 m. It acts on the fluid-wall pairs of a vertical wall as on the floor's," % max(
            z for _, z in ups["vb0"]))
        w("and the run-up is a layer a few particles thick. With it no bore reaches H2 before 2 s (the")
        w("fluid section's mDBC runs at dp 0.04 and 0.02 miss it too); without it one does, %s." % (
            "%.2f s after the experiment's" % (bores["vb0"] - bore_exp) if bores["vb0"] else "not before 2 s either"))
        w()
    late = []  # how much of H2's squared error falls after 1.5 s, where the bore comes
    for lab, P in runup_probes.items():
        m = wl_exp[:, 0] <= min(2.0, P["t"][-1])
        err = np.interp(wl_exp[m, 0], P["t"], P["H2"]) - wl_exp[m, 2]
        after = wl_exp[m, 0] > 1.5
        late.append("%s %.0f %% (RMS over 0-1.5 s %.4f m)" % (
            SPHERIC_SETS[lab][1], 100 * np.sum(err[after] ** 2) / np.sum(err ** 2),
            np.sqrt(np.mean(err[~after] ** 2))))
    w("Of H2's squared error over 0-2 s, the share after t = 1.5 s: %s." % "; ".join(late))
    w()


def fluid_spheric_row(dp):
    """The fluid section's SPHERIC Test 2 figures for the case (mDBC walls) at dp, from its
    fragment's table: (H2 RMS, H4 RMS, P1 peak time - exp, P1 peak kPa) as strings, or None."""
    try:
        for ln in open(os.path.join(os.path.dirname(FRAG), "fluid.md")):
            c = [x.strip() for x in ln.strip().strip("|").split("|")]
            if len(c) >= 7 and c[0] == "mDBC" and c[1] == dp and c[2] == "2":
                return c[3], c[4], c[5], c[6].split(" / ")[0]
    except OSError:
        pass
    return None


# The no-wall-viscosity setting over 0-2 s at the targets' dp: what the short runs below
# found on time, with H2 and H4 beside it (a run of an hour or more on 2 cores, checkpointed).
VB0_FULL_DP = SEL["CHOICE_SPHERIC_VB0_DP"]
d_vb0 = run("spheric2", "spheric2_vb0_dp%s" % VB0_FULL_DP,
            ["dp=%s" % VB0_FULL_DP] + SPHERIC_SETS["vb0"][2], ["--checkpoint-every", "600"], partial_ok=True)
w("### SPHERIC Test 2 without the wall viscosity at dp = %s m, 0-2 s" % VB0_FULL_DP)
w()
st_v, wall_v, _ = status(d_vb0)
if st_v == "done":
    out = subprocess.check_output([sys.executable, os.path.join(HERE, "compare_spheric2.py"),
                                   os.path.join(DATA, "spheric-test2"), os.path.join(IMG, "choices_spheric2_vb0.png")]
                                  + ["%s=%s" % (lab, d) for lab, d in
                                     [("vb0_dp%s" % VB0_FULL_DP, d_vb0)] + [("%s_dp%s" % (lab, SPHERIC_DP), d)
                                                                            for lab, d in sph_done
                                                                            if lab in ("case", "vb0")]]).decode()
    r = json.loads(out.splitlines()[0])
    case_row = fluid_spheric_row(VB0_FULL_DP)
    sv = summary(d_vb0)
    w("spheric2.json with `%s` at dp = %s m (%.0f s of wall time on %d threads%s), against the case at" % (
        "`, `".join(SPHERIC_SETS["vb0"][2]), VB0_FULL_DP, wall_v, sv["threads"],
        ", over more than one call: continued from a checkpoint" if sv.get("t_start", 0) > 0 else ""))
    w("the same dp in the fluid section's table (figures copied from there by this tool; that run is the")
    w("fluid section's):")
    w()
    w("| settings | H2 RMS (m) | H4 RMS (m) | P1 peak time - exp (s) | P1 peak (kPa) / exp |")
    w("|---|---|---|---|---|")
    if case_row:
        w("| as the case (fluid section) | %s | %s | %s | %s / %.3g |" % (case_row + (r["P1_peak_Pa_exp"] / 1e3,)))
    w("| %s | %.4f | %.4f | %+.3f | %.3g / %.3g |" % (
        SPHERIC_SETS["vb0"][0], r["H2_rms_m"], r["H4_rms_m"], r["P1_peak_dt"], r["P1_peak_Pa"] / 1e3,
        r["P1_peak_Pa_exp"] / 1e3))
    w()
    w("![SPHERIC Test 2 without the wall viscosity](img/choices_spheric2_vb0.png)")
    w()
    P_v = probes(d_vb0)
    bore_v = bore_at_h2(P_v["t"], P_v["H2"])
    w("Its run-up on the back wall reaches %.2f m (the table above, at dp = %s m: %s); H2 first reads more" % (
        max(z for _, z in runup(d_vb0)), SPHERIC_DP,
        ", ".join("%s %.2f m" % (SPHERIC_SETS[lab][1], max(z for _, z in ups[lab])) for lab, _ in RUNUP_RUNS)
        if RUNUP_RUNS else "not run"))
    w("than %g m after 1 s %s (the experiment's %.2f s)." % (
        BORE_H, "not before 2 s" if bore_v is None else "at %.2f s" % bore_v, bore_exp))
    if sv.get("n_lost"):
        w("%d fluid particles left the domain, the first at t = %.2f s: water over the top of the tank's" % (
            sv["n_lost"], first_loss(d_vb0)))
        w("walls (1 m, open above in the case), where the run-up climbs.")
    w()
    if float(VB0_FULL_DP) <= 0.02:  # issue 3's targets are at dp <= 0.02 m
        doc.target("SPHERIC Test 2, H2 and H4 RMS, dp %s m, no artificial viscosity with the walls" % VB0_FULL_DP,
                   "<= 0.02 m each", "H2 %.4f m, H4 %.4f m" % (r["H2_rms_m"], r["H4_rms_m"]),
                   "met" if max(r["H2_rms_m"], r["H4_rms_m"]) <= 0.02 else "NOT met")
        doc.target("SPHERIC Test 2, first P1 peak, dp %s m, no artificial viscosity with the walls" % VB0_FULL_DP,
                   "within 0.02 s and 25 % of the experiment's",
                   "%+.3f s, %.3g kPa against %.3g" % (r["P1_peak_dt"], r["P1_peak_Pa"] / 1e3,
                                                       r["P1_peak_Pa_exp"] / 1e3),
                   "met" if abs(r["P1_peak_dt"]) <= 0.02 and abs(r["P1_peak_rel"]) <= 0.25 else "NOT met")
else:
    ck_v = checkpoint_state(d_vb0)
    w("Not done yet%s (the command at the end; REUSE=1 goes on from the checkpoint)." % (
        ": checkpoint at t = %.2f s" % ck_v[0] if ck_v else ""))
    w()

# Where SPHERIC Test 2's lateness is built: the front's tip (the fluid's
# smallest x; the column runs towards x = 0) against the experiment's gauges
# wetting, at three dp, in short runs that end after the first impact.
ARRIVAL_DPS = SEL["CHOICE_ARRIVAL_DPS"].split()
SPHERIC_CASE = json.load(open(page_case("spheric2")))
SPHERIC_CASE_OUTPUT = SPHERIC_CASE["pipeline"]["output"]
ARRIVAL_END = 0.5  # s: past the first P1 impact (0.42 s in the experiment)
SPHERIC_GAUGES = {o["name"]: o for o in SPHERIC_CASE_OUTPUT if isinstance(o, dict) and o.get("stage") == "probe.gauge"}
GAUGE_X = {k: SPHERIC_GAUGES[k]["x"] for k in ("H3", "H2")}  # the case's gauges
H3_DRY = SPHERIC_GAUGES["H3"]["z_min"]  # what the H3 gauge reads dry: the bottom of its segment
H4_FIT = (0.05, 0.35)  # s: H4's drawdown compared over this, before the front's return
IMPULSE_S = 0.05  # s: P1 averaged over this from its rise, through the run's pressure oscillation
WET = 0.005  # m: a gauge reads water (the experiment's read 0.0002-0.0005 m dry)
COLUMN = next(b for b in SPHERIC_CASE["particles"] if b["type"] == "fluid_box")
COLUMN_H = COLUMN["max"][2] - COLUMN["min"][2]


def tip_arrival(P):
    """On a run's probes P: the times its front tip passes each gauge, first P1
    above 3 kPa, the largest P1 with its time over the run's span, and P1's mean
    after its rise."""
    t, tip, p1 = P["t"], P["front"], P["P1"]
    at = {k: next((ti for ti, xi in zip(t, tip) if xi <= x), float("nan")) for k, x in GAUGE_X.items()}
    rise = first_above(t, p1)
    return at, rise, t[np.argmax(p1)], p1.max(), mean_after(t, p1, rise)


def tip_speed(at):
    """The tip's mean speed from H3 to H2 (m/s)."""
    return gap / (at["H2"] - at["H3"])


def column_depth(dp):
    """The water column's depth at dp: the fluid box fills whole multiples of dp."""
    return math.floor(COLUMN_H / float(dp) + 1e-9) * float(dp)


def drawdown_shift(P, col):
    """By how much the run's drawdown at H4 (in the reservoir) lags the
    experiment's over H4_FIT s: the shift that best matches H4(0) - H4(t),
    the run's depths and times first scaled to the experiment's column
    (Ritter: depth as H, time as sqrt(H / g))."""
    t = P["t"] * math.sqrt(COLUMN_H / col)
    fall = (P["H4"][0] - P["H4"]) * COLUMN_H / col
    m = (wl[:, 0] >= H4_FIT[0]) & (wl[:, 0] <= H4_FIT[1])
    exp_fall = wl[0, 4] - wl[m, 4]
    shifts = np.arange(-0.02, 0.08, 0.0025)
    err = [np.mean((np.interp(wl[m, 0] + sh, t, fall) - exp_fall) ** 2) for sh in shifts]
    return shifts[int(np.argmin(err))]


def p1_target(what, dp, tpk, ppk):
    """Issue 3's P1 target on a short run at dp <= 0.02 m: its largest P1 (at tpk, ppk
    Pa) against the experiment's first peak, within 0.02 s and 25 %."""
    if float(dp) > 0.02:
        return
    dt_pk, rel_pk = tpk - EXP_PEAK_T, ppk / EXP_PEAK_P - 1
    doc.target("SPHERIC Test 2 first P1 peak, dp %s m%s (a run to %g s: the largest P1 before it)" % (
        dp, what, ARRIVAL_END), "within 0.02 s and 25 % of the experiment's",
        "%+.3f s, %+.0f %%" % (dt_pk, 100 * rel_pk), "met" if abs(dt_pk) <= 0.02 and abs(rel_pk) <= 0.25 else "NOT met")


def arrival_run(tag, dp, sets=()):
    """A short spheric2 run with the front probe in H1's place: OUT/spheric2_arrival_<tag>dp<dp>;
    each run once, however many tables show it."""
    if (tag, dp) not in arrival_dirs:
        arrival_dirs[(tag, dp)] = _arrival_run(tag, dp, sets)
    return arrival_dirs[(tag, dp)]


arrival_dirs = {}


def _arrival_run(tag, dp, sets):
    return run("spheric2", "spheric2_arrival_%sdp%s" % (tag, dp), [
        "dp=%s" % dp, "time.end=%g" % ARRIVAL_END,
        'pipeline.output[0]={"stage":"probe.position","name":"front","axis":"x","stat":"min"}'] + list(sets))


def lateness(at, rise):
    """ms by which the tip is late at H3 and H2 and P1 rises late, against the experiment."""
    return 1e3 * (at["H3"] - exp_at["H3"]), 1e3 * (at["H2"] - exp_at["H2"]), 1e3 * (rise - exp_rise)


def mean_after(t, p, t0):
    """The mean of p over IMPULSE_S from t0 (the impact's impulse per time)."""
    win = (t >= t0) & (t < t0 + IMPULSE_S)
    return p[win].mean() if win.any() else float("nan")


w("### SPHERIC Test 2: where the front's lateness is built")
w()
w("The fluid section's P1 impact comes late, less so at finer dp, and the H2 gauge wets late alike. Short runs of")
w("spheric2.json to t = %g s with probe H1 (dry before 0.9 s) swapped for the fluid's smallest x (the" % ARRIVAL_END)
w("front's tip, the column running towards x = 0): when the tip passes the H3 and H2 gauges, and when")
w("P1 first reads above 3 kPa, against the experiment's gauges first reading %g m of water and its P1." % WET)
w("The tip, not the run's own gauge: a kernel gauge reads nothing until the layer under it fills half its")
w("kernel (*gauge's first reading*: already over a dp deep). *Column*: the water's depth at t = 0; the fluid box fills whole")
w("multiples of dp, %.2f m asked. *H4's drawdown*: how late the reservoir's level falls at H4, the" % COLUMN_H)
w("shift that best matches the run's H4(0) - H4(t) to the experiment's over %g-%g s, the run's depths" % H4_FIT)
w("and times first scaled to the experiment's column (as H and sqrt(H/g)): the bulk's collapse,")
w("where the tip's lateness is the front's.")
w()
wl = np.array([[float(c) for c in ln.split()] for ln in open(os.path.join(DATA, "spheric-test2", "water_level.tsv"))
               if not ln.startswith("#") and ln.strip()])
exp_at = {k: wl[np.argmax(wl[:, col] > WET), 0] for k, col in (("H3", 3), ("H2", 2))}
arr = [(dp, arrival_run("", dp)) for dp in ARRIVAL_DPS]
arr = [(dp, d) for dp, d in arr if status(d)[0] == "done"]
w("| run | column (m) | tip at H3, x = %.3f (s) | at H2, x = %.3f (s) | P1 first above 3 kPa (s) "
  "| speed H3 to H2 (m/s) | late at H3 / H2 / P1 (ms) | largest P1 to %g s (kPa, s) | P1's mean over %g ms from its rise (kPa) "
  "| gauge's first reading at H3 (m) | H4's drawdown late by (ms) | wall s |" % (
      GAUGE_X["H3"], GAUGE_X["H2"], ARRIVAL_END, 1e3 * IMPULSE_S))
w("|---|---|---|---|---|---|---|---|---|---|---|---|")
gap = GAUGE_X["H3"] - GAUGE_X["H2"]
pk = exp_t < 1.0  # the fluid section's first peak: the largest before 1 s
EXP_PEAK_T, EXP_PEAK_P = exp_t[pk][np.argmax(exp_p1[pk])], exp_p1[pk].max()
w("| experiment | %.3f | %.3f | %.3f | %.3f | %.2f | | %.1f at %.3f | %.1f | | | |" % (
    COLUMN_H, exp_at["H3"], exp_at["H2"], exp_rise, tip_speed(exp_at),
    EXP_PEAK_P / 1e3, EXP_PEAK_T, mean_after(exp_t, exp_p1, exp_rise) / 1e3))
late, draw = [], []
for dp, d in arr:
    P = probes(d)
    at, rise, tpk, ppk, pmean = tip_arrival(P)
    first_wet = next(((ti, hi) for ti, hi in zip(P["t"], P["H3"]) if hi > H3_DRY), (float("nan"), float("nan")))
    col = column_depth(dp)
    lt = lateness(at, rise)
    late.append((float(dp), lt, tip_speed(at)))
    p1_target("", dp, tpk, ppk)
    draw.append(1e3 * drawdown_shift(P, col))
    w("| dp %s | %.3f | %.3f | %.3f | %.3f | %.2f | %.0f / %.0f / %.0f | %.1f at %.3f | %.1f | %.3f at %.3f s | %.0f | %.0f |" % (
        dp, col, at["H3"], at["H2"], rise, tip_speed(at), *lt, ppk / 1e3, tpk, pmean / 1e3,
        first_wet[1], first_wet[0], draw[-1], status(d)[1]))
w()
if len(late) >= 2:
    exp_speed = tip_speed(exp_at)
    speeds_ = [v for _, _, v in late]
    w("Between the gauges the tip runs at %.2f-%.2f m/s, the experiment's %.2f m/s: %s." % (
        min(speeds_), max(speeds_), exp_speed, "as fast or faster" if min(speeds_) >= exp_speed else "slower"))
    built = all(lt[0] > lt[1] for _, lt, _ in late)
    w("%s: late by more at H3, half a metre from the column, than at H2." % (
        "So the lateness is built in the column's collapse and the stream then gains on the experiment's"
        if built else "Not all of it is built in the column's collapse"))
    h3_late = [lt[0] for _, lt, _ in late]
    w("The reservoir's drawdown at H4 is late by %.0f-%.0f ms, the tip at H3 by %.0f-%.0f ms%s." % (
        min(draw), max(draw), min(h3_late), max(h3_late),
        ": the bulk of the column collapses nearly in time, and what the runs lack is the front's thin tongue"
        if max(draw) < 0.5 * min(h3_late) else ""))
    fit = {}
    for i, what in enumerate(("the tip at H3", "the tip at H2", "P1's rise")):
        b, a = np.polyfit([dp for dp, _, _ in late], [lt[i] for _, lt, _ in late], 1)
        fit[what] = (a, b)
    w("A straight line through each lateness against dp (%s) puts a converged run late by" % (
        "two points: the line is theirs" if len(late) == 2 else "%d points, least squares" % len(late)))
    w(", ".join("%.0f ms (%s, %+.1f ms per mm of dp)" % (a, what, b / 1e3) for what, (a, b) in fit.items()) + ".")
    a, b = fit["P1's rise"]
    w("With the case's settings the P1 timing target (0.02 s), read on the rise, would be met %s; P1's rise at coarse dp is early, besides, by" % (
        "from dp = %.3f m" % ((20 - a) / b) if b > 0 and a < 20 else "at no dp on that line"))
    w("the probe's reach: it reads the water within 2h of the face (%s)." % ", ".join(
        "%.3f m at dp %s" % (2 * SPHERIC_CASE["physics"]["h_over_dp"] * dp, dp) for dp, _, _ in late))
    w("The column's shortfall in depth accounts for little of it: Ritter's front speed goes as the square")
    fine = min(dp for dp, _, _ in late)
    col = column_depth(fine)
    w("root of the depth (%.1f %% slower at %.3f m than at %.2f m, the column at dp %g m)." % (
        100 * (1 - math.sqrt(col / COLUMN_H)), col, COLUMN_H, fine))
    w()

# What the fluid's settings do to the same lateness at the coarsest dp: the
# wall viscosity, the density diffusion, the kernel's reach, the sound speed
# and DBC walls (sph.forces is rates[3] with mDBC walls).
ARRIVAL_SETTINGS = [
    ("vb0", "no artificial viscosity with the walls", ["pipeline.rates[3].visc_boundary=0"]),
    ("nodiff", "no density diffusion", ["pipeline.rates[3].diffusion=none"]),
    ("h13", "h = 1.3 dp", ["physics.h_over_dp=1.3"]),
    ("c40", "sound speed 40 sqrt(gH)", ["physics.coef_sound=40"]),
    ("dbc", "DBC walls, one layer", ["pipeline.rates[1]=null", "particles[0].layers=1", "particles[1].layers=1"]),
]
base_d = dict(arr).get(ARRIVAL_DPS[0])
set_rows = [("as the case", base_d)] if base_d else []
for key, label, sets in ARRIVAL_SETTINGS:
    d = arrival_run(key + "_", ARRIVAL_DPS[0], sets)
    if status(d)[0] == "done":
        set_rows.append((label, d))
if base_d and len(set_rows) > 1:
    w("The same lateness at dp = %s m with one setting changed from the case's:" % ARRIVAL_DPS[0])
    w()
    w("| settings | late at H3 / H2 / P1 (ms) | speed H3 to H2 (m/s) | largest P1 to %g s (kPa) | wall s |" % ARRIVAL_END)
    w("|---|---|---|---|---|")
    for label, d in set_rows:
        at, rise, _, ppk, _ = tip_arrival(probes(d))
        w("| %s | %.0f / %.0f / %.0f | %.2f | %.1f | %.0f |" % (
            label, *lateness(at, rise), tip_speed(at), ppk / 1e3, status(d)[1]))
    w()
# The setting that moved the tip most, across dp.
VB0 = ARRIVAL_SETTINGS[0]
vb0_rows = []
for dp in ARRIVAL_DPS:
    d = arrival_run(VB0[0] + "_", dp, VB0[2])
    if status(d)[0] == "done":
        vb0_rows.append((dp, d))
if len(vb0_rows) > 1:
    w("With %s (`%s`) at each dp; *P1's peak*: the largest P1 to %g s against the experiment's" % (
        VB0[1], VB0[2][0], ARRIVAL_END))
    w("first peak (%.1f kPa at %.3f s), issue 3's target being 0.02 s and 25 %%:" % (
        EXP_PEAK_P / 1e3, EXP_PEAK_T))
    w()
    w("| dp (m) | late at H3 / H2 / P1 (ms) | speed H3 to H2 (m/s) | P1's peak: late by (ms), value (kPa) "
      "| P1's mean over %g ms from its rise (kPa) | wall s |" % (1e3 * IMPULSE_S))
    w("|---|---|---|---|---|---|")
    for dp, d in vb0_rows:
        at, rise, tpk, ppk, pmean = tip_arrival(probes(d))
        w("| %s | %.0f / %.0f / %.0f | %.2f | %+.0f, %.1f | %.1f | %.0f |" % (
            dp, *lateness(at, rise), tip_speed(at), 1e3 * (tpk - EXP_PEAK_T), ppk / 1e3,
            pmean / 1e3, status(d)[1]))
        p1_target(", %s" % VB0[1], dp, tpk, ppk)
    w()
    w("The case's artificial viscosity acts on fluid-wall pairs too (`visc_boundary` 1): over the 2h")
    w("next to the floor it is a friction on the tip, whose layer is only a few particles deep; the")
    w("real floor's boundary layer is millimetres thick. Over 0-2 s it is in the clamp section's table")
    w("above at dp = %s m, and at dp = %s m in its own section above (H2 and H4 as well)." % (
        SPHERIC_DP, VB0_FULL_DP))
    w()
# Koshizuka & Oka's front (issue 3's 5 % target, missed in the fluid section):
# where along the run the error is made. The case as shipped, at the fluid
# section's three dp; the experiment's clock against the run's.
KO_DATA = np.loadtxt(os.path.join(DATA, "dambreak-2d", "koshizuka_oka_1996_front.csv"), delimiter=",", skiprows=1)
KO_LATE = 0.3  # s: the data from here on, past the start
KO_SHIFTS = np.arange(-0.1, 0.2 + 1e-9, 0.001)  # s: the experiment's clock started this much later


def ko_errors(P, shift=0.0):
    """(x_sim - x_exp)/x_exp at the data's times, the run's front P (rows t, x) read `shift` s earlier."""
    te, xe = KO_DATA[:, 0], KO_DATA[:, 1]
    return (np.interp(te - shift, P[:, 0], P[:, 1]) - xe) / xe


def fit_speed(t, x):
    """A line's slope through x(t) from KO_LATE to the data's end (m/s)."""
    sel = (t >= KO_LATE) & (t <= KO_DATA[-1, 0])
    return np.polyfit(t[sel], x[sel], 1)[0]


ko_rows = []
for dp in SEL["CHOICE_FRONT_DPS"].split():
    d = run("dambreak2d_koshizuka", "koshizuka_dp%s" % dp, ["dp=%s" % dp])
    if status(d)[0] == "done":
        ko_rows.append((dp, d))
if ko_rows:
    w("### The Koshizuka & Oka front: where the error is made")
    w()
    w("dambreak2d_koshizuka.json as shipped (the fluid section's runs, rerun here). *RMS*: of")
    w("(x_sim - x_exp)/x_exp over the data, the fluid section's figure; *from %g s*: over the data from" % KO_LATE)
    w("then on. *Shift*: the experiment's clock read as started that much after the run's (the column")
    w("released by a gate that takes time to clear it, which the run does not have), the one that fits best")
    w("(1 ms steps), with the RMS then: a fit to the data, one free parameter, not a result. *Speed*: a")
    w("line through the front from %g s to the data's end (the experiment: %.2f m/s)." % (
        KO_LATE, fit_speed(KO_DATA[:, 0], KO_DATA[:, 1])))
    w()
    w("| dp (m) | RMS | from %g s | error at %.3f / %.3f s | best shift (s) | RMS with it | speed (m/s) | wall s |" % (
        KO_LATE, KO_DATA[0, 0], KO_DATA[1, 0]))
    w("|---|---|---|---|---|---|---|---|")
    te = KO_DATA[:, 0]
    for dp, d in ko_rows:
        P = front_track(d)
        err = ko_errors(P)
        rms_at = [math.sqrt(np.mean(ko_errors(P, sh) ** 2)) for sh in KO_SHIFTS]
        k = int(np.argmin(rms_at))
        w("| %s | %.1f %% | %.1f %% | %+.1f / %+.1f %% | %+.3f | %.1f %% | %.2f | %.0f |" % (
            dp, 100 * math.sqrt(np.mean(err ** 2)), 100 * math.sqrt(np.mean(err[te >= KO_LATE] ** 2)),
            100 * err[0], 100 * err[1], KO_SHIFTS[k], 100 * rms_at[k], fit_speed(P[:, 0], P[:, 1]), status(d)[1]))
    w()
    P = front_track(ko_rows[-1][1])
    err = ko_errors(P)
    w("At dp = %s m the run is %+.1f %% off at the first point (%.3f s) and %+.1f %% at the second (%.3f s):" % (
        ko_rows[-1][0], 100 * err[0], KO_DATA[0, 0], 100 * err[1], KO_DATA[1, 0]))
    w("between them the experiment's front moves at %.2f m/s, the run's at %.2f; from %g s on the two" % (
        (KO_DATA[1, 1] - KO_DATA[0, 1]) / (KO_DATA[1, 0] - KO_DATA[0, 0]),
        (np.interp(KO_DATA[1, 0], P[:, 0], P[:, 1]) - np.interp(KO_DATA[0, 0], P[:, 0], P[:, 1]))
        / (KO_DATA[1, 0] - KO_DATA[0, 0]), KO_LATE))
    w("move at nearly one speed (the table) and the lead the run took in that first 0.1 s stays. A shift of")
    w("the experiment's clock is what a gate's opening would make; its time is not in the data, so the")
    w("shifted RMS is no figure for the target, only where the error sits: in the start, not in how the")
    w("front runs once it is away. The fluid section sets the same runs against Martin & Moyce's front,")
    w("which is the faster: the two experiments bracket the run.")
    w()


# the three resolutions: DBC with each setting, every coupling with the film's rim at h
for which, key in [(w_, "dbc") for w_ in ("clamp_a02", "clamp_a02_seep", "clamp_a02_seep_h", "clamp_a02_seep_h_vb0",
                                         "clamp_a02_seep_h_vb0_floor",
                                         "clamp_a02_seep_h_vb0_floor_fill%r" % min(FILL_GAPS))] \
        + [("clamp_a02_seep_h", c) for c in ("mdbc", "potential")]:
    chosen_rms = chosen_by_coupling.get((which, key), [])
    at_02 = [r for dp, r in chosen_rms if float(dp) <= 0.02]
    doc.target("canelas1 cube x(t), %s, %s" % (CANELAS_COUPLINGS[key][0], CANELAS_SETTINGS[which][0]),
               "RMS <= %g m at dp <= 0.02 m; three resolutions" % CANELAS_RMS_TARGET,
               "; ".join("dp %s: %.3f m" % x for x in chosen_rms) or "-",
               ("met" if min(at_02) <= CANELAS_RMS_TARGET else "NOT met") if at_02 else
               "dp 0.02 m run at t = %.2f s (checkpoint)" % partial_at[(which, key)] if (which, key) in partial_at
               else "not run at dp 0.02 m")
for dp in SEL["CHOICE_QIU_DPS"].split():
    if ("fsi.seepage, rim at h", dp) in qiu_rms:
        doc.target("qiu_floating z(t), mDBC body particles with fsi.seepage (dp %s m)" % dp,
                   "RMS stated at two resolutions (no bound)",
                   "%.4f m (rim at dp/2: %s; as the case: %s)" % (qiu_rms[("fsi.seepage, rim at h", dp)], *(
                       "%.4f m" % qiu_rms[(k, dp)] if (k, dp) in qiu_rms else "not run"
                       for k in ("fsi.seepage, rim at dp/2", "as the case"))), "stated")
doc.write(FRAG)
print("wrote " + FRAG, file=sys.stderr)
