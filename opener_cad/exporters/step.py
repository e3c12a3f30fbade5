"""STEP export of the assembly (part names and colours, millimetres) and of single parts."""

from __future__ import annotations

from pathlib import Path
from typing import Mapping

from .atomic import atomic_path


def assembly_of(solids: Mapping[str, object], colours: Mapping[str, tuple[float, float, float]], name: str):
    """A CadQuery assembly of the placed solids, each named and coloured."""
    import cadquery as cq

    assy = cq.Assembly(name=name)
    for part, solid in solids.items():
        assy.add(solid, name=part, color=cq.Color(*colours[part], 1.0))
    return assy


def write_assembly_step(path: Path, solids: Mapping[str, object],
                        colours: Mapping[str, tuple[float, float, float]], name: str = "opener") -> None:
    """Write the assembly to ``path`` as STEP AP214 in millimetres.

    OCCT writes to a path: :func:`~.atomic.atomic_path` gives it a temporary one.
    """
    with atomic_path(path) as tmp:
        assembly_of(solids, colours, name).export(str(tmp), "STEP")


def write_part_step(path: Path, solid) -> None:
    """One part as STEP (mm)."""
    import cadquery as cq

    with atomic_path(path) as tmp:
        cq.exporters.export(cq.Workplane().add(solid), str(tmp), "STEP")


def read_assembly_step(path: Path) -> dict:
    """``{part name: solid}`` read back from an assembly STEP file (for round-trip checks)."""
    import cadquery as cq

    assy = cq.Assembly.importStep(str(path))
    out = {}
    for name, child in assy.traverse():
        if child.obj is not None and child is not assy:
            shape = child.obj if isinstance(child.obj, cq.Shape) else child.obj.val()
            out[name] = shape.moved(child.loc) if child.loc is not None else shape
    return out
