# YADE version of the benchmark cannon scene (workflow/scripts/bench_cannon.py).
#
#   yade -n -x -j THREADS bench/yade_cannon.py yade_spec.json
#
# Same grains (positions and radii of the LIGGGHTS run's sample_placed.data),
# same time step, gravity along the flume, PVC base y = 0 and side walls
# z = 0, W (YADE walls), the 4 x 4 cm obstacle (a fixed YADE box), all grains
# at V_i along +X.  Contact law: ViscElMat (linear spring-dashpot, Pournin
# 2001) with the walton element stiffnesses: material kn = E_n R_m, ks = nu kn
# (YADE joins two materials as springs in series with 2 kn each: the pair
# gets the harmonic mean, k_n = 24 660 N/m grain-grain, as the walton k1), the
# normal damping set by YADE from e_n = 0.5, no tangential damping (et = 1),
# friction angle = min of the two materials (30 deg grain, 19 deg wall,
# 18 deg obstacle).  Feeding zone: grains with x < x_feed have all DOFs
# blocked (NewtonIntegrator keeps their velocity V_i exactly: no gravity, no
# contact force, like LIGGGHTS' setforce 0); a grain is released when it
# crosses x_feed (known in advance: it moves at V_i; a PyRunner every 20 steps
# releases the due grains).  Not reproduced: deletion of grains leaving the
# box (none leave in the timed window of the benchmark).
#
# Prints one line:  YADE_RESULT {"bodies": N, "steps": S, "wall_s": T, ...}
import json
import math
import sys
import time

from yade import O, utils
from yade.wrapper import (ViscElMat, ForceResetter, InsertionSortCollider, Bo1_Sphere_Aabb,
                          Bo1_Wall_Aabb, Bo1_Box_Aabb, InteractionLoop, Ig2_Sphere_Sphere_ScGeom,
                          Ig2_Wall_Sphere_ScGeom, Ig2_Box_Sphere_ScGeom,
                          Ip2_ViscElMat_ViscElMat_ViscElPhys, Law2_ScGeom_ViscElPhys_Basic,
                          NewtonIntegrator, PyRunner)
import yade

spec = json.load(open(sys.argv[-1]))
rad = math.radians
mats = {}
for name in ("grain", "wall", "obstacle"):
    m = spec["materials"][name]
    mats[name] = O.materials.append(ViscElMat(
        kn=m["kn"], ks=m["ks"], en=spec["e_n"], et=1.0, density=spec["density"],
        frictionAngle=rad(spec["friction_deg"][name]), label=name))

W = spec["width"]
O.bodies.append([utils.wall(0.0, axis=1, material=mats["wall"]),
                 utils.wall(0.0, axis=2, material=mats["wall"]),
                 utils.wall(W, axis=2, material=mats["wall"])])
o = spec["obstacle"]
O.bodies.append(utils.box(center=(o["x_face"] + o["depth"] / 2, o["elevation"] + o["height"] / 2, o["z_centre"]),
                          extents=(o["depth"] / 2, o["height"] / 2, o["width"] / 2), fixed=True,
                          material=mats["obstacle"]))

V = spec["V_i"]
x_feed = spec["x_feed"]
ids = O.bodies.append([utils.sphere(tuple(p), r, material=mats["grain"])
                       for p, r in zip(spec["pos"], spec["radius"])])
release = []   # (time the grain crosses x_feed, id), in order
for i, p in zip(ids, spec["pos"]):
    b = O.bodies[i]
    b.state.vel = (V, 0.0, 0.0)
    if p[0] < x_feed:
        b.state.blockedDOFs = "xyzXYZ"
        release.append(((x_feed - p[0]) / V, i))
release.sort()
nxt = [0]


def release_due():
    t = O.time
    k = nxt[0]
    while k < len(release) and release[k][0] <= t:
        O.bodies[release[k][1]].state.blockedDOFs = ""
        k += 1
    nxt[0] = k


O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb(), Bo1_Box_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
                    [Ip2_ViscElMat_ViscElMat_ViscElPhys()],
                    [Law2_ScGeom_ViscElPhys_Basic()]),
    NewtonIntegrator(damping=0.0, gravity=tuple(spec["gravity"])),
    PyRunner(command="release_due()", iterPeriod=20),
]
O.dt = spec["dt"]
steps = int(spec["steps"])
t0 = time.time()
O.run(steps, True)
wall = time.time() - t0
ke = sum(0.5 * O.bodies[i].state.mass * O.bodies[i].state.vel.squaredNorm() for i in ids)
print("YADE_RESULT " + json.dumps({
    "bodies": len(ids), "steps": steps, "wall_s": wall, "threads": yade.config.openmp_threads
    if hasattr(yade.config, "openmp_threads") else None,
    "version": yade.config.version, "interactions": O.interactions.countReal(), "ke": ke,
    "released": nxt[0]}), flush=True)
