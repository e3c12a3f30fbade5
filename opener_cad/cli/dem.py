"""``opener-cad dem``: simulation-ready export (meshes, manifest) and decks for DEM engines."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer
from typer.core import TyperGroup

from .common import (CommandGroup, DesignOptions, ForceOption, OutFolderOption, UnitsOption, build_into_folder,
                     positive_length, run_guarded)

try:  # typer >= 0.2x vendors click as typer._click
    from typer import _click as click
except ImportError:  # pragma: no cover - older typer on click
    import click

ENGINES = ("liggghts",)
COMMANDS = ("export", "check") + ENGINES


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
    out: OutFolderOption = None,
    force: ForceOption = False,
    units: UnitsOption = "mm",
    max_edge: Annotated[Optional[str], typer.Option(
        "--max-edge", help="longest triangle edge, a length [default: no limit]", metavar="LENGTH")] = None,
    step_parts: Annotated[bool, typer.Option("--step-parts", help="also write <part>.step (mm) per part")] = False,
) -> None:
    """Build with a mesh budget: the build folder plus per-part STEP on request; prints the mesh figures."""

    def run():
        edge = positive_length(max_edge, "max_edge")
        target, outputs = build_into_folder(design, out, force, units, max_edge=edge, step_parts=step_parts)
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
