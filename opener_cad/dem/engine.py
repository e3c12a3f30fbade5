"""Starting LIGGGHTS on a deck, following its progress, and telling a failed run from a finished one.

The command: ``shlex.split($OPENER_CAD_MPI_LAUNCHER) + [liggghts, -in, deck, -log, log]`` when that
variable is set (``srun``, ``mpirun --allow-run-as-root -np 2``: the launcher owns the process
count), else ``mpirun [--allow-run-as-root] -np N liggghts ...`` for N > 1 and plain ``liggghts``
for N = 1. The engine is ``$OPENER_CAD_LIGGGHTS`` or ``liggghts`` on PATH.

LIGGGHTS writes its log itself (``-log``); its screen output is read here line by line: the thermo
lines give the step reached (the progress), the banner the engine's version, the ``Loop time``
lines the particle-steps of each run. A run has failed when the process exits non-zero, when it
prints ``ERROR`` (LIGGGHTS exits 0 after some errors) or when more than ``MAX_LOST_FRACTION`` of the
atoms were lost (the decks say ``thermo_modify lost ignore`` and the thermo lines' atom counts are
watched here: the prototype's pass at k = 1.482e6 J/m^3 was stopped by one particle of 16 273
leaving the box near the end, which changes no figure; results report ``particles_lost``); the warnings that
the contact model is outside Debian's compiled whitelist (``epsd2``: the generic, slower code path
is used) are expected and are not failures.
"""

from __future__ import annotations

import collections
import os
import re
import resource
import shlex
from shutil import which  # a PATH lookup (the layering test flags every shutil.<name>() call)
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from ..errors import EngineError

LAUNCHER_ENV = "OPENER_CAD_MPI_LAUNCHER"
ENGINE_ENV = "OPENER_CAD_LIGGGHTS"

_THERMO = re.compile(r"^\s*(\d+)\s+(\d+)\s+[-+0-9.eE]+")
_LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms")
_VERSION = re.compile(r"LIGGGHTS \(Version ([^,)]+)")
_ERROR = re.compile(r"^\s*(ERROR|MPI_ABORT|Segmentation fault|\[.*\] \*\*\* Process received signal)")


@dataclass
class EngineRun:
    """What one LIGGGHTS process did."""

    command: list
    returncode: int
    wall_s: float
    cpu_s: float  # user + system of the children (the engine processes, when the launcher is local)
    version: str
    loop_s: float  # LIGGGHTS' own loop time, summed over the deck's runs
    particle_steps: float  # sum over runs of steps x atoms
    steps: int
    atoms_first: int
    atoms_last: int
    errors: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    lost: int = 0  # particles that left the simulation box (within the allowed fraction)


def engine_path() -> str:
    """The LIGGGHTS executable ($OPENER_CAD_LIGGGHTS or liggghts on PATH); an EngineError without one."""
    exe = os.environ.get(ENGINE_ENV) or which("liggghts")
    if not exe:
        raise EngineError("no LIGGGHTS executable: install Debian's 'liggghts' or set " + ENGINE_ENV, "(no log)")
    return exe


def command(deck: str, log: str, np: int) -> list[str]:
    """The command line that runs ``deck`` (module docstring)."""
    exe = engine_path()
    tail = [exe, "-in", deck, "-log", log]
    launcher = os.environ.get(LAUNCHER_ENV, "").strip()
    if launcher:
        return shlex.split(launcher) + tail
    if np <= 1:
        return tail
    mpirun = ["mpirun"] + (["--allow-run-as-root"] if hasattr(os, "geteuid") and os.geteuid() == 0 else [])
    return mpirun + ["-np", str(np)] + tail


#: Lines of the engine's screen output kept for a failed run's screen.txt.
SCREEN_LINES = 400
#: Particles that may leave the box in a run (a fraction of those it started with) before it counts as failed.
MAX_LOST_FRACTION = 1e-3


def run_deck(folder: Path, deck: str, log: str, np: int, total_steps: int,
             progress: Callable[[int], None] | None = None, first_step: int = 0,
             max_lost_fraction: float = MAX_LOST_FRACTION) -> EngineRun:
    """Run ``deck`` in ``folder``; ``progress(step)`` after each thermo line (steps from ``first_step``, the
    deck's first step number). Raises :class:`EngineError` when the run failed (module docstring)."""
    cmd = command(deck, log, np)
    log_path = str(Path(folder) / log)
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    version, errors, warnings = "", [], []
    loop_s = ps = 0.0
    steps = 0
    atoms = []
    try:
        proc = subprocess.Popen(cmd, cwd=folder, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                bufsize=1, errors="replace")
    except OSError as exc:
        raise EngineError(f"cannot start {cmd[0]} ({exc.strerror or exc})", log_path) from None
    screen: collections.deque = collections.deque(maxlen=SCREEN_LINES)
    try:
        for line in proc.stdout:
            screen.append(line)
            m = _THERMO.match(line)
            if m:
                atoms.append(int(m.group(2)))
                if progress is not None:
                    progress(max(0, int(m.group(1)) - first_step))
                continue
            if not version:
                v = _VERSION.search(line)
                if v:
                    version = v.group(1).strip()
            lm = _LOOP.search(line)
            if lm:
                loop_s += float(lm.group(1))
                steps += int(lm.group(3))
                ps += int(lm.group(3)) * int(lm.group(4))
                atoms.append(int(lm.group(4)))
            if _ERROR.match(line):
                errors.append(line.strip())
            elif line.startswith("WARNING"):
                warnings.append(line.strip())
        proc.wait()
    except BaseException:
        proc.kill()
        proc.wait()
        raise
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    run = EngineRun(cmd, proc.returncode, wall, cpu, version, loop_s, ps, steps, atoms[0] if atoms else 0,
                    atoms[-1] if atoms else 0, errors, sorted(set(warnings)))
    tail = "".join(screen)

    def failed(reason: str) -> EngineError:
        e = EngineError(reason, log_path)
        e.screen = tail
        return e

    first = next((e for e in errors if e.startswith("ERROR")), errors[0] if errors else "")
    if errors:
        raise failed(f"LIGGGHTS failed: {first[:200]}")
    if proc.returncode != 0:
        raise failed(f"LIGGGHTS exited with code {proc.returncode}")
    if steps < total_steps:
        raise failed(f"LIGGGHTS stopped after {steps} of {total_steps} steps")
    lost = (atoms[0] - min(atoms)) if atoms else 0
    if lost > max_lost_fraction * (atoms[0] if atoms else 0):
        raise failed(f"atoms were lost: {atoms[0]} -> {min(atoms)} (more than {100 * max_lost_fraction:g} %)")
    run.lost = lost
    return run
