"""``opener-cad dem``: simulation-ready export (meshes, manifest) and decks for DEM engines."""

from __future__ import annotations

import dataclasses
from pathlib import Path
from typing import Annotated, Optional

import typer
from typer.core import TyperGroup

from ..dem.seeds import DEFAULT_SEED
from .common import (BuildFolderOptions, CommandGroup, DesignOptions, ForceOption, OutFolderOption, SoilOption,
                     build_into_folder, fail, option_group, positive_length, run_guarded)

try:  # typer >= 0.2x vendors click as typer._click
    from typer import _click as click
except ImportError:  # pragma: no cover - older typer on click
    import click

ENGINES = ("liggghts",)
COMMANDS = ("export", "check", "run", "calibrate") + ENGINES


class _OneLineGroup(TyperGroup):
    """An unknown subcommand (an engine we write no deck for) is one line and exit 2."""

    def resolve_command(self, ctx: click.Context, args):
        try:
            return super().resolve_command(ctx, args)
        except click.exceptions.UsageError:
            name = args[0] if args else ""
            typer.echo(f"opener-cad: error: dem {name}: unknown engine or command; allowed are "
                       f"{', '.join(COMMANDS)} (EDEM, Yade and Chrono set-ups: docs/dem.md)", err=True)
            raise typer.Exit(2)


group = CommandGroup("dem", "Simulation-ready export: DEM-quality meshes, manifest.json, and input decks for "
                     "DEM engines.", cls=_OneLineGroup)

BuildDir = Annotated[Path, typer.Argument(help="a build output folder (opener-cad build --out DIR)")]


def _quality_line(name: str, q, problems: list[str]) -> str:
    return (f"{name:<12} {q.triangles:>9} {q.min_angle_deg:>8.2f} deg {q.max_neighbours:>10}  "
            + ("FAIL: " + "; ".join(problems) if problems else "pass"))


_HEAD = f"{'part':<12} {'triangles':>9} {'min angle':>10} {'neighbours':>10}  LIGGGHTS checks"


@group.command("export", design=True)
def export_command(
    design: DesignOptions,
    output: BuildFolderOptions = BuildFolderOptions(),
    max_edge: Annotated[Optional[str], typer.Option(
        "--max-edge", help="longest triangle edge, a length [default: no limit]", metavar="LENGTH")] = None,
    step_parts: Annotated[bool, typer.Option("--step-parts", help="also write <part>.step (mm) per part")] = False,
) -> None:
    """Build with a mesh budget: the build folder plus per-part STEP on request; prints the mesh figures."""

    def run():
        edge = positive_length(max_edge, "max_edge")
        target, outputs = output.build(design, max_edge=edge, step_parts=step_parts)
        return target, outputs.result.tolerances, edge, outputs.result.quality

    target, tol, edge, quality = run_guarded(run)
    budget = f"deflection {tol.mesh_deflection:g} mm, max edge {'none' if edge is None else f'{edge:g} mm'}"
    typer.echo(f"wrote {target}/ (STL, OBJ{', STEP' if step_parts else ''} per part, manifest.json); "
               f"mesh budget: {budget}")
    typer.echo(_HEAD)
    for name, q in quality.items():
        typer.echo(_quality_line(name, q, list(q.problems)))
    typer.echo(f"{'total':<12} {sum(q.triangles for q in quality.values()):>9}")


@group.command("check")
def check_command(build_dir: BuildDir) -> None:
    """Check every STL of a build folder as LIGGGHTS would (angles, neighbours, duplicates, closure, header).

    Exit 0 if all pass, 1 if any fails, 2 on bad input.
    """

    def run():
        from ..dem.folder import check_build_folder

        return check_build_folder(build_dir)

    results = run_guarded(run)
    typer.echo(_HEAD)
    failed = 0
    for name, (q, header_ok) in results.items():
        problems = list(q.problems) + ([] if header_ok else ["header begins with 'solid'"])
        failed += bool(problems)
        typer.echo(_quality_line(name, q, problems))
    if failed:
        raise typer.Exit(1)


@group.command("liggghts")
def liggghts_command(
    build_dir: BuildDir,
    out: Annotated[Optional[Path], typer.Option("--out", help="deck folder [default DIR/liggghts]")] = None,
    force: ForceOption = False,
    scale: Annotated[float, typer.Option("--scale", help="shrink the paper's 1500 x 500 x 200 mm bin by this "
                                         "factor, in (0, 1]")] = 1.0,
    steps: Annotated[Optional[int], typer.Option("--steps", help="motion steps after settling [default: until "
                                                 "the disks have crossed the bin]")] = None,
    particle_diameter: Annotated[str, typer.Option("--particle-diameter", help="soil sphere diameter, a length",
                                                   metavar="LENGTH")] = "10 mm",
    settle_time: Annotated[float, typer.Option("--settle-time", help="settling time before the motion, s")] = 0.05,
    output_every: Annotated[int, typer.Option("--output-every", help="steps between two lines of forces.txt")] = 20,
) -> None:
    """Write a runnable LIGGGHTS-PUBLIC 3.8 input deck (in.opener, with a README.md) for a build folder."""

    def run():
        from ..dem.liggghts import DeckOptions
        from ..pipeline import write_liggghts_deck

        options = DeckOptions(scale=scale, particle_diameter_mm=positive_length(particle_diameter, "particle_diameter"),
                              steps=steps, settle_time_s=settle_time, output_every=output_every)
        return write_liggghts_deck(build_dir, out, options, force=force)

    folder, plan = run_guarded(run)
    b = plan.bin_m
    typer.echo(f"wrote {folder}/in.opener and README.md: bin {1e3 * (b[1] - b[0]):.0f} x {1e3 * (b[3] - b[2]):.0f} x "
               f"{1e3 * (b[5] - b[4]):.0f} mm, {plan.particles} spheres of {1e3 * plan.diameter_m:g} mm, "
               f"time step {plan.timestep_s:g} s, {plan.settle_steps} + {plan.motion_steps} steps")
    for note in plan.notes:
        typer.echo(f"note: {note}")
    typer.echo(f"run: cd {folder} && liggghts -in in.opener   (or: mpirun -np N liggghts -in in.opener)")
    typer.echo(f"forces and torques per part: forces.txt, every {plan.output_every} steps "
               "(N, N m about the moving reference point, m)")


# ----------------------------------------------------------------------------
# dem run: a pass through a consolidated soil bed in LIGGGHTS

RUN_TARGET = ("DIR|DESIGN.toml", "a build folder (run its opener) or a TOML design file (build it into --out "
              "first, as 'opener-cad build'); none: the default design with the design options")
BinOption = Annotated[Optional[str], typer.Option(
    "--bin", metavar="BIN", show_default=False,
    help="soil bin: reduced (800 x 200 x 100 mm, the default on 2 cores), full (the paper's 1500 x 500 x 200 mm), "
         "tiny (550 x 150 x 80 mm, for tests), or a size such as '1000 x 300 x 120 mm'")]
ScaleOption = Annotated[Optional[float], typer.Option(
    "--scale", help="instead of --bin: the paper's full bin shrunk by this factor, in (0, 1]", show_default=False)]
DiameterOption = Annotated[Optional[str], typer.Option(
    "--particle-diameter", metavar="LENGTH", show_default=False,
    help="soil sphere diameter, a length [default: the soil file's, 10 mm]")]
NpOption = Annotated[Optional[int], typer.Option(
    "--np", help="MPI processes [default: the machine's cores; $OPENER_CAD_MPI_LAUNCHER, when set, starts the "
                 "engine instead]", show_default=False)]
SeedOption = Annotated[int, typer.Option("--seed", help="seed of the bed's lattice jitter, a prime above 10000 "
                                         "(LIGGGHTS' rule; the seed varies the bed)")]
StepsOption = Annotated[Optional[int], typer.Option(
    "--steps", help="cap on the motion's time steps [default: until the opener is 60 mm from the far wall]",
    show_default=False)]
BedsOption = Annotated[Optional[Path], typer.Option(
    "--beds", help="bed cache folder [default outputs/dem-beds]", show_default=False)]


@option_group
class RunSettings:
    """The options of a DEM run that `dem run` and `dem calibrate` share: the bin, the spheres, the MPI
    processes, the bed's seed and the cap on the motion's steps."""

    bin_text: BinOption = None
    scale: ScaleOption = None
    particle_diameter: DiameterOption = None
    np_: NpOption = None
    seed: SeedOption = DEFAULT_SEED
    steps: StepsOption = None

    def soil(self, soil: Optional[str]):
        """(DemSoil, LoadedSoil): the soil file of ``--soil``, with ``--particle-diameter`` if given."""
        return _soil_of(soil, self.particle_diameter)

    def bin(self):
        """(name, SoilBin) of ``--bin`` or ``--scale``."""
        return _bin_of(self.bin_text, self.scale)

    def run_options(self, bin_, beds: Optional[Path], **options):
        """The :class:`~opener_cad.dem.run.RunOptions` of these settings in ``bin_`` (:meth:`bin`'s), with
        the bed cache ``beds`` (default outputs/dem-beds) and ``options``; they check the seed, --np and
        --steps."""
        import os

        from ..dem.run import DEFAULT_BEDS, RunOptions

        n = self.np_ if self.np_ is not None else (os.cpu_count() or 1)
        return RunOptions(*bin_, seed=self.seed, np=n, steps=self.steps,
                          beds_dir=beds if beds is not None else DEFAULT_BEDS, **options)


#: The mesh deflection of a design that `dem run` builds (unless --tolerance is given): the 10 mm spheres
#: cannot feel 0.5 mm, and the moving meshes' cost grows with their triangles (docs/dem.md).
DEM_MESH_DEFLECTION = "0.5 mm"
#: Simulated time between two VTK dumps with --dump (s).
DUMP_INTERVAL_S = 0.01


def _bin_of(bin_text: Optional[str], scale: Optional[float]):
    from ..dem.soilbin import BINS, SoilBin, parse_bin
    from ..errors import ParameterError

    if scale is not None:
        if bin_text is not None:
            raise ParameterError("scale", scale, "give --bin or --scale, not both")
        if not (0 < scale <= 1):
            raise ParameterError("scale", scale, "must lie in (0, 1] (1 is the paper's 1500 x 500 x 200 mm bin)")
        full = BINS["full"]
        return f"scale{scale:g}", SoilBin(full.length_mm * scale, full.width_mm * scale, full.depth_mm * scale)
    return parse_bin(bin_text)


def _soil_of(soil: Optional[str], particle_diameter: Optional[str]):
    from ..dem.soilmodel import load_dem_soil

    dem_soil, loaded = load_dem_soil(soil)
    d = positive_length(particle_diameter, "particle_diameter")
    if d is not None:
        from ..errors import ParameterError

        if not (1.0 <= d <= 50.0):
            raise ParameterError("particle_diameter", particle_diameter, "must lie in [1 mm, 50 mm]")
        dem_soil = dem_soil.with_diameter(d * 1e-3)
    return dem_soil, loaded


def _run_folder(design: DesignOptions, out: Optional[Path], force: bool) -> Path:
    """The build folder to run: the one given, or the design built into --out at DEM_MESH_DEFLECTION (or
    --tolerance). An existing build of the same design is reused (at any deflection unless --tolerance is
    given); another design there is refused unless --force."""
    target = design.file
    if target is not None and target.is_dir():
        given = design.flags_given() + (["--out"] if out is not None else [])
        if given:
            fail(f"{', '.join(given)}: design options apply when building a design, not to the build folder {target}")
        return target
    if target is not None and not target.is_file():
        fail(f"{target}: no such build folder or design file")
    any_tolerance = design.tolerance is None  # an existing build of the design will do, whatever its mesh
    if design.tolerance is None:  # a DEM mesh: 0.5 mm is d/20 of the default spheres
        design = dataclasses.replace(design, tolerance=DEM_MESH_DEFLECTION)
    d = design.design()
    folder = out if out is not None else Path("outputs") / d.name
    if (folder / "manifest.json").is_file() and (folder / "design.toml").is_file():
        if (folder / "design.toml").read_text() == d.to_toml() and (any_tolerance or _same_tolerance(folder, design)):
            return folder
        if not force:
            from ..errors import OutputExistsError

            raise OutputExistsError(str(folder))
    from ..errors import OutputExistsError

    try:
        build_into_folder(design, folder, force, "mm")
    except OutputExistsError:  # built meanwhile by another run of the same design: use it if it is this design
        if not ((folder / "design.toml").is_file() and (folder / "design.toml").read_text() == d.to_toml()):
            raise
    return folder


def _same_tolerance(folder: Path, design: DesignOptions) -> bool:
    import json

    try:
        built = json.loads((folder / "report.json").read_text())["tolerances"]["mesh_deflection_mm"]
    except (OSError, ValueError, KeyError):
        return False
    return abs(built - design.tolerances().mesh_deflection) < 1e-12


class _Bars:
    """Progress of simulated time per stage (bed settling, bed consolidation, pass) on stderr: a bar on a
    terminal, else one line per tenth (for logs and batch jobs)."""

    def __init__(self):
        import sys

        self.tty = sys.stderr.isatty()
        self.stage, self.bar, self.done = None, None, 0

    def __call__(self, stage: str, done_s: float, total_s: float) -> None:
        import sys

        if stage != self.stage:
            self.close()
            self.stage, self.done = stage, 0
            if self.tty:
                self.bar = typer.progressbar(length=1000, label=f"{stage} ({total_s:.3f} s simulated)",
                                             file=sys.stderr, show_eta=True)
                self.bar.__enter__()
            else:
                typer.echo(f"{stage}: 0 % of {total_s:.3f} s simulated", err=True)
        n = int(1000 * done_s / total_s) if total_s else 1000
        if n <= self.done:
            return
        if self.tty:
            self.bar.update(n - self.done)
        elif n // 100 > self.done // 100:
            typer.echo(f"{stage}: {n // 10} % ({done_s:.3f} of {total_s:.3f} s simulated)", err=True)
        self.done = n

    def close(self) -> None:
        if self.bar is not None:
            self.bar.__exit__(None, None, None)
            self.bar = None


@group.command("run", design=True, file_argument=RUN_TARGET)
def run_command(
    design: DesignOptions,
    out: OutFolderOption = None,
    soil: SoilOption = None,
    settings: RunSettings = RunSettings(),
    dump: Annotated[bool, typer.Option("--dump", help=f"VTK dumps of the particles (and STL snapshots of the "
                                       f"opener) every {DUMP_INTERVAL_S:g} s, in DIR/dem/<run-id>/post/")] = False,
    run_id: Annotated[Optional[str], typer.Option("--run-id", help="run folder name [default <bin>-seed<seed>-<soil>]",
                                                  show_default=False)] = None,
    beds: BedsOption = None,
    force: ForceOption = False,
) -> None:
    """Run the opener through a DEM soil bin in LIGGGHTS: Y1 (resistance), Y2 (depth stability) in DIR/dem/<run-id>/.

    Writes the deck, the engine's log, forces.txt, forces.png, furrow.png and, last, result.json.
    Exit 0: done; 1: LIGGGHTS failed (one line naming the run and its log; no result.json); 2: bad input.
    """
    from ..errors import EngineError

    bars = _Bars()

    def run():
        from ..dem.run import run_pass

        dem_soil, loaded = settings.soil(soil)
        bin_ = settings.bin()
        dump_every = 0
        if dump:
            dump_every = max(1, int(round(DUMP_INTERVAL_S / dem_soil.timestep())))
        options = settings.run_options(bin_, beds, dump_every=dump_every, run_id=run_id, force=force)
        folder = _run_folder(design, out, force)
        return run_pass(folder, dem_soil, options, bars, soil_file=loaded.provenance())

    try:
        run_dir, r = run_guarded(run)
    except EngineError as exc:
        bars.close()
        fail(f"dem run {run_id or 'of ' + str(design.file or 'the design')}: {exc}", 1)
    bars.close()
    typer.echo(f"wrote {run_dir}/: result.json, forces.txt, forces.png, furrow.png, in.pass, log.liggghts")
    typer.echo(f"Y1 = {r['Y1_resistance_N']:.1f} ± {r['Y1_se_N']:.1f} N (steady window {r['Y1_window_s'][0]:.3f}-"
               f"{r['Y1_window_s'][1]:.3f} s, SE of {r['Y1_batches']} batch means); Fz = {r['Fz_N']:.1f} N")
    depths = ", ".join(f"{h:.1f}" for h in r["furrow_depths_mm"])
    typer.echo(f"Y2 = {r['Y2_stability_pct']:.1f} % (depths {depths} mm; mean {r['furrow_depth_mean_mm']:.1f} mm, "
               f"S {r['furrow_depth_S_mm']:.1f} mm)")
    bed = "reused" if r["bed"]["reused"] else f"made in {r['bed']['made_wall_s']:.0f} s"
    typer.echo(f"{r['particles']} particles, dt {r['timestep_s']:.3g} s, {r['steps']['total']} steps, "
               f"pass {r['pass_wall_time_s']:.0f} s wall ({r['particle_steps_per_s'] / 1e6:.2f} M particle-steps/s), "
               f"bed {bed}; np {r['np']}, seed {r['seed']}, soil {r['soil']['name']} ({r['soil']['sha256'][:12]})")


# ----------------------------------------------------------------------------
# dem calibrate: k fitted so that the target runs' Y1 is met

@group.command("calibrate")
def calibrate_command(
    runs: Annotated[str, typer.Option("--runs", help="Table 3 runs that are the target, one design "
                                      "[default: the centre point 3,8,9,10,14]")] = "3,8,9,10,14",
    target: Annotated[Optional[str], typer.Option("--target", metavar="FORCE", show_default=False,
                                                  help="target Y1, a force [default: the runs' mean]")] = None,
    soil: SoilOption = None,
    out: Annotated[Optional[Path], typer.Option("--out", show_default=False,
                                                help="calibrated soil file [default outputs/soils/<soil>-calibrated.toml]"
                                                )] = None,
    start: Annotated[Optional[str], typer.Option("--start", metavar="ENERGY_DENSITY", show_default=False,
                                                 help="first k [default: the soil file's]")] = None,
    accept: Annotated[Optional[str], typer.Option("--accept", metavar="FORCE", show_default=False,
                                                  help="accepted |Y1 - target| [default: the larger of 1 % of the "
                                                       "target and the run's standard error]")] = None,
    max_evaluations: Annotated[int, typer.Option("--max-evaluations", help="DEM runs at most")] = 4,
    work: Annotated[Optional[Path], typer.Option("--work", show_default=False,
                                                 help="folder of the target design's build and runs "
                                                      "[default outputs/calibration]")] = None,
    settings: RunSettings = RunSettings(),
    beds: BedsOption = None,
    force: ForceOption = False,
) -> None:
    """Fit the soil's cohesion energy density k (sjkr) so that DEM runs of the target design hit the target Y1.

    Each evaluation is a 'dem run' (same options); writes a new soil file with the target, the settings, the
    date and every evaluation in [dem.calibration]. Exit 0: converged; 1: LIGGGHTS failed or no convergence
    within --max-evaluations (the soil file is written all the same, marked converged = false); 2: bad input.
    """
    import datetime
    import shlex
    import sys

    from ..errors import EngineError

    bars = _Bars()

    def prepare():
        from ..dem.calibrate import table3_target
        from ..errors import ParameterError
        from ..exporters.atomic import check_output_file

        try:
            numbers = [int(r) for r in runs.replace(" ", "").split(",") if r]
        except ValueError:
            raise ParameterError("runs", runs, "must be Table 3 run numbers such as '3,8,9,10,14'") from None
        tgt = table3_target(numbers, None if target is None else _quantity(target, "force", "target"))
        dem_soil, loaded = settings.soil(soil)
        k0 = dem_soil.soil_soil_cohesion_energy_density if start is None else _quantity(start, "energy_density",
                                                                                          "start")
        if not k0 > 0:
            raise ParameterError("start", start or k0, "must be an energy density above 0 J/m^3")
        acc = None if accept is None else _quantity(accept, "force", "accept")
        bin_ = settings.bin()
        target_file = out if out is not None else Path("outputs") / "soils" / f"{loaded.name}-calibrated.toml"
        check_output_file(target_file, force)
        base = settings.run_options(bin_, beds, force=True)
        values = {"disk_diameter": f"{tgt.factors['disk_diameter']:g} mm",
                  "disk_angle": f"{tgt.factors['disk_angle']:g} deg",
                  "convergence_angle": f"{tgt.factors['convergence_angle']:g} deg"}
        runs_name = "runs" + "-".join(map(str, tgt.runs))
        folder = _run_folder(DesignOptions(None, values, runs_name, None),
                             (work if work is not None else Path("outputs") / "calibration") / runs_name, True)
        return tgt, dem_soil, loaded, k0, acc, base, folder, target_file

    tgt, dem_soil, loaded, k0, acc, base, folder, target_file = run_guarded(prepare)
    typer.echo(f"target: {tgt.text}; design built in {folder}/")

    def evaluate(k):
        from dataclasses import replace

        from ..dem.calibrate import Evaluation
        from ..dem.run import run_pass

        options = replace(base, run_id=f"k{k:.4g}-{base.bin_name}-seed{base.seed}")
        run_dir, r = run_guarded(run_pass, folder, dem_soil.with_cohesion(k), options, bars,
                                 soil_file=loaded.provenance())
        bars.close()
        typer.echo(f"k = {k:.4g} J/m^3: Y1 = {r['Y1_resistance_N']:.1f} ± {r['Y1_se_N']:.1f} N "
                   f"(window {r['Y1_window_s'][0]:.3f}-{r['Y1_window_s'][1]:.3f} s), pass {r['pass_wall_time_s']:.0f} s "
                   f"wall; {run_dir}/")
        return Evaluation(k, r["Y1_resistance_N"], r["Y1_se_N"], str(run_dir), r["pass_wall_time_s"],
                          r["pass_cpu_time_s"])

    def finish():
        from ..dem.calibrate import calibrate, soil_file_text
        from ..dem.soilmodel import load_dem_soil
        from ..exporters.atomic import write_output_file

        history, chosen, converged = calibrate(evaluate, k0, tgt.y1, acc, max_evaluations)
        run_settings = {"bin": base.bin.text, "particle_diameter": f"{dem_soil.particle_diameter_m * 1e3:g} mm",
                        "seed": base.seed, "np": base.np, "steps": base.steps or "full pass",
                        "engine": "LIGGGHTS", "from_soil": f"{loaded.path} (sha256 {loaded.sha256})"}
        text = soil_file_text(Path(loaded.path).read_text(encoding="utf-8"), chosen, history, tgt, converged,
                              run_settings, datetime.date.today().isoformat(),
                              "opener-cad " + " ".join(shlex.quote(a) for a in sys.argv[1:]))
        write_output_file(target_file, text, force)
        load_dem_soil(target_file)  # the file it wrote reads back
        return history, chosen, converged

    try:
        history, chosen, converged = run_guarded(finish)
    except EngineError as exc:
        bars.close()
        fail(f"dem calibrate: an evaluation failed: {exc}", 1)
    typer.echo(f"{'converged' if converged else 'NOT converged'} after {len(history)} evaluation(s): "
               f"k = {chosen.k:.4g} J/m^3, Y1 = {chosen.y1:.1f} ± {chosen.se:.1f} N against {tgt.y1:.1f} N; "
               f"wrote {target_file}")
    if not converged:
        raise typer.Exit(1)


def _quantity(text: str, kind: str, parameter: str) -> float:
    from ..errors import ParameterError
    from ..units import QuantityError, to_internal

    try:
        return to_internal(text, kind, bare_number=False)
    except QuantityError as exc:
        raise ParameterError(parameter, text, exc.reason) from None
