# aggpack peer trajectories `linear_frictionless` and `hertz_frictionless` (YADE 2023.02a), by the argument
# `linear` or `hertz`: the linear law of the dissertation's chapter 3 (Ip2_FrictMat_FrictMat_FrictPhys +
# Law2_ScGeom_FrictPhys_CundallStrack) or Hertz-Mindlin (Ip2_FrictMat_FrictMat_MindlinPhys +
# Law2_ScGeom_MindlinPhys_Mindlin), frictionless, no damping, no gravity: two unequal spheres in an oblique impact,
# and a third sphere thrown at a wall (utils.wall, z = -1.5 mm). Writes trajectory.txt: iteration, body id, x y z,
# v, angular velocity every 10 iterations. Regenerate: `cargo xtask peer-trajectories` (runs
# `yade -n -x frictionless_yade.py LAW`).
import sys
from yade import *
O.materials.append(FrictMat(young=5e7, poisson=0.3, frictionAngle=0.0, density=2600, label='grain'))
s1 = sphere((0, 0, 0), 1e-3, material='grain')
s2 = sphere((1.6e-3, 0, 0.7e-3), 0.5e-3, material='grain')
w = utils.wall((0, 0, -1.5e-3), axis=2, sense=1, material='grain')
s3 = sphere((5e-3, 0, -1.5e-3 + 0.6e-3), 0.6e-3, material='grain')
O.bodies.append([s1, s2, w, s3])
O.bodies[0].state.vel = Vector3(0.8, 0.1, 0)
O.bodies[1].state.vel = Vector3(-0.4, 0, 0.2)
O.bodies[3].state.vel = Vector3(0.3, 0, -0.2)
out = open('trajectory.txt', 'w')
def dump():
    for i in (0, 1, 3):
        b = O.bodies[i]
        p, v, a = b.state.pos, b.state.vel, b.state.angVel
        out.write("%d %d %.17e %.17e %.17e %.17e %.17e %.17e %.17e %.17e %.17e\n"
                  % (O.iter, i, p[0], p[1], p[2], v[0], v[1], v[2], a[0], a[1], a[2]))
law = sys.argv[1] if len(sys.argv) > 1 else 'linear'
if law == 'linear':
    ip2, law2 = Ip2_FrictMat_FrictMat_FrictPhys(), Law2_ScGeom_FrictPhys_CundallStrack()
elif law == 'hertz':
    ip2, law2 = Ip2_FrictMat_FrictMat_MindlinPhys(), Law2_ScGeom_MindlinPhys_Mindlin()
else:
    raise SystemExit('law must be linear or hertz, not %r' % law)
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()], verletDist=5e-4),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()], [ip2], [law2]),
    NewtonIntegrator(damping=0.0, gravity=(0, 0, 0)),
    PyRunner(command='dump()', iterPeriod=10),
]
O.dt = 1e-6
O.run(600, True)
out.close()
