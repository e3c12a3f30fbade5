"""Speed of the closed forms over many designs and of the whole `opener-cad map` command.

1. The closed forms of the seed-baffle clearance, b, m and the surface width together, for 10^6
   random designs over the paper's ranges in chunks of 10^5, in this process: designs per second
   of wall time and per CPU second (one core: numpy runs these single-threaded).
2. ``opener-cad map`` on a 200 x 200 grid with three seed-baffle thicknesses (five PNGs, grid.csv,
   grid.json): the real CLI in fresh processes, best of N, wall and CPU time, imports included;
   then its parts (benchmarks/stages.py map), so that the parts sum to the whole.

Targets (issue 12): at least 10^6 designs per second per core; the map under 2 s of wall time.

    python benchmarks/bench_space.py [--repeat N]
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from stages import MAP_ARGS
from timing import report


def closed_forms_rate(n: int = 1_000_000, chunk: int = 100_000) -> tuple[float, float]:
    """(designs per second of wall time, designs per CPU second)."""
    from opener_cad.closed_forms import seed_baffle_clearance, surface_width
    from opener_cad.design_arrays import design_arrays
    from opener_cad.frame import eq20_width, frame_arrays

    rng = np.random.default_rng(0)
    values = {"disk_diameter": rng.uniform(320, 400, n), "disk_angle": rng.uniform(10, 20, n),
              "convergence_angle": rng.uniform(55, 75, n), "seed_baffle_thickness": rng.uniform(16, 24, n)}
    t0, c0 = time.perf_counter(), time.process_time()
    for i in range(0, n, chunk):
        da = design_arrays({k: v[i:i + chunk] for k, v in values.items()})
        f = frame_arrays(da)
        seed_baffle_clearance(da, f, refine=False)
        eq20_width(da.disk_diameter, da.disk_angle, da.convergence_angle)
        f.m[2]  # noqa: B018 - m above the surface is a coordinate of the frame
        surface_width(da, f)
    return n / (time.perf_counter() - t0), n / (time.process_time() - c0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    load = os.getloadavg()
    wall, cpu = closed_forms_rate()
    print(f"closed forms (clearance, b, m, surface width), 10^6 designs in chunks of 10^5, load average "
          f"{load[0]:.2f}: {wall / 1e6:.2f} M designs/s wall, {cpu / 1e6:.2f} M designs per CPU second "
          f"(target >= 1 M/s per core: {'met' if cpu >= 1e6 else 'MISSED'})")
    print()
    report("opener-cad map (disk_angle x disk_diameter, 200 x 200, thicknesses 16, 20, 24 mm)",
           MAP_ARGS + ["--out", "{out}"], "map", args.repeat, {"wall": (2.0, "s")})


if __name__ == "__main__":
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    main()
