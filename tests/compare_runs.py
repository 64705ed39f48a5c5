#!/usr/bin/python3
"""compare_runs.py A B: the two runs' snapshots are bit for bit the same
(same times; same values per particle id in every field).  Restart
equivalence is tested with it: an uninterrupted run against one that was
stopped, checkpointed and restarted."""
import sys

import h5py
import numpy as np

a, b = sys.argv[1], sys.argv[2]
with h5py.File(f"{a}/particles.h5", "r") as fa, h5py.File(f"{b}/particles.h5", "r") as fb:
    ga = sorted(k for k in fa if k.startswith("step_"))
    gb = sorted(k for k in fb if k.startswith("step_"))
    ta = [fa[k].attrs["time"] for k in ga]
    tb = [fb[k].attrs["time"] for k in gb]
    if ta != tb:
        print(f"FAIL: snapshot times differ: {ta} vs {tb}")
        sys.exit(1)
    for k in ga:
        oa = np.argsort(fa[k]["id"][:])
        ob = np.argsort(fb[k]["id"][:])
        for name in fa[k]:
            x, y = fa[k][name][:][oa], fb[k][name][:][ob]
            if x.shape != y.shape or not np.array_equal(x, y):
                d = np.abs(x.astype(float) - y.astype(float)).max() if x.shape == y.shape else "shape"
                print(f"FAIL: {k}/{name} differs (max |diff| {d})")
                sys.exit(1)
print(f"ok: {len(ga)} snapshots identical bit for bit (t = {ta[0]}..{ta[-1]})")
