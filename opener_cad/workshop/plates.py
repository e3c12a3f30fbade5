"""The plates of constant thickness a workshop cuts, each flattened from its part's exact B-rep (pure).

Five plates: the disk's blank (before the bevel is ground and the hub is fitted: the
disk's flat inner face, rim to bore), the bracket's plate (its face at y = -t/2: the
outline; where the stub axle leaves that face is a weld seat, marked, not cut), the
bracket's flange (its top face: the outline and the bolt holes), the seed baffle and the
soil baffle (their faces at y = -t/2). The plane each face lies in comes from the layout
the part was built from; the face itself, its edges and the plate's thickness (the
distance to the opposite face) are read from the solid.

:func:`cutting_file` turns a plate into the DXF exporter's record.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from ..exporters.dxf import CuttingFile
from .features import holes_along
from .flat import FlatFace, FlatLoop, flatten, planar_face, plate_thickness
from .grades import material_of


@dataclass(frozen=True)
class Plate:
    """One plate to cut, flattened."""

    key: str  # the DXF file's stem
    part: str  # the part (report name) it is cut for
    title: str
    quantity: int
    thickness_mm: float  # measured on the solid
    flat: FlatFace
    holes: tuple[FlatLoop, ...]  # inner contours to cut
    marks: tuple[FlatLoop, ...]  # inner curves to mark (weld seats)
    notes: tuple[str, ...] = ()

    @property
    def cut_size_mm(self) -> tuple[float, float]:
        return self.flat.size_mm

    @property
    def material(self):
        return material_of(self.part)


def _y_plate(solid, thickness_guess: float, what: str):
    """The face at y = -t/2 of a plate in the plane of symmetry, seen from the opener's right (X travel, Y up)."""
    face = planar_face(solid, (0.0, -1.0, 0.0), (0.0, -thickness_guess / 2, 0.0), what)
    return face, (1.0, 0.0, 0.0), (0.0, 0.0, 1.0)


def opener_plates(solids: Mapping[str, object], layout) -> dict[str, Plate]:
    """The five plates of the opener, by key, flattened from ``solids`` (placed, as built) laid out by ``layout``."""
    f, d = layout.frame, layout.design
    out: dict[str, Plate] = {}

    def add(key, part, title, quantity, solid, face, x, y, holes: bool, notes=()):
        flat = flatten(face, x, y)
        out[key] = Plate(key, part, title, quantity, plate_thickness(solid, face), flat,
                         flat.inner if holes else (), () if holes else flat.inner, tuple(notes))

    disk = solids["disk_left"]
    n = np.asarray(f.normal_left, dtype=float)
    x = np.asarray(f.rotation_left, dtype=float)[:, 0]
    face = planar_face(disk, -n, f.centre_left, "disk blank")
    add("disk_blank", "disk_left", "disk blank", 2, disk, face, x, np.cross(-n, x), True,
        ["blank of the disk before the bevel is ground and the hub is fitted: the inner face, flat to the rim"])

    bracket = solids["bracket"]
    face, x, y = _y_plate(bracket, d.bracket_thickness, "bracket plate")
    add("bracket_plate", "bracket", "bracket plate", 1, bracket, face, x, y, False,
        ["marked (not cut): where the stub axle is welded on this face"])
    face = planar_face(bracket, (0.0, 0.0, 1.0), (0.0, 0.0, layout.flange_top_z), "flange")
    add("flange", "bracket", "bracket flange", 1, bracket, face, (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), True)

    seed = solids["seed_baffle"]
    face, x, y = _y_plate(seed, d.seed_baffle_thickness, "seed baffle")
    add("seed_baffle", "seed_baffle", "seed baffle", 1, seed, face, x, y, True)

    soil = solids["soil_baffle"]
    face, x, y = _y_plate(soil, d.soil_baffle_thickness, "soil baffle")
    cuts = holes_along(soil, f.normal_left) + holes_along(soil, f.normal_right)
    notes = []
    if cuts:
        tilt = math.degrees(math.acos(min(1.0, abs(float(cuts[0].axis[1])))))
        notes += [f"curved edges: the rim clearance cylinders, R{cuts[0].radius:.2f} mm about each disk axis,",
                  f"{tilt:.2f} deg off square to the plate; cut square along this contour (its face at y = -t/2)"]
    add("soil_baffle", "soil_baffle", "soil baffle", 1, soil, face, x, y, True, notes)
    return out


def cutting_file(plate: Plate, design_name: str, design_sha256: str) -> CuttingFile:
    """The DXF record of ``plate``: its contours to cut, its marks, and what it is, as text and properties."""
    m = plate.material
    w, h = plate.cut_size_mm
    props = {"PART": plate.title, "DESIGN": design_name, "DESIGN_SHA256": design_sha256,
             "MATERIAL": f"{m.name}, {m.grade}", "THICKNESS": f"{plate.thickness_mm:.2f} mm",
             "QUANTITY": str(plate.quantity), "CUT_SIZE": f"{w:.2f} x {h:.2f} mm", "UNITS": "mm",
             "FRAME": plate.flat.frame.to_text() + " (opener frame, docs/frame.md)"}
    text = (f"{plate.title.upper()}  x{plate.quantity}  design {design_name}",
            f"{m.name} {m.grade}, {plate.thickness_mm:.2f} mm plate, cut size {w:.2f} x {h:.2f} mm",
            f"layer CUT: {1 + len(plate.holes)} closed contours (outer + {len(plate.holes)} holes); "
            f"layer MARK: text{' and weld seats' if plate.marks else ''}",
            *plate.notes, f"design sha256 {design_sha256}")
    return CuttingFile(contours=(plate.flat.outer.entities,) + tuple(h.entities for h in plate.holes),
                       marks=tuple(m.entities for m in plate.marks), text=text, properties=props)
