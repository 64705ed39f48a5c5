#!/usr/bin/env python3
"""tools/runs.py's archive: a finished run is copied (small files, the case's
hash) into the archive; a fresh out folder then reads it from there under
REUSE, a changed case's hash makes it run again, and without REUSE it always
runs.  `runs.py archive` does the same for a run made by hand (a run not done
is refused), and bench_long.py --archive reads a run out/ lacks from there,
saying so and whether its case file changed; a leak count read from a run's
snapshots is kept beside its archived copy (runs.measured_once).
check_runs_archive.py SPHDEM TMP (from the repository root)."""
import os
import subprocess
import sys

sys.path.insert(0, "tools")
import runs  # noqa: E402
from fragment import Fragment  # noqa: E402

sd, tmp = sys.argv[1:3]
archive = os.path.join(tmp, "archive")
sets = ["time.end=0.01"]


def make(out, reuse):
    os.environ["REUSE"] = reuse
    return runs.Runs(sd, os.path.join(tmp, out), Fragment(), archive=archive)


d = make("out1", "0").run("ballistic", "b", sets)
assert runs.status(d)[0] == "done", d
kept = os.path.join(archive, "b")
assert sorted(os.listdir(kept)) == sorted(["case.sha256", "log.txt", "summary.json"] + [
    f for f in ("bodies.csv", "probes.csv") if os.path.exists(os.path.join(d, f))]), os.listdir(kept)
assert "particles.h5" not in os.listdir(kept)

# A fresh out folder (a new checkout): REUSE reads the archived copy, runs nothing.
d2 = make("out2", "only").run("ballistic", "b", sets)
assert d2 == kept, d2
assert not os.path.exists(os.path.join(tmp, "out2", "b")), "ran although archived"
d2 = make("out2", "1").run("ballistic", "b", sets)
assert d2 == kept, d2

# Another case file's hash: the archived run is not this case's, so it runs.
open(os.path.join(kept, "case.sha256"), "w").write("0" * 64 + "\n")
d3 = make("out3", "1").run("ballistic", "b", sets)
assert d3 == os.path.join(tmp, "out3", "b") and runs.status(d3)[0] == "done", d3
assert open(os.path.join(kept, "case.sha256")).read().strip() == runs.file_hash("cases/ballistic.json")

# Without REUSE a run is always made, archive or not.
d4 = make("out4", "0").run("ballistic", "b", sets)
assert d4 == os.path.join(tmp, "out4", "b") and runs.status(d4)[0] == "done", d4

# By hand: the command line archives a done run and refuses one that is not.
cli = [sys.executable, "tools/runs.py", "archive", os.path.join(tmp, "hand")]
assert subprocess.run(cli + [d4]).returncode == 0
hand = os.path.join(tmp, "hand", "b")
assert sorted(os.listdir(hand)) == sorted(os.listdir(kept)), os.listdir(hand)
assert runs.archived_case_changed(hand) is False
assert subprocess.run(cli + [os.path.join(tmp, "none")], stderr=subprocess.DEVNULL).returncode == 1
assert not os.path.exists(os.path.join(tmp, "hand", "none"))

# A leak count is measured once: from the run's last snapshot, kept beside
# its archived copy (and only this very run's), read back from there; another
# figure is kept beside it.
box = ("0,0,0", "1,1,1")
assert os.path.exists(os.path.join(d4, "particles.h5"))
n = runs.outside_once(d4, *box, archive=os.path.join(tmp, "hand"))
assert n[0] is not None and runs.outside_once(hand, *box) == n, n
assert runs.measured_once(d4, os.path.join(tmp, "hand"), "other", lambda _: 7) == 7
assert runs.measured_once(hand, None, "other", lambda _: 1 / 0) == 7  # read, not computed
assert runs.outside_once(hand, *box) == n, "the second figure lost the first"
runs.outside_once(d, *box, archive=archive)  # out1/b: the archive holds another run (out3's)
assert not os.path.exists(os.path.join(kept, runs.MEASURED)), "kept another run's count"
assert runs.outside_once(kept, *box) == (None, None)
# Archiving the same run again keeps its figures; another run over it drops them.
assert subprocess.run(cli + [d4]).returncode == 0 and runs.outside_once(hand, *box) == n
assert subprocess.run(cli + [d3]).returncode == 0 and not os.path.exists(os.path.join(hand, runs.MEASURED))

# bench_long.py reads the archived copy of a run out/ no longer holds.
bench = [sys.executable, "tools/bench_long.py", "--archive", os.path.join(tmp, "hand"), os.path.join(tmp, "gone", "b")]
row = subprocess.check_output(bench, text=True).splitlines()[-1]
assert row.startswith("| b (archived in ") and "| done, " in row and "changed" not in row, row
open(os.path.join(hand, "case.sha256"), "w").write("0" * 64 + "\n")
assert runs.archived_case_changed(hand) is True
row = subprocess.check_output(bench, text=True).splitlines()[-1]
assert "its case file has changed since" in row, row
print("archive ok")
