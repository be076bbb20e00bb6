#!/usr/bin/env python3
"""Build a large benchmark pack by tiling a settled pack laterally.

The settled pack (default: settled20000.csv next to this script, 20,000 balls,
R = 3 mm, box x, y in [0, L], z in [0, H] with L = 0.1575 m, H = 0.2079 m) is
copied NX x NY times side by side with a pitch of exactly L, so the tiled pack
lives in a box [0, NX*L] x [0, NY*L] x [0, H].  Ids are renumbered 1..N in the
order tile (ix, iy) then the source row order, so the output is deterministic
(byte-identical on every run with the same inputs).

The default 5 x 2 tiling gives 200,000 balls in a 0.7875 x 0.315 x 0.2079 m box.
Balls that touched an inner wall of the source box now meet the balls of the
neighbouring tile (overlap of a few tens of micrometres at the seams), so the
tiled pack relaxes slightly in its first steps; it stays a quasi-static pack.

Usage:
    python3 bench/packs/tile_pack.py [--src settled20000.csv] [--l 0.1575]
        [--h 0.2079] [--nx 5] [--ny 2] [-o settled200000.csv]

Prints the box dimensions of the tiled pack as a line
    BOX N=<n> LX=<lx> LY=<ly> H=<h>
Standard library only.
"""
import argparse
import csv
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--src", default=os.path.join(HERE, "settled20000.csv"),
                    help="source pack CSV (id,x,y,z,radius)")
    ap.add_argument("--l", type=float, default=0.1575,
                    help="lateral side L of the source box (m), used as tile pitch")
    ap.add_argument("--h", type=float, default=0.2079, help="height H of the box (m)")
    ap.add_argument("--nx", type=int, default=5, help="tiles along x")
    ap.add_argument("--ny", type=int, default=2, help="tiles along y")
    ap.add_argument("-o", "--out", default=os.path.join(HERE, "settled200000.csv"),
                    help="output CSV")
    a = ap.parse_args(argv)

    with open(a.src, newline="") as f:
        rd = csv.reader(f)
        header = next(rd)
        if [h.strip() for h in header] != ["id", "x", "y", "z", "radius"]:
            sys.exit("unexpected header %r (want id,x,y,z,radius)" % header)
        rows = [(float(r[1]), float(r[2]), float(r[3]), r[4].strip()) for r in rd if r]

    for x, y, z, rad in rows:
        if not (0.0 <= x <= a.l and 0.0 <= y <= a.l and 0.0 <= z <= a.h):
            sys.exit("ball at (%g, %g, %g) outside the source box L=%g H=%g"
                     % (x, y, z, a.l, a.h))

    tmp = a.out + ".tmp"
    n = 0
    with open(tmp, "w", newline="") as f:
        f.write("id,x,y,z,radius\n")
        for ix in range(a.nx):
            ox = ix * a.l
            for iy in range(a.ny):
                oy = iy * a.l
                lines = []
                for x, y, z, rad in rows:
                    n += 1
                    lines.append("%d,%r,%r,%r,%s\n" % (n, x + ox, y + oy, z, rad))
                f.write("".join(lines))
    os.replace(tmp, a.out)

    lx, ly = a.nx * a.l, a.ny * a.l
    print("BOX N=%d LX=%.10g LY=%.10g H=%.10g" % (n, lx, ly, a.h))
    print("wrote %s (%d balls, %.1f MB); box [0,%.10g] x [0,%.10g] x [0,%.10g] m"
          % (a.out, n, os.path.getsize(a.out) / 1e6, lx, ly, a.h), file=sys.stderr)


if __name__ == "__main__":
    main()
