"""Time the whole default `opener-cad build` and what each part of it costs.

The whole command: the real CLI in a fresh process, best of N (wall, CPU, max RSS).
Its parts: benchmarks/stages.py, which does the same work in a fresh process with
every library imported on its own first: interpreter start-up, imports by library,
kernel, mesh, mesh quality, mass, furrow, rules, manifest and report, each export;
a line for what no stage accounts for, so the parts sum to the whole.

Targets (issue 8): the whole default build under 3.0 s wall on the 2-core machine,
peak memory (max RSS) at most 580 MiB; the 41-slice furrow profile under 50 ms (issue 2).

    python benchmarks/bench_build.py [--repeat N]
"""

from __future__ import annotations

import argparse

from timing import report


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    report("opener-cad build (the default design)", ["build", "--out", "{out}"], "build", args.repeat,
           {"wall": (3.0, "s"), "max_rss_mib": (580.0, "MiB")})


if __name__ == "__main__":
    main()
