"""What the validation tools share about runs: starting one (or reusing the
one there), reading its summary and checkpoint, and the two measurements
more than one page takes from a dam-break run (the 2D front's speed, the
canelas1 cube's track against the data)."""
import csv
import hashlib
import json
import os
import re
import shutil
import subprocess
import sys

import h5py
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


# The validation pages' runs were made with the cases as they were when each
# study ran; where a shipped case has since taken the studies' findings, its
# earlier version is kept in BASE (byte for byte, so the hashes their
# archived runs keep still match) and the pages run and read that one.
BASE = os.path.join(os.path.dirname(HERE), "studies", "base")


def page_case(name):
    """The case file the validation pages run for case NAME: its frozen
    version in studies/base/ where there is one, else cases/NAME.json
    (paths relative to the repository, as the pages print them)."""
    return "studies/base/%s.json" % name if os.path.exists(os.path.join(BASE, name + ".json")) \
        else "cases/%s.json" % name


def base_of(path):
    """A case path as a page's run recorded it (cases/NAME.json), mapped to
    the file that now holds that case's bytes (page_case)."""
    m = re.fullmatch(r"cases/([A-Za-z0-9_]+)\.json", path)
    return page_case(m.group(1)) if m else path


ARCHIVED = ("summary.json", "bodies.csv", "probes.csv", "log.txt")  # what a page reads of a run


class Runs:
    """Runs of one page into OUT/name. REUSE=1 in the environment: a run
    done and newer than its case file is not run again; REUSE=only:
    nothing is run and the page shows what is there (a missing run says
    so). Every command is recorded on the page's fragment.

    With an archive folder (committed, e.g. docs/runs/PAGE), each finished
    run's small outputs (ARCHIVED: no snapshots) are copied there with the
    hash of the case file it ran, and a run missing from OUT is read from
    there while that hash still matches: a fresh checkout, whose out/ is
    empty, regenerates the page without running hours again."""

    def __init__(self, sd, out, doc, archive=None):
        self.sd, self.out, self.doc, self.archive = sd, out, doc, archive
        self.reuse = os.environ.get("REUSE") in ("1", "only")
        self.reuse_only = os.environ.get("REUSE") == "only"
        os.makedirs(out, exist_ok=True)

    def run(self, case, name, sets, extra=(), partial_ok=False):
        """Run a case into OUT/name (unless REUSE keeps what is there); with
        partial_ok, REUSE goes on from the checkpoint of a run not yet done
        (a run of hours spread over several calls), and REUSE=only shows it
        as it stands. Returns the folder to read the run from."""
        case_file = page_case(case)
        out = os.path.join(self.out, name)
        summ = os.path.join(out, "summary.json")
        ck = os.path.join(out, "checkpoint.h5")
        cmd = [self.sd, "run", case_file, "--out", out, "--quiet"] \
            + sum((["--set", s] for s in sets), []) + list(extra)
        self.doc.command(cmd)
        if self.reuse and os.path.exists(summ) and os.path.getmtime(summ) > os.path.getmtime(case_file):
            if json.load(open(summ)).get("status") == "done":
                return self._archived(out, name, case_file)
        kept = self._from_archive(name, case_file) if self.reuse and not os.path.exists(summ) else None
        if kept:
            return kept
        if self.reuse_only:
            return out
        if self.reuse and partial_ok and os.path.exists(ck):
            cmd = [self.sd, "run", "--restart", ck, "--out", out, "--quiet"] + list(extra)
            self.doc.command(cmd)
        # a fresh run replaces what the folder holds (the page shows the plain command)
        subprocess.run(cmd if "--restart" in cmd else cmd + ["--overwrite"])
        return self._archived(out, name, case_file) if status(out)[0] == "done" else out

    def _archived(self, out, name, case_file):
        """Copy a finished run's small outputs into the archive (when there is one)."""
        if self.archive:
            archive_run(out, os.path.join(self.archive, name), case_file)
        return out

    def _from_archive(self, name, case_file):
        """The archived copy of a finished run of this very case file, or None."""
        return from_archive(os.path.join(self.archive, name), case_file) if self.archive else None


def from_archive(d, case_file):
    """Archived run folder D if it holds a finished run of CASE_FILE as it is
    now (the hash it kept matches), else None."""
    return d if kept_hash_matches(d, case_file) and status(d)[0] == "done" else None


def kept_hash_matches(d, case_file):
    """Whether the case hash archived run D kept is CASE_FILE's now (None:
    either is missing)."""
    try:
        return open(os.path.join(d, "case.sha256")).read().strip() == file_hash(case_file)
    except OSError:
        return None


def archived_copy(archive, d):
    """Where ARCHIVE keeps (or would keep) run folder D: under the run's name."""
    return os.path.join(archive, os.path.basename(os.path.normpath(d)))


def archive_run(out, dst, case_file):
    """Copy run OUT's small outputs (ARCHIVED) into folder DST with the hash
    of the case file it ran (case.sha256), which a reader compares with
    the case file as it is now; figures kept there of another run (MEASURED)
    go."""
    os.makedirs(dst, exist_ok=True)
    if not same_bytes(os.path.join(out, "summary.json"), os.path.join(dst, "summary.json")) \
            and os.path.exists(os.path.join(dst, MEASURED)):
        os.remove(os.path.join(dst, MEASURED))  # another run's figures: not this one's
    for f in ARCHIVED:
        if os.path.exists(os.path.join(out, f)):
            shutil.copyfile(os.path.join(out, f), os.path.join(dst, f))
    open(os.path.join(dst, "case.sha256"), "w").write(file_hash(case_file) + "\n")


def archived_case_changed(d):
    """For an archived run: True if the case file it names (summary.json's
    "case") has changed since it ran, False if not, None if unknown."""
    same = kept_hash_matches(d, base_of(summary(d).get("case", "")))
    return None if same is None else not same


def file_hash(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def check_info(sd, case_file, sets=(), cwd=None):
    """What `sphdem check` counts of a case (with --set overrides): particles
    (all kinds), bodies, first_dt and end (s); None when check fails, with
    its message as "error"."""
    out = subprocess.run([sd, "check", case_file] + sum((["--set", s] for s in sets), []),
                         capture_output=True, text=True, cwd=cwd)
    if out.returncode:
        return {"error": out.stderr.strip()}
    info = dict(re.split(r"\s{2,}", ln.strip(), maxsplit=1) for ln in out.stdout.splitlines() if "  " in ln.strip())
    n = re.search(r"\((\d+) in all\)", info.get("particles", ""))
    b = re.match(r"(\d+)", info.get("bodies", "0"))
    dt = re.match(r"([0-9.e+-]+) s", info.get("first dt", ""))
    end = re.match(r"([0-9.e+-]+) s", info.get("end time", ""))
    return {"particles": int(n.group(1)) if n else 0, "bodies": int(b.group(1)) if b else 0,
            "first_dt": float(dt.group(1)) if dt else None, "end": float(end.group(1)) if end else None}


def summary(d):
    try:
        return json.load(open(os.path.join(d, "summary.json")))
    except (OSError, ValueError):
        return {}


def status(d):
    """A run's status, its wall time (s) and particle count; "missing" when
    it has no summary."""
    s = summary(d)
    if not s:
        return "missing", 0, 0
    # a run continued from checkpoints: its whole wall time, not the last call's
    return (s.get("status"), s.get("wall_s_total", s.get("wall_s", 0)),
            s.get("n_fluid", 0) + s.get("n_boundary", 0))


def checkpoint_state(d):
    """t, particle count and particles lost of the run's checkpoint, or None."""
    ck = os.path.join(d, "checkpoint.h5")
    if not os.path.exists(ck):
        return None
    with h5py.File(ck, "r") as f:
        return float(f.attrs["t"]), int(f.attrs["n"]), int(f.attrs["n_lost"])


CANELAS_TANK = ("0,0,0", "8,0.7,1")  # the Canelas tank's inner box (fsi_check.py's lo, hi)


def fsi_check(*args):
    return json.loads(subprocess.check_output([sys.executable, os.path.join(HERE, "fsi_check.py")] + list(args)))


MEASURED = "measured.json"  # figures taken once from an archived run's snapshots, before they went


def measured_once(d, archive, key, compute):
    """compute(d), a figure read from run D's snapshots, taken once: a run
    that has its snapshots is measured, and when ARCHIVE holds this very run
    (the same summary.json) the figure is kept beside it under KEY (in
    MEASURED); an archived run, which has no snapshots, reads the figure
    kept.  None when there is neither (or compute gives None)."""
    if os.path.exists(os.path.join(d, "particles.h5")):
        v = compute(d)
        # (an archived copy has no snapshots, so D is never KEPT itself here)
        kept = archived_copy(archive, d) if archive else None
        if v is not None and kept and same_bytes(os.path.join(d, "summary.json"), os.path.join(kept, "summary.json")):
            m = read_measured(kept)
            m[key] = v
            with open(os.path.join(kept, MEASURED), "w") as f:
                json.dump(m, f, indent=1, sort_keys=True)
                f.write("\n")
        return v
    return read_measured(d).get(key)


def read_measured(d):
    try:
        return json.load(open(os.path.join(d, MEASURED)))
    except (OSError, ValueError):
        return {}


def same_bytes(a, b):
    try:
        return open(a, "rb").read() == open(b, "rb").read()
    except OSError:
        return False


def outside_once(d, lo, hi, archive=None):
    """Fluid past the first wall layer of the tank [lo, hi] in run D's last
    snapshot, and that snapshot's time (fsi_check.py outside), measured once
    (measured_once, kept in ARCHIVE); (None, None) when there is neither."""
    def count(d_):
        o = fsi_check("outside", d_, lo, hi)
        return None if o["outside"] is None else [o["outside"], o["t"]]
    v = measured_once(d, archive, "outside %s %s" % (lo, hi), count)
    return tuple(v) if v else (None, None)


def in_walls(d, lost, with_t=False, archive=None):
    """'in walls / lost' for a Canelas run: fluid past the first wall layer in
    its last snapshot (and that snapshot's time; outside_once, kept in
    ARCHIVE), and the fluid the domain removed."""
    n, t = outside_once(d, *CANELAS_TANK, archive=archive)
    n = "-" if n is None else "%d (t = %g s)" % (n, t) if with_t else n
    return "%s / %s" % (n, "-" if lost is None else lost)


# The couplings a case with bodies is run with: key -> (label, --set list turning the
# cases' own (fsi.boundary_particles with mDBC body particles, boundary.mdbc at rates[1],
# the coupling at rates[4]) into this one).
COUPLINGS = {
    "mdbc": ("fsi.boundary_particles + boundary.mdbc", []),
    "dbc": ("fsi.boundary_particles (DBC)", ["pipeline.rates[1]=null"]),
    "potential": ("fsi.contact_potential", ["pipeline.rates[4]=fsi.contact_potential", "pipeline.rates[1]=null"]),
}
CANELAS_CUBE_SIDE = 0.15  # m, the canelas cubes' side
CANELAS_GATE = 3.5  # m: the gate's x in the cases; the canelas data measure x from it
CUBE_FACE_X = 5.2  # m: the canelas1 cube's upstream face (1.7 m past the gate at x = 3.5 m)
C_DAM = (9.81 * 0.4) ** 0.5  # sqrt(g H), H = 0.4 m: the canelas reservoir's depth
CANELAS_RMS_TARGET = 0.05  # m, issue 5's bound on the canelas1 cube's x(t) RMS at dp <= 0.02 m
CANELAS_LAG_D = 0.2  # m the cube has moved when the lag is read (past the data's slow creep)


def body_track(d, axis, body="0"):
    """t and one coordinate of a body's centre from a run's bodies.csv, as arrays."""
    rows = [r for r in csv.DictReader(open(os.path.join(d, "bodies.csv"))) if r["body"] == body]
    return np.array([float(r["t"]) for r in rows]), np.array([float(r[axis]) for r in rows])


def lifted(d, t_end):
    """A body's largest rise (m) above its start while t <= t_end (body 0)."""
    t, z = body_track(d, "z")
    return z[t <= t_end].max() - z[0]


def tipped(d, t_end):
    """A body's largest rotation (degrees) from its start while t <= t_end
    (body 0, which starts unrotated: qw = 1)."""
    t, qw = body_track(d, "qw")
    return np.degrees(2 * np.arccos(min(1.0, np.abs(qw[t <= t_end]).min())))


def front_track(d):
    """A run's probe front_x against t, as an array of rows (t, x)."""
    return np.array([[float(r["t"]), float(r["front_x"])]
                     for r in csv.DictReader(open(os.path.join(d, "probes.csv")))])


def front(d):
    """A canelas2d_front run's front speed, a line fitted to front_x over
    0.4-1 s (m/s), and the time it reaches the cube's face ("> 1" if it
    does not)."""
    P = front_track(d)
    fit = (P[:, 0] >= 0.4) & (P[:, 0] <= 1.0)
    hit = P[P[:, 1] >= CUBE_FACE_X, 0]
    return np.polyfit(P[fit, 0], P[fit, 1], 1)[0], "%.2f" % hit[0] if len(hit) else "> 1"


QIU_DATA = {"qiu_sinking": "sinking_cube_z.csv", "qiu_floating": "floating_block_z.csv"}  # in qiu-2017/


def qiu_data(data_dir, case):
    """The path of a Qiu case's digitized z(t)."""
    return os.path.join(data_dir, "qiu-2017", QIU_DATA[case])


def qiu_track(d, data_dir, case, lag_d=None, until=None):
    """compare_track.py on a Qiu run: RMS of z(t) against the data (the string
    the tool prints); with lag_d, also its lag by a fall of lag_d metres and the
    RMS without it (three strings, as canelas1_track); with until, over the data
    points up to that time only."""
    out = subprocess.check_output([sys.executable, os.path.join(HERE, "compare_track.py"), d,
                                   qiu_data(data_dir, case), "z"]
                                  + ([] if lag_d is None else ["--lag", str(lag_d)])
                                  + ([] if until is None else ["--until", str(until)])).decode().strip()
    return out if lag_d is None else out.split("\t")


def canelas1_track(d, data_dir, lag_d=None, shift=CANELAS_GATE, since=None):
    """compare_track.py on a canelas1 run: RMS of x(t) against the data (the
    data measure x from the gate, at x = SHIFT in the run), and with lag_d
    the lag (by a move of lag_d metres) and the RMS with the lag removed
    (strings as the tool prints them: a list of three with lag_d, else the
    RMS alone); with since, over the data points from that time on only."""
    out = subprocess.check_output(
        [sys.executable, os.path.join(HERE, "compare_track.py"), d,
         os.path.join(data_dir, "canelas-single-cube", "cube_x.csv"), "x", str(shift)]
        + ([] if lag_d is None else ["--lag", str(lag_d)])
        + ([] if since is None else ["--since", str(since)])).decode().strip()
    return out if lag_d is None else out.split("\t")


def canelas1_creep(data_dir):
    """What the canelas1 data say before the water can reach the cube: the
    track (t, its travel from its first point), the cube's upstream face from
    the gate, when Ritter's ideal front (2 sqrt(gH) t, no dam-break front is
    faster) reaches it, and how far the data's cube has moved by then."""
    cx = np.loadtxt(os.path.join(data_dir, "canelas-single-cube", "cube_x.csv"), delimiter=",", skiprows=1)
    t, x = cx[:, 0], cx[:, 1] - cx[0, 1]
    face = cx[0, 1] - CANELAS_CUBE_SIDE / 2
    t_ritter = face / (2 * C_DAM)
    return {"start": cx[0, 1], "t": t, "x": x, "face": face, "t_ritter": t_ritter,
            "moved": float(np.interp(t_ritter, t, x))}


def ritter(s):
    """Ritter's ideal dam break (H = 0.4 m, a dry frictionless bed; the canelas reservoir):
    the stream's speed and depth (m/s, m) at x/t = s from the gate, inside the wave."""
    return 2 / 3 * (C_DAM + s), (2 * C_DAM - s) ** 2 / (9 * 9.81)


def snapshot(d, t, fields):
    """The arrays `fields` of the run's particles.h5 snapshot at time t, or None if it has none."""
    with h5py.File(os.path.join(d, "particles.h5"), "r") as f:
        g = next((f[k] for k in f if k.startswith("step") and abs(f[k].attrs["time"] - t) < 1e-6), None)
        return None if g is None else [g[k][:] for k in fields]


def snapshot_times(d):
    """The times (s) of a run's particles.h5 snapshots, in order."""
    with h5py.File(os.path.join(d, "particles.h5"), "r") as f:
        return sorted(float(f[k].attrs["time"]) for k in f if k.startswith("step"))


OPEN_STREAM = (0.3, 0.6)  # m upstream of a canelas cube's upstream face: past the water it backs up
SIDE_MARGIN = 0.05  # m kept off each side wall (their particles' stand-off)


def open_stream(d, span, archive=None):
    """The stream that meets a canelas cube (body 0), where the cube does not
    back it up: OPEN_STREAM upstream of its upstream face, across the tank
    less SIDE_MARGIN at each side wall, in each snapshot of run D within
    SPAN (s). Rows (t, depth, lowest, speed, ritter_speed, ritter_depth):
    the water's depth as its volume over the window's area (sum of m/rho,
    m = rho0 dp^3: so a stand-off off the floor does not count as water),
    the height of its lowest particle's centre above the floor, its mean x
    velocity, and Ritter's ideal stream at the window's middle. Read from
    the snapshots once (measured_once, kept in ARCHIVE); None without."""
    def measure(d_):
        dp, rho0 = summary(d_)["dp"], 1000.0  # the canelas cases' rho0
        bt, bx = body_track(d_, "x")
        lo, hi = (float(c.split(",")[1]) for c in CANELAS_TANK)  # the tank's side walls' y (floor at z = 0)
        y0, y1 = lo + SIDE_MARGIN, hi - SIDE_MARGIN
        rows = []
        with h5py.File(os.path.join(d_, "particles.h5"), "r") as f:  # one pass, a snapshot at a time
            for t, k in sorted((float(f[k].attrs["time"]), k) for k in f if k.startswith("step")):
                if not span[0] - 1e-9 <= t <= span[1] + 1e-9:
                    continue
                kind, x, v, rho = (f[k][a][:] for a in ("kind", "position", "velocity", "density"))
                face = float(np.interp(t, bt, bx)) - CANELAS_CUBE_SIDE / 2
                x0, x1 = face - OPEN_STREAM[1], face - OPEN_STREAM[0]
                m = (kind == 0) & (x[:, 0] > x0) & (x[:, 0] < x1) & (x[:, 1] > y0) & (x[:, 1] < y1)
                if m.sum() < 10:
                    continue
                ur, hr = ritter((0.5 * (x0 + x1) - CANELAS_GATE) / t)
                rows.append([t, float((rho0 * dp ** 3 / rho[m]).sum() / ((x1 - x0) * (y1 - y0))),
                             float(x[m, 2].min()), float(v[m, 0].mean()), ur, hr])
        return rows or None
    return measured_once(d, archive, "open stream %g-%g m, %g-%g s" % (OPEN_STREAM + tuple(span)), measure)


# The guard's removal warning (core/run.c guard_check): "t = T s: N fluid particle(s) HOW and were
# removed (...); the first, id I, at x = (X, Y, Z) ...".
REMOVAL_LINE = re.compile(r"t = ([0-9.eE+-]+) s: (\d+) fluid particle\(s\) (.*) and were removed"
                          r".* at x = \(([^,]+), ([^,]+), ([^)]+)\)")
REMOVAL_REASONS = (("left the domain", "out of the domain"), ("moved faster than", "faster than sound"),
                   ("fell to a density", "at a density <= the guard's bound"))


def guard_reports(d):
    """Each removal warning in a run's log: (t, count, how, position (x, y, z) of the first particle it names)."""
    return [(float(m.group(1)), int(m.group(2)), m.group(3), tuple(float(m.group(k)) for k in (4, 5, 6)))
            for m in map(REMOVAL_LINE.search, open(os.path.join(d, "log.txt"))) if m]


GAP_LINE = re.compile(r"bodies\[0\]: the nearest fluid starts ([0-9.]+) dp from its surface")


def start_gap(d):
    """How far from the body its nearest fluid starts, in dp (the log's mean over the first shell):
    set by where the fluid's lattice planes fall against the body's faces."""
    for m in map(GAP_LINE.search, open(os.path.join(d, "log.txt"))):
        if m:
            return float(m.group(1))
    return float("nan")


FACE_LINE = re.compile(r"bodies\[0\]: at its faces the fluid starts (\S+) \| (\S+) \(x\), (\S+) \| (\S+) \(y\), "
                       r"(\S+) \| (\S+) \(z\)")


def face_gaps(d):
    """Where the fluid starts at each face of a box body, in dp, as the log
    gives it: - x, + x, - y, + y, - z, + z ("-" where no fluid is), or None
    for a log without the line (not a box, or an older build)."""
    for m in map(FACE_LINE.search, open(os.path.join(d, "log.txt"))):
        if m:
            return list(m.groups())
    return None


def fall_at(t, z, t0):
    """The fall from z's first value by t0, interpolated."""
    return z[0] - np.interp(t0, t, z)


def added_mass(acc, s):
    """The added-mass coefficient Ca that a fall from rest at acc implies for a
    body of relative density s, drag aside: acc = g (s - 1) / (s + Ca)."""
    return 9.81 * (s - 1) / acc - s


if __name__ == "__main__":
    # runs.py archive ARCHIVE_DIR RUN_DIR...: archive finished runs made by hand
    # with a page's own command (a run of hours outside make validate), or by
    # a page written in shell, as a page of this module would; a run not done
    # is refused.  runs.py find ARCHIVE_DIR NAME CASE_FILE: print the archived
    # run NAME if it is a finished run of CASE_FILE as it is now (exit 1 if not).
    # runs.py outside RUN_DIR LO HI [ARCHIVE_DIR]: print outside_once's count
    # ("-" when there is none), for a page written in shell.
    cmd = sys.argv[1] if len(sys.argv) > 1 else ""
    if cmd == "outside" and len(sys.argv) in (5, 6):
        n, _ = outside_once(*sys.argv[2:5], archive=sys.argv[5] if len(sys.argv) == 6 else None)
        print("-" if n is None else n)
        sys.exit(0)
    if cmd == "case" and len(sys.argv) == 3:  # runs.py case NAME: the file the pages run (page_case)
        print(page_case(sys.argv[2]))
        sys.exit(0)
    if cmd == "find" and len(sys.argv) == 5:
        kept = from_archive(os.path.join(sys.argv[2], sys.argv[3]), sys.argv[4])
        if kept:
            print(kept)
        sys.exit(0 if kept else 1)
    if cmd != "archive" or len(sys.argv) < 4:
        sys.exit("usage: runs.py archive ARCHIVE_DIR RUN_DIR... | runs.py find ARCHIVE_DIR NAME CASE_FILE"
                 " | runs.py outside RUN_DIR LO HI [ARCHIVE_DIR]")
    bad = 0
    for d in sys.argv[3:]:
        st = status(d)[0]
        if st != "done":
            print("runs.py: %s: status %s, not archived (only a finished run is)" % (d, st), file=sys.stderr)
            bad = 1
            continue
        dst = archived_copy(sys.argv[2], d)
        archive_run(d, dst, base_of(summary(d)["case"]))
        print("archived %s -> %s" % (d, dst))
    sys.exit(bad)
