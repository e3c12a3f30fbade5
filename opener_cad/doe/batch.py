"""Building every run of a study into its own folder, in parallel and resumable.

A run's folder is complete when it holds ``report.json`` (the build writes it
last, and publishes the folder only when every file is written). Complete folders
are skipped; missing or incomplete ones are (re)built. Runs are spread over
worker processes (:class:`concurrent.futures.ProcessPoolExecutor`, forked from a fork
server that has loaded the libraries); the caller
follows progress through a callback, this module prints nothing.
"""

from __future__ import annotations

import os
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

from ..design import Design

COMPLETE_MARKER = "report.json"

#: ``builder(design, folder)`` writes one run's full output into ``folder`` (replacing it).
Builder = Callable[[Design, Path], object]
#: ``progress(done, total, outcome)`` after each run (built, skipped or failed).
Progress = Callable[[int, int, "RunOutcome"], None]


@dataclass(frozen=True)
class RunOutcome:
    name: str
    folder: str
    status: str  # 'built', 'skipped' (already complete) or 'failed'
    seconds: float = 0.0  # wall time of the build
    cpu_seconds: float = 0.0  # CPU time of the build (in the process that ran it)
    error: str | None = None


def is_complete(folder: Path) -> bool:
    return (Path(folder) / COMPLETE_MARKER).is_file()


def default_builder(design: Design, folder: Path) -> None:
    """The full ``opener-cad build`` output of ``design`` (STLs, STEP, reports, furrow.png)."""
    from ..pipeline import build_to_folder

    build_to_folder(design, Path(folder), force=True)


def build_with_deflection(mesh_deflection: float, design: Design, folder: Path) -> None:
    """:func:`default_builder` with the meshes' deflection (mm) instead of the default one."""
    from ..pipeline import build_to_folder
    from ..tolerances import Tolerances

    build_to_folder(design, Path(folder), force=True, tolerances=Tolerances(mesh_deflection=mesh_deflection))


def builder_for(mesh_deflection: float | None) -> Builder:
    """The builder of a study's runs: the default one, or one with this mesh deflection (mm); a
    module-level function or a partial of one, so that it can be sent to a worker."""
    import functools

    return default_builder if mesh_deflection is None else functools.partial(build_with_deflection,
                                                                                mesh_deflection)


def _build_one(builder: Builder, design: Design, folder: str) -> tuple[str, float, float, str | None]:
    """(status, wall seconds, CPU seconds of this process, error) of one build."""
    start, cpu = time.perf_counter(), time.process_time()

    def took():
        return time.perf_counter() - start, time.process_time() - cpu

    try:
        builder(design, Path(folder))
    except Exception as exc:  # reported per run; the other runs go on
        return ("failed", *took(), f"{type(exc).__name__}: {exc}")
    if not is_complete(Path(folder)):
        return ("failed", *took(), f"the builder left no {COMPLETE_MARKER}")
    return ("built", *took(), None)


def _worker_setup(owner: int) -> None:
    """Worker set-up: exit when the process that owns the pool dies; keep log chatter quiet.

    Without the first, the workers of a killed ``doe bbd`` go on building and then wait for
    ever on the dead owner's queue (and keep their fork server alive).
    """
    import logging
    import threading

    def watch() -> None:
        try:
            import select

            fd = os.pidfd_open(owner)  # Linux: readable once the owner has exited
            select.select([fd], [], [])
        except (AttributeError, OSError):  # no pidfd: poll
            while True:
                try:
                    os.kill(owner, 0)
                except ProcessLookupError:
                    break
                except PermissionError:  # pragma: no cover - alive, another user's pid
                    pass
                time.sleep(1.0)
        os._exit(1)

    threading.Thread(target=watch, name="owner-watch", daemon=True).start()
    logging.getLogger("matplotlib").setLevel(logging.ERROR)


def _context():
    """How workers start: forked from a fork server that has the libraries loaded, else spawned.

    Never forked from the caller: a process that has run a build holds OCCT's worker threads,
    and a child forked from it can inherit one of their locks held and hang for ever. The fork
    server only imports (:mod:`._preload`), so its children start at once with everything loaded.
    """
    import multiprocessing

    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(["opener_cad.doe._preload"])
        return ctx
    return multiprocessing.get_context("spawn")  # pragma: no cover - not POSIX


def start_workers_early() -> None:
    """Start the workers' fork server now; it loads the libraries while the caller goes on."""
    ctx = _context()
    if ctx.get_start_method() == "forkserver":
        from multiprocessing import forkserver

        forkserver.ensure_running()


def default_workers() -> int:
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def build_runs(designs: Sequence[tuple[str, Design]], out_dir: Path, *, builder: Builder = default_builder,
               workers: int | None = None, force: bool = False,
               progress: Progress | None = None) -> list[RunOutcome]:
    """Build each ``(folder name, design)`` into ``out_dir/<folder name>``.

    Complete folders are skipped unless ``force``. ``workers`` processes (default:
    every core this process may use; 1 builds in this process, one after another).
    ``builder`` must be a module-level function so that it can be sent to a worker.
    Returns one outcome per run, in the order given.
    """
    out_dir = Path(out_dir)
    workers = default_workers() if workers is None else workers
    if workers < 1:
        from .errors import DoeError

        raise DoeError(f"--jobs {workers}: at least 1")
    total = len(designs)
    outcomes: dict[str, RunOutcome] = {}
    todo = []
    done = 0
    for name, design in designs:
        folder = out_dir / name
        if not force and is_complete(folder):
            outcomes[name] = RunOutcome(name, str(folder), "skipped")
            done += 1
            if progress:
                progress(done, total, outcomes[name])
        else:
            todo.append((name, design, folder))

    def record(name, folder, result):
        nonlocal done
        status, seconds, cpu, error = result
        outcomes[name] = RunOutcome(name, str(folder), status, seconds, cpu, error)
        done += 1
        if progress:
            progress(done, total, outcomes[name])

    if workers == 1 or len(todo) <= 1:
        for name, design, folder in todo:
            record(name, folder, _build_one(builder, design, str(folder)))
    else:
        with ProcessPoolExecutor(max_workers=min(workers, len(todo)), mp_context=_context(),
                                 initializer=_worker_setup,
                                 initargs=(os.getpid(),)) as pool:
            pending = {pool.submit(_build_one, builder, design, str(folder)): (name, folder)
                       for name, design, folder in todo}
            try:
                while pending:
                    finished, _ = wait(pending, return_when=FIRST_COMPLETED)
                    for fut in finished:
                        name, folder = pending.pop(fut)
                        try:
                            result = fut.result()
                        except Exception as exc:  # a worker died (e.g. killed): report, go on
                            result = ("failed", 0.0, 0.0, f"worker failed: {type(exc).__name__}: {exc}")
                        record(name, folder, result)
            except BaseException:
                for fut in pending:
                    fut.cancel()
                raise
    return [outcomes[name] for name, _ in designs]
