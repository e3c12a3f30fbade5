"""``opener-cad build``, ``furrow`` and ``params``: the design, its files, its furrow."""

from __future__ import annotations

import json
from typing import Annotated

import typer

from ..design import PARAMETERS
from .common import (FORMATS, BuildFolderOptions, CommandGroup, DesignOptions, FormatOption, RulesOption,
                     check_format, rule_deck, run_guarded)

group = CommandGroup(None)


@group.command("build", design=True)
def build_command(
    design: DesignOptions,
    output: BuildFolderOptions = BuildFolderOptions(),
    rules: RulesOption = None,
    review: Annotated[bool, typer.Option("--review", help="also write review/ (see 'opener-cad review')")] = False,
    workshop: Annotated[bool, typer.Option(
        "--workshop", help="also write workshop/: part drawings, DXF cutting files, bom.csv "
                           "(see 'opener-cad workshop')")] = False,
) -> None:
    """Build the opener: STL and OBJ per part, the STEP assembly, manifest.json, furrow.png, report.json, report.md.

    The design-rule verdicts go into the report; failed rules do not change the exit code
    (use 'opener-cad check' for that). With --review, the folder holds review/ too; with --workshop, workshop/.
    """
    target, outputs = run_guarded(lambda: output.build(design, review=review, workshop=workshop,
                                                       rules=rule_deck(rules)))
    report = outputs.report
    fr = report["furrow"]
    typer.echo(f"wrote {target}/: {len(report['parts'])} parts as STL ({output.units}) and OBJ, opener.step, "
               "manifest.json, report.json, report.md, furrow.png")
    typer.echo(f"furrow: eq. 20 b = {fr['eq20_width_mm']:.2f} mm; mesh width at the surface "
               f"{fr['surface_width_mm']:.2f} mm ({fr['surface_to_eq20_ratio']:.2f} b); "
               f"just above the bottom {fr['bottom_width_mm']:.2f} mm; area {fr['area_mm2']:.0f} mm^2")
    verdicts = report.get("rules")
    if verdicts is not None:
        failed = [r for r in verdicts if r["status"] == "fail"]
        typer.echo(f"rules: {len(verdicts)} checked, {len(failed)} failed"
                   + (": " + ", ".join(f"{r['id']} ({r['severity']})" for r in failed) if failed else ""))
    if outputs.review is not None:
        from .review import review_summary

        typer.echo(review_summary(target / "review", outputs.review))
    if outputs.workshop is not None:
        from .workshop import workshop_summary

        typer.echo(workshop_summary(target / "workshop", outputs.workshop))


def furrow_text(design, result, fmt: str) -> str:
    """The furrow figures and the profile w(z) as text (a table) or Markdown."""
    rows = [("eq. 20 width b = D(1-cos b)sin(phi/2)", f"{result.eq20_width_mm:.2f} mm"),
            ("mesh width at the surface (z = 0)", f"{result.surface_width_mm:.2f} mm"),
            ("ratio surface width / b", f"{result.ratio:.3f}"),
            ("mesh width just above the bottom", f"{result.bottom_width_mm:.2f} mm"),
            ("cross-section area", f"{result.area_mm2:.1f} mm2")]
    head = (f"design {design.name}: D {design.disk_diameter:g} mm, phi {design.disk_angle:g} deg, "
            f"beta {design.convergence_angle:g} deg, h {design.depth:g} mm")
    if fmt == "md":
        out = [f"## Furrow of `{design.name}`", "", head, "", "| figure | value |", "|---|---:|"]
        out += [f"| {k} | {v} |" for k, v in rows]
        out += ["", "| z [mm] | w(z) [mm] |", "|---:|---:|"]
        out += [f"| {z:.1f} | {w:.3f} |" for z, w in result.profile_mm]
        return "\n".join(out) + "\n"
    out = [head, "", f"{'figure':<38} {'value':>10}"] + [f"{k:<38} {v:>10}" for k, v in rows]
    out += ["", f"{'z [mm]':>8} {'w(z) [mm]':>10}"] + [f"{z:>8.1f} {w:>10.3f}" for z, w in result.profile_mm]
    return "\n".join(out) + "\n"


@group.command("furrow", design=True)
def furrow_command(design: DesignOptions, fmt: FormatOption = "text") -> None:
    """Print the furrow width of the paper's equation 20 beside the sliced mesh widths and the profile w(z)."""
    check_format(fmt)

    def run():
        from ..build import mesh_parts
        from ..furrow import furrow_figures
        from ..parts import build_parts

        d, tol = design.design(), design.tolerances()
        return d, furrow_figures(d, mesh_parts(build_parts(d), tol), tol)

    d, result = run_guarded(run)
    if fmt == "json":
        typer.echo(json.dumps({"design": d.name, **result.to_report()}, indent=2))
    else:
        typer.echo(furrow_text(d, result, fmt), nl=False)


@group.command("params")
def params_command(fmt: Annotated[str, typer.Option(
        "--format", help="text, json, md, or toml (a design file of the defaults)")] = "text") -> None:
    """List every design parameter with its unit, default, allowed range and description."""
    check_format(fmt, FORMATS + ("toml",))
    if fmt == "toml":
        from ..design import Design

        typer.echo(Design().to_toml(with_name=False), nl=False)
    elif fmt == "json":
        rows = [{"key": p.key, "unit": p.unit, "default": p.default, "low": p.low, "high": p.high,
                 "low_open": p.low_open, "high_open": p.high_open, "group": p.group,
                 "description": p.description} for p in PARAMETERS]
        typer.echo(json.dumps(rows, indent=2))
    elif fmt == "md":
        typer.echo("| parameter | unit | default | allowed | description |\n|---|---|---:|---|---|")
        for p in PARAMETERS:
            typer.echo(f"| `{p.key}` | {p.unit} | {p.default:g} | {p.allowed()} | {p.description} |")
    else:
        width = max(len(p.key) for p in PARAMETERS)
        typer.echo(f"{'parameter':<{width}}  {'unit':<4}  {'default':>8}  {'allowed':<22}  description")
        for p in PARAMETERS:
            typer.echo(f"{p.key:<{width}}  {p.unit:<4}  {p.default:>8.4g}  {p.allowed():<22}  {p.description}")
