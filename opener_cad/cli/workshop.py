"""``opener-cad workshop``: a drawing of every part, DXF cutting files of the plates and bom.csv, in ``workshop/``.

``build --workshop`` (:mod:`.build`) prints the same summary line (:func:`workshop_summary`).
The workshop's libraries (CadQuery, ezdxf, matplotlib) are imported when the command runs.
"""

from __future__ import annotations

from pathlib import Path

import typer

from .common import BuildFolderOptions, CommandGroup, DesignOptions, RulesOption, fail, rule_deck, run_guarded
from .review import _options_given_with_a_folder

group = CommandGroup(None)

TARGET = ("DIR|DESIGN.toml",
          "a build folder (into DIR/workshop/, from what it holds) or a TOML design file (build it first, as "
          "'opener-cad build'); none: the default design with the design options")


def workshop_summary(folder: Path, files) -> str:
    """The one line every workshop command prints."""
    drawings = sum(n.endswith(".svg") for n in files)
    plates = sum(n.endswith(".dxf") for n in files)
    return (f"wrote {folder}/: parts.pdf and {drawings} part drawings (SVG), {plates} DXF cutting files (mm), "
            "bom.csv")


@group.command("workshop", design=True, file_argument=TARGET)
def workshop_command(
    design: DesignOptions,
    output: BuildFolderOptions = BuildFolderOptions(),
    rules: RulesOption = None,
) -> None:
    """Write workshop/: parts.pdf and an SVG drawing per part, a DXF cutting file per plate, bom.csv.

    Given a build folder, it reads what the build wrote (nothing is built again; design options
    are refused). Given a design file or design options, it builds the design first into --out
    (default outputs/<name>), with workshop/ in it. The drawings' general tolerances are the
    rule deck's (--rules; default ISO 2768-m); --force replaces an existing workshop/ (or build folder).
    """
    target = design.file
    if target is not None and target.is_dir():
        given = _options_given_with_a_folder(design, output.out, output.units, None)  # --rules is allowed here
        if given:
            fail(f"{', '.join(given)}: design options apply when building a design, not to the build folder "
                 f"{target}")

        def from_folder():
            from ..pipeline import workshop_build_folder
            from ..rules import load_deck

            return workshop_build_folder(target, force=output.force, deck=None if rules is None else load_deck(rules))

        folder, files = run_guarded(from_folder)
    else:
        if target is not None and not target.is_file():
            fail(f"{target}: no such build folder or design file")

        def build_and_make():
            built, outputs = output.build(design, workshop=True, rules=rule_deck(rules))
            return built / "workshop", outputs.workshop

        folder, files = run_guarded(build_and_make)
    typer.echo(workshop_summary(folder, files))
