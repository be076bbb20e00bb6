#!/usr/bin/env python3
"""A pack of a wide size distribution: a few coarse grains among many fines.

    python3 bench/wide_pack.py [N_COARSE N_FINE R_COARSE R_FINE FILL OUT.csv]

Defaults: 30 coarse grains of R = 3 mm and 19,970 fines of R = 0.3-0.45 mm (uniform), placed at
random without overlap (random sequential addition, coarse grains first) in a cube sized for a
solid fraction of 0.30, written as `id,x,y,z,radius` (SI units) to bench/packs/wide20000.csv.
R_max / R_min = 10: the plain cell list (cells of 2 R_max) holds ~50 fines a cell. The same
file on every machine (Python's Mersenne Twister, seed 2); a few minutes. Used by
bench/wide20000.toml and the "wide size distributions" section of BENCHMARKS.md.
"""
import math
import os
import random
import sys

args = sys.argv[1:]
n_coarse = int(args[0]) if len(args) > 0 else 30
n_fine = int(args[1]) if len(args) > 1 else 19970
r_coarse = float(args[2]) if len(args) > 2 else 3e-3
r_fine = float(args[3]) if len(args) > 3 else 3e-4
fill = float(args[4]) if len(args) > 4 else 0.30
out = args[5] if len(args) > 5 else os.path.join(os.path.dirname(__file__), "packs", "wide20000.csv")

random.seed(2)
radii = [r_coarse] * n_coarse + [r_fine * (1 + 0.5 * random.random()) for _ in range(n_fine)]
side = (sum(4 / 3 * math.pi * r**3 for r in radii) / fill) ** (1 / 3)
cell = 2 * max(radii)
grid = {}
placed = []


def free(p, r):
    k = [int(c // cell) for c in p]
    for dx in (-1, 0, 1):
        for dy in (-1, 0, 1):
            for dz in (-1, 0, 1):
                for q, rq in grid.get((k[0] + dx, k[1] + dy, k[2] + dz), ()):
                    if sum((a - b) ** 2 for a, b in zip(p, q)) < (r + rq) ** 2:
                        return False
    return True


for r in radii:
    for _ in range(1_000_000):
        p = [random.uniform(r, side - r) for _ in range(3)]
        if free(p, r):
            grid.setdefault(tuple(int(c // cell) for c in p), []).append((p, r))
            placed.append((p, r))
            break
    else:
        sys.exit(f"no room for a ball of radius {r} m: lower FILL")
tmp = out + ".tmp"
with open(tmp, "w") as f:
    f.write("id,x,y,z,radius\n")
    for i, (p, r) in enumerate(placed):
        f.write(f"{i + 1},{p[0]:.9e},{p[1]:.9e},{p[2]:.9e},{r:.9e}\n")
os.replace(tmp, out)
print(f"{len(placed)} balls in a cube of side {side:.6f} m: {out}")
