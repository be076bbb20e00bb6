# Bonded cross-check of soildem against Yade (see README.md in this directory).
#
#   yade -n -x yade_spin.py PACK_CSV OUT_CSV [--omega 20] [--steps 5000] [--every 500] [--dt 1e-5]
#
# The initial state of make_spin.py (its formulas are imported): the pack spinning at 20 rad/s with
# a shear wave, no walls, no gravity. Every pair within 0.1 mm is bonded on the first step
# (Ip2_CohFrictMat_CohFrictMat_CohFrictPhys.setCohesionNow, pairs found with
# interactionDetectionFactor = 1 + 0.1 mm / 2R), and the bonds stand for soildem's parallel bonds
# without linear contacts: one spring per bond, kn = k̄n Ā, ks = k̄s Ā, bending kr = k̄n Ī and
# twisting ktw = k̄s J̄ (moments in the incremental form), strengths out of reach. With Ā = πR²,
# Ī = πR⁴/4, J̄ = πR⁴/2 and ks = kn/2 this is E = kn/R, poisson = 1/2, alphaKr = alphaKtw = 1/2 of
# Yade's kr = alphaKr ks R1 R2 and ktw = alphaKtw ks R1 R2; the script checks the stiffnesses and
# the number of bonds. Writes soildem's history.csv columns every EVERY steps.
import argparse
import csv
import math
import os
import sys

from yade import O, utils
from yade.wrapper import (ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb, InteractionLoop,
                          Ig2_Sphere_Sphere_ScGeom6D, Ip2_CohFrictMat_CohFrictMat_CohFrictPhys,
                          Law2_ScGeom6D_CohFrictPhys_CohesionMoment, NewtonIntegrator, CohFrictMat)

# make_spin.py sits beside this script (yade -x puts the script's path in sys.argv[0]).
sys.path.insert(0, os.path.dirname(os.path.abspath(sys.argv[0])))
import make_spin  # noqa: E402

p = argparse.ArgumentParser()
p.add_argument("pack")
p.add_argument("out")
p.add_argument("--omega", type=float, default=make_spin.OMEGA)
p.add_argument("--dt", type=float, default=1.0e-5)
p.add_argument("--steps", type=int, default=5000)
p.add_argument("--every", type=int, default=500)
a = p.parse_args(sys.argv[1:])

BKN, BKS, GAP, RHO = 7.0e8, 3.5e8, 1.0e-4, 2600.0
rows = list(csv.DictReader(open(a.pack)))
R = float(rows[0]["radius"])
area, inertia, polar = math.pi * R**2, math.pi * R**4 / 4.0, math.pi * R**4 / 2.0
kn, ks = BKN * area, BKS * area
mat = O.materials.append(CohFrictMat(young=kn / R, poisson=ks / kn, density=RHO, frictionAngle=0.0,
                                     isCohesive=True, momentRotationLaw=True, alphaKr=0.5,
                                     alphaKtw=0.5, normalCohesion=1e30, shearCohesion=1e30,
                                     fragile=False))
c = make_spin.centre(rows)
ids = {}
for r in rows:
    x, y, z = float(r["x"]), float(r["y"]), float(r["z"])
    b = utils.sphere((x, y, z), R, material=mat)
    v, w = make_spin.initial_velocity(x, y, z, c, a.omega)
    b.state.vel, b.state.angVel = v, w
    ids[O.bodies.append(b)] = int(r["id"])

factor = 1.0 + GAP / (2.0 * R)
ip2 = Ip2_CohFrictMat_CohFrictMat_CohFrictPhys(setCohesionNow=True, setCohesionOnNewContacts=False)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(aabbEnlargeFactor=factor)], verletDist=0.0015),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom6D(interactionDetectionFactor=factor)], [ip2],
                    [Law2_ScGeom6D_CohFrictPhys_CohesionMoment(useIncrementalForm=True)]),
    NewtonIntegrator(damping=0.0, gravity=(0, 0, 0)),
]

out = open(a.out, "w", newline="")
wr = csv.writer(out)
wr.writerow("step,time,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz".split(","))


def snapshot(step):
    for bid in sorted(ids, key=ids.get):
        s = O.bodies[bid].state
        f = O.forces.f(bid)
        wr.writerow([step, repr(O.time), ids[bid]] + [repr(float(v)) for v in (*s.pos, *s.vel, *s.angVel, *f)])


# A first cycle with dt = 0 finds the pairs and bonds them without moving anything; the bonds are
# then made stress-free at their present gap (unp), as soildem's parallel bonds are installed.
O.dt = 0.0
O.run(1, True)
for i in O.interactions:
    if i.isReal:
        i.phys.unp = i.geom.penetrationDepth
        i.phys.normalForce = (0, 0, 0)
        i.phys.shearForce = (0, 0, 0)
O.dt = a.dt
start = O.iter
bonds = [i for i in O.interactions if i.isReal and i.phys.cohesionBroken is False]
print("yade_spin.py: %d bonds, %d real interactions" % (len(bonds), len([i for i in O.interactions if i.isReal])))
for i in bonds[:1]:
    print("yade_spin.py: kn %g ks %g kr %g ktw %g (want %g %g %g %g)" % (
        i.phys.kn, i.phys.ks, i.phys.kr, i.phys.ktw, kn, ks, BKN * inertia, BKS * polar))
snapshot(0)
while O.iter - start < a.steps:
    done = O.iter - start
    O.run(min(a.every - done % a.every, a.steps - done), True)
    done = O.iter - start
    if done % a.every == 0 or done == a.steps:
        snapshot(done)
out.close()
real = [i for i in O.interactions if i.isReal]
print("yade_spin.py: %d steps; %d real interactions, %d bonded at the end -> %s" % (
    O.iter - start, len(real), len([i for i in real if not i.phys.cohesionBroken]), a.out))
