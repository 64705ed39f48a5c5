#!/usr/bin/python3
"""quicklook.py RUN_DIR [--color speed|pressure] [--every N] [--out DIR]:
pictures of a run without ParaView: one PNG per snapshot of particles.h5
(every Nth), the fluid coloured by speed or pressure, the walls faint, the
bodies' surface spheres outlined; seen from the side (x-z) and, in 3D,
from above (x-y). Writes DIR/frame_NNNN.png (DIR: RUN_DIR/quicklook),
RUN_DIR/quicklook.png (the last frame) and, where ffmpeg is installed,
RUN_DIR/quicklook.mp4.
"""
import argparse
import glob
import os
import shutil
import subprocess

import h5py
import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PatchCollection  # noqa: E402
from matplotlib.patches import Circle  # noqa: E402

FLUID, WALL, BODY = 0, 1, 2  # particles.h5 "kind"


def frames(h5):
    """The snapshot groups in time order."""
    return sorted((k for k in h5 if k.startswith("step_")), key=lambda k: int(k.split("_")[1]))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("run")
    ap.add_argument("--color", choices=("speed", "pressure"), default="speed")
    ap.add_argument("--every", type=int, default=1, help="every Nth snapshot")
    ap.add_argument("--out")
    a = ap.parse_args()
    out = a.out or os.path.join(a.run, "quicklook")
    os.makedirs(out, exist_ok=True)
    for old in glob.glob(os.path.join(out, "frame_*.png")):
        os.remove(old)
    h5 = h5py.File(os.path.join(a.run, "particles.h5"), "r")
    names = frames(h5)[::a.every]
    if not names:
        raise SystemExit("quicklook.py: %s: no snapshots in particles.h5" % a.run)
    first = h5[names[0]]
    dim3 = np.ptp(first["position"][:, 1]) > 0
    # one colour scale for the whole film: from the first and last snapshots' fluid
    def field(g):
        fl = g["kind"][:] == FLUID
        if a.color == "speed":
            return np.linalg.norm(g["velocity"][:][fl], axis=1)
        return g["pressure"][:][fl]
    hi = max(float(np.percentile(field(h5[n]), 99.5)) if field(h5[n]).size else 0 for n in (names[0], names[-1]))
    hi = hi if hi > 0 else 1.0
    pos_all = first["position"][:]
    lo_x, hi_x = pos_all[:, 0].min(), pos_all[:, 0].max()
    label = "speed (m/s)" if a.color == "speed" else "pressure (Pa)"
    for k, name in enumerate(names):
        g = h5[name]
        pos, kind = g["position"][:], g["kind"][:]
        fl, wl = kind == FLUID, kind == WALL
        c = field(g)
        panels = [(0, 2, "x (m)", "z (m)", "side")] + ([(0, 1, "x (m)", "y (m)", "from above")] if dim3 else [])
        spans = [np.ptp(pos_all[:, j]) / max(np.ptp(pos_all[:, 0]), 1e-9) for _, j, _, _, _ in panels]
        fig, axes = plt.subplots(len(panels), 1, figsize=(11, 1.0 + 10 * sum(spans) + 0.6 * len(panels)),
                                 squeeze=False, constrained_layout=True, gridspec_kw={"height_ratios": spans})
        for ax, (i, j, xl, yl, title) in zip(axes[:, 0], panels):
            ax.scatter(pos[wl, i], pos[wl, j], s=0.2, c="0.85", rasterized=True, linewidths=0)
            sc = ax.scatter(pos[fl, i], pos[fl, j], s=0.6, c=c, cmap="viridis", vmin=0, vmax=hi, rasterized=True,
                            linewidths=0)
            if "bodies" in g:
                b = g["bodies"]
                circles = [Circle((p[i], p[j]), r) for p, r in zip(b["position"][:], b["radius"][:])]
                ax.add_collection(PatchCollection(circles, facecolor="none", edgecolor="k", linewidth=0.6))
            ax.set_xlim(lo_x, hi_x)
            ax.set_aspect("equal")
            ax.set_xlabel(xl)
            ax.set_ylabel(yl)
            ax.set_title("%s, t = %.2f s" % (title, g.attrs["time"]), fontsize=9)
        fig.colorbar(sc, ax=axes[:, 0].tolist(), label=label, shrink=0.9, aspect=15)
        fig.savefig(os.path.join(out, "frame_%04d.png" % k), dpi=90)
        plt.close(fig)
    last = os.path.join(a.run, "quicklook.png")
    shutil.copyfile(os.path.join(out, "frame_%04d.png" % (len(names) - 1)), last)
    print("wrote %d frames in %s; the last: %s" % (len(names), out, last))
    if shutil.which("ffmpeg"):
        mp4 = os.path.join(a.run, "quicklook.mp4")
        r = subprocess.run(["ffmpeg", "-y", "-loglevel", "error", "-framerate", "10", "-i",
                            os.path.join(out, "frame_%04d.png"), "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2",
                            "-pix_fmt", "yuv420p", mp4])
        print("wrote " + mp4 if r.returncode == 0 else "ffmpeg failed: no MP4")
    else:
        print("no ffmpeg on PATH: no MP4 (apt-get install ffmpeg)")


if __name__ == "__main__":
    main()
