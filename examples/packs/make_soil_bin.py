#!/usr/bin/env python3
"""Writes soil_bin.csv: a loose simple-cubic lattice of 18 x 5 x 7 = 630 balls, R = 2 mm,
spacing 4.4 mm (0.4 mm gaps), each centre jittered by up to +-0.1 mm per axis (seeded, so the
file is the same on every run). Bin: x in [0, 79.2 mm], y in [0, 22 mm], balls up to
z = 30.8 mm. Used by examples/wheel.toml.

    python3 examples/packs/make_soil_bin.py > examples/packs/soil_bin.csv
"""
import random

R = 0.002
S = 0.0044
J = 0.0001
rng = random.Random(20261224)
print("id,x,y,z,radius")
i = 0
for k in range(7):
    for j in range(5):
        for l in range(18):
            i += 1
            x, y, z = ((c + 0.5) * S + rng.uniform(-J, J) for c in (l, j, k))
            print(f"{i},{x:.9e},{y:.9e},{z:.9e},{R}")
