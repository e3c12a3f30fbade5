"""The clearance measures' bookkeeping, against hand derivations (issue 13's survivors of
opener_cad/rules/measures.py: _box_gap, mirrored, _pair and clearance_measures).

_box_gap and _pair are checked on axis-aligned boxes whose gaps are known by hand; mirrored on
points flipped by hand; clearance_measures on the default design, its records named as the
catalogue names them and its calls to the exact clearance read back."""

from __future__ import annotations

import dataclasses
import math
from types import SimpleNamespace

import cadquery as cq
import numpy as np
import pytest

import opener_cad.rules.measures as measures
from opener_cad.build import build_design
from opener_cad.design import Design
from opener_cad.rules.clearance import PairClearance
from opener_cad.rules.measures import _box_gap, _Context, _pair, clearance_measures, mirrored


def box(x0, y0, z0, dx=10.0, dy=10.0, dz=10.0) -> cq.Solid:
    return cq.Solid.makeBox(dx, dy, dz, cq.Vector(x0, y0, z0))


# ---------------------------------------------------------------------------- _box_gap

@pytest.mark.parametrize("offset, gap", [
    ((13.0, 0.0, 0.0), 3.0), ((-14.0, 0.0, 0.0), 4.0),   # b beyond a in +x, in -x
    ((0.0, 15.0, 0.0), 5.0), ((0.0, -16.0, 0.0), 6.0),   # in +y, in -y
    ((0.0, 0.0, 17.0), 7.0), ((0.0, 0.0, -18.0), 8.0),   # in +z, in -z
    ((0.0, 12.0, 19.0), 9.0),                            # apart in y and z: the larger gap
])
def test_box_gap_of_boxes_apart_in_each_direction(offset, gap):
    # two 10 mm cubes, b offset from a: along that axis the gap is |offset| - 10 (by hand)
    a, b = box(0, 0, 0), box(*offset)
    assert _box_gap(a, b) == pytest.approx(gap, abs=1e-3)
    assert _box_gap(b, a) == pytest.approx(gap, abs=1e-3)


def test_box_gap_of_overlapping_boxes_is_minus_the_least_overlap():
    # b overlaps a by 10-7 = 3 in x, 10-2 = 8 in y, 10-4 = 6 in z: the lower bound is -3
    a, b = box(0, 0, 0), box(7, 2, 4)
    assert _box_gap(a, b) == pytest.approx(-3.0, abs=1e-3)


# ---------------------------------------------------------------------------- mirrored

def test_mirrored_flips_y_of_every_point_and_renames():
    pc = PairClearance("seed_baffle", "disk_left", 2.5, (1.0, 2.0, 3.0), (4.0, 5.0, 6.0),
                       points=(((1.0, 2.0, 3.0), (4.0, 5.0, 6.0)), ((7.0, -8.0, 9.0), (1.5, 0.0, -2.5))))
    m = mirrored(pc, "seed_baffle", "disk_right")
    assert (m.a, m.b, m.distance) == ("seed_baffle", "disk_right", 2.5)
    assert m.point_a == (1.0, -2.0, 3.0) and m.point_b == (4.0, -5.0, 6.0)
    assert m.points == (((1.0, -2.0, 3.0), (4.0, -5.0, 6.0)), ((7.0, 8.0, 9.0), (1.5, -0.0, -2.5)))


# ---------------------------------------------------------------------------- _pair

def pair_ctx(known, contact=0.1):
    """A stand-in of the measuring context: the left disk's plate is the cube at the origin, its hub
    the cube at x = 100."""
    pieces = SimpleNamespace(plate=lambda side: box(0, 0, 0), hub=lambda side: box(100, 0, 0))
    return SimpleNamespace(tolerances=SimpleNamespace(contact=contact), known=known, pieces=pieces)


FACES = {"left": None, "right": None}


def test_pair_far_from_both_pieces_is_the_nearer_known_clearance_under_the_part_name():
    part = box(50, 0, 0)  # 40 mm from the plate, 40 mm from the hub
    known = {("bracket", "disk_left", "plate"): PairClearance("bracket", "disk_left", 40.0, (50, 0, 0), (10, 0, 0)),
             ("bracket", "disk_left", "hub"): PairClearance("bracket", "disk_left", 41.0, (60, 0, 0), (100, 0, 0))}
    pc = _pair(pair_ctx(known), "bracket", part, "disk_left", box(0, 0, 0), FACES)
    assert (pc.a, pc.b, pc.distance) == ("bracket", "disk_left", 40.0)


def test_pair_with_only_the_hub_known_and_the_part_in_the_plate_measures_the_overlap():
    # the part overlaps the plate cube by 5 x 10 x 10 mm (by hand); the hub is known far
    part = box(5, 0, 0)
    known = {("bracket", "disk_left", "hub"): PairClearance("bracket", "disk_left", 85.0, (15, 0, 0), (100, 0, 0))}
    pc = _pair(pair_ctx(known), "bracket", part, "disk_left", box(0, 0, 0), FACES)
    assert pc.a == "bracket" and pc.b == "disk_left"
    assert pc.distance == pytest.approx(0.0, abs=1e-6)
    assert pc.overlap_volume == pytest.approx(500.0, rel=1e-6)


def test_pair_with_only_the_plate_known_and_the_part_in_the_hub_measures_the_overlap():
    # the part overlaps the hub cube by 4 x 10 x 10 mm (by hand); the plate is known far
    part = box(94, 0, 0)
    known = {("bracket", "disk_left", "plate"): PairClearance("bracket", "disk_left", 84.0, (94, 0, 0), (10, 0, 0))}
    pc = _pair(pair_ctx(known), "bracket", part, "disk_left", box(100, 0, 0), FACES)
    assert pc.a == "bracket"
    assert pc.distance == pytest.approx(0.0, abs=1e-6)
    assert pc.overlap_volume == pytest.approx(400.0, rel=1e-6)


@pytest.fixture
def pair_calls(monkeypatch):
    """The calls of measures.measure_pair, each (args, kwargs), while the real one still answers them."""
    seen = []
    real = measures.measure_pair

    def spy(*args, **kwargs):
        seen.append((args, kwargs))
        return real(*args, **kwargs)

    monkeypatch.setattr(measures, "measure_pair", spy)
    return seen


def test_pair_measures_with_the_contact_distance_of_the_tolerances(pair_calls):
    seen = pair_calls
    part = box(5, 0, 0)
    pc = _pair(pair_ctx({}, contact=0.25), "bracket", part, "disk_left", box(0, 0, 0), FACES)
    assert pc.a == "bracket"
    (args, kwargs), = seen
    contact = args[4] if len(args) > 4 else kwargs["contact"]
    assert contact == 0.25


# ---------------------------------------------------------------------------- clearance_measures

@pytest.fixture(scope="module")
def built():
    return build_design(Design())


def run(built, mirror_symmetric=True):
    ctx = _Context(built.design, built.parts, built.tolerances, mirror_symmetric)
    clearance_measures(ctx)
    return ctx


GROUPS = [("seed_baffle", "disk", "disk"), ("seed_baffle", "hub", "hub"), ("bracket", "disk", "disk"),
          ("bracket", "hub", "hub"), ("soil_baffle", "rim", "disk")]


def test_clearance_records_name_their_parts_and_state(built):
    ms = run(built).measures
    for part, other, target in GROUPS:
        for side in ("left", "right"):
            m = ms[f"clearance.{part}.{other}_{side}"]
            assert m.parts == (part, f"{target}_{side}")
            assert m.value > built.tolerances.contact  # the default design is clear everywhere
            assert m.note == "clear" and m.detail["state"] == "clear"
    assert ms["clearance.seed_baffle.closed_form"].parts == ("seed_baffle", "disk_left")
    assert ms["clearance.seed_baffle.closed_form_error"].parts == ("seed_baffle", "disk_left")


def test_symmetric_clearances_measure_the_left_side_only_with_each_piece_face(built, pair_calls):
    from opener_cad.rules.solids import piece_face

    seen = pair_calls
    run(built, mirror_symmetric=True)
    assert [(a[0], a[2]) for a, _ in seen] == [(p, f"{t}_left") for p, _, t in GROUPS]
    for (args, kwargs), piece in zip(seen, ["plate", "hub", "plate", "hub", "plate"]):
        face = kwargs["inner_face"]
        for got, want in zip(face, piece_face(built.parts.layout.frame, "left", piece)):
            assert np.allclose(got, want)
        assert args[4] == built.tolerances.contact


def test_the_nearer_side_is_reported(built, monkeypatch):
    # a stand-in exact clearance: the right side 1 mm nearer than the left
    def fake(a, sa, b, sb, contact, inner_face=None):
        d = 5.0 if b.endswith("right") else 6.0
        return PairClearance(a, b, d, (0.0, 0.0, 0.0), (d, 0.0, 0.0))

    monkeypatch.setattr(measures, "measure_pair", fake)
    ms = run(built, mirror_symmetric=False).measures
    for part, other, target in GROUPS:
        m = ms[f"clearance.{part}.{other}"]
        assert m.value == 5.0 and m.parts == (part, f"{target}_right")


def test_closed_form_record_has_its_corner_and_foot_and_hinge_distance(built):
    ms = run(built).measures
    m = ms["clearance.seed_baffle.closed_form"]
    corner, foot = m.points
    # the foot is that of the perpendicular from the corner on the inner-face plane: their distance
    # is the corner's distance to the plane, the closed form's value
    assert len(corner) == 3 and len(foot) == 3
    assert math.dist(corner, foot) == pytest.approx(abs(m.value), abs=1e-6)
    assert m.detail["hinge_distance_mm"] > 0 and m.detail["valid"] is True


def test_an_inapplicable_closed_form_says_so(built, monkeypatch):
    real = measures.seed_baffle_closed_form
    monkeypatch.setattr(measures, "seed_baffle_closed_form",
                        lambda layout: dataclasses.replace(real(layout), valid=False))
    ms = run(built).measures
    err = ms["clearance.seed_baffle.closed_form_error"]
    assert err.value is None
    assert "does not apply" in err.note
    assert ms["clearance.seed_baffle.closed_form_error"].parts == ("seed_baffle", "disk_left")
