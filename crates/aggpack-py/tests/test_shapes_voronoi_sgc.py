"""aggpack.shapes, aggpack.voronoi and aggpack.sgc against the CLI's JSON; seeds give identical arrays."""

import tomllib

import numpy as np
import pytest

from aggpack import dem, sgc, shapes, voronoi
from conftest import EXAMPLES, plain

SGC = EXAMPLES / "sgc"


def test_generated_particles_equal_cli_shapes_generate(cli):
    p = shapes.generate(0.1, 0.05, 0.02, n=3, seed=5)
    out = cli("shapes", "generate", "--d2", 0.1, "--d3", 0.05, "--d8", 0.02, "-n", 3, "--seed", 5)
    assert p.mesh_vertices == out["mesh_vertices"] == 2562
    assert plain(p.to_dict()["spectrum"]) == out["spectrum"]
    for ours, theirs in zip(p.particles, out["particles"]):
        d = ours.to_dict()
        assert ours.vertices.shape == (2562, 3) and ours.vertices.dtype == np.float64
        assert ours.faces.shape == (5120, 3) and ours.faces.dtype == np.int64
        del d["vertices"], d["faces"]
        assert plain(d) == theirs
    assert p.mean.to_dict() == out["mean"] and p.sd.to_dict() == out["sd"]
    again = shapes.generate(0.1, 0.05, 0.02, n=3, seed=5)
    assert all(np.array_equal(a.vertices, b.vertices) for a, b in zip(p.particles, again.particles))
    other = shapes.generate(0.1, 0.05, 0.02, n=1, seed=6)
    assert not np.array_equal(other.particles[0].vertices, p.particles[0].vertices)


def test_spectrum_fit_equals_cli_shapes_fit(cli):
    kw = dict(flatness=0.7, elongation=0.75, particles=4, validation=4, mesh_level=2, seed=3)
    r = shapes.fit(**kw)
    out = cli("shapes", "fit", "--flatness", 0.7, "--elongation", 0.75, "--particles", 4, "--validation", 4,
              "--mesh-level", 2, "--seed", 3)
    assert plain(r.to_dict()) == out


def test_odec_clump_of_a_particle_is_a_dem_template():
    part = shapes.generate(0.1, 0.0, 0.0, n=1, seed=2, level=2).particles[0]
    c = shapes.odec(part.vertices, part.faces, max_spheres=8, seed=4)
    k = c.radii.shape[0]
    assert c.centres.shape == (k, 3) and 1 <= k <= 8 and 0.0 < c.coverage <= 1.0
    again = shapes.odec(part.vertices, part.faces, max_spheres=8, seed=4)
    assert np.array_equal(again.centres, c.centres) and np.array_equal(again.radii, c.radii)
    with pytest.raises(ValueError, match=r"faces\[0, 0\] = 9999 must be an integer in \[0, 162\)"):
        shapes.odec(part.vertices, np.full((1, 3), 9999), max_spheres=8)
    with pytest.raises(ValueError, match="order"):
        shapes.odec(part.vertices, part.faces, order="smallest_first")
    # The clump as a DEM template: two bodies of it, scaled to millimetres, one turned a quarter about z.
    scale = 1e-3
    q = np.array([[1.0, 0.0, 0.0, 0.0], [np.cos(np.pi / 4), 0.0, 0.0, np.sin(np.pi / 4)]])
    s = dem.Scene(np.zeros((0, 3)), np.zeros(0), simulation=dict(dt_s=1e-7, gravity_m_s2=[0, 0, -9.81],
                  cundall_damping=0.0), contact=dict(law="linear_coulomb", kt_over_kn=0.3),
                  materials=[dict(density_kg_m3=2600.0, youngs_modulus_pa=5e7, poisson_ratio=0.3,
                                  friction_coefficient=0.7, restitution=0.5)],
                  clump_templates=[(c.centres * scale, c.radii * scale)], clump_template_index=[0, 0],
                  clump_positions_m=[[0.0, 0.0, 0.01], [0.0, 0.0, 0.02]], clump_orientations=q)
    assert len(s) == 2 * k and s.clump_positions_m.shape == (2, 3)
    with pytest.raises(ValueError, match=r"clump_orientations\[0\] .* must be a unit quaternion"):
        dem.Scene(np.zeros((0, 3)), np.zeros(0), simulation=dict(dt_s=1e-7, gravity_m_s2=[0, 0, 0],
                  cundall_damping=0.0), contact=dict(law="linear_coulomb", kt_over_kn=0.3),
                  materials=[dict(density_kg_m3=2600.0, youngs_modulus_pa=5e7, poisson_ratio=0.3,
                                  friction_coefficient=0.7, restitution=0.5)],
                  clump_templates=[(c.centres * scale, c.radii * scale)], clump_template_index=[0],
                  clump_positions_m=[[0.0, 0.0, 0.01]], clump_orientations=[[2.0, 0.0, 0.0, 0.0]])


def test_voronoi_cells_equal_cli_voronoi(cli, tmp_path):
    seeds = np.random.default_rng(11).random((40, 3))
    path = tmp_path / "seeds.csv"
    np.savetxt(path, seeds, delimiter=",", header="x,y,z", comments="", fmt="%.17g")
    for dom, flags in ((dict(box=(0, 0, 0, 1, 1, 1)), ["--box", "0,0,0,1,1,1"]),
                       (dict(cylinder=(0.5, 0.5, 0.6, 0.0, 1.0), sides=24),
                        ["--cylinder", "0.5,0.5,0.6,0,1", "--sides", 24])):
        if "cylinder" in dom:
            inside = np.hypot(seeds[:, 0] - 0.5, seeds[:, 1] - 0.5) < 0.55
            s = seeds[inside]
            np.savetxt(path, s, delimiter=",", header="x,y,z", comments="", fmt="%.17g")
        else:
            s = seeds
        c = voronoi.cells(s, **dom)
        out = cli("voronoi", path, *flags)
        assert c.volumes.shape == (len(s),) and c.centroids.shape == (len(s), 3)
        assert c.domain_volume == out["domain_volume"] and c.total_volume == out["total_volume"]
        for i, cell in enumerate(out["cells"]):
            assert c.volumes[i] == cell["volume"] and list(c.centroids[i]) == cell["centroid"]
            assert list(c.neighbours[i]) == cell.get("neighbours", cell.get("neighbors"))
            assert c.faces[i] == cell["faces"]
    with pytest.raises(ValueError, match="give the domain as box"):
        voronoi.cells(seeds)
    with pytest.raises(ValueError, match=r"seeds: expected shape \(N, 3\)"):
        voronoi.cells(seeds[:, :2], box=(0, 0, 0, 1, 1, 1))


def test_power_newton_tessellation_reaches_the_target_volumes():
    rng = np.random.default_rng(5)
    seeds = rng.random((30, 3))
    target = rng.uniform(0.5, 2.0, 30)
    r = voronoi.cvt(seeds, target, box=(0, 0, 0, 1, 1, 1))
    assert r.converged and r.seeds.shape == (30, 3) and r.weights.shape == (30,)
    want = np.sort(target / target.sum())  # targets are rescaled to the unit cube's volume
    # The solve stops when every cell is within volume_tolerance_rel (1e-6) of its target.
    assert np.max(np.abs(np.sort(r.volumes) - want) / want) <= 1e-6
    moved = voronoi.cvt(seeds, target, box=(0, 0, 0, 1, 1, 1), method="random_moves", max_iterations=200, seed=3)
    again = voronoi.cvt(seeds, target, box=(0, 0, 0, 1, 1, 1), method="random_moves", max_iterations=200, seed=3)
    assert np.array_equal(moved.seeds, again.seeds) and moved.error == again.error
    with pytest.raises(ValueError, match="method"):
        voronoi.cvt(seeds, target, box=(0, 0, 0, 1, 1, 1), method="lloyd")


def test_sgc_run_from_a_dict_equals_cli_sgc_run(cli):
    with open(SGC / "tiny.toml", "rb") as fh:
        spec = tomllib.load(fh)
    seen = []
    r = sgc.run(spec, progress=lambda g: seen.append((g.gyration, g.height_mm)))
    out = cli("sgc", "run", SGC / "tiny.toml", "--quiet")
    assert list(r.gyrations) == out["gyrations"] and [g for g, _ in seen] == out["gyrations"]
    assert r.height_mm.dtype == np.float64 and list(r.height_mm) == out["height_mm"]
    assert [h for _, h in seen] == out["height_mm"]
    assert list(r.pct_gmm) == out["pct_gmm"] and list(r.servo_mean_error) == out["servo_mean_error"]
    # The ram force per gyration: the CLI's to the bit, and within the servo's 1 % of p A (600 kPa, 9 mm mould).
    assert list(r.ram_force_n) == out["ram_force_n"] and r.target_ram_force_n == out["target_ram_force_n"]
    assert abs(r.target_ram_force_n - 600e3 * np.pi * (0.5e-3 * spec["mould"]["diameter_mm"]) ** 2) < 1e-9
    assert np.all(np.abs(r.ram_force_n / r.target_ram_force_n - 1.0) < 0.01)
    assert plain(r.measures.to_dict()) == plain(out["measures"])
    assert r.particles == out["particles"] and r.steps == out["steps"] and r.dt_s == out["dt_s"]
    assert r.fine_mass_pct == out.get("fine_mass_pct", out.get("fine_mass_percent"))


def test_sgc_progress_errors_and_bad_specs():
    def boom(g):
        raise KeyError("stop here")

    with pytest.raises(KeyError, match="stop here"):
        sgc.run(SGC / "tiny.toml", progress=boom)
    with open(SGC / "tiny.toml", "rb") as fh:
        spec = tomllib.load(fh)
    spec["mould"]["diameter_mm"] = -9.0
    with pytest.raises(ValueError, match="mould"):
        sgc.run(spec)
    with pytest.raises(ValueError, match="spec: expected a dict"):
        sgc.run(3.5)


def test_sweep_manifest_expansion():
    m = sgc.sweep_cases(SGC / "sweep-tiny.toml")
    assert m.name == "sweep-tiny" and len(m.cases) == 4 and len(m.hash) == 16
    ids = [c.id for c in m.cases]
    assert len(set(ids)) == 4 and [c.index for c in m.cases] == [0, 1, 2, 3]
    pairs = {(c.spec.specimen.size_ratio, c.spec.specimen.fine_mass_percent) for c in m.cases}
    assert pairs == {(0.5, 20.0), (0.5, 40.0), (0.66, 20.0), (0.66, 40.0)}
    assert all(c.spec.mould.diameter_mm == 9.0 for c in m.cases)  # the base spec under each case
    assert sgc.sweep_cases(SGC / "sweep-tiny.toml").to_dict() == m.to_dict()
    with pytest.raises(ValueError):
        sgc.sweep_cases(SGC / "no-such-manifest.toml")
