"""``opener-cad review``: renders, the section at the seed baffle, the drawing and a page, in ``review/``.

``build --review`` (:mod:`.build`) and ``doe report`` (:mod:`.doe`) print the same
summary line (:func:`review_summary`). The review's libraries are imported when a
command runs.
"""

from __future__ import annotations

from pathlib import Path

import typer

from .common import BuildFolderOptions, CommandGroup, DesignOptions, RulesOption, fail, rule_deck, run_guarded

group = CommandGroup(None)

TARGET = ("DIR|DESIGN.toml",
          "a build folder (review what it holds, into DIR/review/) or a TOML design file (build it first, "
          "as 'opener-cad build'); none: the default design with the design options")


def review_summary(review_dir: Path, files) -> str:
    """The one line every review command prints."""
    return f"wrote {review_dir}/: {len(files)} files; open {review_dir / 'index.html'}"


def _options_given_with_a_folder(design: DesignOptions, out, units: str, rules) -> list[str]:
    given = design.flags_given() + [flag for flag, value in (("--out", out), ("--rules", rules)) if value is not None]
    return given + (["--units"] if units != "mm" else [])


@group.command("review", design=True, file_argument=TARGET)
def review_command(
    design: DesignOptions,
    output: BuildFolderOptions = BuildFolderOptions(),
    rules: RulesOption = None,
) -> None:
    """Write review/: shaded views, the section at the seed baffle, drawing.svg and .pdf, opener.glb, index.html.

    Given a build folder, it reviews what the build wrote (nothing is built again; design
    options are refused). Given a design file or design options, it builds the design first
    into --out (default outputs/<name>), with the review in it; --force replaces an existing
    review (or build folder).
    """
    target = design.file
    if target is not None and target.is_dir():
        given = _options_given_with_a_folder(design, output.out, output.units, rules)
        if given:
            fail(f"{', '.join(given)}: design options apply when building a design, not to the build folder "
                 f"{target}")

        def review_folder():
            from ..pipeline import review_build_folder

            return review_build_folder(target, force=output.force)

        review_dir, files = run_guarded(review_folder)
    else:
        if target is not None and not target.is_file():
            fail(f"{target}: no such build folder or design file")

        def build_and_review():
            folder, outputs = output.build(design, review=True, rules=rule_deck(rules))
            return folder / "review", outputs.review

        review_dir, files = run_guarded(build_and_review)
    typer.echo(review_summary(review_dir, files))
