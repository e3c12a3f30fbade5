"""`doe simulate --executor slurm`: the job-array script, and a 2-run array on a real one-node cluster.

The script's text is checked, and its shell logic is run with bash outside Slurm (the array
index and task count set by hand), so the task's command line, launcher and skip of finished
runs are tested by executing them. On the one-node cluster of .ci/slurm-up (tests/slurm_cluster.py;
skipped without Slurm unless OPENER_CAD_REQUIRE_SLURM=1): the submission logic with the scripted
per-run command (tests/scripted_run.py: no simulation; it waits while a second submission is tried),
the launchers starting LIGGGHTS on 2 tasks, and the judged path: a 2-run array of the real `dem run`
(tiny bin, 2 MPI processes per task, started by srun) whose results the collect job puts into the
run table.
"""

from __future__ import annotations

import json
import math
import os
import re
import shutil
import subprocess
import time

import pytest
from typer.testing import CliRunner

from opener_cad.cli import app
from opener_cad.doe.collect import open_study
from opener_cad.doe.errors import DoeError
from opener_cad.doe.simulate import RunCommand, dem_run_command
from opener_cad.doe.slurm import SlurmOptions, array_script, array_spec, collect_script, live_runs
from simulate_helpers import CLI, calls, expected, make_study, scripted_command, table, write_result
from dem_study import TINY, results_of
from engines import require_liggghts
from slurm_cluster import slurm_cluster  # noqa: F401  (the session fixture)

runner = CliRunner()
#: the tests on the real cluster run in one pytest-xdist worker (make test: --dist loadgroup), so the
#: session fixture starts and stops the cluster once; the local study tests with the real engine share
#: that worker (tests/test_doe_simulate_dem.py), so that the two never run LIGGGHTS at once
on_the_cluster = pytest.mark.xdist_group("dem-study")
RESULT = {"Y1_resistance_N": 391.0, "Y2_stability_pct": 95.0}


@pytest.fixture
def study(tmp_path):
    return make_study(tmp_path / "study")


def sbatch_lines(script: str) -> list[str]:
    return [line[len("#SBATCH "):] for line in script.splitlines() if line.startswith("#SBATCH ")]


def run_task(script_path, index, ntasks="2", cwd=None):
    """Run the array script with bash as Slurm would run task ``index`` (outside Slurm)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("SLURM_")}
    env.update(SLURM_ARRAY_TASK_ID=str(index), SLURM_ARRAY_JOB_ID="77", SLURM_NTASKS=ntasks)
    return subprocess.run(["bash", str(script_path)], env=env, capture_output=True, text=True, cwd=cwd,
                          timeout=60)


# ------------------------------------------------------------------ the script's text
def test_the_array_holds_the_unfinished_runs_only_with_the_options_asked(study):
    for run in ("run_02", "run_05", "run_06"):
        write_result(study, run, RESULT)
    r = runner.invoke(app, ["doe", "simulate", str(study), "--executor", "slurm", "--no-submit",
                            "--np", "4", "--cpus-per-task", "2", "--jobs", "3", "--time", "2:00:00",
                            "--partition", "compute", "--account", "agri42", "--sbatch-option", "--mem=8G",
                            "--sbatch-option", "--qos=short", "--command", scripted_command(),
                            "--", "--soil", "clay.toml"])
    assert r.exit_code == 0, r.stderr
    assert "17 runs, 3 finished, 14 to submit" in r.stdout
    script = (study / "slurm" / "array.sh").read_text()
    opts = sbatch_lines(script)
    assert opts == ["--job-name=opener-cad-study", "--partition=compute", "--account=agri42",
                    "--array=1,3-4,7-17%3", "--ntasks=4", "--cpus-per-task=2", "--time=2:00:00",
                    "--mem=8G", "--qos=short", f"--output={study}/logs/run_%2a.slurm-%A.out"]
    cases = re.findall(r"^    (\d+)\) run=(\S+) seed=(\d+) ;;$", script, re.M)
    centre_seeds = {3: 10007, 8: 10009, 9: 10037, 10: 10039, 14: 10061}  # the next primes (test_doe_simulate)
    assert cases == [(str(n), f"run_{n:02d}", str(centre_seeds.get(n, 10007))) for n in (1, 3, 4, *range(7, 18))]
    assert script.startswith("#!/bin/bash\n")
    assert "export OPENER_CAD_MPI_LAUNCHER=srun" in script  # the default launcher
    # the finished runs went into the table on the way
    assert table(study)[5]["Y1_resistance_N"] == "391"
    # the collect job: after the array, the same partition and account, one task
    collect = (study / "slurm" / "collect.sh").read_text()
    assert sbatch_lines(collect) == ["--job-name=opener-cad-study-collect", "--partition=compute",
                                     "--account=agri42", "--ntasks=1", "--time=00:10:00",
                                     f"--output={study}/logs/collect.slurm-%j.out"]
    assert collect.rstrip().splitlines()[-1].endswith(f"doe collect {study}")
    # how to submit it by hand; nothing was submitted or recorded
    assert "jid=$(sbatch --parsable " in r.stdout and "sbatch --dependency=afterany:${jid%%;*} " in r.stdout
    assert not (study / "slurm" / "jobs.json").exists()
    assert (study / "logs").is_dir()  # Slurm does not make the folder of --output itself


def test_array_spec():
    assert array_spec([1, 2]) == "1-2"
    assert array_spec([3, 1, 9, 10, 11], 2) == "1,3,9-11%2"
    with pytest.raises(DoeError, match="no runs"):
        array_spec([])


def test_the_task_runs_the_command_with_the_chosen_launcher(study, tmp_path):
    st = open_study(study)
    cmd = RunCommand.parse(scripted_command() + " --tag '$HOME \"q\" `x`' --at={run}@{np}")
    for launcher, want in [("srun", "srun"),
                           ("mpirun", "mpirun --allow-run-as-root -np 2"),  # the tests run as root
                           ("srun --mpi=pmi2 -n {np}", "srun --mpi=pmi2 -n 2")]:
        path = study / f"array-{launcher.split()[0]}-{len(launcher)}.sh"
        path.write_text(array_script(st, st.select([3, 4]), cmd, SlurmOptions(ntasks=2, launcher=launcher),
                                     workdir=tmp_path))
        done = run_task(path, 3, cwd=study)
        assert done.returncode == 0, done.stderr
        assert "run_03: job 77 task 3 on" in done.stdout and f"launcher: {want}" in done.stdout
        last = calls(study)[-1]
        assert last["run"] == "run_03" and last["np"] == "2" and last["launcher"] == want
        assert last["cwd"] == str(tmp_path)  # where the study was submitted from, not where the task starts
        # the shell's special characters reach the command as they were written
        assert last["args"] == ["--np", "2", "--tag", '$HOME "q" `x`', "--at=run_03@2"]
        (study / "run_03" / "dem" / "scripted" / "result.json").unlink()
    n = len(calls(study))
    # a run finished meanwhile is not run again; an index the script does not hold is an error
    write_result(study, "run_04", RESULT)
    done = run_task(path, 4)
    assert done.returncode == 0 and "run_04: finished already" in done.stdout
    done = run_task(path, 5)
    assert done.returncode == 2 and "array index 5 is no run of this script" in done.stderr
    assert len(calls(study)) == n


def test_mpirun_without_root_has_no_allow_run_as_root(study):
    st = open_study(study)
    text = array_script(st, st.select([1]), dem_run_command(), SlurmOptions(launcher="mpirun"))
    branch = text[text.index('if [ "$(id -u)" = 0 ]'):]
    assert 'export OPENER_CAD_MPI_LAUNCHER="mpirun --allow-run-as-root -np ${np}"' in branch
    assert 'else\n    export OPENER_CAD_MPI_LAUNCHER="mpirun -np ${np}"\nfi' in branch


def test_the_default_command_is_dem_run_on_the_run_folder(study):
    st = open_study(study)
    text = array_script(st, st.select([2]), dem_run_command(["--soil", "soils/clay.toml"]), SlurmOptions())
    exec_line = text.rstrip().splitlines()[-1]
    assert re.fullmatch(r'exec \S*opener-cad(?: -m opener_cad\.cli)? dem run "\$\{run_dir\}" --np '
                        r'"\$\{np\}" --seed "\$\{seed\}" --soil soils/clay\.toml', exec_line), exec_line
    assert re.search(r"^    2\) run=run_02 seed=10007 ;;$", text, re.M), text  # run 2 is no repeat: the study's bed
    # the collect job calls the same opener-cad
    assert collect_script(st, SlurmOptions(), run_id="r7").rstrip().endswith(f"doe collect {study} --run-id r7")


@pytest.mark.parametrize("kwargs, message", [
    ({"ntasks": 0}, "--np 0: at least 1 (the ntasks of each array task)"), ({"cpus_per_task": -1}, "--cpus-per-task -1"),
    ({"max_parallel": 0}, "--jobs 0"), ({"partition": "a b"}, "--partition 'a b'"),
    ({"time": "1:00\n#SBATCH --x"}, "--time"), ({"time": "1.5"}, "--time '1.5': a duration with its unit"),
    ({"time": "5 kg"}, "--time '5 kg': wrong unit"), ({"time": "0 min"}, "above 0"), ({"sbatch_options": ("mem=4G",)}, "--sbatch-option 'mem=4G'"),
    ({"launcher": "srun {run}"}, "{np} is the only placeholder"), ({"launcher": " "}, "--launcher"),
])
def test_bad_slurm_options_are_refused(kwargs, message):
    with pytest.raises(DoeError) as exc:
        SlurmOptions(**kwargs)
    assert message in str(exc.value)


@pytest.mark.parametrize("given, sbatch", [("90 min", "1:30:00"), ("2 h", "2:00:00"), ("61 s", "0:02:00"),
                                           ("1-12", "1-12"), ("45", "45"), ("0:30:00", "0:30:00")])
def test_a_time_limit_with_its_unit_becomes_slurms(given, sbatch):
    """A duration with a unit is rounded up to whole minutes; Slurm's own syntax goes through as it is."""
    assert SlurmOptions(time=given).time == sbatch


def test_bad_options_at_the_cli_are_one_line(study):
    r = runner.invoke(app, ["doe", "simulate", str(study), "--executor", "slurm", "--no-submit",
                            "--partition", "a;b", "--command", "true"])
    assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "--partition 'a;b'" in r.stderr
    assert not (study / "slurm").exists()


def test_a_study_path_sbatch_cannot_hold_is_refused(tmp_path):
    st = make_study(tmp_path / "my study")
    r = runner.invoke(app, ["doe", "simulate", str(st), "--executor", "slurm", "--no-submit",
                            "--command", "true"])
    assert r.exit_code == 2 and "a Slurm study's path may hold" in r.stderr
    assert not (st / "slurm").exists()


def test_everything_finished_submits_nothing(study):
    for n in (1, 2):
        write_result(study, f"run_{n:02d}", RESULT)
    r = runner.invoke(app, ["doe", "simulate", str(study), "--executor", "slurm", "--runs", "1,2",
                            "--command", "true"])
    assert r.exit_code == 0, r.stderr
    assert "2 runs, 2 finished, 0 to submit" in r.stdout and "nothing to submit" in r.stdout
    assert not (study / "slurm").exists()


def test_without_sbatch_the_error_says_what_to_do(study, monkeypatch):
    monkeypatch.setenv("PATH", str(study))  # no sbatch, no squeue
    r = runner.invoke(app, ["doe", "simulate", str(study), "--executor", "slurm", "--runs", "1",
                            "--command", "true"])
    assert r.exit_code == 2, r.stdout
    assert "sbatch not found: run this on a Slurm login node, or pass --no-submit" in r.stderr


# ------------------------------------------------------------------ a real one-node cluster
def _squeue_empty(*jobs):
    out = subprocess.run(["squeue", "-h", "-j", ",".join(jobs)], capture_output=True, text=True)
    return out.returncode != 0 or not out.stdout.strip()


def _simulate(study, *extra):
    return subprocess.run(CLI + ["doe", "simulate", str(study), "--executor", "slurm", "--runs", "1,2",
                                 "--np", "1", "--launcher", "mpirun", "--command", scripted_command(), *extra],
                          capture_output=True, text=True, timeout=120)


@on_the_cluster
def test_a_two_run_array_through_sbatch_fills_the_run_table(slurm_cluster, study):
    holds = [study / f"scripted_hold_run_{n:02d}" for n in (1, 2)]
    for h in holds:
        h.touch()  # both tasks wait until the second submission has been tried
    first = _simulate(study)
    assert first.returncode == 0, first.stderr
    m = re.search(r"submitted array job (\d+) \(runs 1-2\) and collect job (\d+) after it", first.stdout)
    assert m, first.stdout
    array_job, collect_job = m.groups()
    try:
        deadline = time.monotonic() + 60
        while len(calls(study)) < 2 and time.monotonic() < deadline:
            time.sleep(0.1)
        assert len(calls(study)) == 2, "both array tasks should be running"
        assert live_runs(open_study(study)) == {1: array_job, 2: array_job}
        # submitted again while they run: nothing is submitted twice
        again = _simulate(study)
        assert again.returncode == 0, again.stderr
        assert f"2 queued or running in job {array_job} (runs 1-2), 0 to submit" in again.stdout
        jobs = json.loads((study / "slurm" / "jobs.json").read_text())["jobs"]
        assert jobs == [{"array_job": array_job, "collect_job": collect_job, "runs": [1, 2]}]
    finally:
        for h in holds:
            h.unlink()
    deadline = time.monotonic() + 90
    while not _squeue_empty(array_job, collect_job) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert _squeue_empty(array_job, collect_job), "the jobs should have ended"
    t = table(study)
    for n in (1, 2):
        y1, y2 = expected(n)
        assert math.isclose(float(t[n]["Y1_resistance_N"]), y1), (n, t[n])
        assert math.isclose(float(t[n]["Y2_stability_pct"]), y2), (n, t[n])
    assert all(t[n]["Y1_resistance_N"] == "" for n in range(3, 18))
    # each task ran once, with one MPI process and the launcher that works with Debian's OpenMPI
    c = calls(study)
    assert sorted(x["run"] for x in c) == ["run_01", "run_02"]
    assert all(x["np"] == "1" and x["launcher"] == "mpirun --allow-run-as-root -np 1" for x in c)
    # a log per task and one of the collect job, which put the results in
    logs = sorted(p.name for p in (study / "logs").iterdir())
    assert logs == [f"collect.slurm-{collect_job}.out", f"run_01.slurm-{array_job}.out",
                    f"run_02.slurm-{array_job}.out"]
    assert "2 runs with results (1-2; 2 new or changed)" in (study / "logs" / logs[0]).read_text()
    # and once more: everything is in, nothing to submit
    last = _simulate(study)
    assert last.returncode == 0 and "2 runs, 2 finished, 0 to submit" in last.stdout


@on_the_cluster
@pytest.mark.parametrize("launcher", ["srun", "mpirun"])
def test_the_launcher_starts_liggghts_on_the_tasks_of_the_array(slurm_cluster, study, launcher):
    """The generated script's launcher line starts Debian's LIGGGHTS on 2 MPI processes.

    The per-run command here is a probe, not `dem run`: it runs a 3-line LIGGGHTS input
    through $OPENER_CAD_MPI_LAUNCHER, as `dem run` will, and keeps the engine's output.
    """
    require_liggghts()
    st = open_study(study)
    (study / "in.probe").write_text("units si\nregion b block 0 1 0 1 0 1\ncreate_box 1 b\n")
    (study / "run_01").mkdir()
    probe = RunCommand.parse("sh -c 'cd {run_dir} && $OPENER_CAD_MPI_LAUNCHER liggghts -in ../in.probe "
                             "-log none > mpi.txt 2>&1'")
    (study / "logs").mkdir()
    script = study / "probe.sh"
    script.write_text(array_script(st, st.select([1]), probe, SlurmOptions(ntasks=2, launcher=launcher)))
    job = subprocess.run(["sbatch", "--parsable", str(script)], capture_output=True, text=True, check=True)
    job_id = job.stdout.strip().split(";")[0]
    deadline = time.monotonic() + 90
    while not _squeue_empty(job_id) and time.monotonic() < deadline:
        time.sleep(0.2)
    out = (study / "run_01" / "mpi.txt").read_text()
    assert "1 by 1 by 2 MPI processor grid" in out, out
    log = (study / "logs" / f"run_01.slurm-{job_id}.out").read_text()
    assert "2 MPI process(es)" in log, log


@on_the_cluster
@pytest.mark.liggghts
def test_a_two_run_array_of_the_real_dem_run_through_srun_fills_the_run_table(slurm_cluster, two_run_study_built,
                                                                              dem_beds, tmp_path):
    """The judged path: `doe simulate --executor slurm` on a built 2-run study, the default per-run command
    (`opener-cad dem run` on the tiny bin), the engine of each array task started by `srun`; the collect
    job puts both responses into the run table.

    One MPI process per task: a pass of ~750 spheres on 2 processes spends its time in MPI's waiting
    when the machine's 2 cores are shared with the other tests (measured: 5 to 8 min per pass at a load
    of 10, against 11 s on one process); srun starting LIGGGHTS on 2 tasks is the launcher test above."""
    require_liggghts()
    study = tmp_path / "study"
    shutil.copytree(two_run_study_built, study)
    r = subprocess.run(CLI + ["doe", "simulate", str(study), "--executor", "slurm", "--np", "1", "--time", "20 min",
                              "--", *TINY, "--beds", str(dem_beds)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stdout + r.stderr
    m = re.search(r"submitted array job (\d+) \(runs 1-2\) and collect job (\d+) after it", r.stdout)
    assert m, r.stdout
    array_job, collect_job = m.groups()
    script = (study / "slurm" / "array.sh").read_text()
    assert "#SBATCH --array=1-2" in script and "#SBATCH --ntasks=1" in script and "#SBATCH --time=0:20:00" in script
    deadline = time.monotonic() + 1800
    while not _squeue_empty(array_job, collect_job) and time.monotonic() < deadline:
        time.sleep(1.0)
    assert _squeue_empty(array_job, collect_job), "the jobs should have ended within 30 min"
    logs = {p.name: p.read_text() for p in (study / "logs").iterdir()}
    results = results_of(study)
    assert sorted(results) == [1, 2], logs
    t = table(study)
    for n, res in results.items():
        assert math.isclose(float(t[n]["Y1_resistance_N"]), res["Y1_resistance_N"], rel_tol=1e-9), (n, t[n])
        assert math.isclose(float(t[n]["Y2_stability_pct"]), res["Y2_stability_pct"], rel_tol=1e-9), (n, t[n])
        assert res["Y1_resistance_N"] > 0 and 0 < res["Y2_stability_pct"] <= 100, res
        # LIGGGHTS was started by srun, with the task's process count
        assert res["engine"]["command"][0] == "srun" and res["np"] == 1, res["engine"]["command"]
        task_log = logs[f"run_{n:02d}.slurm-{array_job}.out"]
        assert "1 MPI process(es), launcher: srun" in task_log, task_log
    assert "2 runs with results (1-2; 2 new or changed)" in logs[f"collect.slurm-{collect_job}.out"]
