"""What a review is made from: a design's solids, meshes and report, from memory or from a build folder.

:func:`source_from_build` takes a build made in this process (nothing is built
again); :func:`opener_cad.pipeline.read_build_folder` reads one back from what
``opener-cad build`` wrote.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from ..design import Design
from ..layout import Layout

if TYPE_CHECKING:  # CadQuery and trimesh are loaded by the build
    import cadquery as cq
    from trimesh import Trimesh

    from ..build import BuildResult


@dataclass(frozen=True)
class ReviewSource:
    """One design as its review sees it (lengths in mm)."""

    design: Design
    layout: Layout
    solids: dict[str, cq.Solid]  # part -> placed exact solid
    meshes: dict[str, Trimesh]  # part -> the mesh the build exported
    report: dict  # report.json's content (rules: the verdicts with their points)
    furrow_png: bytes  # the furrow plot
    folder: Path | None = None  # the build folder, when read from one

    @property
    def rules(self) -> list:
        return list(self.report.get("rules") or [])


def mesh_of_corners(corners) -> Trimesh:
    """A trimesh (vertices merged) of triangle corners (3k, 3) as a binary STL stores them."""
    import numpy as np
    import trimesh

    corners = np.asarray(corners, dtype=float)
    return trimesh.Trimesh(vertices=corners, faces=np.arange(len(corners)).reshape(-1, 3), process=True)


def source_from_build(result: BuildResult, report: dict, furrow_png: bytes) -> ReviewSource:
    """The review source of a build made in this process: its :class:`~opener_cad.build.BuildResult`,
    its report.json and its furrow plot (PNG bytes)."""
    return ReviewSource(result.design, result.parts.layout, dict(result.parts.items()), dict(result.meshes),
                        report, furrow_png)
