"""The part drawings: every dimension in the SVG's text is the design's value or its closed form (derived here
from the parameters and the sampled disk of tests/oracles.py), a changed design changes them, the title
block says what the part is, and parts.pdf has one page per part."""

from __future__ import annotations

import hashlib
import io
import math

import numpy as np
import pytest

from oracles import placed_left_disk
from review_helpers import SVG_NS, number_in, svg_root
from workshop_helpers import outputs_of

OTHER = {"disk_diameter": 380.0, "disk_angle": 16.5, "convergence_angle": 70.0, "depth": 45.0,
         "disk_thickness": 5.0, "disk_bevel_width": 10.0, "disk_edge_thickness": 1.5, "hub_diameter": 100.0,
         "hub_length": 35.0, "bore_diameter": 35.0, "axle_diameter": 30.0, "bracket_thickness": 12.0,
         "bracket_boss_diameter": 70.0, "flange_thickness": 14.0, "flange_width": 110.0,
         "seed_baffle_thickness": 18.0, "seed_baffle_top_length": 70.0, "seed_baffle_outlet_length": 35.0,
         "soil_baffle_thickness": 8.0, "soil_baffle_clearance": 7.0, "bolt_spacing_x": 140.0,
         "bolt_spacing_y": 50.0, "bolt_hole_diameter": 11.0}
DESIGNS = [({}, "default"), (OTHER, "other")]
#: The drawings write two decimals; the sampled disk (20000 points a circle) is within 1e-4 mm.
TEXT_TOL = 0.005 + 2e-4


def expected(design) -> dict:
    """Every drawn dimension by sheet and quantity, from the parameters and docs/frame.md's closed forms."""
    from opener_cad.layout import AXLE_PROUD_MM

    D, phi, beta = design.disk_diameter, math.radians(design.disk_angle), math.radians(design.convergence_angle)
    c, n, m, hull = placed_left_disk(design, n=20000)
    top_z, front_x = hull[:, 2].max(), hull[:, 0].max()
    axle = c - n * (c[1] / n[1])  # both axes cross y = 0 there
    flange_bottom = top_z + design.flange_clearance
    rear = axle[0] - design.bracket_boss_diameter / 2
    x0 = rear - design.seed_baffle_top_length
    x1 = front_x + design.soil_baffle_clearance + design.soil_baffle_width
    grow = max(design.bolt_spacing_x + 3 * design.bolt_hole_diameter - (x1 - x0), 0.0) / 2
    length = x1 - x0 + 2 * grow
    return {
        "disk": {"disk_diameter": D, "hub_diameter": design.hub_diameter, "bore_diameter": design.bore_diameter,
                 "hub_length": design.hub_length, "disk_thickness": design.disk_thickness,
                 "disk_edge_thickness": design.disk_edge_thickness, "disk_bevel_width": design.disk_bevel_width},
        "bracket": {"bracket_plate_width": design.bracket_boss_diameter,
                    "bracket_boss_radius": design.bracket_boss_diameter / 2,
                    "bracket_plate_height": flange_bottom - axle[2], "flange_length": length,
                    "plate_from_flange_end": rear - (x0 - grow), "flange_thickness": design.flange_thickness,
                    "bolt_spacing_x": design.bolt_spacing_x, "bolt_spacing_y": design.bolt_spacing_y,
                    "flange_width": design.flange_width, "bolt_offset_x": (length - design.bolt_spacing_x) / 2,
                    "bolt_hole_diameter": design.bolt_hole_diameter, "bracket_thickness": design.bracket_thickness,
                    "axle_diameter": design.axle_diameter,
                    "axle_length": np.linalg.norm(c - axle) + design.disk_thickness + design.hub_length
                    + AXLE_PROUD_MM,
                    "axle_plan_angle": math.degrees(math.atan(math.sin(beta) * math.tan(phi / 2))),
                    "axle_lean_angle": math.degrees(math.asin(math.cos(beta) * math.sin(phi / 2)))},
        "seed_baffle": {"seed_baffle_thickness": design.seed_baffle_thickness,
                        "seed_baffle_top_length": design.seed_baffle_top_length,
                        "seed_baffle_outlet_length": design.seed_baffle_outlet_length,
                        "seed_baffle_height": flange_bottom + design.depth - design.seed_baffle_outlet_height},
        "soil_baffle": {"soil_baffle_thickness": design.soil_baffle_thickness,
                        "soil_baffle_length": x1 - (axle[0] + design.bracket_boss_diameter / 2),
                        "soil_baffle_height": flange_bottom - (m[2] + design.soil_baffle_lift),
                        "soil_cut_radius": D / 2 + design.soil_baffle_clearance},
    }


def texts(svg: bytes, attribute: str) -> dict:
    """{value of ``data-<attribute>``: text} of every text of a sheet that has the attribute."""
    root = svg_root(svg)
    return {t.get(f"data-{attribute}"): t.text for t in root.findall(f".//svg:text[@data-{attribute}]", SVG_NS)}


def drawn(svg: bytes) -> dict:
    return texts(svg, "quantity")


@pytest.mark.parametrize("changes, label", DESIGNS, ids=[d[1] for d in DESIGNS])
def test_every_dimension_is_the_designs(changes, label):
    outputs = outputs_of(changes)
    expect = expected(outputs.design)
    for sheet, values in expect.items():
        found = drawn(outputs.workshop[f"{sheet}.svg"])
        assert set(found) == set(values), (sheet, set(found) ^ set(values))
        for key, text in found.items():
            value = number_in(text.split("⌀")[-1].replace("R", "", 1) if "⌀" in text or text.startswith("R")
                              else text)
            assert value == pytest.approx(values[key], abs=TEXT_TOL), (sheet, key, text, values[key])
    disk = drawn(outputs.workshop["disk.svg"])
    assert disk["disk_diameter"].startswith("⌀") and disk["bore_diameter"].startswith("⌀")
    assert drawn(outputs.workshop["bracket.svg"])["bolt_hole_diameter"].startswith("4× ⌀")


def test_a_changed_design_changes_the_drawings():
    a, b = outputs_of({}), outputs_of(OTHER)
    for sheet in ("disk", "bracket", "seed_baffle", "soil_baffle"):
        da, db = drawn(a.workshop[f"{sheet}.svg"]), drawn(b.workshop[f"{sheet}.svg"])
        assert [k for k in da if da[k] != db[k]], sheet


def fields(svg: bytes) -> dict:
    return texts(svg, "field")


@pytest.mark.parametrize("changes, label", DESIGNS, ids=[d[1] for d in DESIGNS])
def test_title_blocks(changes, label):
    outputs = outputs_of(changes)
    d, report = outputs.design, outputs.report
    sha = hashlib.sha256(d.to_toml().encode("utf-8")).hexdigest()
    for sheet, part, quantity in (("disk", "disk_left", "2"), ("bracket", "bracket", "1"),
                                  ("seed_baffle", "seed_baffle", "1"), ("soil_baffle", "soil_baffle", "1")):
        f = fields(outputs.workshop[f"{sheet}.svg"])
        assert f["design"] == d.name and f["sha256"] == sha and f["quantity"] == quantity
        assert f["mass"] == f"{report['parts'][part]['mass_kg']:.3f} kg"
        assert f["general_tolerance"] == "ISO 2768-m"
        assert "steel" in f["material"] and f["projection"].startswith("first angle")
        a, b = f["scale"].split(":")
        assert float(a) / float(b) in (1.0, 0.5, 0.2, 0.1, 0.05)
        root = svg_root(outputs.workshop[f"{sheet}.svg"])
        assert len(root.findall(".//svg:path[@class='visible']", SVG_NS)) >= 8  # every view's outline


def test_the_deck_sets_the_general_tolerances(tmp_path):
    from opener_cad.design import Design
    from opener_cad.errors import RuleDeckError
    from opener_cad.pipeline import general_tolerance
    from opener_cad.rules import load_deck

    deck = tmp_path / "fine.toml"
    deck.write_text('format = 1\nextends = "default"\ngeneral_tolerance = "ISO 2768-fH"\n')
    loaded = load_deck(str(deck))
    assert general_tolerance(loaded) == "ISO 2768-fH"
    assert general_tolerance(True) == "ISO 2768-m" and general_tolerance(False) == "ISO 2768-m"
    child = tmp_path / "child.toml"
    child.write_text(f'format = 1\nextends = "{deck.name}"\n')
    assert load_deck(str(child)).general_tolerance == "ISO 2768-fH"  # inherited
    bad = tmp_path / "bad.toml"
    bad.write_text('format = 1\n\ngeneral_tolerance = "DIN 7168"\n')
    with pytest.raises(RuleDeckError) as err:
        load_deck(str(bad))
    assert err.value.line == 3 and "ISO 2768" in str(err.value)
    from opener_cad.workshop.folder import make_workshop, source_from_report

    outputs = outputs_of({})
    r = outputs.result
    files = make_workshop(source_from_report(Design(), r.parts.layout, dict(r.parts.items()), outputs.report,
                                             loaded.general_tolerance)).files
    assert fields(files["disk.svg"])["general_tolerance"] == "ISO 2768-fH"


def test_parts_pdf_has_one_page_per_part_of_the_sheets_size():
    from pypdf import PdfReader

    from opener_cad.review.sheet import SHEETS

    outputs = outputs_of({})
    pages = PdfReader(io.BytesIO(outputs.workshop["parts.pdf"])).pages
    assert len(pages) == 4
    for page, sheet in zip(pages, ("disk", "bracket", "seed_baffle", "soil_baffle")):
        W, H = SHEETS[svg_root(outputs.workshop[f"{sheet}.svg"]).get("data-sheet")]
        assert float(page.mediabox.width) == pytest.approx(W * 72 / 25.4, abs=0.5)
        assert float(page.mediabox.height) == pytest.approx(H * 72 / 25.4, abs=0.5)
        assert "ISO 2768-m" in page.extract_text()


@pytest.mark.parametrize("changes", [{}, OTHER, {"disk_diameter": 800.0, "depth": 60.0}],
                         ids=["default", "other", "D800"])
def test_views_stay_inside_the_frame_and_clear_of_the_title_block(changes):
    from review_helpers import path_points, text_boxes

    from opener_cad.review.sheet import SHEETS
    from opener_cad.workshop.drawing import NOTES_H, TITLE_H, TITLE_W

    outputs = outputs_of(changes)
    for sheet in ("disk", "bracket", "seed_baffle", "soil_baffle"):
        root = svg_root(outputs.workshop[f"{sheet}.svg"])
        W, H = SHEETS[root.get("data-sheet")]
        block = (W - 10 - TITLE_W, H - 10 - TITLE_H - NOTES_H)  # the title block and the notes above it
        for group in root.findall("svg:g", SVG_NS):
            if group.get("id") in ("frame", "title-block", "notes"):
                continue
            pts = path_points(group)
            if len(pts):
                assert pts[:, 0].min() >= 20 and pts[:, 1].min() >= 10, (sheet, group.get("id"))
                assert pts[:, 0].max() <= W - 10 and pts[:, 1].max() <= H - 10, (sheet, group.get("id"))
                assert not ((pts[:, 0] > block[0]) & (pts[:, 1] > block[1])).any(), (sheet, group.get("id"))
        for text, group, lo, hi in text_boxes(root):
            assert lo[0] >= 20 and lo[1] >= 10 and hi[0] <= W - 10 and hi[1] <= H - 10, (sheet, text)
