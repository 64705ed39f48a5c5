#!/usr/bin/python3
"""make_stl.py cylinder R H N OUT.stl: write a closed cylinder of radius R
and height H (m), its axis the z axis from z = 0, its side N flat facets,
as an ASCII STL with outward normals (cases/meshes/pier.stl:
`make_stl.py cylinder 0.05 0.6 32 cases/meshes/pier.stl`)."""
import math
import sys


def cylinder(r, h, n):
    ring = [(r * math.cos(2 * math.pi * k / n), r * math.sin(2 * math.pi * k / n)) for k in range(n)]
    tris = []
    for k in range(n):
        (x0, y0), (x1, y1) = ring[k], ring[(k + 1) % n]
        tris.append(((x0, y0, 0), (x1, y1, 0), (x1, y1, h)))  # side, counter-clockwise seen from outside
        tris.append(((x0, y0, 0), (x1, y1, h), (x0, y0, h)))
        tris.append(((0, 0, 0), (x1, y1, 0), (x0, y0, 0)))    # bottom, facing -z
        tris.append(((0, 0, h), (x0, y0, h), (x1, y1, h)))    # top, facing +z
    return tris


def normal(a, b, c):
    u = [b[i] - a[i] for i in range(3)]
    v = [c[i] - a[i] for i in range(3)]
    n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
    s = math.sqrt(sum(x * x for x in n))
    return [x / s for x in n]


def main():
    if len(sys.argv) != 6 or sys.argv[1] != "cylinder":
        sys.exit(__doc__)
    r, h, n, out = float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4]), sys.argv[5]
    with open(out, "w") as f:
        f.write("solid cylinder\n")
        for t in cylinder(r, h, n):
            f.write(" facet normal %.9g %.9g %.9g\n  outer loop\n" % tuple(normal(*t)))
            for p in t:
                f.write("   vertex %.9g %.9g %.9g\n" % p)
            f.write("  endloop\n endfacet\n")
        f.write("endsolid cylinder\n")


if __name__ == "__main__":
    main()
