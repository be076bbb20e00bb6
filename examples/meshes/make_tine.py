#!/usr/bin/env python3
"""Writes tine.stl: a straight tine for examples/tine.toml, a plate 12 mm wide and 2 mm thick
whose working face rises 25 mm from its tip at a rake angle of 60 degrees to the horizontal,
leaning back from the direction of travel (+x). Millimetres; the tip's front edge runs along y
at x = 0, z = 0, from y = -6 to +6. A closed solid of 12 facets, each counter-clockwise seen
from outside (its outward side: where the balls are)."""
import math

W, T, L, RAKE = 12.0, 2.0, 25.0, math.radians(60.0)
up = (-math.cos(RAKE), 0.0, math.sin(RAKE))        # along the face, from the tip upwards
n = (math.sin(RAKE), 0.0, math.cos(RAKE))          # the working face's outward normal
def p(s, y, t):
    # s along the face from the tip, y across, t behind the face (into the plate)
    return tuple(s * up[k] + (y if k == 1 else 0.0) - t * n[k] for k in range(3))
# Corners: bits 0 = up the face, 1 = +y, 2 = behind.
c = [p(L * (i & 1), W * ((i >> 1) & 1) - W / 2, T * ((i >> 2) & 1)) for i in range(8)]
def out(f):
    # The outward normal of the corners' quad, to check the winding.
    a, b, d = c[f[0]], c[f[1]], c[f[3]]
    u = [b[k] - a[k] for k in range(3)]
    v = [d[k] - a[k] for k in range(3)]
    return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]
faces = [
    [0, 1, 3, 2],  # the working face (t = 0)
    [4, 6, 7, 5],  # the back (t = T)
    [0, 4, 5, 1],  # y = -W/2
    [2, 3, 7, 6],  # y = +W/2
    [0, 2, 6, 4],  # the tip edge (s = 0)
    [1, 5, 7, 3],  # the top (s = L)
]
centre = [sum(q[k] for q in c) / 8 for k in range(3)]
lines = ["solid tine"]
for f in faces:
    m = [sum(c[i][k] for i in f) / 4 - centre[k] for k in range(3)]
    if sum(a * b for a, b in zip(out(f), m)) < 0:
        f = f[::-1]
    for tri in ([f[0], f[1], f[2]], [f[0], f[2], f[3]]):
        lines.append("  facet normal 0 0 0")
        lines.append("    outer loop")
        for i in tri:
            lines.append("      vertex %.9g %.9g %.9g" % c[i])
        lines.append("    endloop")
        lines.append("  endfacet")
lines.append("endsolid tine")
open("tine.stl", "w").write("\n".join(lines) + "\n")
