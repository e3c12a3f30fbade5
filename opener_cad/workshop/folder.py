"""Every file of ``workshop/``, in memory: one drawing per part (SVG, and all in parts.pdf), one DXF per plate,
bom.csv. :func:`make_workshop` returns them as bytes; :mod:`opener_cad.pipeline` writes them (one staged
folder, renamed into place when complete)."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from typing import Mapping

from ..exporters.dxf import dxf_bytes
from ..exporters.pdf import pdf_pages_bytes
from ..exporters.tables import csv_text
from .bom import COLUMNS, bill_of_materials
from .plates import cutting_file, opener_plates
from .sheets import SheetSource, part_drawings

PARTS_PDF = "parts.pdf"
BOM_CSV = "bom.csv"


def design_sha256(design) -> str:
    """The sha256 of the design file a build writes (``design.toml``, :meth:`Design.to_toml`)."""
    return hashlib.sha256(design.to_toml().encode("utf-8")).hexdigest()


@dataclass(frozen=True)
class WorkshopSource:
    """One design as the workshop sees it: its solids (placed, exact), layout, exact masses (kg by part)."""

    design: object
    layout: object
    solids: Mapping[str, object]
    masses: Mapping[str, float]
    general_tolerance: str = "ISO 2768-m"
    date: str = ""
    version: str = ""


@dataclass
class Workshop:
    files: dict  # name -> bytes, in the order listed
    drawings: list = field(default_factory=list)  # opener_cad.workshop.drawing.PartDrawing
    plates: dict = field(default_factory=dict)  # key -> opener_cad.workshop.plates.Plate
    bom: list = field(default_factory=list)  # the rows


def source_from_report(design, layout, solids, report: Mapping, general_tolerance: str) -> WorkshopSource:
    """The workshop's source of a build: its solids, and the exact masses, date and version of its report.json."""
    masses = {name: float(p["mass_kg"]) for name, p in report["parts"].items()}
    return WorkshopSource(design, layout, solids, masses, general_tolerance, str(report.get("created", ""))[:10],
                          str(report.get("tool", {}).get("version", "")))


def make_workshop(source: WorkshopSource) -> Workshop:
    """The drawings, cutting files and bill of materials of ``source``."""
    from ..review.sheet import sheet_figure, svg_text

    d = source.design
    sha = design_sha256(d)
    plates = opener_plates(source.solids, source.layout)
    bom = bill_of_materials(source.solids, source.layout, plates, source.masses)
    drawings = part_drawings(SheetSource(d, source.layout, source.solids, plates, source.masses,
                                         source.general_tolerance, sha, source.date, source.version))
    files = {PARTS_PDF: pdf_pages_bytes([sheet_figure(dr.sheet) for dr in drawings],
                                        {"Title": f"opener-cad workshop drawings of '{d.name}'",
                                         "Creator": f"opener-cad {source.version}"})}
    for dr in drawings:
        files[f"{dr.key}.svg"] = svg_text(dr.sheet).encode("utf-8")
    for key, plate in plates.items():
        files[f"{key}.dxf"] = dxf_bytes(cutting_file(plate, d.name, sha))
    files[BOM_CSV] = csv_text(COLUMNS, [[r[c] for c in COLUMNS] for r in bom]).encode("utf-8")
    return Workshop(files, drawings, plates, bom)

