# aggpack `cargo xtask bench-peers --clumps`: the dimer variant of the settle scene in YADE (run as
# `yade -n -x [-j2] settle_clumps_yade.py`). Written from the scene specification (docs/PERFORMANCE.md,
# "Clumps against YADE"); the runner replaces the double-brace fields. The cloud's fifth column is the clump:
# consecutive rows of one clump become one rigid body by `O.bodies.appendClumped` with the union's mass and
# inertia integrated on a grid (discretization {{clump_discretization}}), as dem-core's union quadrature does.
# Physics as settle_yade.py: Hertz-Mindlin (Ip2_FrictMat_FrictMat_MindlinPhys + Law2_ScGeom_MindlinPhys_Mindlin)
# with en = es = restitution, Coulomb friction, six infinite walls, gravity -z, NewtonIntegrator damping 0.
# Prints one line "AGGPACK_TIMING {json}" with the wall time of each segment and the CPU time of the dense one.
import json, math, time
from yade import utils

side, height = {{side_m}}, {{height_m}}
steel = O.materials.append(FrictMat(young={{youngs_pa}}, poisson={{poisson}}, density={{density}},
                                    frictionAngle=math.atan({{friction}})))
walls = [(0.0, 0), (side, 0), (0.0, 1), (side, 1), (0.0, 2), (height, 2)]
O.bodies.append([utils.wall(pos, axis=axis, sense=0, material=steel) for pos, axis in walls])
clumps = {}
order = []
with open('cloud.txt') as cloud:
    for row in cloud:
        if row.startswith('#') or not row.strip():
            continue
        x, y, z, r, c = row.split()[:5]
        if c not in clumps:
            clumps[c] = []
            order.append(c)
        clumps[c].append(utils.sphere((float(x), float(y), float(z)), float(r), material=steel))
members = []
for c in order:
    _, ids = O.bodies.appendClumped(clumps[c], discretization={{clump_discretization}})
    members.extend(ids)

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
    for i in members:
        b = O.bodies[i]
        p = b.state.pos
        out.write('%.9e %.9e %.9e %.9e\n' % (p[0], p[1], p[2], b.shape.radius))
print('AGGPACK_TIMING ' + json.dumps({'settle_s': mid - start, 'dense_s': end - mid,
                                     'dense_cpu_s': cpu_end - cpu_mid, 'threads': O.numThreads}))
