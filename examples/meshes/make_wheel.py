#!/usr/bin/env python3
"""Writes wheel.stl: a lugged wheel for examples/wheel.toml, its axle along y through the
origin. Millimetres: a rim of radius 8 and width 12 (y from -6 to +6) carrying 8 straight lugs
across its width, each 2 high, 3 wide at its root and 2 at its tip. The outline in the x-z
plane (the points of 64 around the rim that lie between the lugs, and 4 for each lug) is star-shaped about the axle, so each side is a
fan of triangles from its centre. A closed solid of 4 facets for each of its outline's points, each
counter-clockwise seen from outside (its outward side: where the balls are).

    cd examples/meshes && python3 make_wheel.py
"""
import math

R, W, H, LUGS = 8.0, 12.0, 2.0, 8
ROOT, TIP = 3.0, 2.0          # lug widths along the rim [mm]
RIM = 64                      # rim points around (lugs between them)

# The outline: (angle, radius) in increasing angle, about the y axis: the rim's points outside
# the lugs' roots, and each lug's four corners.
centres = [2 * math.pi * (j + 0.25) / LUGS for j in range(LUGS)]
half_root = ROOT / 2 / R
def in_lug(a):
    return any(abs((a - c + math.pi) % (2 * math.pi) - math.pi) <= half_root for c in centres)
outline = [(2 * math.pi * k / RIM, R) for k in range(RIM) if not in_lug(2 * math.pi * k / RIM)]
for c in centres:
    for da, r in ((-half_root, R), (-TIP / 2 / (R + H), R + H),
                  (TIP / 2 / (R + H), R + H), (half_root, R)):
        outline.append(((c + da) % (2 * math.pi), r))
outline.sort()
# x = r cos a, z = r sin a: the angle grows from +x towards +z.
pts = [(r * math.cos(a), r * math.sin(a)) for a, r in outline]

def v(p, y):
    return (p[0], y, p[1])

def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])

def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))

tris = []
n = len(pts)
for i in range(n):
    p, q = pts[i], pts[(i + 1) % n]
    # The outer surface between outline points p and q: outward is away from the axle.
    tris.append([v(p, -W / 2), v(q, -W / 2), v(q, W / 2)])
    tris.append([v(p, -W / 2), v(q, W / 2), v(p, W / 2)])
    # The two sides: fans from the centres, outward along -y and +y.
    tris.append([(0.0, -W / 2, 0.0), v(q, -W / 2), v(p, -W / 2)])
    tris.append([(0.0, W / 2, 0.0), v(p, W / 2), v(q, W / 2)])

def dot(a, b):
    return sum(x * y for x, y in zip(a, b))

# Outward winding: the solid's signed volume (the divergence theorem) is positive, and every
# facet of the outer surface faces away from the solid's inside (the midpoint of its edge on
# the axle side lies behind it).
volume = sum(dot(t[0], cross(t[1], t[2])) for t in tris) / 6
if volume < 0:
    tris = [[t[0], t[2], t[1]] for t in tris]
    volume = -volume
for t in tris:
    nrm = cross(sub(t[1], t[0]), sub(t[2], t[0]))
    m = [sum(c[k] for c in t) / 3 for k in range(3)]
    if abs(abs(m[1]) - W / 2) < 1e-9:
        assert nrm[1] * m[1] > 0, t
    else:
        inside = (0.3 * m[0], m[1], 0.3 * m[2])
        assert dot(nrm, sub(m, inside)) > 0, t
ring = math.pi * R * R * W
print("volume %.1f mm3 (the rim alone %.1f)" % (volume, ring))
lines = ["solid wheel"]
for t in tris:
    lines.append("  facet normal 0 0 0")
    lines.append("    outer loop")
    for p in t:
        lines.append("      vertex %.9g %.9g %.9g" % p)
    lines.append("    endloop")
    lines.append("  endfacet")
lines.append("endsolid wheel")
open("wheel.stl", "w").write("\n".join(lines) + "\n")
print(len(tris), "facets")
