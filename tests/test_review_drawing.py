"""The drawing: its dimensions are the design's values (read back from the SVG's text), its views are the
exact projections at the sheet's scale, and the PDF is one page of the sheet's size."""

from __future__ import annotations

import io
import json
import math
import re

import numpy as np
import pytest

from oracles import placed_left_disk
from review_helpers import (SVG_NS, build_of, exact_view_bounds, number_in, path_points, review_of, svg_root,
                            text_boxes)

OTHER = {"disk_diameter": 380.0, "disk_angle": 16.5, "convergence_angle": 70.0, "depth": 45.0,
         "seed_baffle_thickness": 18.0, "seed_baffle_outlet_height": 15.0, "bolt_spacing_x": 140.0,
         "bolt_spacing_y": 50.0, "bolt_hole_diameter": 11.0}
DESIGNS = [({}, "default"), (OTHER, "other")]
#: Sheet extents against the exact projection (model mm): lines are discretised within 0.02 mm and
#: coordinates written to 0.001 sheet mm.
EXTENT_TOL_MM = 0.05


def expected_values(design) -> dict:
    """Every dimension's value, from geometry.md's closed forms and the sampled oracle (not the package)."""
    D, phi, beta, h = design.disk_diameter, design.disk_angle, design.convergence_angle, design.depth
    _, _, m, _ = placed_left_disk(design, n=20000)
    return {
        "disk_diameter": D, "disk_angle": phi, "convergence_angle": beta, "depth": h,
        "eq20_width": D * (1 - math.cos(math.radians(beta))) * math.sin(math.radians(phi / 2)),
        "m_above_bottom": m[2] + h, "m_above_surface": m[2],
        "seed_baffle_thickness": design.seed_baffle_thickness,
        "seed_outlet_height": design.seed_baffle_outlet_height,
        "bolt_spacing_x": design.bolt_spacing_x, "bolt_spacing_y": design.bolt_spacing_y,
        "bolt_hole_diameter": design.bolt_hole_diameter,
    }


def sheet_scale(root) -> float:
    """The scale the title block states ('1:2' -> 0.5)."""
    field = root.find(".//svg:text[@data-field='scale']", SVG_NS)
    a, b = re.fullmatch(r"(\d+(?:\.\d+)?):(\d+(?:\.\d+)?)", field.text.strip()).groups()
    return float(a) / float(b)


@pytest.mark.parametrize("changes, label", DESIGNS, ids=[d[1] for d in DESIGNS])
def test_dimensions_are_the_design_values(changes, label):
    design = build_of(changes).design
    root = svg_root(review_of(changes).files["drawing.svg"])
    texts = root.findall(".//svg:text[@data-quantity]", SVG_NS)
    found = {t.get("data-quantity"): t.text for t in texts}
    expect = expected_values(design)
    assert set(found) == set(expect), set(found) ^ set(expect)
    for key, text in found.items():
        # two decimals at most on the drawing; '4× ⌀13' is four holes of 13 mm
        assert number_in(text.split("⌀")[-1]) == pytest.approx(expect[key], abs=0.005 + 1e-9), (key, text, expect[key])
    assert found["disk_diameter"].startswith("⌀")
    assert found["disk_angle"].startswith("φ") and found["disk_angle"].endswith("°")
    assert found["convergence_angle"].startswith("β") and found["convergence_angle"].endswith("°")
    assert "eq. 20" in found["eq20_width"]
    assert found["bolt_hole_diameter"].startswith("4×")


@pytest.mark.parametrize("changes, label", DESIGNS, ids=[d[1] for d in DESIGNS])
def test_views_are_the_exact_projections_at_the_sheet_scale(changes, label):
    solids = dict(build_of(changes).parts.items())
    root = svg_root(review_of(changes).files["drawing.svg"])
    k = sheet_scale(root)
    boxes = {}
    for name in ("front", "side", "top"):
        group = root.find(f".//svg:g[@id='view-{name}']", SVG_NS)
        eye = [float(v) for v in group.get("data-towards-eye").split()]
        right = [float(v) for v in group.get("data-right").split()]
        x0, y0, x1, y1 = exact_view_bounds(solids, eye, right)
        pts = path_points(group)
        assert len(group.findall("svg:path[@class='hidden']", SVG_NS)) > 10, f"{name}: no hidden lines"
        assert len(group.findall("svg:path[@class='visible']", SVG_NS)) > 10
        width, height = np.ptp(pts[:, 0]) / k, np.ptp(pts[:, 1]) / k
        assert width == pytest.approx(x1 - x0, abs=EXTENT_TOL_MM), name
        assert height == pytest.approx(y1 - y0, abs=EXTENT_TOL_MM), name
        boxes[name] = (pts[:, 0].min(), pts[:, 1].min(), pts[:, 0].max(), pts[:, 1].max())
    # first-angle arrangement: the side view right of the front view at the same heights, the top view
    # below it at the same y
    front, side, top = boxes["front"], boxes["side"], boxes["top"]
    assert side[0] > front[2] and side[1] == pytest.approx(front[1], abs=0.01)
    assert side[3] == pytest.approx(front[3], abs=0.01)
    assert top[1] > front[3] and top[0] == pytest.approx(front[0], abs=0.01)
    assert top[2] == pytest.approx(front[2], abs=0.01)
    # hidden lines are dashed, visible ones are not
    style = root.find("svg:style", SVG_NS).text
    assert re.search(r"path\.hidden \{[^}]*stroke-dasharray", style)
    assert not re.search(r"path\.visible \{[^}]*stroke-dasharray", style)


@pytest.mark.parametrize("changes, label", DESIGNS + [({"disk_diameter": 800.0, "depth": 60.0}, "D800")],
                         ids=[d[1] for d in DESIGNS] + ["D800"])
def test_views_and_title_block_fit_the_sheet_without_overlapping(changes, label):
    from opener_cad.review.sheet import SHEETS

    root = svg_root(review_of(changes).files["drawing.svg"])
    sheet = root.get("data-sheet")
    W, H = SHEETS[sheet]
    assert root.get("width") == f"{W:g}mm" and root.get("height") == f"{H:g}mm"
    assert root.get("viewBox") == f"0 0 {W:g} {H:g}"
    k = sheet_scale(root)
    assert k in (1.0, 0.5, 0.2, 0.1, 0.05)  # ISO 5455 scales
    title = path_points(root.find(".//svg:g[@id='title-block']", SVG_NS))
    tb = (title[:, 0].min(), title[:, 1].min())
    boxes = []
    for group in root.findall(".//svg:g[@class='view']", SVG_NS):
        pts = path_points(group)
        box = (pts[:, 0].min(), pts[:, 1].min(), pts[:, 0].max(), pts[:, 1].max())
        assert box[0] >= 20 and box[1] >= 10 and box[2] <= W - 10 and box[3] <= H - 10, (group.get("id"), box)
        assert box[2] < tb[0] or box[3] < tb[1], f"{group.get('id')} runs into the title block"
        boxes.append(box)
    for i, a in enumerate(boxes):
        for b in boxes[i + 1:]:
            assert a[2] < b[0] or b[2] < a[0] or a[3] < b[1] or b[3] < a[1], "two views overlap"


#: The corners of the paper's ranges (D mm, phi deg, beta deg) and the largest allowed disk.
SHEET_DESIGNS = [{}, OTHER, {"disk_diameter": 400.0, "disk_angle": 20.0, "convergence_angle": 75.0},
                 {"disk_diameter": 320.0, "disk_angle": 10.0, "convergence_angle": 55.0},
                 {"disk_diameter": 800.0, "depth": 60.0}]


@pytest.mark.parametrize("changes", SHEET_DESIGNS, ids=["default", "other", "D400", "D320", "D800"])
def test_every_line_and_text_is_inside_the_frame_and_no_two_texts_collide(changes):
    from opener_cad.review.sheet import SHEETS

    root = svg_root(review_of(changes).files["drawing.svg"])
    W, H = SHEETS[root.get("data-sheet")]
    title = path_points(root.find(".//svg:g[@id='title-block']", SVG_NS))
    tb = (title[:, 0].min(), title[:, 1].min())
    for group in root.findall("svg:g", SVG_NS):
        if group.get("id") in ("frame", "title-block"):
            continue
        pts = path_points(group)
        if len(pts):
            assert pts[:, 0].min() >= 20 and pts[:, 1].min() >= 10, group.get("id")
            assert pts[:, 0].max() <= W - 10 and pts[:, 1].max() <= H - 10, group.get("id")
            assert not ((pts[:, 0] > tb[0]) & (pts[:, 1] > tb[1])).any(), f"{group.get('id')} in the title block"
    boxes = text_boxes(root)
    for text, group, lo, hi in boxes:
        assert lo[0] >= 20 and lo[1] >= 10 and hi[0] <= W - 10 and hi[1] <= H - 10, (text, group)
        if group != "title-block":
            assert hi[0] < tb[0] or hi[1] < tb[1], (text, "in the title block")
    for i, (t1, _, lo1, hi1) in enumerate(boxes):
        for t2, _, lo2, hi2 in boxes[i + 1:]:
            assert not ((lo1 < hi2).all() and (lo2 < hi1).all()), f"{t1!r} and {t2!r} overlap"


def test_the_sheet_is_the_smallest_workshop_sheet_at_the_largest_standard_scale():
    """The default design fits A2 at 1:2 and not A3 there; the paper's largest corner does not fit A2 at 1:2
    and goes to A3 at 1:5. Checked against the views' exact sizes (the B-rep's bounding box)."""
    from opener_cad.review import drawing

    for changes, expect in (({}, ("A2", 0.5)),
                            ({"disk_diameter": 400.0, "disk_angle": 20.0, "convergence_angle": 75.0}, ("A3", 0.2))):
        d = review_of(changes).drawing
        assert (d.sheet.name, d.scale) == expect, changes
        solids = dict(build_of(changes).parts.items())
        height = {n: np.ptp(exact_view_bounds(solids, v.towards_eye, v.right)[1::2])
                  for n, v in (("front", drawing.FRONT), ("top", drawing.TOP))}
        # the front view above the top view at 1:2 needs their heights and the rooms between and around them
        need = (height["front"] + height["top"]) * 0.5 + drawing.TOP_ROOM + drawing.ROW_ROOM + drawing.BOTTOM_ROOM
        assert (need <= 420 - 2 * drawing.BORDER) == (expect == ("A2", 0.5))
        assert need > 297 - 2 * drawing.BORDER  # never A3 at 1:2


def test_title_block_states_design_date_version_scale_units_frame():
    from opener_cad import __version__

    review = review_of()
    root = svg_root(review.files["drawing.svg"])
    fields = {t.get("data-field"): t.text for t in root.findall(".//svg:text[@data-field]", SVG_NS)}
    assert fields["design"] == "default"
    assert re.fullmatch(r"\d{4}-\d{2}-\d{2}", fields["date"])
    assert fields["version"] == f"opener-cad {__version__}"
    assert fields["units"] == "mm, degrees"
    assert "+x travel" in fields["frame"] and "z = 0 soil surface" in fields["frame"]
    assert "first angle" in fields["projection"]


@pytest.mark.parametrize("changes, label", DESIGNS, ids=[d[1] for d in DESIGNS])
def test_pdf_is_one_page_of_the_sheet_size(changes, label):
    from pypdf import PdfReader

    from opener_cad.review.sheet import SHEETS

    review = review_of(changes)
    sheet = svg_root(review.files["drawing.svg"]).get("data-sheet")
    W, H = SHEETS[sheet]
    pdf = PdfReader(io.BytesIO(review.files["drawing.pdf"]))
    assert len(pdf.pages) == 1
    box = pdf.pages[0].mediabox
    assert float(box.width) == pytest.approx(W / 25.4 * 72, abs=0.01)
    assert float(box.height) == pytest.approx(H / 25.4 * 72, abs=0.01)
    text = pdf.pages[0].extract_text()
    scale = svg_root(review.files["drawing.svg"]).find(".//svg:text[@data-field='scale']", SVG_NS).text
    assert scale in text and "first angle" in text


def test_the_figures_docs_review_quotes_are_the_programs():
    """docs/review.md's sheet decision and section label, derived again here (so that the page cannot drift)."""
    from docs import ROOT
    from opener_cad.review import drawing

    page = " ".join((ROOT / "docs" / "review.md").read_text(encoding="utf-8").split())
    d = review_of().drawing
    assert (d.sheet.name, d.scale) == ("A2", 0.5) and "**A2 at 1:2**" in page
    solids = dict(build_of({}).parts.items())
    size = {n: exact_view_bounds(solids, v.towards_eye, v.right) for n, v in (("front", drawing.FRONT),
                                                                               ("top", drawing.TOP))}
    front_w, front_h = size["front"][2] - size["front"][0], size["front"][3] - size["front"][1]
    top_h = size["top"][3] - size["top"][1]
    assert f"front view is {front_w:.0f} mm wide and {front_h:.1f} mm high" in page
    assert f"the top view {top_h:.1f} mm deep" in page
    assert f"{(front_h + top_h) / 2:.0f} mm of height at 1:2" in page
    rooms = drawing.TOP_ROOM + drawing.ROW_ROOM + drawing.BOTTOM_ROOM
    assert f"the {rooms:.0f} mm their dimensions take {(front_h + top_h) / 2 + rooms:.0f} mm" in page
    corner = {"disk_diameter": 400.0, "disk_angle": 20.0, "convergence_angle": 75.0}
    c = exact_view_bounds(dict(build_of(corner).parts.items()), drawing.FRONT.towards_eye, drawing.FRONT.right)
    assert f"({c[3] - c[1]:.1f} mm high)" in page and review_of(corner).drawing.sheet.name == "A3"
    label = " ".join(json.loads(review_of().files["section.json"])["label"].split())
    assert f"`{label}`" in page
