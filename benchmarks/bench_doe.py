"""Time to build all 17 runs of the paper's Box-Behnken design, serial and in parallel.

    .venv/bin/python benchmarks/bench_doe.py [--jobs N] [--runs N]

Builds each run's full output (STLs, STEP, reports, furrow.png) with the real
builder into temporary folders, with one process and with ``--jobs`` worker
processes (default: every core), and prints both times and their ratio: first
cold (each side pays its one-time import of CadQuery and the rest), then warm
(the same again, with everything loaded: the cost per run that a long study pays).
On a 2-core machine the ratio should be under 0.6. It also prints how much CPU other
processes took meanwhile: on a shared machine that, not the pool, can make the ratio worse.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path


def _machine_busy() -> float:
    """CPU-seconds all processes have used since boot (Linux /proc/stat; 0 elsewhere)."""
    try:
        fields = Path("/proc/stat").read_text().splitlines()[0].split()[1:]
    except OSError:
        return 0.0
    user, nice, system, idle, iowait, irq, softirq, steal = (int(x) for x in fields[:8])
    return (user + nice + system + irq + softirq + steal) / os.sysconf("SC_CLK_TCK")


def _my_cpu() -> float:
    """CPU-seconds of this process and its finished children."""
    import resource

    a, b = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return a.ru_utime + a.ru_stime + b.ru_utime + b.ru_stime


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=None, help="worker processes [default: all cores]")
    ap.add_argument("--runs", type=int, default=17, help="build only the first N runs")
    args = ap.parse_args()

    import cadquery  # noqa: F401 - load CadQuery once, before either timing
    from opener_cad.doe.batch import build_runs, default_workers
    from opener_cad.doe.bbd import make_runs
    from opener_cad.doe.levels import TABLE2

    runs = make_runs(TABLE2)[: args.runs]
    designs = [(r.name, TABLE2.design(dict(zip(TABLE2.keys, r.actual)), r.name)) for r in runs]
    jobs = args.jobs or default_workers()
    load = os.getloadavg()[0]
    print(f"{len(designs)} runs, {jobs} workers, {os.cpu_count()} cores, load average {load:.2f} at the start"
          + (" (other work is running: the ratio will be worse than on a quiet machine)" if load > 0.5 else ""))
    ratios = {}
    for round_ in ("cold", "warm"):
        times = {}
        for label, workers in (("serial", 1), ("parallel", jobs)):
            with tempfile.TemporaryDirectory(prefix=f"bench_doe_{label}_") as tmp:
                busy0, mine0 = _machine_busy(), _my_cpu()
                start = time.perf_counter()
                out = build_runs(designs, Path(tmp), workers=workers)
                times[label] = time.perf_counter() - start
                mine = _my_cpu() - mine0
                if workers > 1:  # the workers' CPU (children of the fork server, not ours; its import is not counted)
                    mine += sum(o.cpu_seconds for o in out)
                others = (_machine_busy() - busy0) - mine
                failed = [o for o in out if o.status != "built"]
                if failed:
                    raise SystemExit(f"{label}: {len(failed)} runs failed, first: {failed[0].name}: {failed[0].error}")
            build_cpu = sum(o.cpu_seconds for o in out)
            print(f"{round_} {label:8s} ({workers} process{'es' if workers > 1 else ''}): {len(designs)} runs in "
                  f"{times[label]:6.1f} s  ({times[label] / len(designs):.2f} s per run; the builds took "
                  f"{build_cpu:.1f} CPU-s); other processes took {max(others, 0.0):.1f} CPU-s meanwhile "
                  f"({max(others, 0.0) / times[label]:.2f} cores)")
        ratios[round_] = times["parallel"] / times["serial"]
    print(f"load average {os.getloadavg()[0]:.2f} at the end")
    print(f"parallel / serial = {ratios['cold']:.2f} cold (each side pays its one-time library import: "
          f"the serial process in its first build, the workers' fork server once), "
          f"{ratios['warm']:.2f} warm (both already loaded), on {jobs} workers "
          f"(ideal {1 / jobs:.2f}; the target on 2 cores is under 0.6)")


if __name__ == "__main__":
    main()
