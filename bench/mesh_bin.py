#!/usr/bin/env python3
"""The cost of a fine mesh under many balls: writes into DIR (default /tmp/mesh_bin) a scene of
the 20,000-ball bench pack (bench/packs/settled20000.csv, in ten blocks of balls) resting for
STEPS steps (default 300) on a floor made of an N x N grid of squares split into 2 N^2 facets
(a binary STL), and the same scene on a plane floor, for timing `soildem run` on each:

    python3 bench/mesh_bin.py [N] [DIR] [STEPS]
    soildem run -q DIR/mesh.toml; soildem run -q DIR/plane.toml
"""
import os, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from floor_stl import write_floor  # noqa: E402

n = int(sys.argv[1]) if len(sys.argv) > 1 else 100
d = sys.argv[2] if len(sys.argv) > 2 else "/tmp/mesh_bin"
steps = int(sys.argv[3]) if len(sys.argv) > 3 else 300
os.makedirs(d, exist_ok=True)
L = 0.1575
count = write_floor(os.path.join(d, "floor.stl"), n, L)
pack = os.path.abspath(os.path.join(os.path.dirname(__file__), "packs", "settled20000.csv"))
head = f"""[simulation]
timestep = 1.0e-5
steps = {steps}
gravity = [0.0, 0.0, -9.81]
local_damping = 0.7
[contact]
convention = "contact"
kn = 2.0e4
ks = 1.0e4
friction = 0.6
[packing]
file = "{pack}"
density = 2600.0
"""
sides = ""
for k, (p, nrm) in enumerate([((0, 0, 0), (1, 0, 0)), ((L, 0, 0), (-1, 0, 0)),
                               ((0, 0, 0), (0, 1, 0)), ((0, L, 0), (0, -1, 0))]):
    sides += f"""[[wall]]
id = {k + 2}
kind = "plane"
point = [{p[0]}, {p[1]}, {p[2]}]
normal = [{nrm[0]}, {nrm[1]}, {nrm[2]}]
kn = 2.0e4
ks = 1.0e4
"""
tail = "[output]\ninterval = 100000\n"
floor_mesh = """[[wall]]
id = 1
kind = "mesh"
file = "floor.stl"
kn = 2.0e4
ks = 1.0e4
friction = 0.6
"""
floor_plane = """[[wall]]
id = 1
kind = "plane"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
kn = 2.0e4
ks = 1.0e4
friction = 0.6
"""
open(os.path.join(d, "mesh.toml"), "w").write(head + floor_mesh + sides + tail)
open(os.path.join(d, "plane.toml"), "w").write(head + floor_plane + sides + tail)
print(count, "facets ->", d)
