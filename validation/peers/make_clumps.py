#!/usr/bin/env python3
"""Writes the clump cross-check's inputs (see README.md): the benchmark's settled 2,000-ball pack
with its touching balls joined two by two into rigid dumbbells, for soildem and for LAMMPS.

    make_clumps.py PACK_CSV SCENE_IN SCENE_OUT LAMMPS_DATA_IN LAMMPS_DATA_OUT [--friction MU]

Pairs: in id order, each ball not yet paired takes the nearest unpaired ball within 1.02 (R_A +
R_B) of it; a ball left without one stays free (LAMMPS: molecule 0). SCENE_IN is a tilt scene
(tilt_elastic.toml): its packing path is made absolute, its friction set to MU if given, and the
pairs appended as [[clump]] entries. LAMMPS_DATA_IN (from bench/csv2lammps.py) gets a Molecules
section: the pair's number for its two balls, 0 for a free ball. Standard library only.
"""
import argparse
import csv
import math
import os
import re


def pairs(rows):
    """The dumbbells: (id, id) pairs, in id order, by the rule above."""
    balls = sorted(
        (int(r["id"]), tuple(float(r[k]) for k in ("x", "y", "z")), float(r["radius"]))
        for r in rows
    )
    # A cell list of twice the largest diameter.
    cell = 2.0 * 2.0 * max(b[2] for b in balls)
    grid = {}
    for k, (_, x, _) in enumerate(balls):
        grid.setdefault(tuple(int(math.floor(c / cell)) for c in x), []).append(k)
    taken = [False] * len(balls)
    out = []
    for k, (i, x, r) in enumerate(balls):
        if taken[k]:
            continue
        key = tuple(int(math.floor(c / cell)) for c in x)
        best = None
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for dz in (-1, 0, 1):
                    for m in grid.get((key[0] + dx, key[1] + dy, key[2] + dz), []):
                        if m == k or taken[m]:
                            continue
                        j, y, s = balls[m]
                        d = math.dist(x, y)
                        if d < 1.02 * (r + s) and (best is None or (d, j) < best[:2]):
                            best = (d, j, m)
        if best is not None:
            taken[k] = taken[best[2]] = True
            out.append((i, best[1]))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("pack")
    ap.add_argument("scene_in")
    ap.add_argument("scene_out")
    ap.add_argument("data_in")
    ap.add_argument("data_out")
    ap.add_argument("--friction", type=float, default=None)
    a = ap.parse_args()
    rows = list(csv.DictReader(open(a.pack, newline="")))
    pp = pairs(rows)
    scene = open(a.scene_in).read()
    scene = re.sub(r'^file = ".*"', 'file = "%s"' % os.path.abspath(a.pack), scene, flags=re.M)
    if a.friction is not None:
        scene = re.sub(r"^friction = .*", "friction = %r" % a.friction, scene, flags=re.M)
    with open(a.scene_out, "w") as f:
        f.write(scene.rstrip("\n") + "\n")
        for n, (i, j) in enumerate(pp, start=1):
            f.write("\n[[clump]]\nid = %d\nballs = [%d, %d]\n" % (n, i, j))
    mol = {int(r["id"]): 0 for r in rows}
    for n, (i, j) in enumerate(pp, start=1):
        mol[i] = mol[j] = n
    with open(a.data_out, "w") as f:
        f.write(open(a.data_in).read().rstrip("\n") + "\n\nMolecules\n\n")
        for i in sorted(mol):
            f.write("%d %d\n" % (i, mol[i]))
    print("%d dumbbells, %d free balls" % (len(pp), len(rows) - 2 * len(pp)))


if __name__ == "__main__":
    main()
