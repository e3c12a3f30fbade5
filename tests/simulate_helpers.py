"""Helpers of the study-simulation tests: a study folder, the scripted per-run command, the table."""

from __future__ import annotations

import csv
import json
import shlex
import sys
import time
from pathlib import Path

SCRIPTED = Path(__file__).resolve().with_name("scripted_run.py")
CLI = [sys.executable, "-m", "opener_cad.cli"]


def make_study(folder: Path) -> Path:
    """The paper's 17-run study as ``doe bbd --table-only`` writes it (no builds)."""
    from opener_cad.doe import study
    from opener_cad.doe.bbd import make_runs
    from opener_cad.doe.levels import TABLE2

    runs = make_runs(TABLE2)
    study.prepare(folder, TABLE2, runs, study.DEFAULT_RESPONSES, study.plan(TABLE2, runs, 5, False, None))
    return folder


def scripted_command() -> str:
    """``--command`` running tests/scripted_run.py (no simulation: the executor's paths on demand)."""
    return f"{shlex.quote(sys.executable)} {shlex.quote(str(SCRIPTED))} {{run_dir}} --np {{np}}"


def expected(n: int) -> tuple[float, float]:
    """The scripted run's responses for run n (its docstring): Y1 = 300 + 10 n, Y2 = 90 + n / 10."""
    return 300.0 + 10 * n, 90.0 + n / 10


def table(folder: Path) -> dict[int, dict[str, str]]:
    """The run table by run number (read here with the csv module, not by the code under test)."""
    with open(folder / "run_table.csv", newline="", encoding="utf-8") as fh:
        return {int(row["run"]): row for row in csv.DictReader(fh)}


def calls(folder: Path) -> list[dict]:
    """The scripted run's calls, in order."""
    path = folder / "scripted_calls.txt"
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def write_result(folder: Path, run: str, payload, run_id: str = "r1") -> Path:
    """A result.json as ``dem run`` publishes it (``payload`` a dict, or raw text)."""
    out = folder / run / "dem" / run_id
    out.mkdir(parents=True, exist_ok=True)
    path = out / "result.json"
    path.write_text(payload if isinstance(payload, str) else json.dumps(payload))
    return path


def wait_for(predicate, timeout: float = 60.0, what: str = "condition", poll: float = 0.05) -> None:
    """Return once ``predicate()`` is true, polling every ``poll`` s; fail the test after ``timeout`` s."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if predicate():
            return
        time.sleep(poll)
    raise AssertionError(f"timed out after {timeout:.0f} s waiting for {what}")
