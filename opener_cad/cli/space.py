"""``opener-cad map``, ``sweep`` and ``forces``: the design space in closed form and the paper's force model.

The work is in opener_cad/space/jobs.py and opener_cad/forces/; nothing here imports CadQuery
(only ``forces --exact`` builds a disk, inside the library).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated, List, Optional

import typer

from .common import (CommandGroup, DesignOptions, ForceOption, FormatOption, RulesOption, SoilOption, check_format,
                     fail, run_guarded)

group = CommandGroup(None)

AtOption = Annotated[Optional[List[str]], typer.Option(
    "--at", metavar="KEY=VALUE", help="fix a parameter, its value with its unit (repeatable); the others keep "
                                      "their defaults")]


@group.command("map")
def map_command(
    x: Annotated[str, typer.Option("--x", help="parameter key on the x axis (e.g. disk_angle)")],
    y: Annotated[str, typer.Option("--y", help="parameter key on the y axis (e.g. disk_diameter)")],
    at: AtOption = None,
    thickness: Annotated[Optional[str], typer.Option(
        "--seed-baffle-thickness", metavar="T1,T2,...",
        help="one feasible boundary per value, with units [default 16,20,24 mm]")] = None,
    rules: RulesOption = None,
    out: Annotated[Optional[Path], typer.Option("--out", help="output folder [default outputs/map-X-Y]")] = None,
    resolution: Annotated[int, typer.Option("--resolution", help="grid points per axis")] = 200,
    x_range: Annotated[Optional[str], typer.Option(
        "--x-range", metavar="LOW,HIGH", help="[default: the paper's range of D, phi, beta and h; else half to "
                                              "one and a half times the default]")] = None,
    y_range: Annotated[Optional[str], typer.Option("--y-range", metavar="LOW,HIGH", help="as --x-range")] = None,
    soil: SoilOption = None,
    force: ForceOption = False,
) -> None:
    """Map the design space over two parameters in closed form: PNG maps of the seed-baffle clearance with
    its feasible boundary per seed-baffle thickness, b, the surface width, m above the surface and the
    analytic Y1, with the grid as grid.csv and grid.json."""

    def run():
        from ..space.jobs import map_job

        return map_job(x, y, at or (), thickness, rules, out, resolution, x_range, y_range, soil, force)

    res = run_guarded(run)
    s = res["summary"]
    values = s["list"]["values"] or [None]
    typer.echo(f"wrote {res['out']}/: {', '.join(res['files'])} ({resolution} x {resolution} x {len(values)})")
    for v, frac, und in zip(values, s["feasible_fraction"], s["undetermined"]):
        typer.echo((f"{s['list']['key']} {v:g} mm: " if v is not None else "")
                   + f"seed-baffle clearance feasible on {100 * frac:.1f} % of the map"
                   + (f", {und} points undetermined" if und else ""))


@group.command("sweep")
def sweep_command(
    samples: Annotated[int, typer.Option("--samples", help="number of designs (Latin hypercube)")],
    seed: Annotated[int, typer.Option("--seed", help="seed of the draw")] = 0,
    ranges: Annotated[Optional[List[str]], typer.Option(
        "--range", metavar="KEY=LOW,HIGH",
        help="a parameter to sweep and its range (repeatable) [default the paper's D, phi, beta]")] = None,
    at: AtOption = None,
    rules: RulesOption = None,
    soil: SoilOption = None,
    out: Annotated[Optional[Path], typer.Option("--out", help="CSV file: one row per design")] = None,
    fmt: FormatOption = "text",
    force: ForceOption = False,
) -> None:
    """Draw designs over ranges (seeded Latin hypercube) and report the feasible fraction per rule, in all,
    and the extremes; --out writes every design with its figures by measure key."""
    check_format(fmt)

    def run():
        from ..space.jobs import sweep_job

        return sweep_job(samples, seed, ranges or (), at or (), rules, soil, out, force)

    res = run_guarded(run)
    data = {**res["result"].to_dict(), "out": res["out"]}
    if fmt == "json":
        typer.echo(json.dumps(data, indent=2))
        return
    typer.echo(sweep_text(data, md=fmt == "md"), nl=False)


def sweep_text(data: dict, md: bool = False) -> str:
    """The sweep's summary as a table (text) or Markdown."""
    ranges = ", ".join(f"{k} {lo:g}..{hi:g}" for k, (lo, hi) in data["ranges"].items())
    head = f"{data['samples']} designs, seed {data['seed']}, over {ranges}"
    rows = [(rid, r["severity"], r["limit"], 100 * r["feasible_fraction"], r["undetermined"])
            for rid, r in data["rules"].items()]
    rows += [("all error rules" if name == "errors" else "all rules", "", "", 100 * o["feasible_fraction"],
              o["undetermined"]) for name, o in data["overall"].items()]
    skipped = ", ".join(r["id"] for r in data["not_evaluated"])
    ext = [(key, e["min"], e["argmin"], e["max"], e["argmax"]) for key, e in data["extremes"].items()]
    if md:
        out = [f"**{head}**", "", "| rule | severity | limit | feasible | undetermined |", "|---|---|---|---:|---:|"]
        out += [f"| `{a}` | {b} | {c} | {f:.1f} % | {u} |" for a, b, c, f, u in rows]
        out += ["", f"Not evaluated (they need the built solids; `opener-cad check`): {skipped}", "",
                "| figure | min | row | max | row |", "|---|---:|---:|---:|---:|"]
        out += [f"| `{k}` | {lo:.4g} | {i} | {hi:.4g} | {j} |" for k, lo, i, hi, j in ext]
    else:
        out = [head, f"{'rule':<32} {'severity':<8} {'limit':<20} {'feasible':>9} {'undet.':>6}"]
        out += [f"{a:<32} {b:<8} {c:<20} {f:>8.1f}% {u:>6}" for a, b, c, f, u in rows]
        out += [f"not evaluated (they need the built solids; use opener-cad check): {skipped}"]
        out += [f"{k:<36} min {lo:10.4g} (row {i})   max {hi:10.4g} (row {j})" for k, lo, i, hi, j in ext]
    if data["out"]:
        out += ["", f"wrote {data['out']}"] if md else [f"wrote {data['out']}"]
    return "\n".join(out) + "\n"


FORCES_TARGET = ("DIR|DESIGN.toml",
                 "a build folder (its design.toml, and the masses of its manifest.json) or a TOML design file; "
                 "none: the default design with the design options")


@group.command("forces", design=True, file_argument=FORCES_TARGET)
def forces_command(
    design: DesignOptions,
    soil: SoilOption = None,
    fmt: FormatOption = "text",
    exact: Annotated[bool, typer.Option("--exact", help="the contact area from the disk's mesh (builds the "
                                                        "disk with CadQuery)")] = False,
    speed: Annotated[Optional[str], typer.Option("--speed", metavar="SPEED",
                                                 help="travel speed [default 1.5 m/s]")] = None,
) -> None:
    """The paper's analytic force model, its equations 1 to 19: every component with its unit and the total
    Y1 resistance, for a design or a build folder.

    Given a build folder (opener-cad build --out DIR), it reads the folder's design.toml and takes the
    disks' and the bracket's masses from its manifest.json; design options are refused then
    (--tolerance, the mesh deflection of --exact, is not one of them).
    """
    check_format(fmt)
    folder = design.file if design.file is not None and design.file.is_dir() else None
    if folder is not None and design.flags_given(tolerance=False):
        fail(f"{', '.join(design.flags_given(tolerance=False))}: design options apply to a design, not to the "
             f"build folder {folder}: its masses belong to its own design")

    def run():
        import dataclasses

        from ..forces.model import design_forces, folder_masses
        from ..pipeline import DESIGN_FILE

        options, masses = design, None
        if folder is not None:
            masses = folder_masses(folder)  # refuses a folder that is not a build output
            options = dataclasses.replace(design, file=folder / DESIGN_FILE)
        return design_forces(options.design(), soil, speed, masses, exact, options.tolerances())

    data = run_guarded(run).to_dict()
    if fmt == "json":
        typer.echo(json.dumps(data, indent=2))
    else:
        typer.echo(forces_text(data, md=fmt == "md"), nl=False)


def forces_text(data: dict, md: bool = False) -> str:
    """The force report as a table (text) or Markdown."""
    soil = data["soil"]
    total = f"Y1_resistance_N = {data['Y1_resistance_N']:.2f} N  ({data['total']})"
    if md:
        out = [f"## Analytic forces of `{data['design']}`", "", f"soil `{soil['name']}` (`{soil['path']}`), "
               f"speed {data['speed']['value']:g} m/s", "", "| component | value | unit | equation |",
               "|---|---:|---|---|"]
        out += [f"| `{c['key']}` | {c['value']:.6g} | {c['unit']} | {c['equation']} |" for c in data["components"]]
        out += ["", total]
    else:
        out = [f"design {data['design']}; soil {soil['name']} ({soil['path']}); speed {data['speed']['value']:g} m/s"]
        out += [f"{c['key']:<34} {c['value']:>12.6g} {c['unit']:<6} {c['equation']}" for c in data["components"]]
        out += [total]
    return "\n".join(out) + "\n"
