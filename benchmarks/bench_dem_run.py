"""Benchmark of ``opener-cad dem run``: throughput, wall time, the wrapper's overhead, the seed-to-seed spread,
and the prediction at the paper's optimum.

Run: python benchmarks/bench_dem_run.py [--bin reduced] [--np 2] [--seeds 10007,10009,10037] [--work DIR]
[--soil SOIL] [--beds DIR] [--fresh] [--skip seeds,centre,alone,optimum]

The paper's full bin at the optimum only (half an hour on 2 cores):
python benchmarks/bench_dem_run.py --bin full --skip centre

1. the centre point (D 360 mm, phi 15 deg, beta 65 deg) once per seed: Y1 +- SE, its window, Y2, wall and CPU
   time of the pass, particle-steps per second (engine loop and wall), the load average; then the mean, the
   standard deviation and the coefficient of variation of Y1 over the seeds (target: CV <= 3 %);
2. the first seed's pass deck run by LIGGGHTS alone (mpirun, the same deck and bed, no opener-cad around
   it): its wall and CPU time against the whole ``dem run`` with a reused bed (target: wrapper <= 10 %);
3. the paper's optimum (D 344 mm, phi 12.9 deg, beta 58.4 deg), first seed: Y1 against the paper's 370.2 N
   (target: within 10 %), a prediction (only the centre point is calibrated).

Runs whose result.json exists in --work are reused (their figures were measured when they ran; --fresh
runs everything again). The machine's load changes wall times by several times: read CPU time too.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

CENTRE = ["-D", "360 mm", "--disk-angle", "15 deg", "--convergence-angle", "65 deg"]
OPTIMUM = ["-D", "344 mm", "--disk-angle", "12.9 deg", "--convergence-angle", "58.4 deg"]
PAPER_OPTIMUM_Y1 = 370.2


def dem_run(work: Path, name: str, design: list, seed: int, args, fresh: bool) -> dict:
    name = name if args.bin == "reduced" else f"{name}-{args.bin}"  # one build folder per bin
    folder = work / name
    run_id = f"{args.bin}-seed{seed}"
    result = folder / "dem" / run_id / "result.json"
    if result.is_file() and not fresh:
        return json.loads(result.read_text()) | {"_reused_result": True}
    cmd = [sys.executable, "-m", "opener_cad.cli", "dem", "run", *design, "--name", name, "--out", str(folder),
           "--bin", args.bin, "--np", str(args.np), "--seed", str(seed), "--run-id", run_id,
           "--beds", str(args.beds), "--force"] + (["--soil", args.soil] if args.soil else [])
    t = time.perf_counter()
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    r = json.loads(result.read_text())
    return r | {"_command_wall_s": time.perf_counter() - t}


def liggghts_alone(run: dict, np_: int) -> dict:
    """The same pass deck, bed and meshes, run by mpirun + LIGGGHTS alone in a copy of the run folder."""
    src = Path(run["build_folder"]) / "dem" / run["run_id"]
    dst = src.with_name(run["run_id"] + "-alone")
    shutil.rmtree(dst, ignore_errors=True)
    dst.mkdir()
    for name in ("in.pass", "bed.data"):
        shutil.copy(src / name, dst / name)
    cmd = (["mpirun", "--allow-run-as-root", "-np", str(np_)] if np_ > 1 else []) + ["liggghts", "-in", "in.pass",
                                                                                   "-log", "log.liggghts"]
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    load0 = os.getloadavg()
    t = time.perf_counter()
    subprocess.run(cmd, cwd=dst, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - t
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return {"wall_s": wall, "cpu_s": (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime),
            "load": [load0[0], os.getloadavg()[0]], "particle_steps_per_s": run["particle_steps"] / wall}


def line(label: str, r: dict) -> str:
    depths = ", ".join(f"{h:.1f}" for h in r["furrow_depths_mm"])
    return (f"{label:<22} Y1 {r['Y1_resistance_N']:7.1f} ± {r['Y1_se_N']:4.1f} N  window {r['Y1_window_s'][0]:.3f}-"
            f"{r['Y1_window_s'][1]:.3f} s  Y2 {r['Y2_stability_pct']:5.1f} % ({depths} mm)  "
            f"{r['particles']} particles x {r['steps']['total']} steps  pass {r['pass_wall_time_s']:5.0f} s wall "
            f"{r['pass_cpu_time_s']:5.0f} s CPU  {r['engine_particle_steps_per_s'] / 1e6:.2f} M p-s/s  "
            f"load {r['load_average']['start'][0]:.1f}-{r['load_average']['end'][0]:.1f}  "
            f"bed {'reused' if r['bed']['reused'] else 'made %.0f s' % r['bed']['made_wall_s']}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default="reduced")
    ap.add_argument("--np", type=int, default=2)
    ap.add_argument("--seeds", default="10007,10009,10037")
    ap.add_argument("--soil", default=None)
    ap.add_argument("--work", type=Path, default=Path("outputs") / "bench-dem")
    ap.add_argument("--beds", type=Path, default=Path("outputs") / "dem-beds", help="bed cache (dem run's default)")
    ap.add_argument("--fresh", action="store_true")
    ap.add_argument("--skip", default="", help="comma-separated parts to skip: seeds (all but the first), centre "
                    "(every centre run, and so alone), alone, optimum")
    args = ap.parse_args()
    skip = set(args.skip.split(",")) - {""}
    args.work.mkdir(parents=True, exist_ok=True)
    seeds = [int(s) for s in args.seeds.split(",")]
    print(f"dem run benchmark: bin {args.bin}, np {args.np}, {os.cpu_count()} cores, load {os.getloadavg()[0]:.1f}")
    runs = []
    for seed in ([] if "centre" in skip else seeds if "seeds" not in skip else seeds[:1]):
        r = dem_run(args.work, "centre", CENTRE, seed, args, args.fresh)
        runs.append(r)
        print(line(f"centre, seed {seed}", r), flush=True)
    if len(runs) >= 2:
        y = [r["Y1_resistance_N"] for r in runs]
        m, s = statistics.mean(y), statistics.stdev(y)
        y2 = ", ".join(f"{r['Y2_stability_pct']:.1f}" for r in runs)
        print(f"centre over {len(y)} seeds: Y1 mean {m:.1f} N, sd {s:.1f} N, CV {100 * s / m:.1f} % (target <= 3 %); "
              f"Y2 {y2} %")
    if "alone" not in skip and runs:
        r = runs[0]
        alone = liggghts_alone(r, args.np)
        again = dem_run(args.work, "centre", CENTRE, seeds[0], args, fresh=True)  # bed reused: the whole wrapper
        over = (again["wall_time_s"] - alone["wall_s"]) / alone["wall_s"]
        print(f"LIGGGHTS alone: {alone['wall_s']:.0f} s wall, {alone['cpu_s']:.0f} s CPU, "
              f"{alone['particle_steps_per_s'] / 1e6:.2f} M p-s/s (load {alone['load'][0]:.1f}-{alone['load'][1]:.1f}); "
              f"dem run (bed reused): {again['wall_time_s']:.0f} s wall, of which the engine "
              f"{again['pass_wall_time_s']:.0f} s ({again['pass_cpu_time_s']:.0f} s CPU), "
              f"{again['particle_steps_per_s'] / 1e6:.2f} M p-s/s; wrapper overhead {100 * over:+.1f} % of the "
              f"engine alone (target <= 10 %; throughput target >= 4 M p-s/s)")
    if "optimum" not in skip:
        r = dem_run(args.work, "optimum", OPTIMUM, seeds[0], args, args.fresh)
        print(line("optimum, prediction", r))
        dev = 100 * (r["Y1_resistance_N"] - PAPER_OPTIMUM_Y1) / PAPER_OPTIMUM_Y1
        print(f"optimum: Y1 {r['Y1_resistance_N']:.1f} N against the paper's {PAPER_OPTIMUM_Y1} N: {dev:+.1f} % "
              f"(target within 10 %)")


if __name__ == "__main__":
    main()
