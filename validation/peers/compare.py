#!/usr/bin/env python3
"""Compare the ball trajectories of two codes on the same scene.

    compare.py FIRST SECOND [--case NAME] [--mass KG] [--gravity GX,GY,GZ] [--periodic LX,LY[,LZ]]
               [--shear RATE --dt DT] [--no-header]

FIRST and SECOND are each either a CSV with the columns of soildem's history.csv
(step,time,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz,...; soildem, or Yade through yade_tilt.py) or a
LAMMPS / LIGGGHTS dump pattern with a '*' for the step (columns id x y z vx vy vz omegax omegay
omegaz fx fy fz; their f includes gravity, which --mass and --gravity take off). For every step
after 0 that both have, it prints the root-mean-square difference of the ball positions, the
root-mean-square displacement of the balls since step 0 in FIRST (the scale of the motion; with
--spin, the displacement from a rigid spin of the initial positions), their ratio, the largest position
difference, the kinetic energies of translation of both (with --mass, the mass of every ball), and
the root-mean-square difference and size of the balls' summed contact forces, as CSV rows that
start with the case name. With --periodic (a cell periodic on x and y, from 0 to LX and LY, and on
z to LZ if given), a position difference or displacement is taken to the nearest image; with
--shear as well, the cell is sheared at RATE (flow x, gradient z: the image one LZ up stands
RATE * LZ * t along x, Lees-Edwards) and the displacement is measured from the start sheared
affinely about the cell's centre (the fluctuation's scale). Standard library only.
"""
import argparse
import csv
import glob
import math
import re
import sys


def read_history(path):
    steps = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            s = int(row["step"])
            steps.setdefault(s, {})[int(row["id"])] = [
                float(row[k]) for k in ("x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz")
            ]
    return steps


def read_lammps(pattern, mass, gravity):
    steps = {}
    for path in glob.glob(pattern):
        m = re.match(re.escape(pattern).replace(r"\*", r"(\d+)") + "$", path)
        if not m:
            continue
        s = int(m.group(1))
        with open(path) as f:
            lines = f.read().splitlines()
        head = lines.index(next(l for l in lines if l.startswith("ITEM: ATOMS")))
        cols = lines[head].split()[2:]
        ix = {c: i for i, c in enumerate(cols)}
        balls = {}
        g = [mass * gi for gi in gravity]
        for line in lines[head + 1 :]:
            v = line.split()
            balls[int(v[ix["id"]])] = [float(v[ix[k]]) for k in ("x", "y", "z", "vx", "vy", "vz")] + [
                float(v[ix[k]]) - gk for k, gk in zip(("fx", "fy", "fz"), g)
            ]
        steps[s] = balls
    return steps


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("first")
    p.add_argument("second")
    p.add_argument("--case", default="compare")
    p.add_argument("--no-header", action="store_true")
    p.add_argument("--mass", type=float, default=0.0)
    p.add_argument("--gravity", default="0,0,0")
    p.add_argument("--spin", default=None, metavar="OMEGA,CX,CY",
                   help="measure the displacement from a rigid spin at OMEGA rad/s about the z axis "
                        "through (CX, CY) instead of from the start")
    p.add_argument("--dt", type=float, default=1e-5, help="timestep [s] (with --spin)")
    p.add_argument("--periodic", default=None, metavar="LX,LY[,LZ]",
                   help="positions differ by the nearest image in a cell periodic on x and y (and z)")
    p.add_argument("--shear", type=float, default=0.0, metavar="RATE",
                   help="the cell periodic on x, y, z is sheared at RATE 1/s, flow x, gradient z")
    a = p.parse_args()
    cell = ([float(v) for v in a.periodic.split(",")] + [0.0, 0.0])[:3] if a.periodic else [0.0] * 3

    def diff(p, q, s):
        d = [p[k] - q[k] for k in range(3)]
        if cell[2] > 0:
            n = round(d[2] / cell[2])
            d[2] -= n * cell[2]
            d[0] -= n * a.shear * cell[2] * s * a.dt
        for k in (0, 1):
            if cell[k] > 0:
                d[k] -= cell[k] * round(d[k] / cell[k])
        return d

    g = [float(x) for x in a.gravity.split(",")]
    load = lambda path: read_lammps(path, a.mass, g) if "*" in path else read_history(path)
    ours, theirs = load(a.first), load(a.second)
    common = sorted(set(ours) & set(theirs))
    common = [s for s in common if s > 0]  # step 0: the same input; forces not yet computed
    if not common or 0 not in ours:
        sys.exit("no common steps after 0 (or no step 0 in %s)" % a.first)
    x0 = ours[0]
    if not a.no_header:
        print("case,step,rms_diff_m,rms_disp_m,ratio,max_diff_m,ke_first_j,ke_second_j,"
              "rms_force_diff_n,rms_force_n")
    for s in common:
        o, t = ours[s], theirs[s]
        ids = sorted(set(o) & set(t))
        n = len(ids)
        d2 = [sum(v * v for v in diff(o[i], t[i], s)) for i in ids]
        ref = x0
        if a.shear:
            g = a.shear * s * a.dt
            ref = {i: [x0[i][0] + g * (x0[i][2] - 0.5 * cell[2]), x0[i][1], x0[i][2]] for i in ids}
        if a.spin:
            om, cx, cy = (float(v) for v in a.spin.split(","))
            c, si = math.cos(om * s * a.dt), math.sin(om * s * a.dt)
            ref = {i: [cx + c * (x0[i][0] - cx) - si * (x0[i][1] - cy),
                       cy + si * (x0[i][0] - cx) + c * (x0[i][1] - cy), x0[i][2]] for i in ids}
        u2 = [sum(v * v for v in diff(o[i], ref[i], s)) for i in ids]
        f2 = [sum((o[i][k] - t[i][k]) ** 2 for k in range(6, 9)) for i in ids]
        fs = [sum(o[i][k] ** 2 for k in range(6, 9)) for i in ids]
        ke_o = 0.5 * a.mass * sum(sum(o[i][k] ** 2 for k in range(3, 6)) for i in ids)
        ke_t = 0.5 * a.mass * sum(sum(t[i][k] ** 2 for k in range(3, 6)) for i in ids)
        rd, ru = math.sqrt(sum(d2) / n), math.sqrt(sum(u2) / n)
        print(f"{a.case},{s},{rd:.4e},{ru:.4e},{(rd / ru if ru > 0 else 0):.4f},{math.sqrt(max(d2)):.4e},"
              f"{ke_o:.4e},{ke_t:.4e},{math.sqrt(sum(f2) / n):.4e},{math.sqrt(sum(fs) / n):.4e}")


if __name__ == "__main__":
    main()
