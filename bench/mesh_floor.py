#!/usr/bin/env python3
"""The cost of a mesh wall: writes into DIR (default /tmp/mesh_floor) a scene of the
settle_box pack (examples/packs/settle_box.csv) settling for 4,000 steps on a floor made of an
N x N grid of squares split into 2 N^2 facets (a binary STL), and the same scene on a rectangle
floor, for timing `soildem run` on each:

    python3 bench/mesh_floor.py [N] [DIR]
    soildem run -q DIR/mesh.toml; soildem run -q DIR/rect.toml
"""
import os, sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from floor_stl import write_floor  # noqa: E402

n = int(sys.argv[1]) if len(sys.argv) > 1 else 100
d = sys.argv[2] if len(sys.argv) > 2 else "/tmp/mesh_floor"
os.makedirs(d, exist_ok=True)
L = 0.0264
count = write_floor(os.path.join(d, "floor.stl"), n, L)
pack = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "examples", "packs", "settle_box.csv"))
head = f'''[simulation]
timestep = "auto"
steps = 4000
gravity = [0.0, 0.0, -9.81]
local_damping = 0.7
[contact]
convention = "contact"
kn = 1.0e4
ks = 5.0e3
friction = 0.5
[packing]
file = "{pack}"
density = 2600.0
'''
sides = ""
for (c, nrm, u, hu, hv) in [
    ([0.0, 0.0132, 0.025], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 0.0132, 0.025),
    ([0.0264, 0.0132, 0.025], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 0.0132, 0.025),
    ([0.0132, 0.0, 0.025], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], 0.0132, 0.025),
    ([0.0132, 0.0264, 0.025], [0.0, -1.0, 0.0], [1.0, 0.0, 0.0], 0.0132, 0.025),
]:
    k = len(sides.split("[[wall]]"))
    sides += f'''[[wall]]
id = {k + 1}
kind = "rectangle"
center = {c}
normal = {nrm}
axis_u = {u}
half_u = {hu}
half_v = {hv}
kn = 1.0e4
ks = 5.0e3
'''
floor_mesh = '''[[wall]]
id = 1
kind = "mesh"
file = "floor.stl"
kn = 1.0e4
ks = 5.0e3
'''
floor_rect = '''[[wall]]
id = 1
kind = "rectangle"
center = [0.0132, 0.0132, 0.0]
normal = [0.0, 0.0, 1.0]
axis_u = [1.0, 0.0, 0.0]
half_u = 0.0132
half_v = 0.0132
kn = 1.0e4
ks = 5.0e3
'''
out = "[output]\ninterval = 4000\n"
open(os.path.join(d, "mesh.toml"), "w").write(head + floor_mesh + sides + out)
open(os.path.join(d, "rect.toml"), "w").write(head + floor_rect + sides + out)
print(f"{count} facets in {d}")
