#!/usr/bin/python3
"""Reads a run's particles.h5 / particles.xdmf / probes.csv back with
independent readers (h5py, xml.etree) and checks them.

  check_output.py xdmf OUT_DIR [INDEX]      the index (particles.xdmf, or
                                            particles_bodies.xdmf) matches
                                            the HDF5 file
  check_output.py ballistic OUT_DIR CASE    positions and probes follow
                                            x0 + v0 t + g t^2 / 2
  check_output.py fields CHECK_OUTPUT       sphdem check's fields line: its
                                            total is the sum of its fields,
                                            the core's among them at their
                                            size, the checkpointed part less
  check_output.py energy OUT_DIR CASE       probe.energy and probe.speed on
                                            the ballistic block: kinetic
                                            M |v0 + g t|^2 / 2, total constant,
                                            speed |v0 + g t|
  check_output.py mesh MESH_CK BOX_CK RUN LO HI DP
                                            a mesh obstacle's particles and
                                            ghosts (checkpoint MESH_CK) are
                                            the box obstacle's (BOX_CK); the
                                            run's fluid stays out of the box
                                            [LO, HI] and dp/2 off it
  check_output.py corrupt CHECKPOINT        overwrite 8 bytes in the middle
                                            of its first field's data (a
                                            fault for the restart to catch)

Prints one line per check and exits 1 on the first failure.
"""
import csv
import json
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np

# Round-off bound for the ballistic check: 1000 steps of ~1e-16 relative
# error on coordinates of at most ~10 m give ~1e-12 m; 1e-10 m leaves a
# factor 100 and still fails for any error of the integrator itself
# (first order in dt would be ~1e-3 m here).
TOL_POS = 1e-10

XDMF_DTYPES = {("Float", "8"): "float64", ("Float", "4"): "float32",
               ("Int", "8"): "int64", ("Int", "4"): "int32", ("Char", "1"): "int8"}


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def read_index(out, index="particles.xdmf"):
    """Steps of the XDMF index: (time, {name: (h5 path, dims, dtype)})."""
    root = ET.parse(f"{out}/{index}").getroot()
    coll = root.find("Domain/Grid")
    if coll is None or coll.get("CollectionType") != "Temporal":
        fail("no temporal collection in the index")
    steps = []
    for g in coll.findall("Grid"):
        t = g.find("Time")
        if t is None:
            fail(f"grid {g.get('Name')} has no <Time>")
        items = {}
        topo = g.find("Topology")
        if topo is None or topo.get("TopologyType") != "Polyvertex":
            fail("topology is not Polyvertex")
        conn = topo.find("DataItem/DataItem[@Format='HDF']")
        if conn is None:
            fail("Polyvertex without connectivity (ParaView's XDMF3 reader then makes no cells)")
        items["connectivity"] = conn
        items["position"] = g.find("Geometry/DataItem")
        for a in g.findall("Attribute"):
            items[a.get("Name")] = a.find("DataItem")
        steps.append((float(t.get("Value")), int(topo.get("NumberOfElements")), items))
    return steps


def check_xdmf(out, index="particles.xdmf"):
    steps = read_index(out, index)
    if not steps:
        fail("the index has no step")
    times = [s[0] for s in steps]
    if any(b <= a for a, b in zip(times, times[1:])):
        fail(f"times not strictly increasing: {times}")
    with h5py.File(f"{out}/particles.h5", "r") as f:
        for t, n, items in steps:
            for name, item in items.items():
                ref = item.text.strip()
                path = ref.split(":", 1)[1]
                if path not in f:
                    fail(f"t={t}: {ref} is not in the HDF5 file")
                ds = f[path]
                want = XDMF_DTYPES[(item.get("NumberType"), item.get("Precision"))]
                if ds.dtype != np.dtype(want):
                    fail(f"{ref}: declared {want}, stored {ds.dtype}")
                dims = tuple(int(x) for x in item.get("Dimensions").split())
                if name == "connectivity":
                    if ds.shape[0] < n or not np.array_equal(ds[:n], np.arange(n)):
                        fail("connectivity is not 0..N-1")
                elif ds.shape != dims:
                    fail(f"{ref}: declared {dims}, stored {ds.shape}")
                elif name == "position" and not np.isfinite(ds[()]).all():
                    fail(f"{ref}: positions not all finite")
            # the step group holds the time (bodies/ is a group inside it)
            grp = f["/" + items["position"].text.strip().split(":", 1)[1].split("/")[1]]
            if abs(grp.attrs["time"] - t) > 0:
                fail(f"{grp.name}: time attribute {grp.attrs['time']} != index {t}")
    print(f"ok: xdmf index of {len(steps)} steps matches the HDF5 file (times {times[0]}..{times[-1]})")
    return steps


def check_energy(out, case_path):
    case = json.load(open(case_path))
    summ = json.load(open(f"{out}/summary.json"))
    v0 = np.array(case["particles"][0]["velocity"], float)
    g = np.array(case["physics"]["gravity"], float)
    mass = summ["n_fluid"] * case["physics"]["rho0"] * case["dp"] ** 3
    rows = list(csv.DictReader(open(f"{out}/probes.csv")))
    if len(rows) < 10:
        fail(f"only {len(rows)} probe rows")
    e0 = float(rows[0]["E_total"])
    for r in rows:
        t = float(r["t"])
        v = v0 + g * t
        ke = 0.5 * mass * v.dot(v)
        # the same round-off bound as the trajectories': ~1e-12 relative
        if abs(float(r["E_kinetic"]) - ke) > 1e-9 * ke:
            fail(f"t={t}: kinetic {r['E_kinetic']} != M |v|^2/2 = {ke}")
        if abs(float(r["E_total"]) - e0) > 1e-9 * abs(e0):
            fail(f"t={t}: total {r['E_total']} drifted from {e0}")
        if abs(float(r["speed_max"]) - np.linalg.norm(v)) > 1e-9 * np.linalg.norm(v):
            fail(f"t={t}: speed_max {r['speed_max']} != |v0 + g t| = {np.linalg.norm(v)}")
    print(f"ok: energy and speed probes over {len(rows)} rows (M = {mass} kg, E = {e0:.6g} J)")


def fields(path, names):
    with h5py.File(path, "r") as f:
        g = f["fields"]
        return [np.stack([g[n][c][()] for c in sorted(g[n])], axis=1) for n in names]


def check_mesh(mesh_ck, box_ck, run, lo, hi, dp):
    lo, hi = np.array(json.loads(lo)), np.array(json.loads(hi))
    (xm, km, gm), (xb, kb, gb) = (fields(p, ["position", "kind", "wall.ghost"])
                                  for p in (mesh_ck, box_ck))
    inside = lambda x: np.all((x > lo) & (x < hi), axis=1)
    sel = [inside(x) & (k[:, 0] == 1) for x, k in ((xm, km), (xb, kb))]
    if sel[0].sum() != sel[1].sum() or sel[0].sum() == 0:
        fail(f"mesh obstacle has {sel[0].sum()} particles, the box {sel[1].sum()}")
    om, ob = (np.lexsort(x[s].T[::-1]) for x, s in ((xm, sel[0]), (xb, sel[1])))
    pm, pb = xm[sel[0]][om], xb[sel[1]][ob]
    if np.max(np.abs(pm - pb)) > 1e-12:
        fail(f"positions differ by {np.max(np.abs(pm - pb))} m")
    # ghosts: equal where one face is strictly nearest (the box maps ties to
    # the edge, the mesh to either face)
    d = np.sort(np.concatenate([pm - lo, hi - pm], axis=1), axis=1)
    clear = d[:, 1] - d[:, 0] > 1e-9
    gdiff = np.max(np.abs(gm[sel[0]][om][clear] - gb[sel[1]][ob][clear]))
    if gdiff > 1e-12:
        fail(f"ghost vectors differ by {gdiff} m")
    with h5py.File(f"{run}/particles.h5", "r") as f:
        steps = sorted(k for k in f if k.startswith("step_"))
        x0, k0 = f[steps[0]]["position"][()], f[steps[0]]["kind"][()]
        last = steps[-1]
        x, kind = f[last]["position"][()], f[last]["kind"][()]
    # the carve: at the start no fluid inside the box or nearer than dp/2
    f0 = x0[k0 == 0]
    gap0 = np.linalg.norm(np.maximum(np.maximum(lo - f0, f0 - hi), 0), axis=1)
    if gap0.min() < 0.5 * dp - 1e-9:
        fail(f"fluid placed {gap0.min()} m from the obstacle, nearer than dp/2")
    fl = x[kind == 0]
    gap = np.linalg.norm(np.maximum(np.maximum(lo - fl, fl - hi), 0), axis=1)
    if np.any(inside(fl)):
        fail(f"{np.sum(inside(fl))} fluid particles inside the obstacle at {last}")
    print(f"ok: {sel[0].sum()} obstacle particles as the box's, {clear.sum()} ghosts equal, "
          f"{len(fl)} fluid particles outside it (nearest {gap.min():.4f} m at {last})")


def corrupt(path):
    with h5py.File(path, "r") as f:
        g = f["fields"]
        ds = g[sorted(g)[0]]["c0"]
        off, size = ds.id.get_offset(), ds.id.get_storage_size()
    if off is None or size < 16:
        fail(f"{path}: no contiguous field data to corrupt")
    with open(path, "r+b") as o:
        o.seek(off + size // 2)
        o.write(b"\xde\xad\xbe\xef" * 2)
    print(f"ok: 8 bytes overwritten at {off + size // 2} of {path}")


def check_fields(path):
    """The per-particle account `sphdem check` prints (see the usage)."""
    import re
    line = [ln for ln in open(path) if ln.startswith("fields")]
    if len(line) != 1:
        fail("%s: no fields line" % path)
    m = re.match(r"fields\s+(\d+) B per particle:(.*); checkpointed .* (\d+) B$", line[0].strip())
    if not m:
        fail("fields line not understood: " + line[0])
    total, kept = int(m.group(1)), int(m.group(3))
    parts = dict((k, int(b)) for k, b in (f.strip().rsplit(" ", 1) for f in m.group(2).split(",")))
    core = {"position": 24, "velocity": 24, "acceleration": 24, "density": 8, "mass": 8, "kind": 1, "id": 8}
    for k, b in core.items():
        if parts.get(k) != b:
            fail("field %s: %s B, expected %d" % (k, parts.get(k), b))
    if sum(parts.values()) != total:
        fail("fields add up to %d B, the line says %d" % (sum(parts.values()), total))
    if not 0 < kept < total:
        fail("checkpointed %d B of %d" % (kept, total))
    print("ok: %d fields, %d B per particle, %d checkpointed" % (len(parts), total, kept))


def check_ballistic(out, case_path):
    case = json.load(open(case_path))
    g = np.array(case.get("physics", {}).get("gravity", [0, 0, -9.81]), float)
    v0 = np.array(case["particles"][0].get("velocity", [0, 0, 0]), float)
    if case["dim"] == 2:
        g[1] = v0[1] = 0.0
    steps = check_xdmf(out)
    with h5py.File(f"{out}/particles.h5", "r") as f:
        first = None
        worst = 0.0
        for t, n, items in steps:
            grp = items["position"].text.strip().split(":", 1)[1].rsplit("/", 1)[0]
            ids = f[grp + "/id"][:]
            order = np.argsort(ids)
            x = f[grp + "/position"][:][order]
            v = f[grp + "/velocity"][:][order]
            if first is None:
                if t != 0.0:
                    fail(f"first snapshot at t = {t}, not 0")
                first = x.copy()
                if not np.all(f[grp + "/kind"][:] == 0):
                    fail("kind is not fluid (0) everywhere")
            xe = first + v0 * t + 0.5 * g * t * t
            ve = v0 + g * t
            err = max(np.abs(x - xe).max(), np.abs(v - ve).max())
            worst = max(worst, err)
            if err > TOL_POS:
                fail(f"t={t}: ballistic error {err:.3e} > {TOL_POS}")
        if steps[-1][0] != case["time"]["end"]:
            fail(f"last snapshot at t = {steps[-1][0]}, not time.end")
    print(f"ok: {len(steps)} snapshots follow x0 + v0 t + g t^2/2, max error {worst:.2e} (tolerance {TOL_POS})")
    rows = list(csv.DictReader(open(f"{out}/probes.csv")))
    z0 = float(rows[0]["z_mean"])
    worst = 0.0
    for r in rows:
        t = float(r["t"])
        worst = max(worst, abs(float(r["z_mean"]) - (z0 + v0[2] * t + 0.5 * g[2] * t * t)))
    if worst > TOL_POS:
        fail(f"probe z_mean off the trajectory by {worst:.3e}")
    ts = [float(r["t"]) for r in rows]
    if any(b <= a for a, b in zip(ts, ts[1:])):
        fail("probes.csv times are not increasing")
    print(f"ok: probes.csv, {len(rows)} rows, z_mean on the trajectory within {worst:.2e}")


if __name__ == "__main__":
    if sys.argv[1] == "xdmf":
        check_xdmf(*sys.argv[2:4])
    elif sys.argv[1] == "ballistic":
        check_ballistic(sys.argv[2], sys.argv[3])
    elif sys.argv[1] == "fields":
        check_fields(sys.argv[2])
    elif sys.argv[1] == "energy":
        check_energy(sys.argv[2], sys.argv[3])
    elif sys.argv[1] == "mesh":
        check_mesh(*sys.argv[2:7], float(sys.argv[7]))
    elif sys.argv[1] == "corrupt":
        corrupt(sys.argv[2])
    else:
        fail("unknown mode " + sys.argv[1])
