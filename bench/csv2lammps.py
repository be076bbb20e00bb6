#!/usr/bin/env python3
"""Convert a pack CSV (id,x,y,z,radius; SI) into a LAMMPS / LIGGGHTS data file.

Both codes read the same file: LAMMPS `atom_style sphere` and LIGGGHTS
`atom_style granular` both use the Atoms line `id type diameter density x y z`.
All balls get type 1 and density 2600 kg/m^3 (override with --density); the file
declares two atom types, the second being the walls' material in LIGGGHTS
(`primitive type 2`), which gives the walls their own damping constant.

The walls of the benchmark (fix wall/gran in the .in files) are planes at
x = 0 and Lx, y = 0 and Ly, z = 0 and H.  With `boundary f f f` the simulation
box must contain them, so the box written here is the wall box grown by
--margin on every side (default 1 mm, a third of a ball radius). With --periodic the box is
the cell [0, Lx] x [0, Ly] itself (`boundary p p f`), grown along z alone; with --periodic-z as
well, [0, Lx] x [0, Ly] x [0, H] (`boundary p p p`).

Usage:
    python3 bench/csv2lammps.py PACK.csv OUT.data --lx LX [--ly LY] --h H
        [--density 2600] [--margin 0.001] [--periodic [--periodic-z]]
Standard library only.
"""
import argparse
import csv
import sys


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("csv", help="pack CSV with header id,x,y,z,radius")
    ap.add_argument("data", help="output data file")
    ap.add_argument("--lx", type=float, required=True, help="wall box side along x (m)")
    ap.add_argument("--ly", type=float, default=None, help="wall box side along y (m), default = lx")
    ap.add_argument("--h", type=float, required=True, help="wall box height (m)")
    ap.add_argument("--density", type=float, default=2600.0, help="kg/m^3")
    ap.add_argument("--margin", type=float, default=0.001,
                    help="box extends this far (m) beyond the walls on every side")
    ap.add_argument("--periodic", action="store_true",
                    help="the box is exactly [0, lx] x [0, ly] (a cell periodic on x and y); the "
                         "margin applies along z alone")
    ap.add_argument("--periodic-z", action="store_true",
                    help="with --periodic: z periodic too, the box exactly [0, h] along z")
    a = ap.parse_args(argv)
    ly = a.lx if a.ly is None else a.ly
    m = a.margin

    with open(a.csv, newline="") as f:
        rd = csv.reader(f)
        header = next(rd)
        if [h.strip() for h in header] != ["id", "x", "y", "z", "radius"]:
            sys.exit("unexpected header %r (want id,x,y,z,radius)" % header)
        rows = [r for r in rd if r]

    out = []
    for r in rows:
        i, x, y, z, rad = int(r[0]), float(r[1]), float(r[2]), float(r[3]), float(r[4])
        if not (0.0 <= x <= a.lx and 0.0 <= y <= ly and 0.0 <= z <= a.h):
            sys.exit("ball %d at (%g, %g, %g) lies outside the walls" % (i, x, y, z))
        out.append("%d 1 %r %r %r %r %r\n" % (i, 2.0 * rad, a.density, x, y, z))

    with open(a.data, "w") as f:
        f.write("# soildem bench pack from %s: %d balls, walls [0,%r]x[0,%r]x[0,%r]\n\n"
                % (a.csv.replace("\\", "/").split("/")[-1], len(rows), a.lx, ly, a.h))
        f.write("%d atoms\n2 atom types\n\n" % len(rows))  # type 2: the walls' material (LIGGGHTS)
        mx = 0.0 if a.periodic else m
        f.write("%r %r xlo xhi\n" % (0.0 - mx, a.lx + mx))
        f.write("%r %r ylo yhi\n" % (0.0 - mx, ly + mx))
        mz = 0.0 if a.periodic and a.periodic_z else m
        f.write("%r %r zlo zhi\n\n" % (-mz, a.h + mz))
        f.write("Atoms\n\n")
        f.writelines(out)
    mx = 0.0 if a.periodic else m
    mz = 0.0 if a.periodic and a.periodic_z else m
    print("wrote %s: %d atoms, box [%g,%g]x[%g,%g]x[%g,%g]"
          % (a.data, len(rows), 0.0 - mx, a.lx + mx, 0.0 - mx, ly + mx, -mz, a.h + mz), file=sys.stderr)


if __name__ == "__main__":
    main()
