"""The helper process of the second core (opener_cad/helper.py) and what the CLI gets from it.

A helper may only be forked by a fresh process (this test process has run OCCT, so every
helper here is forked by a fresh interpreter of its own). Its results must be the same
records as without it, and nothing it does may change an error or leave a process behind.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from opener_cad.design import Design
from opener_cad.rules import check_design, load_deck
from opener_cad.rules.render import render


def run_script(code: str, timeout: float = 120) -> dict:
    """Run ``code`` in a fresh interpreter; the JSON object it prints last."""
    done = subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                          timeout=timeout)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


PRELUDE = """
    import json, os, sys, time
    from opener_cad import helper as H

    def pid():
        return os.getpid()

    def fails(x):
        raise ValueError(f"bad {x}")

    def dies():
        if os.getpid() != PARENT:
            os._exit(3)
        return "ran here"

    def unpicklable():
        return (lambda: None) if os.getpid() != PARENT else "ran here"

    def hangs():
        if os.getpid() != PARENT:
            time.sleep(600)
        return "ran here"

    PARENT = os.getpid()
"""


def test_calls_run_in_the_helper_in_order_and_errors_are_raised_here():
    out = run_script(PRELUDE + """
    assert H.Helper.start() is None  # not allowed yet
    H.allow_fork()
    h = H.Helper.start()
    assert H.Helper.start() is None  # once per process
    calls = [h.submit(pid), h.submit(pow, 2, 10), h.submit(fails, 7)]
    first, power = h.result(calls[0]), h.result(calls[1])
    try:
        h.result(calls[2])
        error = None
    except ValueError as exc:
        error = str(exc)
    child = h.pid
    h.close()
    try:
        os.waitpid(child, os.WNOHANG)
        reaped = False
    except ChildProcessError:
        reaped = True
    print(json.dumps({"helper": first, "parent": PARENT, "power": power, "error": error, "reaped": reaped}))
    """)
    assert out["helper"] != out["parent"]  # it ran in the helper
    assert out["power"] == 1024
    assert out["error"] == "bad 7"  # the same error, raised by the caller's own run of the call
    assert out["reaped"]  # no zombie


@pytest.mark.parametrize("trouble, later_here", [("dies", True), ("unpicklable", False)])
def test_a_call_the_helper_cannot_finish_is_run_here(trouble, later_here):
    """A helper that died leaves every later call to the caller; one whose result could not be sent goes on."""
    out = run_script(PRELUDE + f"""
    H.allow_fork()
    h = H.Helper.start()
    calls = [h.submit({trouble}), h.submit(pid)]
    values = [h.result(c) for c in calls]
    h.close()
    print(json.dumps({{"values": values, "parent": PARENT}}))
    """)
    assert out["values"][0] == "ran here"
    assert (out["values"][1] == out["parent"]) == later_here


def test_no_helper_on_one_core():
    """On one core (taskset, a cpuset) no helper is forked: the caller does the work."""
    out = run_script(PRELUDE + """
    os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})
    H.allow_fork()
    h = H.Helper.start()
    print(json.dumps({"helper": h is not None, "cores": H.usable_cores()}))
    """)
    assert out == {"helper": False, "cores": 1}


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="needs two cores to compare with and without")
def test_check_on_one_core_gives_what_it_gives_on_two(tmp_path):
    deck = Path(__file__).resolve().parents[1] / "rules" / "default.toml"
    args = ("check", "--format", "json", "--disk-angle", "9 deg", "--rules", str(deck))
    one = _cli(*args, cwd=tmp_path, cores=1)
    two = _cli(*args, cwd=tmp_path)
    assert one.returncode == two.returncode == 1, one.stderr + two.stderr
    assert one.stdout == two.stdout and one.stderr == two.stderr


def test_a_stuck_helper_is_given_up():
    out = run_script(PRELUDE + """
    H.STUCK_SECONDS = 2.0
    H.allow_fork()
    h = H.Helper.start()
    start = time.perf_counter()
    value = h.result(h.submit(hangs))
    took = time.perf_counter() - start
    h.close()
    print(json.dumps({"value": value, "took": took}))
    """)
    assert out["value"] == "ran here" and out["took"] < 30


def test_the_helper_dies_with_its_parent():
    code = textwrap.dedent(PRELUDE + """
    H.allow_fork()
    h = H.Helper.start()
    h.submit(time.sleep, 600)
    print(h.pid, flush=True)
    time.sleep(600)
    """)
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        child = int(proc.stdout.readline())
        os.kill(child, 0)  # alive
        proc.send_signal(signal.SIGKILL)
        proc.wait(timeout=30)
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline:
            try:
                os.kill(child, 0)
            except ProcessLookupError:
                break
            time.sleep(0.1)
        else:
            pytest.fail("the helper outlived its parent")
    finally:
        proc.kill()
        proc.wait()


def _cli(*args, cwd, cores=None):
    """The real command line in a fresh process (on its first ``cores`` cores when given)."""
    first = sorted(os.sched_getaffinity(0))[:cores] if cores else None
    return subprocess.run([sys.executable, "-m", "opener_cad.cli", *args], capture_output=True, text=True,
                          cwd=cwd, timeout=300, preexec_fn=(lambda: os.sched_setaffinity(0, first)) if first else None)


@pytest.mark.parametrize("angle", [9.0, 1e-9])
def test_check_gives_the_same_verdicts_with_the_helper_as_without(tmp_path, angle):
    """The command line's check (helper: a mesh and the exact measures on the second core) against
    check_design in this process (no helper): designs that fail rules, with interference and fixes."""
    deck = Path(__file__).resolve().parents[1] / "rules" / "default.toml"  # the same file (and path) both ways
    done = _cli("check", "--format", "json", "--disk-angle", f"{angle:g} deg", "--rules", str(deck), cwd=tmp_path)
    assert done.returncode == 1, done.stderr
    assert done.stdout == render(check_design(Design(disk_angle=angle), load_deck(deck)), "json")


def test_build_writes_the_same_files_with_the_helper_as_without(tmp_path):
    from opener_cad.pipeline import build_outputs, write_outputs

    done = _cli("build", "--out", str(tmp_path / "cli"), cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    write_outputs(build_outputs(Design()), tmp_path / "here")
    names = sorted(p.name for p in (tmp_path / "here").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "cli").iterdir())
    for name in names:
        a, b = (tmp_path / "cli" / name).read_bytes(), (tmp_path / "here" / name).read_bytes()
        if name == "report.json":
            a, b = (json.loads(x) for x in (a, b))
            a.pop("created"), b.pop("created")
        elif name in ("report.md", "opener.step"):
            continue  # a time stamp (and STEP's colour records come in no fixed order); report.json holds the figures
        assert a == b, name
