"""``opener-cad check`` and ``opener-cad rules ...``: the design-rule checker on the command line.

Exit codes of ``check``: 0 when no rule of severity error fails, 1 when one does,
2 for bad input (design, option or rule deck).
"""

from __future__ import annotations

from typing import Annotated

import typer

from .common import CommandGroup, DesignOptions, FormatOption, RulesOption, check_format, fail, run_guarded

check_group = CommandGroup(None)
group = CommandGroup("rules", "Rule decks and measures of the design-rule checker.")


@check_group.command("check", design=True)
def check_command(
    design: DesignOptions,
    rules: RulesOption = None,
    fmt: FormatOption = "text",
    no_fixes: Annotated[bool, typer.Option("--no-fixes", help="do not compute fixes for failing clearances")] = False,
) -> None:
    """Check a design against a rule deck; exit 1 when a rule of severity error fails.

    Builds the parts and meshes in memory (no files), measures them once and
    prints one verdict per rule: a table (text), JSON or Markdown. Failing
    clearance rules come with computed fixes (largest baffle thickness, lowest
    outlet height, smallest disk angle, ...).
    """
    check_format(fmt)

    def run():
        from ..pipeline import check_in_memory
        from ..rules import load_deck

        deck = load_deck(rules)  # a bad deck fails before the build
        return check_in_memory(design.design(), deck, design.tolerances(), with_fixes=not no_fixes)

    result = run_guarded(run)
    from ..rules.render import render

    typer.echo(render(result, fmt), nl=False)
    raise typer.Exit(result.exit_code)


@group.command("measures", design=True)
def measures_command(
    design: DesignOptions,
    values: Annotated[bool, typer.Option("--values", help="build the design and show each measure's value")] = False,
    fmt: FormatOption = "text",
) -> None:
    """List every measure a rule can read (key, kind, description); with --values, of a design."""
    check_format(fmt)
    if not values and design.given:
        fail("a design or design options were given without --values")

    def run():
        from ..rules.render import render_measures

        if not values:
            return render_measures(None, fmt)
        from ..build import build_design
        from ..rules import compute_measures

        return render_measures(compute_measures(build_design(design.design(), design.tolerances())), fmt)

    typer.echo(run_guarded(run), nl=False)


@group.command("show")
def show_command(rules: RulesOption = None, fmt: FormatOption = "text") -> None:
    """Show the rules of a deck as resolved (extends, overrides and switched-off rules applied)."""
    check_format(fmt)

    def run():
        from ..rules import load_deck
        from ..rules.render import render_deck

        return render_deck(load_deck(rules), fmt)

    typer.echo(run_guarded(run), nl=False)
