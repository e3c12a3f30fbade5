"""Simulating a study's runs on this machine, N at a time, resumably.

Each unfinished run (no result.json, see :mod:`.collect`) is handed to a *runner*: a callable
that simulates one run and publishes its result.json. The usual runner is a
:class:`CommandRunner` around the per-run command (by default ``opener-cad dem run
STUDY/run_NN --np N ...``; any argv template with the placeholders of :data:`PLACEHOLDERS`).
As each run finishes, its result goes into the run table (locked, atomic), so the table always
holds every finished run; finished runs are skipped on the next call, and their results are
collected first (a result published just before a kill is not lost).

Interrupted (Ctrl-C, SIGTERM), :func:`simulate` stops the runs in progress (their commands get
SIGTERM, then SIGKILL after a grace period) and re-raises; a run stopped that way has no
result.json, so it is simply run again next time. Nothing here prints: progress goes to a
callback.
"""

from __future__ import annotations

import contextlib
import os
import shlex
import signal
import string
import subprocess
import sys
import threading
import time
from concurrent.futures import FIRST_COMPLETED, Future, ThreadPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable, Mapping, Sequence

from ..dem.seeds import DEFAULT_SEED, primes_from
from .collect import RunResult, Study, StudyRun, fill_table, find_result, read_result
from .errors import DoeError, RunResultError

#: Placeholders of a per-run command: the run's folder, its name, the study folder, the MPI
#: process count, the run-id (empty when none is set) and the seed of the run's bed
#: (:func:`bed_seeds`).
PLACEHOLDERS = ("run_dir", "run", "study", "np", "run_id", "seed")
LOG_FOLDER = "logs"
#: Seconds a stopped command gets between SIGTERM and SIGKILL.
GRACE_SECONDS = 10.0


def opener_cad_argv() -> list[str]:
    """How to call this opener-cad from a child process or a batch job (absolute paths)."""
    script = Path(sys.executable).with_name("opener-cad")
    if script.is_file() and os.access(script, os.X_OK):
        return [str(script)]
    return [sys.executable, "-m", "opener_cad.cli"]


@dataclass(frozen=True)
class RunCommand:
    """An argv template run once per run; ``{run_dir}`` etc. are filled in per run.

    ``requires_build``: the command needs the run's build folder (``report.json``, as
    written by ``doe bbd``); runs without one are refused before anything starts.
    """

    words: tuple[str, ...]
    requires_build: bool = False

    def __post_init__(self):
        if not self.words:
            raise DoeError("--command: the per-run command is empty")
        for word in self.words:
            for name in template_fields(word):
                if name not in PLACEHOLDERS:
                    raise DoeError(f"--command: unknown placeholder {{{name}}} in {word!r}; allowed are "
                                   + ", ".join("{" + p + "}" for p in PLACEHOLDERS))

    @classmethod
    def parse(cls, text: str) -> "RunCommand":
        """A command line written as in a shell (``python stand_in.py {run_dir} --np {np}``)."""
        try:
            words = shlex.split(text)
        except ValueError as exc:
            raise DoeError(f"--command {text!r}: {exc}") from None
        return cls(tuple(words))

    def argv(self, run: StudyRun, study: Study, np: int, run_id: str | None, seed: int = DEFAULT_SEED) -> list[str]:
        values = {"run_dir": str(run.path), "run": run.folder, "study": str(study.path), "np": str(np),
                  "run_id": run_id or "", "seed": str(seed)}
        return [word.format(**values) for word in self.words]


def template_fields(word: str, option: str = "--command") -> list[str]:
    """The placeholder names in one word of a template; a malformed brace is an error."""
    try:
        fields = [(name, spec, conv) for _, name, spec, conv in string.Formatter().parse(word)
                  if name is not None]
    except ValueError as exc:
        raise DoeError(f"{option}: {word!r}: {exc} (write a literal brace as {{{{ or }}}})") from None
    for name, spec, conv in fields:
        if spec or conv:
            raise DoeError(f"{option}: {word!r}: a placeholder is written {{{name}}}, without a "
                           "format or conversion")
    return [name for name, _, _ in fields]


def dem_run_command(extra_args: Sequence[str] = (), run_id: str | None = None) -> RunCommand:
    """``opener-cad dem run {run_dir} --np {np} --seed {seed}``, ``--run-id {run_id}`` when the study
    names one, and the DEM options given (``--soil``, ``--bin``, ``--steps``...).

    ``dem run`` (issue 9) writes run_NN/dem/<run-id>/result.json; it needs the run's build.
    """
    if run_id is not None and "--run-id" in extra_args:
        raise DoeError("--run-id: give it once, before '--' (the study reads the results under it)")
    if any(a == "--seed" or a.startswith("--seed=") for a in extra_args):
        raise DoeError("--seed: give it to 'doe simulate', before '--' (the study seeds the bed of each "
                       "replicate of a point with a seed of its own)")
    return RunCommand(literal(opener_cad_argv()) + ("dem", "run", "{run_dir}", "--np", "{np}", "--seed", "{seed}")
                      + (("--run-id", "{run_id}") if run_id is not None else ()) + literal(extra_args),
                      requires_build=True)


def bed_seeds(study: Study, base: int = DEFAULT_SEED) -> dict[int, int]:
    """The seed of each run's soil bed, by run number.

    The first run of each factor setting gets ``base``, so every distinct design is simulated on
    the same bed and their differences are paired; the k-th repeat of a setting (the 2nd, 3rd...
    centre point) gets the k-th prime after ``base``, a bed of its own, so the replicates measure
    the bed-to-bed scatter (the pure error of the fit) instead of repeating the first run exactly
    (a DEM run on the same bed and process count is deterministic). Counted over the whole study
    in run order, so a run's seed does not depend on which runs are simulated now.
    """
    seen: dict[tuple[str, ...], int] = {}
    repeats = []
    for run in study.runs:
        repeats.append(seen.get(run.setting, 0))
        seen[run.setting] = repeats[-1] + 1
    primes = primes_from(base, max(repeats, default=0) + 1)
    return {run.number: primes[k] for run, k in zip(study.runs, repeats)}


def literal(words: Sequence[str]) -> tuple[str, ...]:
    """Words that go into a template as they are (their braces are no placeholders)."""
    return tuple(w.replace("{", "{{").replace("}", "}}") for w in words)


def unbuilt(runs: Iterable[StudyRun]) -> list[StudyRun]:
    """Runs whose folder holds no complete build (``report.json``)."""
    from .batch import is_complete

    return [r for r in runs if not is_complete(r.path)]


class RunFailed(Exception):
    """A run's command failed; the message says how and where its log is."""


class CommandRunner:
    """Runs the per-run command of one run, its output in ``STUDY/logs/<run>.log``.

    The command runs in the current folder (relative paths among its options mean what they
    mean to the person who started the study).

    ``env`` is added to the environment of the command; ``seeds`` (run number -> seed, see
    :func:`bed_seeds`) fills ``{seed}``. :meth:`stop` ends every command still running (SIGTERM,
    then SIGKILL after :data:`GRACE_SECONDS`).
    """

    def __init__(self, study: Study, command: RunCommand, np: int = 1, run_id: str | None = None,
                 env: Mapping[str, str] | None = None, seeds: Mapping[int, int] | None = None):
        if isinstance(np, bool) or not isinstance(np, int) or np < 1:
            raise DoeError(f"--np {np}: at least 1 MPI process per run")
        self.study, self.command, self.np, self.run_id = study, command, np, run_id
        self.seeds = bed_seeds(study) if seeds is None else dict(seeds)
        self.env = dict(env or {})
        self._live: set[subprocess.Popen] = set()
        self._lock = threading.Lock()
        self._stopping = False

    def log_path(self, run: StudyRun) -> Path:
        return self.study.path / LOG_FOLDER / f"{run.folder}.log"

    def __call__(self, run: StudyRun) -> None:
        argv = self.command.argv(run, self.study, self.np, self.run_id, self.seeds.get(run.number, DEFAULT_SEED))
        from ..exporters.study_files import open_log

        log = self.log_path(run)
        with open_log(log, f"# {run.folder}: {shlex.join(argv)}") as fh:
            with self._lock:
                if self._stopping:
                    raise RunFailed("not started: the study was interrupted")
                try:
                    proc = subprocess.Popen(argv, stdout=fh, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                            env={**os.environ, **self.env})
                except OSError as exc:
                    raise RunFailed(f"cannot start {argv[0]!r}: {exc.strerror or exc}") from None
                self._live.add(proc)
            try:
                code = proc.wait()
            finally:
                with self._lock:
                    self._live.discard(proc)
        if code != 0:
            how = f"killed by signal {-code}" if code < 0 else f"exit code {code}"
            raise RunFailed(f"the command ended with {how}; its output is in {log}")

    def stop(self) -> None:
        with self._lock:
            self._stopping = True
            procs = list(self._live)
        for p in procs:
            with contextlib.suppress(ProcessLookupError):  # ended meanwhile
                p.terminate()
        deadline = time.monotonic() + GRACE_SECONDS
        for p in procs:
            try:
                p.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):  # ended meanwhile
                    p.kill()
                p.wait()


#: ``runner(run)`` simulates one run and publishes its result.json (or raises).
Runner = Callable[[StudyRun], None]


@dataclass(frozen=True)
class RunOutcome:
    run: StudyRun
    status: str  # 'done' (simulated now), 'skipped' (finished before) or 'failed'
    seconds: float = 0.0
    result: RunResult | None = None
    error: str | None = None


#: ``progress(done, total, outcome)`` after each run (skipped runs first).
Progress = Callable[[int, int, RunOutcome], None]


def pending(study: Study, runs: Sequence[StudyRun], run_id: str | None) -> list[StudyRun]:
    """The runs among ``runs`` without a result.json."""
    return [r for r in runs if find_result(r, run_id) is None]


def simulate(study: Study, runner: Runner, numbers: Iterable[int] | None = None, jobs: int = 1,
             run_id: str | None = None, progress: Progress | None = None) -> list[RunOutcome]:
    """Simulate every unfinished run of ``study`` (or of ``numbers``), ``jobs`` at a time.

    The run table gets each result as the run finishes. A run fails when its runner raises,
    or returns without a result.json, or the result is malformed; the other runs go on.
    """
    if isinstance(jobs, bool) or not isinstance(jobs, int) or jobs < 1:
        raise DoeError(f"--jobs {jobs}: at least 1 run at a time")
    runs = study.select(numbers)
    todo = pending(study, runs, run_id)
    total = len(runs)
    outcomes: list[RunOutcome] = []

    def report(outcome: RunOutcome) -> None:
        outcomes.append(outcome)
        if progress is not None:
            progress(len(outcomes), total, outcome)

    # Runs finished before: their results go into the table first.
    finished = {}
    for run in runs:
        if run in todo:
            continue
        try:
            finished[run.number] = read_result(find_result(run, run_id))
        except RunResultError as exc:
            report(RunOutcome(run, "failed", error=f"{exc} (delete it to run {run.folder} again)"))
    fill_table(study, finished)
    for run in runs:
        if run.number in finished:
            report(RunOutcome(run, "skipped", result=finished[run.number]))
    if not todo:
        return outcomes

    def one(run: StudyRun) -> float:
        start = time.perf_counter()
        runner(run)
        return time.perf_counter() - start

    pool = ThreadPoolExecutor(max_workers=min(jobs, len(todo)), thread_name_prefix="run")
    futures: dict[Future, StudyRun] = {}
    with _sigterm_as_interrupt():
        try:
            for run in todo:
                futures[pool.submit(one, run)] = run
            waiting = set(futures)
            while waiting:
                done, waiting = wait(waiting, timeout=1.0, return_when=FIRST_COMPLETED)
                for fut in done:
                    report(_finish(study, futures[fut], fut, run_id))
        except BaseException:
            for fut in futures:
                fut.cancel()
            stop = getattr(runner, "stop", None)
            if stop is not None:
                stop()
            raise
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
    return outcomes


def _finish(study: Study, run: StudyRun, fut: Future, run_id: str | None) -> RunOutcome:
    try:
        seconds = fut.result()
    except Exception as exc:  # reported per run; the other runs go on
        return RunOutcome(run, "failed", error=str(exc) or exc.__class__.__name__)
    try:
        path = find_result(run, run_id)
        if path is None:
            where = f"dem/{run_id}/" if run_id else "dem/<run-id>/"
            return RunOutcome(run, "failed", seconds,
                              error=f"the run ended without publishing {run.folder}/{where}result.json")
        result = read_result(path)
        fill_table(study, {run.number: result})
    except (RunResultError, DoeError) as exc:
        return RunOutcome(run, "failed", seconds, error=str(exc))
    return RunOutcome(run, "done", seconds, result=result)


class _sigterm_as_interrupt:
    """In the main thread, SIGTERM raises KeyboardInterrupt (so the runs are stopped cleanly)."""

    def __enter__(self):
        self.old = None
        if threading.current_thread() is threading.main_thread():
            self.old = signal.signal(signal.SIGTERM, self._raise)
        return self

    @staticmethod
    def _raise(signum, frame):
        raise KeyboardInterrupt

    def __exit__(self, *exc):
        if self.old is not None:
            signal.signal(signal.SIGTERM, self.old)
        return False
