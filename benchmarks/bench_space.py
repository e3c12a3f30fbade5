"""Speed of the closed forms and of `opener-cad map` (prints figures; targets in docs/space.md)."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

import numpy as np


def closed_forms_rate(n=1_000_000, chunk=100_000):
    from opener_cad.space import closed_forms as cf
    from opener_cad.space.designs import design_arrays

    rng = np.random.default_rng(0)
    da = design_arrays({"disk_diameter": rng.uniform(320, 400, n), "disk_angle": rng.uniform(10, 20, n),
                        "convergence_angle": rng.uniform(55, 75, n), "seed_baffle_thickness": rng.uniform(16, 24, n)})
    t0, c0 = time.perf_counter(), time.process_time()
    for i in range(0, n, chunk):
        sub = design_arrays({k: v[i:i + chunk] for k, v in da.values.items()})
        f = cf.frame_arrays(sub)
        cf.seed_baffle_clearance(sub, f, refine=False)
        cf.eq20_width(sub)
        cf.m_above_surface(f)
        cf.surface_width(sub, f)
    return n / (time.perf_counter() - t0), n / (time.process_time() - c0)


def map_wall(resolution=200):
    out = tempfile.mkdtemp()
    cmd = [sys.executable, "-m", "opener_cad.cli", "map", "--x", "disk_angle", "--y", "disk_diameter",
           "--seed-baffle-thickness", "16,20,24", "--resolution", str(resolution), "--out", f"{out}/m"]
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True, capture_output=True)
    return time.perf_counter() - t0


def grid_only(resolution=200):
    t0 = time.perf_counter()
    from opener_cad.forces.model import mechanics
    from opener_cad.space.grid import map_grid

    map_grid("disk_angle", "disk_diameter", (10, 20), (320, 400), resolution, {}, "seed_baffle_thickness",
             [16, 20, 24], mechanics=mechanics())
    return time.perf_counter() - t0


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    wall, cpu = closed_forms_rate()
    print(f"closed forms (clearance, b, m, surface width), 1e6 designs in chunks of 1e5: "
          f"{wall / 1e6:.2f} M designs/s wall, {cpu / 1e6:.2f} M/s per CPU second (target >= 1 M/s per core)")
    print(f"200 x 200 x 3 grid with every figure and verdict (imports of numpy and the package included): "
          f"{grid_only():.2f} s")
    print(f"'opener-cad map' 200 x 200, three thicknesses, five PNGs + CSV + JSON, new process: {map_wall():.2f} s wall "
          f"(target < 2 s)")
