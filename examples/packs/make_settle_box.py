#!/usr/bin/env python3
"""Writes settle_box.csv: a loose simple-cubic lattice of 6 x 6 x 9 = 324 balls, R = 2 mm,
spacing 4.4 mm (0.4 mm gaps), each centre jittered by up to +-0.1 mm per axis (seeded, so the
file is the same on every run). Box: x, y in [0, 26.4 mm], balls up to z = 39.7 mm.

    python3 examples/packs/make_settle_box.py > examples/packs/settle_box.csv
"""
import random

R = 0.002
S = 0.0044
J = 0.0001
rng = random.Random(20240607)
print("id,x,y,z,radius")
i = 0
for k in range(9):
    for j in range(6):
        for l in range(6):
            i += 1
            x, y, z = ((c + 0.5) * S + rng.uniform(-J, J) for c in (l, j, k))
            print(f"{i},{x:.9e},{y:.9e},{z:.9e},{R}")
