"""What a review is made from: a design's solids, meshes and report, from memory or from a build folder.

:func:`source_from_build` takes a build made in this process (nothing is built
again); :func:`source_from_folder` reads what ``opener-cad build`` wrote:
``design.toml``, ``report.json`` (with the rule verdicts and their points),
``opener.step`` (the exact solids, by part name), ``furrow.png`` and the part
meshes that ``manifest.json`` lists (read by :mod:`opener_cad.dem.folder`, in the
units it states). Reading only; nothing is written here.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from ..errors import BuildFolderError
from ..parts import PART_NAMES

REPORT_FILE = "report.json"
DESIGN_FILE = "design.toml"
STEP_FILE = "opener.step"
FURROW_FILE = "furrow.png"


@dataclass(frozen=True)
class ReviewSource:
    design: object  # opener_cad.design.Design
    layout: object  # opener_cad.layout.Layout
    solids: dict  # part -> CadQuery solid, mm
    meshes: dict  # part -> trimesh, mm
    report: dict  # report.json's content (rules: the verdicts with their points)
    furrow_png: bytes  # the furrow plot
    folder: Path | None = None  # the build folder, when read from one

    @property
    def rules(self) -> list:
        return list(self.report.get("rules") or [])


def mesh_of_corners(corners):
    """A trimesh (vertices merged) of triangle corners (3k, 3) as a binary STL stores them."""
    import numpy as np
    import trimesh

    corners = np.asarray(corners, dtype=float)
    return trimesh.Trimesh(vertices=corners, faces=np.arange(len(corners)).reshape(-1, 3), process=True)


def source_from_build(result, report: dict, furrow_png: bytes) -> ReviewSource:
    """The review source of a build made in this process: its :class:`~opener_cad.build.BuildResult`,
    its report.json and its furrow plot (PNG bytes)."""
    return ReviewSource(result.design, result.parts.layout, dict(result.parts.items()), dict(result.meshes),
                        report, furrow_png)


def source_from_folder(folder: Path) -> ReviewSource:
    """The review source of a build folder; a :class:`BuildFolderError` names what is missing."""
    from ..dem.folder import load_manifest, part_points
    from ..design import load_design_file
    from ..exporters.step import read_assembly_step

    folder = Path(folder)
    if not folder.is_dir():
        raise BuildFolderError(str(folder), "not a folder (give a build folder or a design file)")
    report_path = folder / REPORT_FILE
    if not report_path.is_file():
        raise BuildFolderError(str(folder), f"no {REPORT_FILE}: not a complete build folder "
                                            "(build it with 'opener-cad build' first)")
    try:
        report = json.loads(report_path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise BuildFolderError(str(report_path), f"cannot be read as JSON ({exc})") from None
    missing = [n for n in (DESIGN_FILE, STEP_FILE, FURROW_FILE) if not (folder / n).is_file()]
    if missing:
        raise BuildFolderError(str(folder), f"missing {', '.join(missing)}: not a complete build folder")
    manifest = load_manifest(folder)  # and every part file it lists
    design = load_design_file(str(folder / DESIGN_FILE))  # a DesignFileError names the file and line
    solids = read_assembly_step(folder / STEP_FILE)
    absent = [n for n in PART_NAMES if n not in solids]
    if absent:
        raise BuildFolderError(str(folder / STEP_FILE), f"has no part named {', '.join(absent)}")
    points = part_points(folder, manifest)
    absent = [n for n in PART_NAMES if n not in points]
    if absent:
        raise BuildFolderError(str(folder / "manifest.json"), f"lists no part named {', '.join(absent)}")
    from ..layout import opener_layout  # rebuilt from the design, as the build made it

    return ReviewSource(design, opener_layout(design), {n: solids[n] for n in PART_NAMES},
                        {n: mesh_of_corners(points[n]) for n in PART_NAMES}, report,
                        (folder / FURROW_FILE).read_bytes(), folder)
