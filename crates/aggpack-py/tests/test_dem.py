"""aggpack.dem: scenes from arrays equal scene files and the CLI, threads and restarts change no bit, the GIL is
released during a run, Ctrl-C interrupts it, a blow-up raises RuntimeError, bad arrays are named."""

import os
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

from aggpack import dem
from conftest import EXAMPLES

CYLINDER = EXAMPLES / "dem" / "small_generated_cylinder.toml"

MATERIAL = dict(density_kg_m3=2600.0, youngs_modulus_pa=5e7, poisson_ratio=0.3, friction_coefficient=0.7,
                restitution=0.5)
SIM = dict(dt_s=2e-6, gravity_m_s2=[0.0, 0.0, -9.81], cundall_damping=0.0)
CONTACT = dict(law="linear_coulomb", kt_over_kn=0.3)
WALLS = [dict(type="cylinder", base_m=[0.0, 0.0, -0.001], axis=[0.0, 0.0, 1.0], radius_m=0.0105, length_m=0.05),
         dict(type="plane", point_m=[0.0, 0.0, 0.0], normal=[0.0, 0.0, 1.0])]


def from_arrays(pos, radii, threads=1, **kw):
    return dem.Scene(pos, radii, simulation=dict(SIM, threads=threads), contact=CONTACT, materials=[MATERIAL],
                     walls=WALLS, analysis=dict(box_min_m=[-0.004, -0.004, 0.003], box_max_m=[0.004, 0.004, 0.008]),
                     **kw)


def test_arrays_scene_equals_the_scene_file_and_the_cli(cli, tmp_path):
    f = dem.Scene.from_file(CYLINDER)
    a = from_arrays(f.positions_m, f.radii_m)
    assert a.positions_m.shape == (200, 3) and a.positions_m.dtype == np.float64 and len(a) == 200
    f.run(2000)
    rep = a.run(2000, chunk=300)
    assert rep.step == 2000 and a.step_count == 2000
    for name in ("positions_m", "velocities_m_s", "angular_velocities_rad_s"):
        assert np.array_equal(getattr(a, name), getattr(f, name)), name
    out = cli("dem", "run", CYLINDER, "--steps", 2000, "--out", tmp_path, "--quiet")
    an = a.analyse()
    assert an.packing_fraction == out["packing_fraction"]
    assert an.coordination_number == out["coordination_number"]
    assert an.spheres_in_box == out["spheres_in_box"]
    e = a.energy()
    assert e.kinetic_j == out["energies"]["kinetic_j"] and e.elastic_j == out["energies"]["elastic_j"]
    final = np.loadtxt(tmp_path / "final.txt", comments="#")
    assert np.allclose(final[:, :3], a.positions_m, rtol=0, atol=1e-12 * 0.03)  # the cloud file's printed digits


def test_contacts_come_back_as_arrays():
    s = dem.Scene.from_file(CYLINDER)
    s.run(30_000)  # the spheres reach the floor and each other after about 12,000 steps
    c = s.contacts()
    m = c.pairs.shape[0]
    assert c.pairs.dtype == np.int64 and c.pairs.shape == (m, 2) and m > 0
    assert c.normal_force_n.shape == (m, 3) and c.tangential_force_n.shape == (m, 3) and c.overlap_m.shape == (m,)
    assert np.all(c.pairs[:, 0] < c.pairs[:, 1]) and np.all(c.overlap_m > 0)
    counts = np.asarray(s.contact_counts())
    assert counts.sum() == 2 * m


def test_one_and_two_threads_and_a_restart_give_the_same_bits(tmp_path):
    f = dem.Scene.from_file(CYLINDER)
    one = from_arrays(f.positions_m, f.radii_m, threads=1)
    two = from_arrays(f.positions_m, f.radii_m, threads=2)
    assert two.threads == 2
    one.run(1500)
    two.run(1500)
    assert np.array_equal(one.positions_m, two.positions_m)
    ck = tmp_path / "ck.bin"
    one.checkpoint(ck)
    blob = one.checkpoint_bytes()
    one.run(1000)
    again = from_arrays(f.positions_m, f.radii_m)
    again.restore(ck)
    assert again.step_count == 1500
    again.run(1000)
    third = from_arrays(f.positions_m, f.radii_m)
    third.restore_bytes(blob)
    third.run(1000)
    for s in (again, third):
        assert np.array_equal(s.positions_m, one.positions_m)
        assert np.array_equal(s.velocities_m_s, one.velocities_m_s)


def test_same_seed_same_arrays():
    a, b = dem.Scene.from_file(CYLINDER), dem.Scene.from_file(CYLINDER)
    assert np.array_equal(a.positions_m, b.positions_m)
    a.run(500)
    b.run(500)
    assert np.array_equal(a.positions_m, b.positions_m)


def test_run_releases_the_gil():
    s = dem.Scene.from_file(CYLINDER)
    t0 = time.perf_counter()
    s.run(1000)
    per_step = (time.perf_counter() - t0) / 1000
    steps = int(0.5 / max(per_step, 1e-7)) + 1000  # about half a second of stepping
    done = threading.Event()

    def work():
        s.run(steps, chunk=steps)
        done.set()

    t = threading.Thread(target=work)
    ticks = 0
    t.start()
    while not done.is_set():
        ticks += 1  # Python bytecode of this thread runs while the other steps in one chunk
        time.sleep(0.001)
    t.join()
    assert s.step_count == 1000 + steps
    assert ticks >= 20, ticks


def test_ctrl_c_interrupts_a_run():
    s = dem.Scene.from_file(CYLINDER)
    # A real SIGINT from another process, as a terminal's Ctrl-C is, with Python's own handler in place:
    # a process started in the background by a non-interactive shell inherits SIGINT ignored, and Python
    # then installs no handler (neither a signal nor _thread.interrupt_main would reach the run).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    killer = subprocess.Popen(["sh", "-c", f"sleep 0.2; kill -INT {os.getpid()}"])
    try:
        with pytest.raises(KeyboardInterrupt):
            s.run(10_000_000, chunk=100)
    finally:
        killer.wait()
        signal.signal(signal.SIGINT, previous)
    assert 0 < s.step_count < 10_000_000 and s.step_count % 100 == 0


def test_a_blow_up_raises_runtime_error_with_the_stop_report():
    pos = np.array([[0.0, 0.0, 0.01], [0.0, 0.0, 0.0125]])
    # A step far above the critical one: the spheres overlap by 1.5 radii in the first step.
    sim = dict(dt_s=2e-4, gravity_m_s2=[0.0, 0.0, 0.0], cundall_damping=0.0, allow_unsafe_dt=True)
    s = dem.Scene(pos, [1e-3, 1e-3], simulation=sim, contact=dict(law="hertz_mindlin"), materials=[MATERIAL],
                  velocities_m_s=[[0.0, 0.0, 5.0], [0.0, 0.0, -5.0]])
    with pytest.raises(RuntimeError, match=r"DEM run stopped: excessive overlap .* between sphere 0 and sphere 1 in "
                       r"step 1; try dt <= \d"):
        s.run(1000)
    assert s.step_count == 1


def test_bad_arrays_and_sections_are_named():
    ok = dict(simulation=SIM, contact=CONTACT, materials=[MATERIAL])
    with pytest.raises(ValueError, match=r"positions_m: expected shape \(N, 3\), got \(2, 2\)"):
        dem.Scene([[0.0, 0.0], [1.0, 1.0]], [1e-3, 1e-3], **ok)
    with pytest.raises(ValueError, match="radii_m: expected 2 values, got 3"):
        dem.Scene([[0, 0, 0.01], [0, 0, 0.02]], [1e-3] * 3, **ok)
    with pytest.raises(ValueError, match=r"positions_m: expected real numbers"):
        dem.Scene(np.array([["a", "b", "c"]]), [1e-3], **ok)
    with pytest.raises(ValueError, match=r"material_index\[1\] = 3 must be an integer in \[0, 1\)"):
        dem.Scene([[0, 0, 0.01], [0, 0, 0.02]], [1e-3, 1e-3], material_index=[0, 3], **ok)
    with pytest.raises(ValueError, match="simulation: missing field `dt_s`"):
        dem.Scene([[0, 0, 0.01]], [1e-3], simulation={"gravity_m_s2": [0, 0, 0], "cundall_damping": 0.0},
                  contact=CONTACT, materials=[MATERIAL])
    with pytest.raises(ValueError, match="contact.law"):
        dem.Scene([[0, 0, 0.01]], [1e-3], simulation=SIM, contact={"law": "glue"}, materials=[MATERIAL])
    with pytest.raises(ValueError, match="radius"):
        dem.Scene([[0, 0, 0.01]], [-1e-3], **ok)
    with pytest.raises(ValueError, match="dt"):
        dem.Scene([[0, 0, 0.01]], [1e-3], simulation=dict(SIM, dt_s=1e-2), contact=CONTACT, materials=[MATERIAL])


def test_clumps_from_member_arrays():
    members = (np.array([[0.0, 0.0, 0.003], [0.0, 0.0, 0.0045]]), np.array([1e-3, 1e-3]))
    sim = dict(SIM, dt_s=1e-6)
    s = dem.Scene(np.zeros((0, 3)), np.zeros(0), simulation=sim, contact=CONTACT, materials=[MATERIAL],
                  walls=[WALLS[1]], clumps=[members])
    assert len(s) == 2 and s.clump_positions_m.shape == (1, 3)
    s.run(2000)
    assert s.clump_positions_m[0, 2] < 0.00375  # it falls
