"""`doe simulate` with the real `dem run` (LIGGGHTS) on its tiny bin: a 2-run study filled, and resumed
after the study was killed in the middle of its second run, without running the first again
(tests/dem_study.py: the study, and why its bin holds 20 mm spheres).

Without a ``liggghts`` binary these tests skip, unless OPENER_CAD_REQUIRE_LIGGGHTS=1 (.ci/run), when
they fail. They run in the xdist group of the other engine-heavy study tests (make test: --dist
loadgroup), one after another on one worker.
"""

from __future__ import annotations

import math
import os
import shutil
import signal
import subprocess
import time

import pytest
from dem_study import TINY, results_of
from engines import require_liggghts
from simulate_helpers import CLI, table, wait_for

pytestmark = [pytest.mark.liggghts, pytest.mark.xdist_group("dem-study")]


def _simulate_argv(study, beds):
    return CLI + ["doe", "simulate", str(study), "--jobs", "1", "--np", "1", "--", *TINY, "--beds", str(beds)]


def _engine_running_for(study, run: str) -> bool:
    """The run's `dem run` has started its pass: a staged run folder with the engine's log in it."""
    return any((p / "log.liggghts").exists() for p in (study / run / "dem").glob(".*.partial"))


def test_a_two_run_study_is_filled_by_dem_run_and_resumes_after_a_kill(two_run_study_built, dem_beds, tmp_path):
    require_liggghts()
    study = tmp_path / "study"
    shutil.copytree(two_run_study_built, study)

    # 1. the study, killed (SIGKILL to simulate and its engine) while run 2 is in its pass
    proc = subprocess.Popen(_simulate_argv(study, dem_beds), stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, start_new_session=True)
    try:
        wait_for(lambda: table(study)[1]["Y1_resistance_N"] != "" or proc.poll() is not None, 1800,
                 "run 1's result in the run table", poll=0.2)
        assert proc.poll() is None, proc.communicate()[0]
        wait_for(lambda: _engine_running_for(study, "run_02") or proc.poll() is not None, 600,
                 "run 2's engine", poll=0.2)
        time.sleep(0.5)  # the engine is running: a pass of the tiny bin takes seconds
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.communicate()
    first = results_of(study)
    assert list(first) == [1], "run 2 was killed: it must have no result.json"
    t = table(study)
    assert t[2]["Y1_resistance_N"] == t[2]["Y2_stability_pct"] == ""
    stamp = os.stat(next((study / "run_01" / "dem").glob("*/result.json")))

    # 2. the same command again: run 1 is skipped, run 2 runs afresh
    again = subprocess.run(_simulate_argv(study, dem_beds), capture_output=True, text=True, timeout=1800)
    assert again.returncode == 0, again.stdout + again.stderr
    assert "1 simulated, 1 finished before, 0 failed" in again.stdout, again.stdout
    assert "[1/2] run_01: finished before" in again.stdout
    after = os.stat(next((study / "run_01" / "dem").glob("*/result.json")))
    assert (after.st_ino, after.st_mtime_ns) == (stamp.st_ino, stamp.st_mtime_ns), "run 1 was run again"

    # 3. both responses in the table, as each run's result.json has them, and physically sensible
    results, t = results_of(study), table(study)
    assert sorted(results) == [1, 2]
    for n, r in results.items():
        y1, y2 = r["Y1_resistance_N"], r["Y2_stability_pct"]
        assert math.isclose(float(t[n]["Y1_resistance_N"]), y1, rel_tol=1e-9), (n, t[n], y1)
        assert math.isclose(float(t[n]["Y2_stability_pct"]), y2, rel_tol=1e-9), (n, t[n], y2)
        assert y1 > 0, f"run {n}: the soil must resist the opener (Y1 = {y1} N)"
        assert 0 < y2 <= 100, f"run {n}: Y2 = {y2} % is no stability"
        assert r["bin"]["name"] == "tiny" and r["np"] == 1 and r["particle_diameter_mm"] == 20.0
    # the two designs differ, and so do their runs
    assert results[1]["design"] != results[2]["design"]
