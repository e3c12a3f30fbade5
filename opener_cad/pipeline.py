"""The orchestration: a design built into a folder, and a build folder turned into a LIGGGHTS deck.

The one place where the layers meet, in this order::

    build (parts, meshes, mesh quality, mass, furrow)      opener_cad.build
      -> rules (measures, verdicts, fixes)                  opener_cad.rules
      -> manifest (what a DEM engine needs)                 opener_cad.dem.manifest
      -> report (report.json, report.md)                    opener_cad.report
      -> review (renders, drawing, pages), when asked       opener_cad.review
      -> exporters (every file, in one staged folder)       opener_cad.exporters

:func:`build_outputs` does the first four in memory, :func:`write_outputs` hands the
result to the exporters, :func:`build_to_folder` does both (refusing an unwritable
target before the expensive work); :func:`review_build_folder` adds ``review/`` to a build
folder written before. Nothing here prints; the CLI does.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from .build import BuildResult, build_design
from .design import Design
from .dem.liggghts import DeckOptions, DeckPlan
from .rules import CheckResult, Deck
from .tolerances import DEFAULT_TOLERANCES, Tolerances

ASSEMBLY_FILE = "opener.step"
FURROW_PNG = "furrow.png"
REPORT_JSON = "report.json"
REPORT_MD = "report.md"
DESIGN_FILE = "design.toml"
REVIEW_DIR = "review"


@dataclass(frozen=True)
class BuildOutputs:
    """Everything a build folder holds, in memory."""

    result: BuildResult
    checks: CheckResult | None  # None when built without rules
    files: dict[str, dict[str, str]]  # part -> {format: file name}
    manifest: dict  # manifest.json
    report: dict  # report.json
    review: dict[str, bytes] | None = None  # the files of review/, when asked for (they hold furrow.png)

    @property
    def design(self) -> Design:
        return self.result.design


def build_outputs(design: Design, tolerances: Tolerances = DEFAULT_TOLERANCES, units: str = "mm",
                  rules: bool | Deck = True, max_edge: float | None = None,
                  step_parts: bool = False, review: bool = False) -> BuildOutputs:
    """Build ``design``, check it, and assemble its manifest and report (no files).

    ``rules``: True checks the default deck, a :class:`~opener_cad.rules.Deck` checks that
    deck, False checks none. The checker measures the parts and meshes built here (nothing
    is built twice). ``step_parts`` lists a STEP file per part in the manifest. ``review``
    makes the files of ``review/`` too (:func:`opener_cad.review.make_review`).
    """
    from .dem.manifest import build_manifest, part_files
    from .report import build_report

    result = build_design(design, tolerances, units, max_edge)
    checks = None
    if rules is not False:
        from .rules import check_build

        checks = check_build(result, None if rules is True else rules)
    files = part_files(list(result.parts), step_parts)
    report_files = {"assembly_step": ASSEMBLY_FILE, "furrow_png": FURROW_PNG, "report_json": REPORT_JSON,
                    "report_md": REPORT_MD, "parts_stl": {n: f["stl"] for n, f in files.items()}}
    report = build_report(result, checks, report_files)
    review_files = None
    if review:
        from .review import make_review, source_from_build

        review_files = make_review(source_from_build(result, report, furrow_png(result))).files
    return BuildOutputs(result, checks, files, build_manifest(result, files), report, review_files)


def furrow_png(result: BuildResult) -> bytes:
    """furrow.png of a build: the furrow plot (:func:`opener_cad.plots.furrow_figure`) as PNG."""
    from .exporters.png import png_bytes
    from .plots import furrow_figure

    return png_bytes(furrow_figure(result.furrow, result.design))


def write_outputs(outputs: BuildOutputs, out_dir: Path, force: bool = False) -> Path:
    """Write every file of ``outputs`` into ``out_dir`` (and ``review/`` when it was made); report.json
    last, and nothing appears at ``out_dir`` unless everything was written."""
    from .dem.manifest import MANIFEST_FILE
    from .exporters.atomic import staged_folder, write_bytes_atomic, write_into_folder, write_text_atomic
    from .exporters.obj import write_obj
    from .exporters.step import write_assembly_step, write_part_step
    from .exporters.stl import write_stl
    from .parts import PART_COLOURS
    from .report import report_markdown

    result, units = outputs.result, outputs.result.units
    with staged_folder(Path(out_dir), force=force) as stage:
        for name, solid in result.parts.items():
            files = outputs.files[name]
            write_stl(stage / files["stl"], result.meshes[name], units=units, part=name)
            write_obj(stage / files["obj"], result.meshes[name], units=units, part=name)
            if "step" in files:
                write_part_step(stage / files["step"], solid)
        write_text_atomic(stage / MANIFEST_FILE, json.dumps(outputs.manifest, indent=2) + "\n")
        write_assembly_step(stage / ASSEMBLY_FILE, dict(result.parts.items()), PART_COLOURS, name=result.design.name)
        # the review holds the build's furrow plot: rendered once for both
        write_bytes_atomic(stage / FURROW_PNG, outputs.review[FURROW_PNG] if outputs.review else furrow_png(result))
        if outputs.review is not None:
            write_into_folder(stage / REVIEW_DIR, outputs.review)
        write_text_atomic(stage / DESIGN_FILE, result.design.to_toml())
        write_text_atomic(stage / REPORT_MD, report_markdown(outputs.report))
        write_text_atomic(stage / REPORT_JSON, json.dumps(outputs.report, indent=2) + "\n")
    return Path(out_dir)


def build_to_folder(design: Design, out_dir: Path, *, force: bool = False, tolerances: Tolerances | None = None,
                    units: str = "mm", rules: bool | Deck = True, max_edge: float | None = None,
                    step_parts: bool = False, review: bool = False) -> BuildOutputs:
    """Build ``design`` into ``out_dir`` (see :func:`build_outputs` for the options).

    With ``review``, the review is made before anything is written, so a review that fails
    (no EGL on the machine) leaves no build folder either."""
    from .exporters.atomic import check_writable_target
    from .units import check_file_units

    check_file_units(units)
    check_writable_target(Path(out_dir), force)  # fail before the expensive build
    outputs = build_outputs(design, tolerances or DEFAULT_TOLERANCES, units, rules, max_edge, step_parts, review)
    write_outputs(outputs, Path(out_dir), force=force)
    return outputs


def review_build_folder(folder: Path, force: bool = False) -> tuple[Path, dict[str, bytes]]:
    """Write ``folder/review/`` from what a build wrote into ``folder`` (nothing is built again);
    returns (the review folder, its files). Everything is made in memory first: a failure leaves
    no files, and an existing ``review/`` is replaced only when ``force``."""
    from .exporters.atomic import check_writable_target, write_folder
    from .review import make_review

    source = read_build_folder(Path(folder))  # refuse a folder that is no build first
    target = Path(folder) / REVIEW_DIR
    check_writable_target(target, force)
    files = make_review(source).files
    write_folder(target, files, force=force)
    return target, files


def read_build_folder(folder: Path):
    """What :func:`write_outputs` wrote into ``folder``, read back for a review (nothing is built again):
    ``design.toml``, ``report.json`` (the rule verdicts with their points), ``opener.step`` (the exact
    solids, by part name), ``furrow.png``, and the part meshes ``manifest.json`` lists, in the units it
    states (:mod:`opener_cad.dem.folder`). A :class:`~opener_cad.errors.BuildFolderError` names what
    is missing. Returns a :class:`opener_cad.review.ReviewSource`."""
    from .dem.folder import load_manifest, part_points
    from .dem.manifest import MANIFEST_FILE
    from .design import load_design_file
    from .errors import BuildFolderError
    from .exporters.step import read_assembly_step
    from .layout import opener_layout
    from .parts import PART_NAMES
    from .review import ReviewSource
    from .review.source import mesh_of_corners

    folder = Path(folder)
    if not folder.is_dir():
        raise BuildFolderError(str(folder), "not a folder (give a build folder or a design file)")
    if not (folder / REPORT_JSON).is_file():
        raise BuildFolderError(str(folder), f"no {REPORT_JSON}: not a complete build folder "
                                            "(build it with 'opener-cad build' first)")
    try:
        report = json.loads((folder / REPORT_JSON).read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise BuildFolderError(str(folder / REPORT_JSON), f"cannot be read as JSON ({exc})") from None
    missing = [n for n in (DESIGN_FILE, ASSEMBLY_FILE, FURROW_PNG) if not (folder / n).is_file()]
    if missing:
        raise BuildFolderError(str(folder), f"missing {', '.join(missing)}: not a complete build folder")
    points = part_points(folder, load_manifest(folder))  # every part file the manifest lists
    design = load_design_file(str(folder / DESIGN_FILE))  # a DesignFileError names the file and line
    solids = read_assembly_step(folder / ASSEMBLY_FILE)
    for file, found in ((ASSEMBLY_FILE, solids), (MANIFEST_FILE, points)):
        absent = [n for n in PART_NAMES if n not in found]
        if absent:
            raise BuildFolderError(str(folder / file), f"has no part named {', '.join(absent)}")
    return ReviewSource(design, opener_layout(design), {n: solids[n] for n in PART_NAMES},
                        {n: mesh_of_corners(points[n]) for n in PART_NAMES}, report,
                        (folder / FURROW_PNG).read_bytes(), folder)


def write_liggghts_deck(build_dir: Path, out_dir: Path | None = None, options: DeckOptions = DeckOptions(),
                        force: bool = False) -> tuple[Path, DeckPlan]:
    """Write ``in.opener`` and its README into ``out_dir`` (default ``build_dir/liggghts``); (folder, plan).

    The meshes are referenced from the deck folder by relative path, so the deck runs
    from its own folder (``cd out_dir && liggghts -in in.opener``).
    """
    import os

    from .dem.folder import load_manifest, part_points
    from .dem.liggghts import DECK_FILE, README_FILE, deck_readme, deck_text, plan_deck
    from .exporters.atomic import check_writable_target, staged_folder, write_text_atomic

    build_dir = Path(build_dir)
    manifest = load_manifest(build_dir)
    out_dir = Path(out_dir) if out_dir is not None else build_dir / "liggghts"
    check_writable_target(out_dir, force)
    plan = plan_deck(manifest, part_points(build_dir, manifest), options)
    mesh_dir = Path(os.path.relpath(build_dir.resolve(), out_dir.resolve())).as_posix()
    with staged_folder(out_dir, force=force) as stage:
        write_text_atomic(stage / DECK_FILE, deck_text(manifest, plan, mesh_dir=mesh_dir))
        write_text_atomic(stage / README_FILE, deck_readme(manifest, plan, mesh_dir=mesh_dir))
    return out_dir, plan
