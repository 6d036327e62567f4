"""A DEM settle from numpy arrays: spheres dropped into a box, their packing fraction and coordination number.

216 spheres of 1 mm radius on a jittered lattice (seeded) fall into a 13 mm box under gravity with the
Hertz-Mindlin law (the settle benchmark's material: glass-like, e = 0.5, mu = 0.7), then the packing fraction
and coordination number are measured in a central box.

    python examples/python/dem_settle.py
"""

import time

import numpy as np

from aggpack import dem

r = 1e-3
side = 0.013
rng = np.random.default_rng(2024)
grid = np.arange(6) * 2.1 * r + 1.05 * r
z = np.arange(6) * 2.2 * r + 1.1 * r
positions_m = np.array([[x, y, zz] for zz in z for y in grid for x in grid])
positions_m[:, :2] += rng.uniform(-0.02 * r, 0.02 * r, size=(len(positions_m), 2))
radii_m = np.full(len(positions_m), r) * rng.uniform(0.97, 1.0, size=len(positions_m))

material = dict(density_kg_m3=2600.0, youngs_modulus_pa=5e7, poisson_ratio=0.3, friction_coefficient=0.7,
                restitution=0.5)
walls = [dict(type="plane", point_m=p, normal=n) for p, n in [
    ([0, 0, 0], [1, 0, 0]), ([side, 0, 0], [-1, 0, 0]), ([0, 0, 0], [0, 1, 0]), ([0, side, 0], [0, -1, 0]),
    ([0, 0, 0], [0, 0, 1])]]
scene = dem.Scene(positions_m, radii_m, simulation=dict(dt_s=1.18e-5, gravity_m_s2=[0, 0, -9.81], cundall_damping=0.0),
                  contact=dict(law="hertz_mindlin"), materials=[material], walls=walls)
t0 = time.perf_counter()
for _ in range(6):
    rep = scene.run(2500)
    print(f"t = {rep.time_s:.4f} s: kinetic energy {rep.kinetic_j:.3e} J, {rep.contacts} contacts")
print(f"{len(scene)} spheres, {scene.step_count} steps in {time.perf_counter() - t0:.2f} s")

top = scene.positions_m[:, 2].max()
a = scene.analyse(box_min_m=[3 * r, 3 * r, 2 * r], box_max_m=[side - 3 * r, side - 3 * r, top - 2 * r])
print(f"bed height {top * 1e3:.2f} mm; central box: packing fraction {a.packing_fraction:.4f} "
      f"(+- {a.packing_fraction_error:.1e}), coordination number {a.coordination_number:.2f} "
      f"over {a.spheres_in_box} spheres")
