"""``opener-cad doe``: the paper's Box-Behnken study (design, batch build, simulation, fit, optimum, plots,
report).

``doe simulate`` and ``doe collect`` are thin wiring: the work is in :mod:`opener_cad.doe.simulate`
(the local executor), :mod:`opener_cad.doe.slurm` (the job array) and :mod:`opener_cad.doe.collect`
(results into the run table).

numpy, scipy and matplotlib are imported inside the commands.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Annotated, List, Optional

import typer

from ..dem.seeds import DEFAULT_SEED
from .common import (CommandGroup, ForceOption, FormatOption, SoilOption, check_format, fail, positive_length,
                     run_guarded)
from .review import review_summary

group = CommandGroup("doe", "The Box-Behnken study: build every run, simulate them (here or on Slurm), fit the "
                     "quadratic models, find the optimum, plot.")

LevelsOption = Annotated[Optional[Path], typer.Option(
    "--levels", help="TOML levels file (factors and levels with units) [default: the paper's Table 2]",
    show_default=False)]
ResultsArg = Annotated[Path, typer.Argument(help="results CSV: the run table with the response columns "
                                            "filled in (e.g. the paper's Table 3, see 'doe example')")]
GoalOption = Annotated[List[str], typer.Option("--goal", help="RESPONSE=min or RESPONSE=max (repeat per response)")]


def _load(results: Path, levels: Optional[Path], responses: Optional[List[str]] = None):
    """Read the results (with the levels file's coding if given) and fit every response."""
    from ..doe.levels import load_levels
    from ..doe.results import match_response, read_results
    from ..doe.rsm import fit_results

    factors = load_levels(levels).factors if levels is not None else None
    res = read_results(results, factors)
    names = None
    if responses:
        names = []
        for r in responses:
            match = match_response(r, list(res.responses))
            if match is None:
                from ..doe.errors import DoeError

                raise DoeError(f"{results}: missing column: {r!r} is not a response column "
                               f"(they are {', '.join(res.responses)})")
            names.append(match)
    return res, fit_results(res, names)


def _goal_names(goals: List[str]) -> List[str]:
    """The responses the goals name (only those are fitted: other columns may still be empty)."""
    from ..doe.errors import DoeError

    names = []
    for g in goals:
        if "=" not in g:
            raise DoeError(f"--goal {g!r}: expected RESPONSE=min or RESPONSE=max")
        name = g.split("=", 1)[0].strip()
        if name not in names:
            names.append(name)
    return names


def _write_or_echo(text: str, out: Optional[Path], force: bool) -> None:
    if out is None:
        typer.echo(text, nl=False)
        return
    from ..exporters.atomic import write_output_file

    write_output_file(out, text, force)
    typer.echo(f"wrote {out}")


@group.command("bbd")
def bbd_command(
    out: Annotated[Path, typer.Option("--out", help="study folder: run_table.csv, doe.json, run_NN/")],
    levels: LevelsOption = None,
    center_points: Annotated[int, typer.Option("--center-points", help="replicated centre points")] = 5,
    randomize: Annotated[bool, typer.Option("--randomize", help="random run order (default: Table 3's "
                                            "order for the paper's design, else standard order)")] = False,
    seed: Annotated[Optional[int], typer.Option("--seed", help="seed of the random order")] = None,
    response: Annotated[Optional[List[str]], typer.Option(
        "--response", help="response column to leave empty for the results (repeat) "
        "[default Y1_resistance_N, Y2_stability_pct]")] = None,
    jobs: Annotated[Optional[int], typer.Option("--jobs", "-j", help="worker processes [default: all cores]")] = None,
    table_only: Annotated[bool, typer.Option("--table-only", help="write the run table, build nothing")] = False,
    tolerance: Annotated[Optional[str], typer.Option(
        "--tolerance", metavar="LENGTH", show_default=False,
        help="mesh deflection of every run's build, a length [default 0.05 mm]; the DEM runs faster on "
             "coarser meshes (docs/open-study.md builds with '0.5 mm')")] = None,
    force: Annotated[bool, typer.Option("--force", help="start afresh in a folder holding another study "
                                        "(clears the run table) and rebuild every run")] = False,
) -> None:
    """Write the Box-Behnken run table and build every run (resumable: complete runs are skipped).

    Running it again on the same --out resumes the study: the run table (with any
    responses filled in) is kept and only runs without a complete folder are built.
    """
    if seed is not None and not randomize:
        fail("--seed needs --randomize")
    if not table_only and jobs != 1:
        from ..doe.batch import start_workers_early

        start_workers_early()  # the workers' libraries load while the run table is written

    def prepare():
        import secrets

        from ..doe import study
        from ..doe.bbd import make_runs
        from ..doe.levels import TABLE2, load_levels

        lv = load_levels(levels) if levels is not None else TABLE2
        s = seed
        if randomize and s is None:
            s = study.saved_seed(out)
            if s is None:
                s = secrets.randbelow(2**31)
        deflection = positive_length(tolerance, "tolerance")
        if deflection is not None:
            from ..tolerances import Tolerances

            Tolerances(mesh_deflection=deflection)  # refused here, before anything is written
        runs = make_runs(lv, center_points, randomize, s)
        plan = study.plan(lv, runs, center_points, randomize, s, deflection)
        state = study.prepare(out, lv, runs, tuple(response or study.DEFAULT_RESPONSES), plan, force)
        return lv, runs, state, s, deflection

    lv, runs, state, used_seed, deflection = run_guarded(prepare)
    verb = {"created": "wrote", "resumed": "resuming", "replaced": "replaced"}[state]
    typer.echo(f"{verb} {out}/run_table.csv: {len(runs)} runs of a {len(lv.factors)}-factor Box-Behnken "
               f"design ({center_points} centre points"
               + (f", random order, seed {used_seed}" if randomize else "") + ")")
    for f in lv.factors:
        typer.echo(f"  {f.describe()}")
    if table_only:
        return

    import gc

    from ..doe.batch import build_runs, builder_for, default_workers

    gc.enable()  # main() turned it off for a one-build command; this one may build many here (--jobs 1)
    designs = run_guarded(lambda: [(r.name, lv.design(dict(zip(lv.keys, r.actual)), r.name)) for r in runs])
    workers = jobs if jobs is not None else default_workers()
    failed = []
    with typer.progressbar(length=len(designs), label=f"building on {workers} worker(s)",
                           show_pos=True) as bar:
        def progress(done, total, outcome):
            bar.update(1)
            if outcome.status == "failed":
                failed.append(outcome)

        outcomes = run_guarded(build_runs, designs, out, builder=builder_for(deflection), workers=workers,
                               force=force, progress=progress)
    _tally(outcomes, failed, ("built", "built"), "already complete", lambda o: o.name)
    typer.echo(f"fill in the response columns of {out}/run_table.csv from the simulations, then: "
               f"opener-cad doe fit {out}/run_table.csv")


@group.command("fit")
def fit_command(
    results: ResultsArg,
    fmt: FormatOption = "text",
    levels: LevelsOption = None,
    response: Annotated[Optional[List[str]], typer.Option("--response", help="fit only this response (repeat)")] = None,
    out: Annotated[Optional[Path], typer.Option("--out", help="write to this file instead of printing")] = None,
    force: Annotated[bool, typer.Option("--force", help="overwrite --out")] = False,
) -> None:
    """Fit the full quadratic model to every response: ANOVA, fit statistics, coefficients, equations."""
    check_format(fmt)

    def run():
        from ..doe.render import render_fits

        _, fits = _load(results, levels, response)
        _write_or_echo(render_fits(fits, fmt), out, force)

    run_guarded(run)


@group.command("optimize")
def optimize_command(
    results: ResultsArg,
    goal: GoalOption,
    fmt: FormatOption = "text",
    levels: LevelsOption = None,
    starts: Annotated[int, typer.Option("--starts", help="random starting points")] = 100,
    seed: Annotated[int, typer.Option("--seed", help="seed of the starting points")] = 0,
    solutions: Annotated[int, typer.Option("--solutions", help="how many solutions to list")] = 10,
    build: Annotated[Optional[Path], typer.Option("--build", help="build the chosen optimum into this folder")] = None,
    force: Annotated[bool, typer.Option("--force", help="replace the --build folder")] = False,
) -> None:
    """Desirability optimisation (Derringer-Suich ramps over the observed ranges, Design-Expert defaults).

    Where D = 1 over a region the region's bounds are reported, and the point
    deepest inside it is the one chosen (and built with --build).
    """
    check_format(fmt)
    if solutions < 1:
        fail(f"--solutions {solutions}: at least 1")

    def run():
        from ..doe.desirability import optimize, parse_goal
        from ..doe.render import render_optimum

        res, fits = _load(results, levels, _goal_names(goal))
        goals = [parse_goal(g, fits) for g in goal]
        opt = optimize(fits, goals, starts=starts, seed=seed, keep=solutions, design_points=res.coded)
        return opt, render_optimum(opt, fmt)

    opt, text = run_guarded(run)
    typer.echo(text, nl=False)
    if build is None:
        return

    def do_build():
        from ..pipeline import build_to_folder
        from ..doe.levels import TABLE2, load_levels

        base = (load_levels(levels) if levels is not None else TABLE2).base
        best = opt.best
        values = {f.key: v for f, v in zip(opt.factors, best.actual)}
        design = base.replace(name="optimum", **values)
        return build_to_folder(design, build, force=force)

    run_guarded(do_build)
    pt = ", ".join(f"{f.label} = {v:.4g} {f.unit}" for f, v in zip(opt.factors, opt.best.actual))
    typer.echo(f"built the optimum ({pt}) into {build}/")


@group.command("plot")
def plot_command(
    results: ResultsArg,
    out: Annotated[Path, typer.Option("--out", help="folder for the PNG files")],
    at: Annotated[str, typer.Option("--at", help="hold the other factors at 'center' or 'optimum' "
                                    "(needs --goal)")] = "center",
    goal: Annotated[Optional[List[str]], typer.Option("--goal", help="RESPONSE=min|max, for --at optimum")] = None,
    levels: LevelsOption = None,
    response: Annotated[Optional[List[str]], typer.Option("--response", help="plot only this response (repeat)")] = None,
    force: Annotated[bool, typer.Option("--force", help="replace an existing --out folder")] = False,
) -> None:
    """Response-surface and contour plots (PNG) for each response and pair of factors, like Figs. 7 and 8."""
    if at not in ("center", "optimum"):
        fail(f"--at = {at}: allowed are center, optimum")
    if at == "optimum" and not goal:
        fail("--at optimum needs the goals: --goal Y1=min --goal Y2=max")

    def run():
        import numpy as np

        from ..exporters.atomic import staged_folder
        from ..exporters.png import write_png
        from ..doe.plots import all_figures

        res, fits = _load(results, levels, response)
        k = len(res.factors)
        hold, mark = np.zeros(k), None
        if at == "optimum":
            from ..doe.desirability import optimize, parse_goal

            _, goal_fits = _load(results, levels, _goal_names(goal))
            goals = [parse_goal(g, goal_fits) for g in goal]
            opt = optimize(goal_fits, goals, design_points=res.coded)
            hold = mark = np.array(opt.best.coded)
        names = []
        with staged_folder(out, force=force) as stage:
            for name, fig in all_figures(fits, hold, mark, res.coded):
                write_png(stage / name, fig)
                names.append(name)
        return names

    names = run_guarded(run)
    typer.echo(f"wrote {len(names)} PNG files into {out}/")


@group.command("report")
def report_command(
    study: Annotated[Path, typer.Argument(help="study folder written by 'opener-cad doe bbd'", show_default=False)],
    goal: Annotated[Optional[List[str]], typer.Option(
        "--goal", help="RESPONSE=min|max for the optimum (repeat) [default: the paper's, Y1_resistance_N=min "
                       "and Y2_stability_pct=max, when both columns are filled in]")] = None,
    force: ForceOption = False,
) -> None:
    """Write STUDY/review/index.html: a thumbnail per run with its levels and responses, ANOVA, surfaces, optimum.

    Runs not built yet are pictured from their parts, built in memory; the fits use the
    response columns of run_table.csv that are filled in.
    """

    def run():
        from ..doe.report import write_study_report

        return write_study_report(study, goals=goal, force=force)

    review_dir, files = run_guarded(run)
    typer.echo(review_summary(review_dir, files))


@group.command("example")
def example_command(
    out: Annotated[Optional[Path], typer.Option("--out", help="copy it to this file instead of printing")] = None,
    force: Annotated[bool, typer.Option("--force", help="overwrite --out")] = False,
) -> None:
    """Print the paper's Table 3 (17 runs with both responses), the example results file."""

    def run():
        from ..doe.results import table3_path

        _write_or_echo(table3_path().read_text(encoding="utf-8"), out, force)

    run_guarded(run)


# ----------------------------------------------------------------------------
# simulating the runs: doe simulate, doe collect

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


def _tally(outcomes, failed, done: tuple[str, str], skipped: str, name_of, tail: str = "") -> None:
    """The line that counts a batch's outcomes ("4 built, 2 already complete, 1 failed"), then one error line
    per failed run (named by ``name_of``); exit 1 if any failed. ``done``: (status, word) of a run done now;
    ``skipped``: the word of a run done before."""
    n_done = sum(o.status == done[0] for o in outcomes)
    n_skipped = sum(o.status == "skipped" for o in outcomes)
    typer.echo(f"{n_done} {done[1]}, {n_skipped} {skipped}, {len(failed)} failed{tail}")
    for o in failed:
        typer.echo(f"opener-cad: error: {name_of(o)}: {o.error}", err=True)
    if failed:
        raise typer.Exit(1)


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


@group.command("simulate", passes_arguments=True)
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
    soil: SoilOption = None,
    runs: RunsOption = None,
    run_id: RunIdOption = None,
    seed: Annotated[int, typer.Option(
        "--seed", help="seed of the study's bed, a prime above 10000: every design runs on it; each repeat "
        "of a point (the 2nd, 3rd... centre run) gets a bed of its own, seeded by the next primes")] = DEFAULT_SEED,
    command: Annotated[Optional[str], typer.Option(
        "--command", help="per-run command instead of 'opener-cad dem run {run_dir} --np {np} --seed {seed}'; "
        "placeholders {run_dir} {run} {study} {np} {run_id} {seed}", show_default=False)] = None,
    cpus_per_task: Annotated[int, typer.Option("--cpus-per-task", help="slurm: CPUs per MPI process",
                                               rich_help_panel="Slurm")] = 1,
    time: Annotated[Optional[str], typer.Option(
        "--time", help="slurm: time limit of each run, a duration ('90 min', '2 h') or Slurm's H:MM:SS",
        metavar="DURATION", rich_help_panel="Slurm", show_default=False)] = None,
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
    go to every 'dem run' (e.g. -- --steps 20000 --bin tiny).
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
        from ..doe.collect import open_study, parse_runs
        from ..dem.seeds import check_seed
        from ..doe.simulate import RunCommand, bed_seeds, dem_run_command, literal, pending, unbuilt

        check_seed(seed)
        st = open_study(study)
        selected = st.select(parse_runs(runs) if runs is not None else None)
        if command is not None:
            base = RunCommand.parse(command)
            cmd = RunCommand(base.words + literal(extra))
        else:
            cmd = dem_run_command(extra, run_id)
        todo = pending(st, selected, run_id)
        if cmd.requires_build:
            missing = unbuilt(todo)
            if missing:
                from ..doe.collect import format_runs
                from ..doe.errors import DoeError

                raise DoeError(f"{study}: run(s) {format_runs([r.number for r in missing])} have no build "
                               "(report.json): build them first with 'opener-cad doe bbd --out "
                               f"{study}' and the options that made the study (it resumes and builds "
                               "only what is missing)")
        return st, selected, cmd, todo, bed_seeds(st, seed)

    st, selected, cmd, todo, seeds = run_guarded(prepare)
    if executor == "local":
        _simulate_local(st, selected, cmd, todo, jobs, np, run_id, seeds)
    else:
        _simulate_slurm(st, selected, cmd, todo, jobs, np, run_id, cpus_per_task, time, partition, account,
                        job_name, launcher, tuple(sbatch_option or ()), no_submit, seeds)


def _simulate_local(st, selected, cmd, todo, jobs, np, run_id, seeds) -> None:
    from ..doe.simulate import CommandRunner, simulate

    jobs = 1 if jobs is None else jobs
    if jobs < 1:
        fail(f"--jobs {jobs}: at least 1 run at a time")
    np = max(1, _cores() // jobs) if np is None else np
    runner = run_guarded(CommandRunner, st, cmd, np=np, run_id=run_id, seeds=seeds)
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
    _tally(outcomes, failed, ("done", "simulated"), "finished before", lambda o: o.run.folder,
           f"; results in {st.table}")


def _simulate_slurm(st, selected, cmd, todo, jobs, np, run_id, cpus_per_task, time, partition, account,
                    job_name, launcher, sbatch_options, no_submit, seeds) -> None:
    from ..doe import slurm
    from ..doe.collect import collect, format_runs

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
    scripts = run_guarded(slurm.write_scripts, st, submit, cmd, options, run_id, seeds=seeds)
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


@group.command("collect")
def collect_command(study: StudyArg, run_id: RunIdOption = None, runs: RunsOption = None) -> None:
    """Fill Y1 and Y2 into the run table from every finished run's result.json (what the Slurm collect job runs)."""

    def run():
        from ..doe.collect import collect, open_study, parse_runs

        st = open_study(study)
        return st, collect(st, run_id, parse_runs(runs) if runs is not None else None)

    from ..doe.collect import format_runs

    st, got = run_guarded(run)
    line = f"{st.table}: {_plural(len(got.filled), 'run')} with results"
    if got.filled:
        line += f" ({format_runs(got.filled)}; {len(got.changed)} new or changed)"
    if got.missing:
        line += f", {len(got.missing)} without a result yet ({format_runs(got.missing)})"
    typer.echo(line)
