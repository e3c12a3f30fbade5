"""Time the whole default `opener-cad check` and what each part of it costs.

As bench_build.py: the real CLI in a fresh process, best of N (wall, CPU, max RSS),
and its parts from benchmarks/stages.py (imports by library, kernel, mesh, mesh
quality, mass, furrow, measures, verdicts and fixes, rendering), summing to the whole.

Targets (issue 8): `opener-cad check` under 2.5 s wall on the 2-core machine, peak
memory at most 580 MiB; (issue 3) the check beyond the build (measures and verdicts)
under 2 s.

    python benchmarks/bench_check.py [--repeat N]
"""

from __future__ import annotations

import argparse

from timing import report


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    report("opener-cad check (the default design)", ["check"], "check", args.repeat,
           {"wall": (2.5, "s"), "max_rss_mib": (580.0, "MiB")})


if __name__ == "__main__":
    main()
