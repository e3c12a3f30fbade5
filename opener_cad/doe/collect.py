"""A study's simulation results: which runs are finished, their ``result.json``, the run table.

A study folder (written by ``doe bbd``, see :mod:`.study`) holds ``doe.json``, ``run_table.csv``
and one folder per run. Each run is simulated by ``opener-cad dem run STUDY/run_NN``, which
writes ``run_NN/dem/<run-id>/result.json`` and publishes it atomically (written beside, then
renamed), so **a run is finished when its result.json exists**, and a killed run has none.

From a result this module takes the two responses of the paper: ``Y1_resistance_N`` (N) and
``Y2_stability_pct`` (%). In ``result.json`` each is either a number or an object whose
``value`` is the number (the DEM run adds its standard error, window and stations beside it).
:func:`fill_table` writes them into the run table: under a lock (the local executor, a Slurm
collect job and a person may collect at once) and atomically (a temporary file renamed over
the table), so a killed collect leaves the table as it was before or after, never half-written.

The run-id: ``dem run`` names the folder of each run under ``dem/``. With ``run_id`` given, only
``dem/<run_id>/result.json`` counts; without it, the one ``dem/*/result.json`` of the run does
(several are an error asking for the run-id).
"""

from __future__ import annotations

import csv
import io
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import ContextManager, Iterable, Mapping, Sequence

from .errors import DoeError, NotAStudyError, RunResultError
from .study import DEFAULT_RESPONSES, PLAN_FILE, RUN_TABLE

#: The responses a DEM run gives, as named in the run table and in result.json.
RESPONSES = DEFAULT_RESPONSES
RESULT_FILE = "result.json"
DEM_FOLDER = "dem"
LOCK_FILE = ".run_table.lock"
_PLAIN_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")


@dataclass(frozen=True)
class StudyRun:
    """One run of a study: its number in run order, its folder and its factor setting (the cells of
    the run table's coded columns, ``*_coded``, or of its level columns in a table without them:
    equal for the replicates of one point)."""

    number: int
    folder: str
    path: Path  # absolute
    setting: tuple[str, ...] = ()


@dataclass(frozen=True)
class Study:
    """A study folder that has passed :func:`open_study`'s checks."""

    path: Path  # absolute
    runs: tuple[StudyRun, ...]

    @property
    def table(self) -> Path:
        return self.path / RUN_TABLE

    def select(self, numbers: Iterable[int] | None = None) -> tuple[StudyRun, ...]:
        """The runs with these numbers, in run order (all runs for None)."""
        if numbers is None:
            return self.runs
        wanted = set(numbers)
        known = {r.number for r in self.runs}
        unknown = sorted(wanted - known)
        if unknown:
            raise DoeError(f"--runs: the study {self.path} has no run {unknown[0]} "
                           f"(its runs are {format_runs(sorted(known))})")
        return tuple(r for r in self.runs if r.number in wanted)


@dataclass(frozen=True)
class RunResult:
    """The two responses of one run's result.json."""

    path: Path
    values: Mapping[str, float]  # response column -> value


def open_study(path: str | Path) -> Study:
    """Check that ``path`` is a study folder with the DEM response columns, and list its runs."""
    given = str(path)
    folder = Path(path)
    if not folder.exists():
        raise NotAStudyError(given, "no such folder")
    if not folder.is_dir():
        raise NotAStudyError(given, "it is a file")
    folder = folder.resolve()
    plan_path, table_path = folder / PLAN_FILE, folder / RUN_TABLE
    missing = [p.name for p in (plan_path, table_path) if not p.is_file()]
    if missing:
        raise NotAStudyError(given, f"no {' and no '.join(missing)}")
    try:
        plan = json.loads(plan_path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise NotAStudyError(given, f"{PLAN_FILE} cannot be read ({exc.strerror or exc})") from None
    except ValueError as exc:  # also UnicodeDecodeError
        raise NotAStudyError(given, f"{PLAN_FILE} is not JSON ({exc})") from None
    if not isinstance(plan, dict) or not isinstance(plan.get("order"), list):
        raise NotAStudyError(given, f"{PLAN_FILE} is not the plan of a study (no run order)")
    header, rows = _read_table(table_path, given)
    for column in ("run", "folder") + RESPONSES:
        if column not in header:
            raise NotAStudyError(given, f"{RUN_TABLE} has no column {column!r}")
    i_run, i_folder = header.index("run"), header.index("folder")
    i_coded = ([i for i, h in enumerate(header) if h.endswith("_coded")]  # doe bbd's; else every level column
               or [i for i, h in enumerate(header) if h not in ("run", "std_order", "folder") + RESPONSES])
    runs: list[StudyRun] = []
    for line, row in rows:
        try:
            number = int(row[i_run])
        except ValueError:
            raise NotAStudyError(given, f"{RUN_TABLE} line {line}: run {row[i_run]!r} is not a whole "
                                 "number") from None
        name = row[i_folder].strip()
        if not _PLAIN_NAME.fullmatch(name):
            raise NotAStudyError(given, f"{RUN_TABLE} line {line}: folder {name!r} is not a plain "
                                 "folder name")
        if any(r.number == number for r in runs):
            raise NotAStudyError(given, f"{RUN_TABLE} line {line}: run {number} appears twice")
        runs.append(StudyRun(number, name, folder / name, tuple(_coded(row[i]) for i in i_coded)))
    if len(runs) != len(plan["order"]):
        raise NotAStudyError(given, f"{RUN_TABLE} has {len(runs)} runs, the plan in {PLAN_FILE} "
                             f"{len(plan['order'])}")
    return Study(folder, tuple(runs))


def _coded(cell: str) -> str:
    """A coded level as one text for every spelling of its number ('0', '0.0', ' -0')."""
    try:
        return repr(float(cell) + 0.0)
    except ValueError:
        return cell.strip()


def _read_table(path: Path, given: str) -> tuple[list[str], list[tuple[int, list[str]]]]:
    """Header and (line, cells) of every non-empty row; each row as long as the header."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise NotAStudyError(given, f"{RUN_TABLE} cannot be read ({exc.strerror or exc})") from None
    except UnicodeDecodeError as exc:
        raise NotAStudyError(given, f"{RUN_TABLE} is not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    try:
        rows = list(csv.reader(io.StringIO(text)))
    except csv.Error as exc:
        raise NotAStudyError(given, f"{RUN_TABLE} is not a CSV file ({exc})") from None
    if not rows:
        raise NotAStudyError(given, f"{RUN_TABLE} is empty")
    header = [c.strip() for c in rows[0]]
    body = []
    for i, row in enumerate(rows[1:], start=2):
        if not any(c.strip() for c in row):
            continue
        if len(row) != len(header):
            raise NotAStudyError(given, f"{RUN_TABLE} line {i} has {len(row)} cells, the header "
                                 f"{len(header)}")
        body.append((i, row))
    return header, body


def parse_runs(text: str) -> list[int]:
    """Run numbers from ``"1,2,5-7"`` (ascending, each once)."""
    numbers: set[int] = set()
    for part in text.split(","):
        part = part.strip()
        m = re.fullmatch(r"(\d+)(?:\s*-\s*(\d+))?", part)
        if not m or int(m.group(1)) < 1 or (m.group(2) and int(m.group(2)) < int(m.group(1))):
            raise DoeError(f"--runs {text!r}: expected run numbers and ranges such as 1,2,5-7 "
                           f"({part!r} is not one)")
        lo = int(m.group(1))
        hi = int(m.group(2)) if m.group(2) else lo
        numbers.update(range(lo, hi + 1))
    return sorted(numbers)


def format_runs(numbers: Sequence[int]) -> str:
    """``[1, 2, 3, 5]`` -> ``"1-3,5"`` (also Slurm's ``--array`` syntax)."""
    out: list[str] = []
    nums = sorted(set(numbers))
    i = 0
    while i < len(nums):
        j = i
        while j + 1 < len(nums) and nums[j + 1] == nums[j] + 1:
            j += 1
        out.append(str(nums[i]) if i == j else f"{nums[i]}-{nums[j]}")
        i = j + 1
    return ",".join(out)


def find_result(run: StudyRun, run_id: str | None = None) -> Path | None:
    """The run's published result.json, or None while it is unfinished."""
    if run_id is not None:
        path = run.path / DEM_FOLDER / run_id / RESULT_FILE
        return path if path.is_file() else None
    found = sorted(p for p in (run.path / DEM_FOLDER).glob(f"*/{RESULT_FILE}") if p.is_file())
    if len(found) > 1:
        ids = ", ".join(p.parent.name for p in found)
        raise DoeError(f"{run.path / DEM_FOLDER}: {run.folder} has {len(found)} results ({ids}): "
                       "pass --run-id to say which one the study uses")
    return found[0] if found else None


def read_result(path: str | Path) -> RunResult:
    """The responses of one result.json; a malformed file is an error naming it and the reason."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise RunResultError(str(path), f"cannot be read ({getattr(exc, 'strerror', None) or exc})") from None
    try:
        data = json.loads(text)
    except ValueError as exc:
        raise RunResultError(str(path), f"not JSON ({exc})") from None
    if not isinstance(data, dict):
        raise RunResultError(str(path), f"expected a JSON object, found {type(data).__name__}")
    values = {}
    for key in RESPONSES:
        if key not in data:
            raise RunResultError(str(path), f"no {key!r}")
        raw = data[key]
        number = raw.get("value") if isinstance(raw, dict) else raw
        if isinstance(raw, dict) and "value" not in raw:
            raise RunResultError(str(path), f"{key!r} is an object without 'value'")
        if isinstance(number, bool) or not isinstance(number, (int, float)):
            raise RunResultError(str(path), f"{key!r} is {json.dumps(number)}, not a number")
        if not math.isfinite(number):
            raise RunResultError(str(path), f"{key!r} is {number}, not a finite number")
        values[key] = float(number)
    return RunResult(path, values)


def locked(study: Study) -> ContextManager[None]:
    """The study's run-table lock (an advisory lock on a file beside the table), to hold in a ``with``."""
    from ..exporters.study_files import held_lock

    return held_lock(study.path / LOCK_FILE)


def fill_table(study: Study, results: Mapping[int, RunResult]) -> list[int]:
    """Write the results (by run number) into the run table; the runs whose cells changed."""
    from ..exporters.atomic import write_text_atomic

    if not results:
        return []
    with locked(study):
        header, rows = _read_table(study.table, str(study.path))
        i_run = header.index("run")
        cols = {key: header.index(key) for key in RESPONSES}
        changed = []
        all_rows = [header]
        for _, row in rows:
            number = int(row[i_run])
            res = results.get(number)
            if res is not None:
                new = list(row)
                for key, j in cols.items():
                    new[j] = f"{res.values[key]:.10g}"
                if new != row:
                    changed.append(number)
                row = new
            all_rows.append(row)
        if changed:
            buf = io.StringIO()
            csv.writer(buf, lineterminator="\n").writerows(all_rows)
            write_text_atomic(study.table, buf.getvalue())
    return changed


@dataclass(frozen=True)
class Collected:
    filled: tuple[int, ...]  # runs whose result is in the table now (changed or already there)
    changed: tuple[int, ...]  # of those, the runs whose cells this collect wrote
    missing: tuple[int, ...]  # runs without a result (unfinished)


def collect(study: Study, run_id: str | None = None, numbers: Iterable[int] | None = None) -> Collected:
    """Read every finished run's result and fill the run table.

    Every result is read before the table is touched: one malformed result.json is an
    error (its file and the reason) and the table is left as it was.
    """
    results: dict[int, RunResult] = {}
    missing = []
    for run in study.select(numbers):
        path = find_result(run, run_id)
        if path is None:
            missing.append(run.number)
        else:
            results[run.number] = read_result(path)
    changed = fill_table(study, results)
    return Collected(tuple(sorted(results)), tuple(changed), tuple(missing))
