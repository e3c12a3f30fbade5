"""The bill of materials: masses are the report's exact ones, quantities and stock are the parts' (read here
from the solids and the cutting files), the fasteners follow ISO 273 and the count of the holes."""

from __future__ import annotations

import csv
import io

import pytest

from workshop_helpers import outputs_of

OTHER = {"disk_diameter": 380.0, "disk_thickness": 5.0, "bore_diameter": 36.0, "axle_diameter": 30.0,
         "hub_length": 35.0, "flange_thickness": 14.0, "bolt_hole_diameter": 17.5, "bolt_spacing_y": 55.0}


@pytest.mark.parametrize("hole, thread, series, exact", [
    (13.0, "M12", "fine", True), (13.5, "M12", "medium", True), (14.5, "M12", "coarse", True),
    (11.0, "M10", "medium", True), (9.0, "M8", "medium", True), (17.5, "M16", "medium", True),
    (24.0, "M22", "medium", True),  # M20's coarse hole too: the larger thread
    (12.2, "M10", "coarser than coarse", False), (13.2, "M12", "between fine and medium", False),
    (1.0, None, None, None), (60.0, None, None, None)])
def test_iso_273_reads_a_hole_back_to_its_thread(hole, thread, series, exact):
    from opener_cad.workshop.fasteners import bolt_for_hole

    bolt = bolt_for_hole(hole)
    if thread is None:
        assert bolt is None
    else:
        assert (bolt.thread, bolt.series, bolt.exact) == (thread, series, exact)


def rows_by_part(rows, word):
    found = [r for r in rows if r["part"].startswith(word)]
    assert len(found) == 1, (word, [r["part"] for r in rows])
    return found[0]


@pytest.mark.parametrize("changes", [{}, OTHER], ids=["default", "other"])
def test_masses_are_the_reports_and_quantities_the_parts(changes):
    import ezdxf.bbox

    outputs = outputs_of(changes)
    report, d = outputs.report, outputs.design
    rows = report["bom"]
    parts = report["parts"]
    disk = rows_by_part(rows, "disk")
    assert disk["quantity"] == 2 and disk["mass_each_kg"] == parts["disk_left"]["mass_kg"]
    assert disk["mass_total_kg"] == parts["disk_left"]["mass_kg"] + parts["disk_right"]["mass_kg"]
    for word, part in (("bracket", "bracket"), ("seed baffle", "seed_baffle"), ("soil baffle", "soil_baffle")):
        row = rows_by_part(rows, word)
        assert row["quantity"] == 1 and row["mass_each_kg"] == row["mass_total_kg"] == parts[part]["mass_kg"]
    made = sum(r["mass_total_kg"] for r in rows if r["mass_total_kg"] is not None)
    assert made == pytest.approx(sum(p["mass_kg"] for p in parts.values()), rel=1e-12)
    # stock: the plate's thickness and the cutting file's extents, read back with ezdxf
    import ezdxf

    for word, key, thickness in (("seed baffle", "seed_baffle", d.seed_baffle_thickness),
                                 ("soil baffle", "soil_baffle", d.soil_baffle_thickness)):
        doc = ezdxf.read(io.StringIO(outputs.workshop[f"{key}.dxf"].decode("utf-8")))
        box = ezdxf.bbox.extents(e for e in doc.modelspace() if e.dxf.layer == "CUT")
        w, h = box.size.x, box.size.y
        fmt = lambda v: f"{v:.2f}".rstrip("0").rstrip(".")  # noqa: E731
        assert rows_by_part(rows, word)["stock"] == f"{fmt(thickness)} mm plate, cut {fmt(w)} × {fmt(h)} mm"
    assert f"{d.disk_thickness:g} mm plate, blank ⌀{d.disk_diameter:g}" in disk["stock"]
    assert f"hub from ⌀{d.hub_diameter:g} mm round bar, {d.hub_length:g} mm long" in disk["stock"]
    assert f"2 × ⌀{d.axle_diameter:g} mm round bar" in rows_by_part(rows, "bracket")["stock"]


@pytest.mark.parametrize("changes, thread, series", [({}, "M12", "fine"), (OTHER, "M16", "medium")],
                         ids=["default", "other"])
def test_fasteners_and_bushes_are_inferred_from_the_holes_and_the_bore(changes, thread, series):
    outputs = outputs_of(changes)
    d, rows = outputs.design, outputs.report["bom"]
    bracket = outputs.result.parts["bracket"]
    # the holes through the flange, counted on the solid: vertical cylinders of the hole's radius
    from OCP.BRepAdaptor import BRepAdaptor_Surface

    holes = [f for f in bracket.Faces() if f.geomType() == "CYLINDER" and abs(f.normalAt().z) < 1e-9
             and abs(2 * BRepAdaptor_Surface(f.wrapped).Cylinder().Radius() - d.bolt_hole_diameter) < 1e-9]
    assert len(holes) == 4
    bolts, nuts, washers = (rows_by_part(rows, w) for w in ("hexagon head bolt", "hexagon nut", "plain washer"))
    assert bolts["quantity"] == nuts["quantity"] == len(holes) and washers["quantity"] == 2 * len(holes)
    assert thread in bolts["part"] and thread in nuts["part"] and f"ISO 273 {series} series" in bolts["note"]
    bush = rows_by_part(rows, "plain bush")
    assert bush["quantity"] == 2
    assert f"⌀{d.axle_diameter:g}/⌀{d.bore_diameter:g} × {d.disk_thickness + d.hub_length:g} mm" in bush["part"]
    for r in (bolts, nuts, washers, bush):
        assert r["inferred"] is True and r["mass_each_kg"] is None
    assert not any(r["inferred"] for r in rows if r["mass_each_kg"] is not None)


def test_bom_csv_report_md_and_the_review_page_hold_the_bill():
    from opener_cad.report import report_markdown
    from opener_cad.review.html import design_page
    from opener_cad.review.source import ReviewSource

    outputs = outputs_of({})
    rows = outputs.report["bom"]
    table = list(csv.DictReader(io.StringIO(outputs.workshop["bom.csv"].decode("utf-8"))))
    assert [r["part"] for r in table] == [r["part"] for r in rows]
    assert float(table[0]["mass_each_kg"]) == pytest.approx(rows[0]["mass_each_kg"], rel=1e-9)
    assert table[4]["inferred"] == "True" and table[0]["inferred"] == "False"
    md = report_markdown(outputs.report)
    assert "## Bill of materials" in md
    assert f"| 1 | {rows[0]['part']} | 2 |" in md and f"{rows[0]['mass_total_kg']:.3f} kg" in md
    r = outputs.result
    source = ReviewSource(r.design, r.parts.layout, dict(r.parts.items()), dict(r.meshes), outputs.report, b"")
    images = {k: b"" for k in ("iso", "front", "side", "top", "section", "furrow")}
    page = design_page(source, images, {k: k for k in images}, "", b"<svg/>", "", {})
    assert 'id="bom-table"' in page and "ISO 4017 M12" in page
