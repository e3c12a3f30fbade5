"""The bill of materials: what to make (the parts, with their stock) and what to buy (what the model implies).

:func:`bill_of_materials` reads the plates flattened from the B-rep (their thickness and
cut size), the disk's and the bracket's features (hub, bore, stub axles) and the parts'
exact masses (OCCT, steel of 7865 kg/m^3: the report's own figures); it returns rows as
plain dicts, for report.json, report.md, the review page and ``workshop/bom.csv``. Rows
the model only implies (bolts, nuts and washers for the flange's holes, the plain bushes
between axle and bore) say ``inferred`` and why. Pure.
"""

from __future__ import annotations

from typing import Mapping

import numpy as np

from ..exporters.dxf import Circle
from .fasteners import ISO_273_SOURCE, bolt_for_hole, thread_diameter
from .features import axle_features, disk_features
from .grades import BAR_STEEL, material_of

#: The columns of bom.csv and of the tables, in order.
COLUMNS = ("item", "part", "quantity", "material", "stock", "mass_each_kg", "mass_total_kg", "inferred", "note")
HEADINGS = ("item", "part", "qty", "material and grade", "stock", "mass each", "mass in all", "inferred", "note")


def mm(v: float) -> str:
    """A length for the bill: two decimals, no trailing zeros."""
    text = f"{v:.2f}".rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def plate_stock(plate) -> str:
    w, h = plate.cut_size_mm
    return f"{mm(plate.thickness_mm)} mm plate, cut {mm(w)} × {mm(h)} mm"


def _row(item, part, quantity, material, stock, each, note="", inferred=False) -> dict:
    return {"item": item, "part": part, "quantity": quantity, "material": material, "stock": stock,
            "mass_each_kg": each, "mass_total_kg": None if each is None else each * quantity,
            "inferred": inferred, "note": note}


def bill_of_materials(solids: Mapping[str, object], layout, plates: Mapping[str, object],
                      masses: Mapping[str, float]) -> list[dict]:
    """The rows of the bill (see the module's docstring); ``masses``: part -> exact mass (kg)."""
    f = layout.frame
    disk = disk_features(solids["disk_left"], f.centre_left, f.normal_left)
    axles = [axle_features(solids["bracket"], n) for n in (f.normal_left, f.normal_right)]
    flange = plates["flange"]
    rows = []

    def material(part):
        m = material_of(part)
        return f"{m.name}, {m.grade}"

    blank = plates["disk_blank"]
    rows.append(_row(1, "disk (left and right, identical)", 2, material("disk_left"),
                     f"{mm(blank.thickness_mm)} mm plate, blank ⌀{mm(disk.diameter)} (cut {mm(blank.cut_size_mm[0])} "
                     f"× {mm(blank.cut_size_mm[1])} mm); hub from ⌀{mm(disk.hub_diameter)} mm round bar, "
                     f"{mm(disk.hub_length)} mm long", masses["disk_left"],
                     f"bevel {mm(disk.bevel_width)} mm wide ground on the outer face to a "
                     f"{mm(disk.edge_land)} mm land"))
    rows[-1]["mass_total_kg"] = masses["disk_left"] + masses["disk_right"]
    axle = axles[0]
    rows.append(_row(2, "bracket (welded: plate, flange, 2 stub axles)", 1, material("bracket"),
                     f"plate: {plate_stock(plates['bracket_plate'])}; flange: {plate_stock(flange)}; "
                     f"stub axles: 2 × ⌀{mm(axle.diameter)} mm round bar ({BAR_STEEL.grade}), "
                     f"{mm(axle.length)} mm from the plate's mid-plane", masses["bracket"]))
    rows.append(_row(3, "seed baffle", 1, material("seed_baffle"), plate_stock(plates["seed_baffle"]),
                     masses["seed_baffle"]))
    rows.append(_row(4, "soil baffle", 1, material("soil_baffle"), plate_stock(plates["soil_baffle"]),
                     masses["soil_baffle"]))

    # bought: what the flange's holes and the disks' bores imply
    # the round holes: contours of one full circle each
    holes = [round(2 * loop.entities[0].radius, 6) for loop in flange.holes
             if len(loop.entities) == 1 and isinstance(loop.entities[0], Circle)]
    for d in sorted(set(holes)):
        count = holes.count(d)
        bolt = bolt_for_hole(d)
        if bolt is None:
            continue
        why = f"{count} × ⌀{mm(d)} mm holes in the flange; {bolt.text()} ({ISO_273_SOURCE})"
        size = thread_diameter(bolt.thread)
        rows.append(_row(len(rows) + 1, f"hexagon head bolt ISO 4017 {bolt.thread} × length to suit, "
                         "property class 8.8", count, "steel, 8.8", "bought", None,
                         f"{why}; length: the flange's {mm(flange.thickness_mm)} mm + the frame's + the nut",
                         inferred=True))
        rows.append(_row(len(rows) + 1, f"hexagon nut ISO 4032 {bolt.thread}, property class 8", count,
                         "steel, 8", "bought", None, why, inferred=True))
        rows.append(_row(len(rows) + 1, f"plain washer ISO 7089 {mm(size)}, 200 HV", 2 * count, "steel, 200 HV",
                         "bought", None, f"{why}; one under the head, one under the nut", inferred=True))
    bore_length = disk.thickness + disk.hub_length
    rows.append(_row(len(rows) + 1, f"plain bush ⌀{mm(axle.diameter)}/⌀{mm(disk.bore)} × {mm(bore_length)} mm", 2,
                     "sintered bronze or copper alloy (ISO 4379 bushes), oil-impregnated", "bought", None,
                     f"one per disk: the ⌀{mm(axle.diameter)} mm stub axle turns in the ⌀{mm(disk.bore)} mm bore, "
                     f"{mm(bore_length)} mm long (disk and hub); match the size to a catalogue",
                     inferred=True))
    return rows


def bom_rows_text(rows) -> list[list[str]]:
    """The rows as table cells (report.md, the review page): masses to three decimals, '-' where none."""
    def kg(v):
        return "-" if v is None else f"{v:.3f} kg"
    return [[str(r["item"]), r["part"], str(r["quantity"]), r["material"], r["stock"], kg(r["mass_each_kg"]),
             kg(r["mass_total_kg"]), "inferred" if r["inferred"] else "", r["note"]] for r in rows]


def total_mass(rows) -> float:
    """The made parts' mass in all (kg): the bought items have none in the model."""
    return float(np.sum([r["mass_total_kg"] for r in rows if r["mass_total_kg"] is not None]))


def bom_of_parts(parts, masses: Mapping[str, float]) -> list[dict]:
    """The bill of ``parts`` (:class:`opener_cad.parts.Parts`, placed and exact) with their ``masses`` (kg)."""
    from .plates import opener_plates

    solids = dict(parts.items())
    return bill_of_materials(solids, parts.layout, opener_plates(solids, parts.layout), masses)
