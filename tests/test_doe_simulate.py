"""`doe simulate` on this machine and `doe collect`: results into the run table, resumably.

The per-run command here is the scripted one of ``--command`` (tests/scripted_run.py): it publishes a
result.json with dem run's keys and responses the tests predict from the run number, and fails,
publishes a malformed result or waits when a test asks; it simulates nothing. The same study with the
real `dem run` on its tiny bin (filled, killed, resumed) is tests/test_doe_simulate_dem.py.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess

import pytest
from typer.testing import CliRunner

from opener_cad.cli import app
from opener_cad.doe.collect import collect, find_result, format_runs, open_study, parse_runs, read_result
from opener_cad.doe.errors import DoeError, RunResultError
from opener_cad.doe.simulate import RunCommand, simulate
from simulate_helpers import CLI, calls, expected, make_study, scripted_command, table, wait_for, write_result

runner = CliRunner()
RESULT = {"Y1_resistance_N": {"value": 391.25, "standard_error": 2.0}, "Y2_stability_pct": 95.5}


@pytest.fixture
def study(tmp_path):
    return make_study(tmp_path / "study")


def one_line_error(r, *parts):
    assert r.exit_code == 2, (r.exit_code, r.stdout, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("opener-cad: error: "), r.stderr
    assert "Traceback" not in r.stdout + r.stderr
    for p in parts:
        assert p in lines[0], lines[0]


def pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie still answers kill(0): look at its state
    try:
        with open(f"/proc/{pid}/stat") as fh:
            return fh.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


# ------------------------------------------------------------------ run lists
def test_run_lists_parse_and_format():
    assert parse_runs("1,3-5, 9") == [1, 3, 4, 5, 9]
    assert parse_runs("2,2,1") == [1, 2]
    assert format_runs([1, 2, 3, 5, 7, 8]) == "1-3,5,7-8"
    for bad in ("0", "5-3", "a", "1,,2", "-1"):
        with pytest.raises(DoeError, match="--runs"):
            parse_runs(bad)


def test_an_unknown_run_is_refused(study):
    r = runner.invoke(app, ["doe", "collect", str(study), "--runs", "1,18"])
    one_line_error(r, "no run 18", "1-17")


# ------------------------------------------------------------------ collect
def test_collect_fills_the_finished_runs_and_leaves_every_other_cell(study):
    before = table(study)
    write_result(study, "run_03", RESULT)
    write_result(study, "run_08", {"Y1_resistance_N": 402, "Y2_stability_pct": {"value": 91.0}})
    r = runner.invoke(app, ["doe", "collect", str(study)])
    assert r.exit_code == 0, r.stderr
    assert "2 runs with results (3,8; 2 new or changed), 15 without a result yet (1-2,4-7,9-17)" in r.stdout
    after = table(study)
    assert (after[3]["Y1_resistance_N"], after[3]["Y2_stability_pct"]) == ("391.25", "95.5")
    assert (after[8]["Y1_resistance_N"], after[8]["Y2_stability_pct"]) == ("402", "91")
    for n, row in after.items():
        for col, cell in row.items():
            if not (n in (3, 8) and col.startswith("Y")):
                assert cell == before[n][col], (n, col)
    # a second collect changes nothing and says so
    got = collect(open_study(study))
    assert got.filled == (3, 8) and got.changed == () and len(got.missing) == 15
    # no temporary file is left beside the table
    assert not [p.name for p in study.iterdir() if p.name.endswith(".tmp")]


@pytest.mark.parametrize("payload, reason", [
    ("{not json", "not JSON"),
    ("[1, 2]", "expected a JSON object"),
    ({"Y2_stability_pct": 90}, "no 'Y1_resistance_N'"),
    ({"Y1_resistance_N": "lots", "Y2_stability_pct": 90}, "'Y1_resistance_N' is \"lots\", not a number"),
    ({"Y1_resistance_N": True, "Y2_stability_pct": 90}, "not a number"),
    ({"Y1_resistance_N": {"mean": 3}, "Y2_stability_pct": 90}, "object without 'value'"),
    ('{"Y1_resistance_N": NaN, "Y2_stability_pct": 90}', "not a finite number"),
    ({"Y1_resistance_N": 300, "Y2_stability_pct": {"value": None}}, "'Y2_stability_pct' is null"),
])
def test_collect_refuses_a_malformed_result_with_file_and_reason(study, payload, reason):
    write_result(study, "run_01", RESULT)
    bad = write_result(study, "run_02", payload)
    text = (study / "run_table.csv").read_bytes()
    r = runner.invoke(app, ["doe", "collect", str(study)])
    one_line_error(r, str(bad), reason)
    assert (study / "run_table.csv").read_bytes() == text  # nothing written, not even run 1
    with pytest.raises(RunResultError) as exc:
        read_result(bad)
    assert exc.value.path == str(bad)


def test_several_results_of_one_run_need_the_run_id(study):
    write_result(study, "run_04", RESULT, run_id="a")
    write_result(study, "run_04", {"Y1_resistance_N": 1.5, "Y2_stability_pct": 2.5}, run_id="b")
    r = runner.invoke(app, ["doe", "collect", str(study)])
    one_line_error(r, "run_04 has 2 results (a, b)", "--run-id")
    r = runner.invoke(app, ["doe", "collect", str(study), "--run-id", "b"])
    assert r.exit_code == 0, r.stderr
    assert table(study)[4]["Y1_resistance_N"] == "1.5"
    assert find_result(open_study(study).runs[3], "c") is None


# ------------------------------------------------------------------ not a study
def _not_studies(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    a_file = tmp_path / "file.csv"
    a_file.write_text("x\n")
    table_only = tmp_path / "table_only"
    make_study(table_only)
    (table_only / "doe.json").unlink()
    no_y1 = tmp_path / "no_y1"
    make_study(no_y1)
    t = no_y1 / "run_table.csv"
    t.write_text(t.read_text().replace("Y1_resistance_N", "Y9"))
    short = tmp_path / "short"
    make_study(short)
    t = short / "run_table.csv"
    t.write_text("\n".join(t.read_text().splitlines()[:-1]) + "\n")
    bad_plan = tmp_path / "bad_plan"
    make_study(bad_plan)
    (bad_plan / "doe.json").write_text("{")
    return [(empty, "no doe.json and no run_table.csv"), (a_file, "it is a file"),
            (table_only, "no doe.json"), (no_y1, "run_table.csv has no column 'Y1_resistance_N'"),
            (short, "run_table.csv has 16 runs, the plan in doe.json 17"), (bad_plan, "doe.json is not JSON (Expecting property name"),
            (tmp_path / "missing", "no such folder")]


@pytest.mark.parametrize("command", [["doe", "simulate"], ["doe", "collect"],
                                     ["doe", "simulate", "--executor", "slurm", "--no-submit"]])
def test_a_folder_that_is_not_a_study_is_refused(tmp_path, command):
    for folder, reason in _not_studies(tmp_path):
        before = sorted(p.name for p in folder.iterdir()) if folder.is_dir() else None
        r = runner.invoke(app, command[:2] + [str(folder)] + command[2:]
                          + ["--command", scripted_command()] * (command[1] == "simulate"))
        one_line_error(r, f"{folder}: not a study folder (", reason)
        if before is not None:  # nothing written into it (no logs/, no slurm/)
            assert sorted(p.name for p in folder.iterdir()) == before


# ------------------------------------------------------------------ local executor
def test_simulate_fills_both_responses_and_skips_finished_runs(study):
    r = runner.invoke(app, ["doe", "simulate", str(study), "--runs", "1,2", "--jobs", "2", "--np", "1",
                            "--command", scripted_command(), "--", "--steps", "7", "--tag={x}"])
    assert r.exit_code == 0, r.stderr
    assert "2 simulated, 0 finished before, 0 failed" in r.stdout
    t = table(study)
    for n in (1, 2):
        y1, y2 = expected(n)
        assert math.isclose(float(t[n]["Y1_resistance_N"]), y1)
        assert math.isclose(float(t[n]["Y2_stability_pct"]), y2)
    assert all(t[n]["Y1_resistance_N"] == "" for n in range(3, 18))
    c = calls(study)
    assert sorted(x["run"] for x in c) == ["run_01", "run_02"]
    assert all(x["np"] == "1" and x["args"] == ["--np", "1", "--steps", "7", "--tag={x}"] for x in c)
    assert all(x["launcher"] is None for x in c)  # the local executor leaves the launcher to dem run
    assert all(x["cwd"] == os.getcwd() for x in c)  # relative DEM options mean what they meant here
    assert (study / "logs" / "run_01.log").read_text().startswith("# run_01: ")
    # again: nothing runs, the results are reported from the table's sources
    r = runner.invoke(app, ["doe", "simulate", str(study), "--runs", "1-2", "--command", scripted_command()])
    assert r.exit_code == 0, r.stderr
    assert "0 simulated, 2 finished before" in r.stdout
    assert len(calls(study)) == 2


def test_a_result_published_before_a_kill_reaches_the_table_on_the_next_run(study):
    write_result(study, "run_05", RESULT)  # published, but the table was never told
    outcomes = simulate(open_study(study), runner=lambda run: pytest.fail("nothing should run"),
                        numbers=[5])
    assert [o.status for o in outcomes] == ["skipped"]
    assert table(study)[5]["Y1_resistance_N"] == "391.25"


def test_failed_runs_are_reported_and_the_others_go_on(study):
    (study / "scripted_fail_run_02").touch()
    (study / "scripted_bad_run_03").touch()
    r = runner.invoke(app, ["doe", "simulate", str(study), "--runs", "1-3", "--command", scripted_command()])
    assert r.exit_code == 1
    assert "1 simulated, 0 finished before, 2 failed" in r.stdout
    err = r.stderr
    assert f"run_02: the command ended with exit code 1; its output is in {study}/logs/run_02.log" in err
    assert "scripted run: run_02 fails as asked" in (study / "logs" / "run_02.log").read_text()
    assert "run_03/dem/scripted/result.json: 'Y1_resistance_N' is \"lots\", not a number" in err
    t = table(study)
    assert t[1]["Y1_resistance_N"] != "" and t[2]["Y1_resistance_N"] == t[3]["Y1_resistance_N"] == ""


def test_a_command_that_publishes_nothing_is_a_failed_run(study):
    r = runner.invoke(app, ["doe", "simulate", str(study), "--runs", "4", "--command", "true"])
    assert r.exit_code == 1
    assert "run_04: the run ended without publishing run_04/dem/<run-id>/result.json" in r.stderr


def test_the_real_command_needs_the_runs_built(study):
    # no --command: the per-run command is 'opener-cad dem run run_NN', which needs the build
    r = runner.invoke(app, ["doe", "simulate", str(study), "--runs", "1,2"])
    one_line_error(r, "run(s) 1-2 have no build (report.json)", "opener-cad doe bbd --out")


@pytest.mark.parametrize("command, reason", [("run {folder}", "unknown placeholder {folder}"),
                                             ("run {np:3}", "without a format or conversion"),
                                             ("run {np", "expected '}'"),
                                             ("'unclosed", "No closing quotation")])
def test_a_bad_command_template_is_refused(study, command, reason):
    r = runner.invoke(app, ["doe", "simulate", str(study), "--command", command])
    one_line_error(r, "--command", reason)


def test_slurm_options_need_the_slurm_executor(study):
    r = runner.invoke(app, ["doe", "simulate", str(study), "--partition", "big", "--command", "true"])
    one_line_error(r, "--partition is an option of --executor slurm")
    r = runner.invoke(app, ["doe", "simulate", str(study), "--executor", "pbs"])
    one_line_error(r, "--executor = pbs")


def test_the_study_s_run_id_reaches_dem_run(study):
    """With --run-id the default command asks dem run for that run folder, where the study then looks."""
    from opener_cad.doe.simulate import dem_run_command

    st = open_study(study)
    argv = dem_run_command(["--bin", "tiny"], "r7").argv(st.runs[0], st, 2, "r7", 10009)
    assert argv[-10:] == ["run", str(study / "run_01"), "--np", "2", "--seed", "10009", "--run-id", "r7",
                          "--bin", "tiny"]
    assert "--run-id" not in dem_run_command(["--bin", "tiny"]).argv(st.runs[0], st, 2, None)
    with pytest.raises(DoeError, match="--run-id: give it once"):
        dem_run_command(["--run-id", "x"], "r7")


def test_run_command_fills_the_placeholders(study):
    st = open_study(study)
    cmd = RunCommand.parse("x {run_dir} {run} --np={np} {study}/{run_id} '{{literal}}' {seed}")
    assert cmd.argv(st.runs[6], st, 3, "r9", 10037) == ["x", str(study / "run_07"), "run_07", "--np=3",
                                                        f"{study}/r9", "{literal}", "10037"]


def _start(study, *extra):
    return subprocess.Popen(CLI + ["doe", "simulate", str(study), "--runs", "1,2", "--jobs", "2", "--np", "1",
                                   "--command", scripted_command(), *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)


def test_resume_after_a_killed_study_does_not_run_the_finished_run_again(study):
    hold = study / "scripted_hold_run_02"
    hold.touch()  # run 2 is still running when the study is killed
    proc = _start(study)
    try:
        wait_for(lambda: table(study)[1]["Y1_resistance_N"] != "", what="run 1 in the table")
        wait_for(lambda: len(calls(study)) == 2, what="run 2 started")
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the whole study: simulate and its running command
        proc.communicate()
    t = table(study)
    assert float(t[1]["Y1_resistance_N"]) == expected(1)[0]
    assert t[2]["Y1_resistance_N"] == "" and t[2]["Y2_stability_pct"] == ""
    assert find_result(open_study(study).runs[1]) is None
    assert not [p.name for p in study.iterdir() if p.name.endswith(".tmp")]
    hold.unlink()
    r = runner.invoke(app, ["doe", "simulate", str(study), "--runs", "1,2", "--command", scripted_command()])
    assert r.exit_code == 0, r.stderr
    assert "1 simulated, 1 finished before" in r.stdout
    assert [x["run"] for x in calls(study)].count("run_01") == 1  # not run again
    assert [x["run"] for x in calls(study)].count("run_02") == 2  # killed once, then finished
    assert float(table(study)[2]["Y2_stability_pct"]) == expected(2)[1]


def test_sigterm_stops_the_running_commands_and_keeps_the_finished_runs(study):
    hold = study / "scripted_hold_run_02"
    hold.touch()
    proc = _start(study)
    try:
        wait_for(lambda: table(study)[1]["Y1_resistance_N"] != "", what="run 1 in the table")
        wait_for(lambda: len(calls(study)) == 2, what="run 2 started")
        child = next(x["pid"] for x in calls(study) if x["run"] == "run_02")
        proc.send_signal(signal.SIGTERM)  # simulate only: it must stop run 2's command itself
        out, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    assert proc.returncode == 130, err
    assert "interrupted: the finished runs are in" in err and "Traceback" not in err
    wait_for(lambda: not pid_alive(child), timeout=15, what="run 2's command to end")
    assert table(study)[2]["Y1_resistance_N"] == ""
    assert json.loads((study / "scripted_calls.txt").read_text().splitlines()[0])["run"] in ("run_01", "run_02")


# ------------------------------------------------------------------ the beds of the replicates
#: The primes that follow 10007 (LIGGGHTS takes a prime above 10000 as its seed).
PRIMES_AFTER_10007 = [10009, 10037, 10039, 10061, 10067, 10069]


def centre_runs(study) -> list[int]:
    """The runs whose coded levels are all 0, read from the run table with the csv module."""
    rows = table(study)
    return [n for n, row in sorted(rows.items()) if all(float(v) == 0 for k, v in row.items() if k.endswith("_coded"))]


def test_every_design_runs_on_one_bed_and_each_repeated_centre_point_on_a_bed_of_its_own(study):
    """Table 3's centre runs are 3, 8, 9, 10 and 14: the first on the study's bed, the 2nd to 5th on the next
    primes; the 12 other designs (each one once) all on the study's bed, so their differences are paired."""
    from opener_cad.doe.simulate import bed_seeds

    assert centre_runs(study) == [3, 8, 9, 10, 14]
    seeds = bed_seeds(open_study(study))
    assert [seeds[n] for n in (3, 8, 9, 10, 14)] == [10007] + PRIMES_AFTER_10007[:4]
    assert {seeds[n] for n in range(1, 18) if n not in (3, 8, 9, 10, 14)} == {10007}
    other = bed_seeds(open_study(study), 10009)
    assert [other[n] for n in (3, 8, 9, 10, 14)] == PRIMES_AFTER_10007[:5]
    assert other[1] == 10009


def test_a_run_s_seed_does_not_depend_on_which_runs_are_simulated(study):
    """--runs 9,14 alone: run 9 still gets the 3rd centre point's seed, run 14 the 5th; the seed reaches the command."""
    r = runner.invoke(app, ["doe", "simulate", str(study), "--runs", "9,14", "--command",
                            scripted_command() + " --seed {seed}"])
    assert r.exit_code == 0, r.stderr
    got = {c["run"]: c["args"][c["args"].index("--seed") + 1] for c in calls(study)}
    assert got == {"run_09": "10037", "run_14": "10061"}


def test_the_study_s_seed_is_checked_and_dem_run_s_own_is_refused(study):
    r = runner.invoke(app, ["doe", "simulate", str(study), "--seed", "10008", "--command", scripted_command()])
    one_line_error(r, "seed", "10008", "prime number above 10000", "10009")
    assert calls(study) == []
    r = runner.invoke(app, ["doe", "simulate", str(study), "--", "--seed", "10009"])
    one_line_error(r, "--seed: give it to 'doe simulate'")


def test_without_coded_columns_the_level_columns_tell_the_replicates(study):
    """A run table without doe bbd's *_coded columns (written by hand): the levels in mm and deg tell the
    centre points apart from the other designs just as well."""
    import csv as csv_module

    from opener_cad.doe.simulate import bed_seeds

    path = study / "run_table.csv"
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv_module.DictReader(fh))
    keep = [k for k in rows[0] if not k.endswith("_coded") and k != "std_order"]
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv_module.DictWriter(fh, keep, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    seeds = bed_seeds(open_study(study))
    assert [seeds[n] for n in (3, 8, 9, 10, 14)] == [10007] + PRIMES_AFTER_10007[:4]
    assert {seeds[n] for n in range(1, 18) if n not in (3, 8, 9, 10, 14)} == {10007}
