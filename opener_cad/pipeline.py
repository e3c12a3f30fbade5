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
folder written before; :func:`check_in_memory` is ``opener-cad check``'s build and check.
Nothing here prints; the CLI does.

The second core: :func:`build_to_folder` and :func:`check_in_memory` fork a
:class:`~opener_cad.helper.Helper` when this process may (the command line's, before
its first kernel operation). It builds the parts too and takes the exact measures of
the solids (:func:`~opener_cad.rules.measures.solid_measures`); for a build it then
renders the furrow picture, for a check it first meshes :data:`HELPER_MESHES_IN_CHECK`.
Meanwhile this process meshes the other parts, judges the meshes, slices the furrow and
writes the files. The results are the same records either way: the helper's calls are
module-level functions of the same inputs, the same code builds the same parts in both
processes, and any call the helper cannot finish is made here instead.
"""

from __future__ import annotations

import contextlib
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

from .build import BuildResult, build_design
from .design import Design
from .dem.liggghts import DeckOptions, DeckPlan
from .helper import Helper
from .rules import CheckResult, Deck
from .tolerances import DEFAULT_TOLERANCES, Tolerances

ASSEMBLY_FILE = "opener.step"
FURROW_PNG = "furrow.png"
REPORT_JSON = "report.json"
REPORT_MD = "report.md"
DESIGN_FILE = "design.toml"
REVIEW_DIR = "review"
WORKSHOP_DIR = "workshop"


@dataclass(frozen=True)
class BuildOutputs:
    """Everything a build folder holds, in memory."""

    result: BuildResult
    checks: CheckResult | None  # None when built without rules
    files: dict[str, dict[str, str]]  # part -> {format: file name}
    manifest: dict  # manifest.json
    report: dict  # report.json
    review: dict[str, bytes] | None = None  # the files of review/, when asked for (they hold furrow.png)
    workshop: dict[str, bytes] | None = None  # the files of workshop/, when asked for

    @property
    def design(self) -> Design:
        return self.result.design


def build_outputs(design: Design, tolerances: Tolerances = DEFAULT_TOLERANCES, units: str = "mm",
                  rules: bool | Deck = True, max_edge: float | None = None,
                  step_parts: bool = False, review: bool = False, workshop: bool = False) -> BuildOutputs:
    """Build ``design``, check it, and assemble its manifest and report (no files).

    ``rules``: True checks the default deck, a :class:`~opener_cad.rules.Deck` checks that
    deck, False checks none. The checker measures the parts and meshes built here (nothing
    is built twice). ``step_parts`` lists a STEP file per part in the manifest. ``review``
    makes the files of ``review/`` too (:func:`opener_cad.review.make_review`), ``workshop`` those of
    ``workshop/`` (:func:`opener_cad.workshop.folder.make_workshop`, the general tolerances of the deck).
    """
    return _build_outputs(design, tolerances, units, rules, max_edge, step_parts, review, None, workshop)[0]


def _build_outputs(design: Design, tolerances: Tolerances, units: str, rules: bool | Deck,
                   max_edge: float | None, step_parts: bool, review: bool,
                   helper: Helper | None, workshop: bool = False) -> tuple[BuildOutputs, int | None]:
    """:func:`build_outputs`, with the solids' measures and the furrow picture sent to ``helper``
    (if not None); (outputs, the helper's call that renders furrow.png, or None)."""
    from .dem.manifest import build_manifest, part_files
    from .report import build_report
    from .rules import check_build, check_build_measured

    measuring = None
    if helper is not None:
        if rules is not False:
            measuring = helper.submit(_solid_measures, design, tolerances)
        helper.submit(_load_plotting)
    result = build_design(design, tolerances, units, max_edge)
    picture = None if helper is None else helper.submit(_furrow_png, result.furrow, result.design)
    checks = None
    if rules is not False:
        deck = None if rules is True else rules
        checks = (check_build(result, deck) if measuring is None
                  else check_build_measured(result, helper.result(measuring), deck))
    files = part_files(list(result.parts), step_parts)
    report_files = {"assembly_step": ASSEMBLY_FILE, "furrow_png": FURROW_PNG, "report_json": REPORT_JSON,
                    "report_md": REPORT_MD, "parts_stl": {n: f["stl"] for n, f in files.items()}}
    report = build_report(result, checks, report_files)
    review_files = None
    if review:
        from .review import make_review, source_from_build

        png = furrow_png(result) if picture is None else helper.result(picture)
        review_files = make_review(source_from_build(result, report, png)).files
    workshop_files = None
    if workshop:
        from .workshop.folder import make_workshop, source_from_report

        source = source_from_report(result.design, result.parts.layout, dict(result.parts.items()), report,
                                    general_tolerance(rules))
        workshop_files = make_workshop(source).files
    return (BuildOutputs(result, checks, files, build_manifest(result, files), report, review_files, workshop_files),
            picture)


def general_tolerance(rules: bool | Deck | None) -> str:
    """The general tolerance class of the workshop drawings: the deck's (``rules``: a deck, or True or None
    for the default deck), ISO 2768-m when built without rules."""
    from .rules.deck import GENERAL_TOLERANCE, load_deck

    if rules is False:
        return GENERAL_TOLERANCE
    return (rules if isinstance(rules, Deck) else load_deck()).general_tolerance


def furrow_png(result: BuildResult) -> bytes:
    """furrow.png of a build: the furrow plot (:func:`opener_cad.plots.furrow_figure`) as PNG."""
    return _furrow_png(result.furrow, result.design)


def write_outputs(outputs: BuildOutputs, out_dir: Path, force: bool = False) -> Path:
    """Write every file of ``outputs`` into ``out_dir`` (and ``review/`` when it was made); report.json
    last, and nothing appears at ``out_dir`` unless everything was written."""
    return _write_outputs(outputs, out_dir, force, None, None)


def _write_outputs(outputs: BuildOutputs, out_dir: Path, force: bool, helper: Helper | None,
                   picture: int | None) -> Path:
    """:func:`write_outputs`; furrow.png is the result of ``helper``'s call ``picture`` when given
    (and the review did not take it already)."""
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
        write_bytes_atomic(stage / FURROW_PNG, outputs.review[FURROW_PNG] if outputs.review
                           else furrow_png(result) if picture is None else helper.result(picture))
        if outputs.review is not None:
            write_into_folder(stage / REVIEW_DIR, outputs.review)
        if outputs.workshop is not None:
            write_into_folder(stage / WORKSHOP_DIR, outputs.workshop)
        write_text_atomic(stage / DESIGN_FILE, result.design.to_toml())
        write_text_atomic(stage / REPORT_MD, report_markdown(outputs.report))
        write_text_atomic(stage / REPORT_JSON, json.dumps(outputs.report, indent=2) + "\n")
    return Path(out_dir)


def build_to_folder(design: Design, out_dir: Path, *, force: bool = False, tolerances: Tolerances | None = None,
                    units: str = "mm", rules: bool | Deck = True, max_edge: float | None = None,
                    step_parts: bool = False, review: bool = False, workshop: bool = False) -> BuildOutputs:
    """Build ``design`` into ``out_dir`` (see :func:`build_outputs` for the options).

    With ``review``, the review is made before anything is written, so a review that fails
    (no EGL on the machine) leaves no build folder either."""
    from .exporters.atomic import check_writable_target
    from .units import check_file_units

    check_file_units(units)
    check_writable_target(Path(out_dir), force)  # fail before the expensive build
    with _helper(("cadquery",)) as helper:  # the helper needs no trimesh: this process loads it after the fork
        outputs, picture = _build_outputs(design, tolerances or DEFAULT_TOLERANCES, units, rules, max_edge,
                                          step_parts, review, helper, workshop)
        _write_outputs(outputs, Path(out_dir), force, helper, picture)
    return outputs


def check_in_memory(design: Design, deck: Deck | None = None, tolerances: Tolerances | None = None,
                    with_fixes: bool = True) -> CheckResult:
    """``opener-cad check``'s work: :func:`opener_cad.rules.check_design` (build in memory, measure,
    judge), with the solids' measures taken by a helper process while this one meshes, when it may."""
    from .build import build_result
    from .mesh.remesh import dem_mesh, mesh_from_arrays
    from .parts import PART_NAMES, build_parts
    from .rules import check_build_measured, check_design

    tolerances = tolerances or DEFAULT_TOLERANCES
    with _helper(("cadquery", "trimesh")) as helper:  # the helper meshes too
        if helper is None:
            return check_design(design, deck, tolerances, with_fixes)
        meshing = helper.submit(_helper_meshes, design, tolerances, HELPER_MESHES_IN_CHECK)
        measuring = helper.submit(_solid_measures, design, tolerances)
        parts = build_parts(design)
        meshes = {name: dem_mesh(solid, tolerances) for name, solid in parts.items()
                  if name not in HELPER_MESHES_IN_CHECK}
        meshes.update({name: mesh_from_arrays(*arrays) for name, arrays in helper.result(meshing).items()})
        result = build_result(design, parts, {name: meshes[name] for name in PART_NAMES}, tolerances)
        return check_build_measured(result, helper.result(measuring), deck, with_fixes)


#: The parts a check's helper meshes (it measures the solids besides; this process meshes the rest):
#: about a fifth of the meshing, which evens out the two processes' work for the default design.
HELPER_MESHES_IN_CHECK = ("disk_right",)


@contextlib.contextmanager
def _helper(libraries: tuple[str, ...]) -> Iterator[Helper | None]:
    """A helper process for the second core, or None when this process may not fork one (see
    :mod:`opener_cad.helper`); ended and reaped when the block ends, however it ends.

    ``libraries`` are imported before the fork, so that both processes have them at no cost
    (CadQuery always; trimesh, and scipy with it, when the helper meshes)."""
    import importlib

    for name in libraries:
        importlib.import_module(name)
    helper = Helper.start()
    try:
        yield helper
    finally:
        if helper is not None:
            helper.close()


# the helper's calls (module-level functions: they are sent to it by reference)

_helper_parts: dict = {}  # design -> its parts, built once by the helper's first call that needs them


def _parts_in_helper(design: Design):
    """``design``'s parts, as the helper's calls share them (built on first use)."""
    from .parts import build_parts

    if design not in _helper_parts:
        _helper_parts.clear()
        _helper_parts[design] = build_parts(design)
    return _helper_parts[design]


def _helper_meshes(design: Design, tolerances: Tolerances, names: tuple[str, ...]) -> dict:
    """``{name: (vertices, faces)}``: the DEM-quality meshes of ``design``'s parts ``names``."""
    from .mesh.remesh import dem_mesh, mesh_arrays

    parts = _parts_in_helper(design)
    return {name: mesh_arrays(dem_mesh(parts[name], tolerances)) for name in names}


def _solid_measures(design: Design, tolerances: Tolerances):
    """The exact measures of ``design``'s solids (:func:`~opener_cad.rules.measures.solid_measures`)."""
    from .rules import solid_measures

    return solid_measures(design, _parts_in_helper(design), tolerances)


def _load_plotting() -> None:
    """Import matplotlib (for :func:`_furrow_png`) while the caller meshes."""
    from matplotlib.backends import backend_agg  # noqa: F401
    from matplotlib import figure  # noqa: F401


def _furrow_png(furrow, design: Design) -> bytes:
    """furrow.png of a design's furrow, rendered in memory (also in the helper, which has no BuildResult)."""
    from .exporters.png import png_bytes
    from .plots import furrow_figure

    return png_bytes(furrow_figure(furrow, design))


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


def workshop_build_folder(folder: Path, force: bool = False, deck: Deck | None = None) -> tuple[Path, dict[str, bytes]]:
    """Write ``folder/workshop/`` from what a build wrote into ``folder`` (the exact solids of opener.step, the
    design, the report's exact masses; nothing is built again), with the general tolerances of ``deck``
    (default: the default deck's); returns (the folder, its files). All or nothing, as the review's."""
    from .exporters.atomic import check_writable_target, write_folder
    from .workshop.folder import make_workshop, source_from_report

    source = read_build_folder(Path(folder))  # refuse a folder that is no build first
    target = Path(folder) / WORKSHOP_DIR
    check_writable_target(target, force)
    files = make_workshop(source_from_report(source.design, source.layout, source.solids, source.report,
                                             general_tolerance(deck))).files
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
