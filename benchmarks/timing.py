"""What bench_build.py and bench_check.py share: timing the real CLI in fresh processes, and its stages.

The whole command is the real ``opener-cad`` in a subprocess, best of N by wall time, with
its CPU time (user + sys) and peak memory (max RSS) from the kernel's accounting of that
child: its CPU time includes its helper process's (reaped before it ends), its max RSS is
that of the larger of the two. The parts are ``benchmarks/stages.py`` in N fresh processes
(the run with the smallest total is shown): interpreter start-up, each library's import,
each stage of the command's own process (wall and CPU), and each call of its helper (CPU,
on the other core meanwhile); what the stages do not account for is printed as its own
line, so the parts sum to the whole.

On a shared machine the wall times are inflated by other work, and so, less, are the CPU
times. :func:`idle_wall` estimates the wall time on an idle 2-core machine from the CPU
times: each process as fast as its CPU time says, the command's process waiting for its
helper where the helper's calls, in order, would not have been done yet.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
MIB = 1024.0  # ru_maxrss is in KiB on Linux


def measured(argv: list[str]) -> dict:
    """Run ``argv`` to the end: wall (s), the child's own CPU time (user + sys, s) and max RSS (MiB)
    from os.wait4, stdout, stderr, returncode."""
    t = time.perf_counter()
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    out = proc.stdout.read()
    err = proc.stderr.read()
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t
    proc.returncode = os.waitstatus_to_exitcode(status)
    return {"wall": wall, "cpu": usage.ru_utime + usage.ru_stime, "max_rss_mib": usage.ru_maxrss / MIB,
            "stdout": out.decode(), "stderr": err.decode(), "returncode": proc.returncode}


def best_of(repeat: int, argv_for) -> tuple[dict, list[dict]]:
    """The run with the smallest wall time of ``repeat`` runs of ``argv_for(i)``, and all of them."""
    runs = []
    for i in range(repeat):
        run = measured(argv_for(i))
        if run["returncode"] not in (0, 1):
            raise SystemExit(f"{argv_for(i)} failed:\n{run['stderr']}")
        runs.append(run)
    return min(runs, key=lambda r: r["wall"]), runs


def cli(command: list[str], repeat: int) -> tuple[dict, list[dict]]:
    exe = str(Path(sys.executable).with_name("opener-cad"))
    tmp = Path(tempfile.mkdtemp())
    return best_of(repeat, lambda i: [exe, *[a.replace("{out}", str(tmp / f"cli{i}")) for a in command]])


def stages(command: str, repeat: int) -> dict:
    tmp = Path(tempfile.mkdtemp())
    runs = []
    for i in range(repeat):
        run = measured([sys.executable, str(HERE / "stages.py"), command, str(tmp / f"stages{i}")])
        if run["returncode"] != 0:
            raise SystemExit(f"stages.py {command} failed:\n{run['stderr']}")
        data = json.loads(run["stdout"])
        data.update(wall=run["wall"], cpu=run["cpu"], max_rss_mib=run["max_rss_mib"])
        runs.append(data)
    return min(runs, key=lambda r: sum(s[1] for s in r["stages"]))


def modules_of_the_command(command: list[str]) -> set[str]:
    """Top-level modules the real command has loaded when it ends."""
    tmp = Path(tempfile.mkdtemp())
    args = [a.replace("{out}", str(tmp / "modules")) for a in command]
    code = ("import gc, sys, json\ngc.disable()\nsys.argv = ['opener-cad'] + %r\n"
            "from opener_cad.helper import allow_fork\nallow_fork()  # as opener_cad.cli.main does\n"
            "from opener_cad.cli import app\n"
            "try:\n    app()\nexcept SystemExit:\n    pass\n"
            "print(json.dumps(sorted({m.split('.')[0] for m in sys.modules})))" % args)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    return set(json.loads(done.stdout.strip().splitlines()[-1]))


def idle_wall(start_cpu: float, parts: dict) -> tuple[float, float]:
    """(estimated wall s on an idle machine, of it waiting for the helper) from a stage run's CPU times."""
    helper_cpu = dict(parts["helper"])
    free, ends, waited = None, {}, 0.0
    for kind, name, cpu in parts["events"]:
        now = cpu + waited  # this process's time line: its CPU and its waits so far
        if kind == "submit":
            start = now if free is None else max(free, now)
            free = ends[name] = start + helper_cpu[name]
        elif ends[name] > now:
            waited += ends[name] - now
    return start_cpu + sum(s[2] for s in parts["stages"]) + waited, waited


def report(title: str, command: list[str], stage_command: str, repeat: int, targets: dict) -> None:
    """Print the whole command's figures, then its parts, then the targets."""
    load = os.getloadavg()
    start, _ = best_of(repeat, lambda i: [sys.executable, "-c", "pass"])
    whole, runs = cli(command, repeat)
    parts = stages(stage_command, repeat)
    print(f"{title}: {os.cpu_count()} cores, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} at the start "
          "(other work on the machine inflates wall times; compare CPU times)")
    print(f"whole command, best of {repeat} fresh processes: wall {whole['wall']:.3f} s, CPU (user + sys) "
          f"{whole['cpu']:.3f} s, max RSS {whole['max_rss_mib']:.0f} MiB "
          "(walls of all runs: " + ", ".join(f"{r['wall']:.2f}" for r in runs) + ")")
    print()
    print(f"{'part of the command (fresh process)':<40} {'wall s':>8} {'CPU s':>8}")
    rows = [("interpreter start-up (python -c pass)", start["wall"], start["cpu"])]
    rows += [(name, wall, cpu) for name, wall, cpu in parts["stages"]]
    for name, wall, cpu in rows:
        print(f"{name:<46} {wall:>8.3f} {cpu:>8.3f}")
    for name, cpu in parts["helper"]:
        print(f"{name:<46} {'-':>8} {cpu:>8.3f}")
    total_wall = sum(r[1] for r in rows)
    total_cpu = sum(r[2] for r in rows) + sum(cpu for _, cpu in parts["helper"])
    print(f"{'not in any stage (process exit, ...)':<46} {parts['wall'] - total_wall:>8.3f} "
          f"{parts['cpu'] - total_cpu:>8.3f}")
    print(f"{'sum: the stage run, whole':<46} {parts['wall']:>8.3f} {parts['cpu']:>8.3f}   "
          f"(max RSS {parts['max_rss_mib']:.0f} MiB)")
    imports = sum(r[1] for r in rows if r[0].startswith("import "))
    print(f"of which imports {imports:.3f} s wall; the real command took {whole['wall']:.3f} s")
    if parts["helper"]:
        own = start["cpu"] + sum(r[2] for r in rows[1:])
        estimate, waited = idle_wall(start["cpu"], parts)
        print(f"the command's own process: {own:.3f} s CPU; its helper (the lines 'helper: ...', on the other "
              f"core meanwhile): {sum(cpu for _, cpu in parts['helper']):.3f} s CPU")
        print(f"estimated (not measured) wall on an idle 2-core machine: {estimate:.2f} s (the own process's "
              f"CPU time and {waited:.2f} s of waiting for the helper that the CPU times imply)")
    mem = parts.get("helper_memory", {})
    if mem:
        print(f"memory: the larger process's max RSS {whole['max_rss_mib']:.0f} MiB (the command's own); the "
              f"helper's max RSS {mem['peak_rss_mib']:.0f} MiB, of it private {mem['private_mib']:.0f} MiB at its "
              f"last call (the rest is shared with the command's process): about "
              f"{whole['max_rss_mib'] + mem['private_mib']:.0f} MiB for the two")
    extra = modules_of_the_command(command) - set(parts["modules"])
    print("modules the command loads that the stage run did not: " + (", ".join(sorted(extra)) or "none"))
    print()
    figures = {"wall": whole["wall"], "max_rss_mib": whole["max_rss_mib"]}
    for key, (limit, unit) in targets.items():
        value = figures[key]
        verdict = "met" if value <= limit else f"MISSED by {value - limit:.2f} {unit}"
        print(f"target: {key} <= {limit:g} {unit}: {value:.2f} {unit}, {verdict}")


def timed(fn, *args, **kwargs):
    """(fn's value, wall s, CPU s of this process) of one call."""
    w, c = time.perf_counter(), time.process_time()
    value = fn(*args, **kwargs)
    return value, time.perf_counter() - w, time.process_time() - c


def beyond_the_build(flag: str, folder_command: str, repeat: int) -> tuple[list[tuple[str, float, float]], dict]:
    """The commands ``build``, ``build FLAG`` and ``FOLDER_COMMAND DIR`` (of the first build), best of
    ``repeat`` each in fresh processes, as rows (name, wall, CPU), and what ``FLAG`` costs beyond the build
    (``build FLAG`` minus ``build``): {"wall", "cpu"}."""
    exe = str(Path(sys.executable).with_name("opener-cad"))
    tmp = tempfile.mkdtemp()
    runs = {"build": [exe, "build", "--out", f"{tmp}/a", "--force"],
            f"build {flag}": [exe, "build", "--out", f"{tmp}/b", "--force", flag],
            f"{folder_command} DIR (of 'build')": [exe, folder_command, f"{tmp}/a", "--force"]}
    best = {}
    for key, argv in runs.items():
        run, _ = best_of(repeat, lambda i, argv=argv: argv)
        best[key] = (run["wall"], run["cpu"])
    rows = [(f"command: {k} (best of {repeat})", w, c) for k, (w, c) in best.items()]
    (bw, bc), (fw, fc) = best["build"], best[f"build {flag}"]
    rows.append((f"command: {folder_command} beyond the build (build {flag} minus build)", fw - bw, fc - bc))
    return rows, {"wall": fw - bw, "cpu": fc - bc}


def print_stages(title: str, load: tuple, rows: list[tuple[str, float, float]], what: str, beyond: dict,
                 target_s: float) -> None:
    """The table of ``rows`` under a line with the machine's load, and the target's verdict in wall and CPU."""
    width = max(len(r[0]) for r in rows)
    end = os.getloadavg()
    print(f"{title}: {os.cpu_count()} cores, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} at the start, "
          f"{end[0]:.2f} at the end (other work inflates wall times; compare CPU times)")
    print(f"{'stage':<{width}}  {'wall s':>7}  {'CPU s':>7}")
    for name, wall, cpu in rows:
        print(f"{name:<{width}}  {wall:7.3f}  {cpu:7.3f}")
    for key in ("wall", "cpu"):
        verdict = "met" if beyond[key] <= target_s else f"MISSED by {beyond[key] - target_s:.2f} s"
        print(f"target: {what} beyond the build ({key}) <= {target_s:g} s: {beyond[key]:.2f} s, {verdict}")
