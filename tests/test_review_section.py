"""The section at the seed baffle's tightest point shows the clearance that 'opener-cad check' reports."""

from __future__ import annotations

import json

import numpy as np
import pytest
from typer.testing import CliRunner

from review_helpers import FAILING, build_of, number_in, review_of


def check_json(args) -> dict:
    from opener_cad.cli import app

    res = CliRunner().invoke(app, ["check", "--format", "json", *args])
    assert res.exit_code in (0, 1), res.output
    return json.loads(res.stdout)


def figure_texts(fig) -> list[str]:
    return [t.get_text() for t in fig.findobj(lambda a: hasattr(a, "get_text")) if t.get_text()]


@pytest.mark.parametrize("changes, args, status", [
    ({}, [], "pass"),
    (FAILING, ["--seed-baffle-thickness", "24 mm"], "fail"),
], ids=["default", "seed-baffle-24mm"])
def test_section_shows_the_clearance_check_reports(changes, args, status):
    review = review_of(changes)
    record = json.loads(review.files["section.json"])
    checked = {r["id"]: r for r in check_json(args)["rules"]}
    # the binding clearance: the seed-baffle clearance rule with the least margin over its minimum
    candidates = [r for r in checked.values() if r["measure"].startswith("clearance.seed_baffle.")
                  and r["min"] is not None and r.get("points_mm")]
    binding = min(candidates, key=lambda r: r["value"] - r["min"])
    assert record["rule"] == binding["id"] == "seed_baffle.disk_clearance"
    assert record["status"] == binding["status"] == status
    assert record["value_mm"] == pytest.approx(binding["value"], abs=1e-9)
    assert np.allclose(record["points_mm"], binding["points_mm"], atol=1e-9)
    # the words drawn in the picture are the record's label: the value to 4 digits and the limit
    label = record["label"]
    assert label in figure_texts(review.section.figure)
    assert number_in(label) == pytest.approx(binding["value"], abs=5e-4 * max(1, abs(binding["value"])))
    assert "limit ≥ 1.6 mm" in label
    assert ("FAILS" in label) == (status == "fail")
    assert record["colour"] == ("#c62828" if status == "fail" else "#1b5e20")
    # the label in the picture is drawn in that colour
    from matplotlib.colors import to_hex

    drawn = [t for t in review.section.figure.findobj(lambda a: hasattr(a, "get_text")) if t.get_text() == label]
    assert to_hex(drawn[0].get_color()) == record["colour"]


def test_section_plane_holds_the_measured_segment_in_true_length():
    review = review_of(FAILING)
    record = json.loads(review.files["section.json"])
    p, q = (np.array(x) for x in record["points_mm"])
    plane = record["plane"]
    n, o = np.array(plane["normal"]), np.array(plane["origin"])
    assert abs((p - o) @ n) < 1e-9 and abs((q - o) @ n) < 1e-9
    assert abs(n[2]) < 1e-12  # a vertical plane
    a, b = (np.array(x) for x in record["points_in_plane_mm"])
    assert np.linalg.norm(a - b) == pytest.approx(record["value_mm"], abs=1e-9)
    # u = 0 on the plane of symmetry; the picture's v is z
    assert a[1] == pytest.approx(p[2], abs=1e-9)


def test_section_cuts_show_the_seed_baffle_at_its_thickness():
    """The cut faces come from the exact solids: the seed baffle's section is its thickness wide."""
    from matplotlib.collections import PolyCollection

    from opener_cad.parts import PART_COLOURS

    for changes in ({}, FAILING):
        review = review_of(changes)
        ax = review.section.figure.axes[0]
        orange = [c for c in ax.collections if isinstance(c, PolyCollection)
                  and np.allclose(c.get_facecolor()[0][:3], PART_COLOURS["seed_baffle"])]
        assert orange, "no cut face of the seed baffle"
        u = np.vstack([p.vertices for c in orange for p in c.get_paths()])[:, 0]
        t = build_of(changes).design.seed_baffle_thickness
        n = np.array(json.loads(review.files["section.json"])["plane"]["normal"])
        # the plane meets the baffle's faces y = +-t/2 at u = +-t/2 / cos(angle between u and y)
        width = t / np.sqrt(1 - n[1] ** 2)
        assert np.ptp(u) == pytest.approx(width, abs=1e-6)


def test_a_build_without_rules_gets_an_unannotated_section_and_says_so():
    from opener_cad.design import Design
    from opener_cad.pipeline import build_outputs

    review = build_outputs(Design(), rules=False, review=True).review
    record = json.loads(review["section.json"])
    assert record["rule"] is None and record["label"] == ""
    html = review["index.html"].decode()
    assert "No design rules were checked in this build." in html and 'id="rule-table"' not in html


def test_the_section_without_a_verdict_draws_no_clearance():
    from opener_cad.parts import PART_COLOURS
    from opener_cad.review.section import section_view

    result = build_of({})
    section = section_view(dict(result.parts.items()), PART_COLOURS, result.design, None)
    assert section.annotation["rule"] is None and section.annotation["label"] == ""
    assert not any("clearance" in t for t in figure_texts(section.figure))
