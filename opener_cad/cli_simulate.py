"""``opener-cad doe simulate`` and ``doe collect``: every run of a study simulated, here or on Slurm.

Thin wiring: the work is in :mod:`opener_cad.doe.simulate` (local executor),
:mod:`opener_cad.doe.slurm` (job array) and :mod:`opener_cad.doe.collect` (results into the
run table). Only this module prints.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Annotated, List, Optional

import typer

from .cli_common import fail, run_guarded

StudyArg = Annotated[Path, typer.Argument(help="study folder written by 'opener-cad doe bbd'",
                                          show_default=False)]
RunIdOption = Annotated[Optional[str], typer.Option(
    "--run-id", help="the run-id under run_NN/dem/ whose result.json counts [default: the one there is]")]
RunsOption = Annotated[Optional[str], typer.Option(
    "--runs", help="only these runs, e.g. 1,2,5-7 [default: every run]", show_default=False)]


def _cores() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def register(doe_app: typer.Typer) -> None:
    doe_app.command("simulate", context_settings={"allow_extra_args": True})(simulate_command)
    doe_app.command("collect")(collect_command)


def simulate_command(
    ctx: typer.Context,
    study: StudyArg,
    executor: Annotated[str, typer.Option("--executor", help="local (this machine) or slurm (a job array)")] = "local",
    jobs: Annotated[Optional[int], typer.Option(
        "--jobs", "-j", help="at most N runs at once [default: local 1; slurm: no limit (%N of --array)]",
        show_default=False)] = None,
    np: Annotated[Optional[int], typer.Option(
        "--np", help="MPI processes per run (slurm: --ntasks of each task) [default: local: the cores / "
        "--jobs; slurm: 1]", show_default=False)] = None,
    soil: Annotated[Optional[str], typer.Option("--soil", help="soil file passed to 'dem run'",
                                                show_default=False)] = None,
    runs: RunsOption = None,
    run_id: RunIdOption = None,
    command: Annotated[Optional[str], typer.Option(
        "--command", help="per-run command instead of 'opener-cad dem run {run_dir} --np {np}'; "
        "placeholders {run_dir} {run} {study} {np} {run_id}", show_default=False)] = None,
    cpus_per_task: Annotated[int, typer.Option("--cpus-per-task", help="slurm: CPUs per MPI process",
                                               rich_help_panel="Slurm")] = 1,
    time: Annotated[Optional[str], typer.Option("--time", help="slurm: time limit of each run (e.g. 2:00:00)",
                                                rich_help_panel="Slurm", show_default=False)] = None,
    partition: Annotated[Optional[str], typer.Option("--partition", help="slurm: partition",
                                                     rich_help_panel="Slurm", show_default=False)] = None,
    account: Annotated[Optional[str], typer.Option("--account", help="slurm: account to charge",
                                                   rich_help_panel="Slurm", show_default=False)] = None,
    job_name: Annotated[Optional[str], typer.Option("--job-name", help="slurm: job name "
                                                    "[default: opener-cad-<study>]", rich_help_panel="Slurm",
                                                    show_default=False)] = None,
    launcher: Annotated[str, typer.Option(
        "--launcher", help="slurm: how each task starts MPI: srun, mpirun (-np $SLURM_NTASKS, "
        "--allow-run-as-root as root) or a command line such as 'srun --mpi=pmix'", rich_help_panel="Slurm")] = "srun",
    sbatch_option: Annotated[Optional[List[str]], typer.Option(
        "--sbatch-option", help="slurm: one more #SBATCH option, e.g. --mem=4G (repeat)",
        rich_help_panel="Slurm", show_default=False)] = None,
    no_submit: Annotated[bool, typer.Option("--no-submit", help="slurm: write the scripts, submit nothing",
                                            rich_help_panel="Slurm")] = False,
) -> None:
    """Simulate every unfinished run of a study and fill Y1 and Y2 into its run table (resumable).

    A run is finished when run_NN/dem/<run-id>/result.json exists; finished runs are
    skipped, and the table gets each result as its run ends. DEM options after '--'
    go to every 'dem run' (e.g. -- --steps 20000 --seed 3).
    """
    if executor not in ("local", "slurm"):
        fail(f"--executor = {executor}: allowed are local, slurm")
    if executor == "local":
        given = [name for name, v in (("--cpus-per-task", cpus_per_task != 1), ("--time", time),
                                      ("--partition", partition), ("--account", account),
                                      ("--job-name", job_name), ("--launcher", launcher != "srun"),
                                      ("--sbatch-option", sbatch_option), ("--no-submit", no_submit)) if v]
        if given:
            fail(f"{given[0]} is an option of --executor slurm")
    extra = list(ctx.args) + (["--soil", soil] if soil is not None else [])

    def prepare():
        from .doe.collect import open_study, parse_runs
        from .doe.simulate import RunCommand, dem_run_command, literal, pending, unbuilt

        st = open_study(study)
        selected = st.select(parse_runs(runs) if runs is not None else None)
        if command is not None:
            base = RunCommand.parse(command)
            cmd = RunCommand(base.words + literal(extra))
        else:
            cmd = dem_run_command(extra)
        todo = pending(st, selected, run_id)
        if cmd.requires_build:
            missing = unbuilt(todo)
            if missing:
                from .doe.collect import format_runs
                from .doe.errors import DoeError

                raise DoeError(f"{study}: run(s) {format_runs([r.number for r in missing])} have no build "
                               "(report.json): build them first with 'opener-cad doe bbd --out "
                               f"{study}' and the options that made the study (it resumes and builds "
                               "only what is missing)")
        return st, selected, cmd, todo

    st, selected, cmd, todo = run_guarded(prepare)
    if executor == "local":
        _simulate_local(st, selected, cmd, todo, jobs, np, run_id)
    else:
        _simulate_slurm(st, selected, cmd, todo, jobs, np, run_id, cpus_per_task, time, partition, account,
                        job_name, launcher, tuple(sbatch_option or ()), no_submit)


def _simulate_local(st, selected, cmd, todo, jobs, np, run_id) -> None:
    from .doe.simulate import CommandRunner, simulate

    jobs = 1 if jobs is None else jobs
    if jobs < 1:
        fail(f"--jobs {jobs}: at least 1 run at a time")
    np = max(1, _cores() // jobs) if np is None else np
    runner = run_guarded(CommandRunner, st, cmd, np=np, run_id=run_id)
    typer.echo(f"{st.path}: {_plural(len(selected), 'run')}, {len(selected) - len(todo)} finished before, "
               f"{len(todo)} to simulate, {jobs} at a time, {np} MPI process(es) each")

    failed = []

    def progress(done, total, o):
        if o.status == "failed":
            failed.append(o)
            typer.echo(f"[{done}/{total}] {o.run.folder}: failed", err=True)
            return
        y = o.result.values
        how = "finished before" if o.status == "skipped" else f"done in {o.seconds:.1f} s"
        typer.echo(f"[{done}/{total}] {o.run.folder}: {how}: Y1 = {y['Y1_resistance_N']:.6g} N, "
                   f"Y2 = {y['Y2_stability_pct']:.6g} %")

    try:
        outcomes = run_guarded(simulate, st, runner, [r.number for r in selected], jobs, run_id, progress)
    except KeyboardInterrupt:
        typer.echo(f"opener-cad: interrupted: the finished runs are in {st.table}; run the same command "
                   "again to resume", err=True)
        raise typer.Exit(130)
    done = sum(o.status == "done" for o in outcomes)
    skipped = sum(o.status == "skipped" for o in outcomes)
    typer.echo(f"{done} simulated, {skipped} finished before, {len(failed)} failed; results in {st.table}")
    for o in failed:
        typer.echo(f"opener-cad: error: {o.run.folder}: {o.error}", err=True)
    if failed:
        raise typer.Exit(1)


def _simulate_slurm(st, selected, cmd, todo, jobs, np, run_id, cpus_per_task, time, partition, account,
                    job_name, launcher, sbatch_options, no_submit) -> None:
    from .doe import slurm
    from .doe.collect import collect, format_runs

    options = run_guarded(slurm.SlurmOptions, ntasks=1 if np is None else np, cpus_per_task=cpus_per_task,
                          max_parallel=jobs, time=time, partition=partition, account=account,
                          job_name=job_name, launcher=launcher, sbatch_options=sbatch_options)
    live = {} if no_submit else slurm.live_runs(st)
    submit = [r for r in todo if r.number not in live]
    finished = len(selected) - len(todo)
    run_guarded(collect, st, run_id, [r.number for r in selected])  # the finished runs into the table
    queued = sorted(r.number for r in todo if r.number in live)
    line = f"{st.path}: {_plural(len(selected), 'run')}, {finished} finished"
    if queued:
        jobs_of = ", ".join(sorted({live[n] for n in queued}))
        line += f", {len(queued)} queued or running in job {jobs_of} (runs {format_runs(queued)})"
    typer.echo(line + f", {len(submit)} to submit")
    if not submit:
        typer.echo(f"nothing to submit; results in {st.table}")
        return
    scripts = run_guarded(slurm.write_scripts, st, submit, cmd, options, run_id)
    typer.echo(f"wrote {scripts.array} (array {slurm.array_spec([r.number for r in submit], jobs)}, "
               f"{options.ntasks} task(s) each, launcher {launcher}) and {scripts.collect}")
    if no_submit:
        typer.echo("submit with:")
        for c in slurm.submit_commands(scripts):
            typer.echo(f"  {c}")
        return
    sub = run_guarded(slurm.submit, st, scripts, submit)
    typer.echo(f"submitted array job {sub.array_job} (runs {format_runs(list(sub.runs))}) and collect job "
               f"{sub.collect_job} after it: the results land in {st.table}")
    typer.echo(f"follow with: squeue -j {sub.array_job},{sub.collect_job}   logs: {st.path}/logs/")


def collect_command(study: StudyArg, run_id: RunIdOption = None, runs: RunsOption = None) -> None:
    """Fill Y1 and Y2 into the run table from every finished run's result.json (what the Slurm collect job runs)."""

    def run():
        from .doe.collect import collect, open_study, parse_runs

        st = open_study(study)
        return st, collect(st, run_id, parse_runs(runs) if runs is not None else None)

    from .doe.collect import format_runs

    st, got = run_guarded(run)
    line = f"{st.table}: {_plural(len(got.filled), 'run')} with results"
    if got.filled:
        line += f" ({format_runs(got.filled)}; {len(got.changed)} new or changed)"
    if got.missing:
        line += f", {len(got.missing)} without a result yet ({format_runs(got.missing)})"
    typer.echo(line)
