#!/usr/bin/env python3
"""Chung & Ooi (2011) tests 3 and 4 as sweeps of real sphdem runs.

  dem_sweep.py t3 SPHDEM OUT [--e 0.2,0.45,0.6,0.85] [--v 0.1,1,10]
      restitution put in vs out, Al oxide and cast iron (data/README.md)
  dem_sweep.py t4 SPHDEM OUT DATA_DIR [--angles 5,10,...] [--png FILE]
      oblique impact: rebound angle of the contact point and tangential
      restitution of the centre against the theory curves in DATA_DIR
Prints one JSON object (errors and the table); exit 0.
"""
import argparse
import csv
import json
import math
import os
import subprocess

MATERIALS = {  # E, nu, density (tests/data/README.md, test 3)
    "al_oxide": (3.8e11, 0.23, 4000.0),
    "cast_iron": (1.0e11, 0.25, 7000.0),
}


def run(sd, case, out, sets):
    cmd = [sd, "run", case, "--out", out, "--quiet", "--threads", "1", "--overwrite"]
    for s in sets:
        cmd += ["--set", s]
    subprocess.run(cmd, check=True)
    rows = list(csv.DictReader(open(os.path.join(out, "bodies.csv"))))
    return rows[0], rows[-1]


def t3(a):
    table, worst = [], 0.0
    for name, (E, nu, rho) in MATERIALS.items():
        for e in [float(x) for x in a.e.split(",")]:
            for v in [float(x) for x in a.v.split(",")]:
                out = os.path.join(a.out, "t3_%s_%g_%g" % (name, e, v))
                # the gap before contact closes in 5 us whatever the speed
                z0 = 0.0025 + 5e-6 * v
                first, last = run(a.sphdem, "cases/dem/chung_ooi_t3.json", out, [
                    "materials.sphere.E=%g" % E, "materials.sphere.nu=%g" % nu,
                    "materials.sphere.density=%g" % rho,
                    "materials.sphere.restitution=%g" % e,
                    "bodies[0].velocity=[0,0,%r]" % -v, "bodies[0].position=[0,0,%r]" % z0,
                    "time.end=%g" % (5e-6 + 8 * 6.1e-6 * (3.9 / v) ** 0.2)])
                got = -float(last["vz"]) / float(first["vz"])
                worst = max(worst, abs(got / e - 1))
                table.append({"material": name, "v": v, "e_in": e, "e_out": got})
    print(json.dumps({"max_rel_err": worst, "runs": table}))


def theory(path):
    rows = [r for r in csv.DictReader(open(path)) if r["series"].startswith("theory")]
    return [(float(r["incident_deg"]), float(r[list(r)[-1]])) for r in rows]


def interp(xs, ys, x):
    for k in range(len(xs) - 1):
        if xs[k] <= x <= xs[k + 1]:
            f = (x - xs[k]) / (xs[k + 1] - xs[k])
            return ys[k] + f * (ys[k + 1] - ys[k])
    return None


def t4(a):
    R, V = 0.0025, 3.9
    ang_th = theory(os.path.join(a.data, "test4_rebound_angle_deg.csv"))
    et_th = theory(os.path.join(a.data, "test4_tangential_restitution.csv"))
    res = []
    for deg in [float(x) for x in a.angles.split(",")]:
        th = math.radians(deg)
        out = os.path.join(a.out, "t4_%g" % deg)
        vx, vz = V * math.sin(th), -V * math.cos(th)
        _, last = run(a.sphdem, "cases/dem/chung_ooi_t4.json", out,
                      ["bodies[0].velocity=[%r,0,%r]" % (vx, vz)])
        ux, uz, wy = float(last["vx"]), float(last["vz"]), float(last["wy"])
        # contact point (the sphere's bottom) moves at ux - R wy along x
        reb = math.degrees(math.atan2(ux - R * wy, uz))
        res.append({"incident_deg": deg, "rebound_deg": reb, "e_t": ux / vx})
    def rms(th, key):
        xs, ys = [p[0] for p in th], [p[1] for p in th]
        d = [r[key] - interp(xs, ys, r["incident_deg"]) for r in res
             if interp(xs, ys, r["incident_deg"]) is not None]
        return math.sqrt(sum(x * x for x in d) / len(d)), len(d)
    ra, na = rms(ang_th, "rebound_deg")
    re, ne = rms(et_th, "e_t")
    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(1, 2, figsize=(9, 3.6))
        for k, (th, key, lab) in enumerate(((ang_th, "rebound_deg", "rebound angle of the contact point (deg)"),
                                            (et_th, "e_t", "tangential restitution"))):
            ax[k].plot([p[0] for p in th], [p[1] for p in th], "k-", label="theory (Chung & Ooi 2011)")
            ax[k].plot([r["incident_deg"] for r in res], [r[key] for r in res], "o", label="sphdem")
            ax[k].set_xlabel("incident angle (deg)")
            ax[k].set_ylabel(lab)
            ax[k].legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(a.png, dpi=80)
    print(json.dumps({"rms_rebound_deg": ra, "rms_e_t": re, "n": min(na, ne), "runs": res}))


if __name__ == "__main__":
    p = argparse.ArgumentParser()
    p.add_argument("test", choices=["t3", "t4"])
    p.add_argument("sphdem")
    p.add_argument("out")
    p.add_argument("data", nargs="?")
    p.add_argument("--e", default="0.2,0.45,0.6,0.85")
    p.add_argument("--v", default="0.1,1,10")
    p.add_argument("--angles", default="5,10,15,20,25,30,35,40,50,60,70,80,85")
    p.add_argument("--png")
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    (t3 if a.test == "t3" else t4)(a)
