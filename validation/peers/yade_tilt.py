# Cross-check of soildem against Yade (see README.md in this directory).
#
#   yade -n -x yade_tilt.py PACK_CSV OUT_CSV [--mu 0.6] [--damping 0.7] [--steps 5000] [--every 500]
#
# The pack (CSV id,x,y,z,radius) at rest in a box of six walls x, y in [0, L], z in [0, H], when
# gravity turns by 20 degrees towards -x. Linear contacts kn = 2e4 N/m, ks = 1e4 N/m (FrictMat with
# E = kn / R and "poisson" = ks / kn, so that Ip2_FrictMat_FrictMat_FrictPhys gives kn and ks for
# equal balls and for the walls; checked on the first step), Coulomb friction mu, Cundall's local
# damping (NewtonIntegrator.damping), no dashpots, dt = 1e-5 s. Writes soildem's history.csv
# columns (step,time,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz) every EVERY steps, ids those of the CSV;
# f is the summed contact force.
import argparse
import csv
import math
import sys

from yade import O, utils
from yade.wrapper import (ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb, Bo1_Wall_Aabb,
                          InteractionLoop, Ig2_Sphere_Sphere_ScGeom, Ig2_Wall_Sphere_ScGeom,
                          Ip2_FrictMat_FrictMat_FrictPhys, Law2_ScGeom_FrictPhys_CundallStrack,
                          NewtonIntegrator, FrictMat)

p = argparse.ArgumentParser()
p.add_argument("pack")
p.add_argument("out")
p.add_argument("--mu", type=float, default=0.6)
p.add_argument("--damping", type=float, default=0.7)
p.add_argument("--steps", type=int, default=5000)
p.add_argument("--every", type=int, default=500)
p.add_argument("--lx", type=float, default=0.0693)
p.add_argument("--h", type=float, default=0.1134)
p.add_argument("--tilt", type=float, default=20.0, help="degrees")
a = p.parse_args(sys.argv[1:])

KN, KS, RHO = 2.0e4, 1.0e4, 2600.0
rows = list(csv.DictReader(open(a.pack)))
radius = float(rows[0]["radius"])
if any(abs(float(r["radius"]) - radius) > 1e-15 for r in rows):
    sys.exit("yade_tilt.py: the stiffness mapping assumes equal balls")
mat = O.materials.append(FrictMat(young=KN / radius, poisson=KS / KN, density=RHO,
                                  frictionAngle=math.atan(a.mu)))
ids = {}
for r in rows:
    b = utils.sphere((float(r["x"]), float(r["y"]), float(r["z"])), radius, material=mat)
    ids[O.bodies.append(b)] = int(r["id"])
for axis, pos, sense in ((0, 0.0, 1), (0, a.lx, -1), (1, 0.0, 1), (1, a.lx, -1), (2, 0.0, 1),
                         (2, a.h, -1)):
    O.bodies.append(utils.wall(pos, axis, sense=sense, material=mat))

t = math.radians(a.tilt)
g = (-9.81 * math.sin(t), 0.0, -9.81 * math.cos(t))
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()], verletDist=0.0015),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()],
                    [Ip2_FrictMat_FrictMat_FrictPhys()], [Law2_ScGeom_FrictPhys_CundallStrack()]),
    NewtonIntegrator(damping=a.damping, gravity=g),
]
O.dt = 1.0e-5

out = open(a.out, "w", newline="")
w = csv.writer(out)
w.writerow("step,time,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz".split(","))


def snapshot():
    for bid in sorted(ids, key=ids.get):
        s = O.bodies[bid].state
        f = O.forces.f(bid)
        w.writerow([O.iter, repr(O.time), ids[bid]] + [repr(float(v)) for v in
                   (*s.pos, *s.vel, *s.angVel, *f)])


snapshot()
O.run(1, True)
kn = {(type(O.bodies[i.id1].shape).__name__, type(O.bodies[i.id2].shape).__name__): (i.phys.kn, i.phys.ks)
      for i in O.interactions if i.isReal}
for k, (n, s) in sorted(kn.items()):
    if abs(n - KN) > 1e-6 * KN or abs(s - KS) > 1e-6 * KS:
        sys.exit("yade_tilt.py: %s contact has kn = %g, ks = %g (want %g, %g)" % (k, n, s, KN, KS))
print("yade_tilt.py: contact stiffnesses", kn)
while O.iter < a.steps:
    O.run(min(a.every - O.iter % a.every, a.steps - O.iter), True)
    if O.iter % a.every == 0 or O.iter == a.steps:
        snapshot()
out.close()
print("yade_tilt.py: %d steps, %d balls -> %s" % (O.iter, len(ids), a.out))
