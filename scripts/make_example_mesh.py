#!/usr/bin/env python3
"""Write scenes/meshes/peanut.off, the example mesh of capsule.shape = "file" (docs/scenes.md).

A peanut: the unit icosphere of `--subdivisions` (2: 162 vertices, 320 triangles) mapped by
(x, y, z) -> (w(z) x, w(z) y, 1.6 z) with the waist w(z) = 0.8 (1 - 0.4 exp(-(z / 0.4)^2)). The map
is one-to-one (w > 0, z -> 1.6 z increasing), so the surface stays closed and embedded; capsim
centres and scales it to equal-volume radius 1 on import. Usage: scripts/make_example_mesh.py [OUT]
"""
import math
import sys


def icosahedron():
    p = (1 + math.sqrt(5)) / 2
    v = [(-1, p, 0), (1, p, 0), (-1, -p, 0), (1, -p, 0), (0, -1, p), (0, 1, p),
         (0, -1, -p), (0, 1, -p), (p, 0, -1), (p, 0, 1), (-p, 0, -1), (-p, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    return [unit(x) for x in v], f


def unit(x):
    n = math.sqrt(sum(c * c for c in x))
    return tuple(c / n for c in x)


def subdivide(v, f):
    mid = {}

    def middle(i, j):
        key = (min(i, j), max(i, j))
        if key not in mid:
            v.append(unit(tuple((a + b) / 2 for a, b in zip(v[i], v[j]))))
            mid[key] = len(v) - 1
        return mid[key]

    out = []
    for a, b, c in f:
        ab, bc, ca = middle(a, b), middle(b, c), middle(c, a)
        out += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
    return v, out


def outward(v, f):
    """Every triangle counter-clockwise seen from outside: (x1 - x0) x (x2 - x0) . x0 > 0."""
    def cross(a, b):
        return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
    res = []
    for a, b, c in f:
        e1 = [q - p for p, q in zip(v[a], v[b])]
        e2 = [q - p for p, q in zip(v[a], v[c])]
        n = cross(e1, e2)
        res.append((a, b, c) if sum(x * y for x, y in zip(n, v[a])) > 0 else (a, c, b))
    return res


def peanut(x):
    w = 0.8 * (1 - 0.4 * math.exp(-(x[2] / 0.4) ** 2))
    return (w * x[0], w * x[1], 1.6 * x[2])


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else "scenes/meshes/peanut.off"
    v, f = icosahedron()
    for _ in range(2):
        v, f = subdivide(v, f)
    f = outward(v, f)
    with open(out, "w") as o:
        o.write("OFF\n# peanut: scripts/make_example_mesh.py (icosphere s = 2 mapped to a waisted capsule)\n")
        o.write(f"{len(v)} {len(f)} 0\n")
        for x in map(peanut, v):
            o.write(" ".join(repr(c) for c in x) + "\n")
        for t in f:
            o.write("3 %d %d %d\n" % t)


if __name__ == "__main__":
    main()
