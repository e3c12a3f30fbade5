"""The build: design -> parts -> meshes -> mesh quality, mass properties and furrow, in memory.

:func:`build_design` is pure: it touches no file and imports nothing from the
layers above it (rules, DEM, report); :mod:`opener_cad.pipeline` checks the rules,
assembles the report and the manifest and hands everything to the exporters.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from .design import Design
from .furrow import FurrowResult, furrow_figures
from .mesh.mass import MassProperties, mass_properties
from .mesh.quality import MeshQuality, stored_quality
from .parts import Parts
from .tolerances import DEFAULT_TOLERANCES, Tolerances
from .units import check_file_units

if TYPE_CHECKING:  # trimesh is imported when the meshes are made
    from trimesh import Trimesh


@dataclass(frozen=True)
class BuildResult:
    """Everything built for one design, in memory (lengths in mm)."""

    design: Design
    tolerances: Tolerances
    units: str  # the units the mesh files will be written in ('mm' or 'm')
    parts: Parts  # the placed solids and their layout
    meshes: dict[str, Trimesh]  # part -> DEM-quality mesh (mm)
    quality: dict[str, MeshQuality]  # part -> its mesh as the STL in ``units`` stores it
    mass: dict[str, MassProperties]  # part -> exact mass properties (OCCT), steel
    furrow: FurrowResult


def mesh_parts(parts: Parts, tolerances: Tolerances = DEFAULT_TOLERANCES,
               max_edge: float | None = None) -> dict[str, Trimesh]:
    """``{name: trimesh}`` of the placed parts, the meshes every export and figure uses.

    DEM-quality meshes (:mod:`opener_cad.mesh.remesh`): OCCT's tessellation within the
    deflection, its slivers re-triangulated, so every exported STL passes LIGGGHTS'
    checks; ``max_edge`` (mm, None: no limit) caps every triangle edge.
    """
    from .mesh.remesh import dem_mesh

    return {name: dem_mesh(solid, tolerances, max_edge) for name, solid in parts.items()}


def build_design(design: Design, tolerances: Tolerances = DEFAULT_TOLERANCES, units: str = "mm",
                 max_edge: float | None = None) -> BuildResult:
    """Build the parts, mesh them, judge the meshes, integrate the masses and slice the furrow."""
    from .parts import build_parts

    check_file_units(units)
    parts = build_parts(design)
    return build_result(design, parts, mesh_parts(parts, tolerances, max_edge), tolerances, units)


def build_result(design: Design, parts: Parts, meshes: dict[str, Trimesh],
                 tolerances: Tolerances = DEFAULT_TOLERANCES, units: str = "mm") -> BuildResult:
    """The rest of :func:`build_design` once the parts are built and meshed (``meshes`` as
    :func:`mesh_parts` makes them, in the order of the parts): judge the meshes, integrate
    the masses, slice the furrow."""
    check_file_units(units)
    return BuildResult(
        design=design, tolerances=tolerances, units=units, parts=parts, meshes=meshes,
        quality={name: stored_quality(mesh, tolerances, units) for name, mesh in meshes.items()},
        mass={name: mass_properties(solid) for name, solid in parts.items()},
        furrow=furrow_figures(design, meshes, tolerances),
    )
