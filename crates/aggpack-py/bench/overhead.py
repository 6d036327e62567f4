"""The cost of the binding, side by side: the same work through one vectorised call and through many calls.

    python crates/aggpack-py/bench/overhead.py

- volumetrics of 10,000 specimens: one call with arrays vs 10,000 calls with numbers;
- a DEM scene (fixtures/examples/dem/small_generated_cylinder.toml, 200 spheres): 2,000 steps as
  ``run(2000)`` vs 2,000 calls of ``run(1)`` (each releases and re-acquires the GIL and returns a record).

Each figure is the best of five repeats (time.perf_counter), printed per item.
"""

import pathlib
import time

import numpy as np

from aggpack import dem, mixdesign

ROOT = pathlib.Path(__file__).resolve().parents[3]
SCENE = ROOT / "fixtures" / "examples" / "dem" / "small_generated_cylinder.toml"


def best(f, repeats=5):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def main():
    n = 10_000
    rng = np.random.default_rng(1)
    gmb = 2.40 + 0.05 * rng.random(n)
    pb = 4.5 + 1.5 * rng.random(n)
    vec = best(lambda: mixdesign.volumetrics(gmb, 2.535, pb, 2.703, 1.030, p200_pct=5.9))
    gl, pl = gmb.tolist(), pb.tolist()

    def one_by_one():
        for g, p in zip(gl, pl):
            mixdesign.volumetrics(g, 2.535, p, 2.703, 1.030, p200_pct=5.9)

    single = best(one_by_one)
    print(f"volumetrics, {n} specimens: vectorised {vec * 1e3:.2f} ms ({vec / n * 1e6:.3f} us per specimen); "
          f"one by one {single * 1e3:.1f} ms ({single / n * 1e6:.2f} us per call); ratio {single / vec:.1f}")

    steps = 2000

    def chunked():
        s = dem.Scene.from_file(SCENE, threads=1)
        t0 = time.perf_counter()
        s.run(steps, chunk=steps)
        return time.perf_counter() - t0

    def single_steps():
        s = dem.Scene.from_file(SCENE, threads=1)
        t0 = time.perf_counter()
        for _ in range(steps):
            s.run(1)
        return time.perf_counter() - t0

    a = min(chunked() for _ in range(5))
    b = min(single_steps() for _ in range(5))
    print(f"DEM, 200 spheres, 1 thread, {steps} steps: run({steps}) {a / steps * 1e6:.2f} us per step; "
          f"run(1) x {steps} {b / steps * 1e6:.2f} us per step; binding cost per run(1) call "
          f"{(b - a) / steps * 1e6:.2f} us")


if __name__ == "__main__":
    main()
