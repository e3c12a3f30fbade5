"""The seed furrow: eq. 20 beside the width of the placed mesh, sliced at every height.

The furrow is what the opener sweeps as it travels along x; its cross-section
is the projection onto the y-z plane of every part below the soil surface. Its
width at height z is the y-extent of the horizontal slice of all the placed
meshes at that height, outer face to outer face (docs/frame.md, "The furrow").

The two widths are reported side by side and never forced to agree: the mesh
width at the surface is two to three times b, because below the surface the
disks are widest where they leave the soil at the rear.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from .design import Design
from .frame import eq20_width
from .tolerances import DEFAULT_TOLERANCES, Tolerances


@dataclass(frozen=True)
class FurrowResult:
    """Furrow figures of one design (mm, mm^2)."""

    eq20_width_mm: float
    surface_width_mm: float  # slice at z = 0
    bottom_width_mm: float  # slice one profile step above z = -h
    area_mm2: float  # integral of w(z) dz from -h to 0 (trapezoid rule on the profile)
    profile_mm: np.ndarray  # (n, 2): z, width; z from -h (+ one deflection) to 0 in steps of ``step_mm``
    step_mm: float

    @property
    def ratio(self) -> float:
        """Mesh width at the surface over eq. 20's b."""
        return self.surface_width_mm / self.eq20_width_mm

    def to_report(self) -> dict:
        return {
            "eq20_width_mm": self.eq20_width_mm,
            "surface_width_mm": self.surface_width_mm,
            "bottom_width_mm": self.bottom_width_mm,
            "surface_to_eq20_ratio": self.ratio,
            "area_mm2": self.area_mm2,
            "profile_step_mm": self.step_mm,
            "profile_mm": [[float(z), float(w)] for z, w in self.profile_mm],
        }


def profile_heights(depth: float, step: float, bottom_offset: float = 0.0) -> np.ndarray:
    """Heights -h, -h + step, ..., 0 (mm); the last one is exactly the soil surface.

    The first height is raised by ``bottom_offset``: the mesh lies up to one
    deflection inside the exact surface, so a slice at exactly z = -h would miss
    the disks' lowest points.
    """
    # n steps up from -h, the last one shorter where the steps do not divide h; every height but the
    # last lies at least a round-off (1e-9 step) below the surface, and the last is put on it
    n = int(np.ceil(depth / step - 1e-9))
    z = -depth + step * np.arange(n + 1)
    z[-1] = 0.0
    z[0] = min(z[0] + bottom_offset, (z[0] + z[1]) / 2 if len(z) > 1 else z[0])
    return z


def slice_widths(meshes: Mapping[str, object], heights: np.ndarray) -> np.ndarray:
    """y-extent (mm) of the horizontal slice of all ``meshes`` together at each height (0 where empty).

    Only the triangles that reach below the highest height are sliced.
    """
    import trimesh

    heights = np.asarray(heights, dtype=float)
    top = heights.max()
    low = np.full(len(heights), np.inf)
    high = np.full(len(heights), -np.inf)
    for mesh in meshes.values():
        zmin = mesh.triangles[:, :, 2].min(axis=1)
        keep = zmin <= top
        if not keep.any():
            continue
        sub = mesh.submesh([np.nonzero(keep)[0]], append=True, repair=False)
        lines, _, _ = trimesh.intersections.mesh_multiplane(
            sub, plane_origin=[0.0, 0.0, 0.0], plane_normal=[0.0, 0.0, 1.0], heights=heights)
        for i, seg in enumerate(lines):
            if len(seg):
                ys = seg[:, :, 1]
                low[i] = min(low[i], ys.min())
                high[i] = max(high[i], ys.max())
    widths = high - low
    widths[~np.isfinite(widths)] = 0.0
    return widths


def furrow_figures(design: Design, meshes: Mapping[str, object],
                   tolerances: Tolerances = DEFAULT_TOLERANCES) -> FurrowResult:
    """eq. 20 and the sliced mesh widths for the placed ``meshes`` of ``design``."""
    step = tolerances.profile_step
    z = profile_heights(design.depth, step, bottom_offset=tolerances.mesh_deflection)
    w = slice_widths(meshes, z)
    area = float(np.sum((w[1:] + w[:-1]) / 2 * np.diff(z)))
    bottom = float(w[1]) if len(w) > 1 else float(w[0])
    return FurrowResult(
        eq20_width_mm=float(eq20_width(design.disk_diameter, design.disk_angle, design.convergence_angle)),
        surface_width_mm=float(w[-1]), bottom_width_mm=bottom, area_mm2=area,
        profile_mm=np.column_stack([z, w]), step_mm=step,
    )
