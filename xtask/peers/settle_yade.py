# aggpack `cargo xtask bench-peers`: the settle scene in YADE (run as `yade -n -x [-j2] settle_yade.py`).
# Written from the scene specification (docs/PERFORMANCE.md, "dem-core benchmarks"); the runner replaces
# the double-brace fields. Physics: Hertz-Mindlin (Ip2_FrictMat_FrictMat_MindlinPhys +
# Law2_ScGeom_MindlinPhys_Mindlin) with en = es = restitution, Coulomb friction, six infinite walls,
# gravity -z, NewtonIntegrator damping explicitly 0 (YADE's default would be 0.2).
# Prints one line "AGGPACK_TIMING {json}" with the wall time of each segment and the CPU time of the dense one.
import json, math, time
from yade import utils

side, height = {{side_m}}, {{height_m}}
steel = O.materials.append(FrictMat(young={{youngs_pa}}, poisson={{poisson}}, density={{density}},
                                    frictionAngle=math.atan({{friction}})))
walls = [(0.0, 0), (side, 0), (0.0, 1), (side, 1), (0.0, 2), (height, 2)]
O.bodies.append([utils.wall(pos, axis=axis, sense=0, material=steel) for pos, axis in walls])
balls = []
with open('cloud.txt') as cloud:
    for row in cloud:
        if row.startswith('#') or not row.strip():
            continue
        x, y, z, r = (float(v) for v in row.split()[:4])
        balls.append(utils.sphere((x, y, z), r, material=steel))
O.bodies.append(balls)

O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Wall_Aabb()]),
    InteractionLoop(
        [Ig2_Sphere_Sphere_ScGeom(), Ig2_Wall_Sphere_ScGeom()],
        [Ip2_FrictMat_FrictMat_MindlinPhys(en={{restitution}}, es={{restitution}})],
        [Law2_ScGeom_MindlinPhys_Mindlin()],
    ),
    NewtonIntegrator(gravity=(0.0, 0.0, -{{gravity}}), damping=0.0),
]
O.dt = {{dt_s}}

start = time.time()
O.run({{settle_steps}}, True)
mid = time.time()
cpu_mid = time.process_time()
O.run({{dense_steps}}, True)
cpu_end = time.process_time()
end = time.time()

with open('final.txt', 'w') as out:
    for b in O.bodies:
        if isinstance(b.shape, Sphere):
            p = b.state.pos
            out.write('%.9e %.9e %.9e %.9e\n' % (p[0], p[1], p[2], b.shape.radius))
print('AGGPACK_TIMING ' + json.dumps({'settle_s': mid - start, 'dense_s': end - mid,
                                     'dense_cpu_s': cpu_end - cpu_mid, 'threads': O.numThreads}))
