"""Exact clearance and interference (opener_cad/rules/clearance.py) on solids whose answer is known by hand.

Boxes a known distance apart, touching face to face, and poking into each other corner first (the
depth is the corner's distance to the nearest face of the other box); a plate with a bore, pierced by
a block and by an axle through the bore (how far the block reaches past the inner face; the axle is not
counted). Small OCCT solids: the whole file runs in a second or two.
"""

from __future__ import annotations

import cadquery as cq
import numpy as np
import pytest

from opener_cad.rules.clearance import (PairClearance, common, depth_past_inner_face, distance, measure_pair,
                                        overlap_depth)

EXACT = 1e-7  # mm: OCCT's confusion tolerance


def cube(x0, y0, z0, size=10.0):
    return cq.Solid.makeBox(size, size, size, cq.Vector(x0, y0, z0))


def test_boxes_apart_have_their_gap_and_the_points_on_the_facing_faces():
    a, b = cube(0, 0, 0), cube(13.5, 2, -4)
    d, pts = distance(a, b)
    assert d == pytest.approx(3.5, abs=EXACT)
    for pa, pb in pts:
        assert pa[0] == pytest.approx(10, abs=EXACT) and pb[0] == pytest.approx(13.5, abs=EXACT)
    pc = measure_pair("a", a, "b", b)
    assert (pc.a, pc.b, pc.state, pc.interferes) == ("a", "b", "clear", False)
    assert pc.clearance == pytest.approx(3.5, abs=EXACT)
    assert pc.overlap_volume == 0 and pc.depth == 0
    assert pc.point_a[0] == pytest.approx(10, abs=EXACT) and pc.point_b[0] == pytest.approx(13.5, abs=EXACT)
    assert len(pc.points) == len(pts) >= 1


def test_boxes_face_to_face_are_in_contact_without_overlap():
    pc = measure_pair("a", cube(0, 0, 0), "b", cube(10, 3, 3))
    assert pc.state == "contact" and not pc.interferes
    assert pc.distance == pytest.approx(0, abs=EXACT) and pc.clearance == pytest.approx(0, abs=EXACT)
    assert pc.overlap_volume == pytest.approx(0, abs=1e-6)
    assert pc.point_a[0] == pytest.approx(10, abs=EXACT)
    assert len(pc.points) >= 1


def test_a_gap_within_the_contact_distance_is_checked_for_overlap_and_stays_clear():
    pc = measure_pair("a", cube(0, 0, 0), "b", cube(10.25, 0, 0), contact=0.5)
    assert pc.state == "clear"  # not overlapping, and 0.25 mm apart: its own distance decides the state
    assert pc.distance == pytest.approx(0.25, abs=EXACT) and pc.overlap_volume == pytest.approx(0, abs=1e-9)


@pytest.mark.parametrize("poke", [0.5, 2.0, 3.0])
def test_a_corner_poking_in_reports_its_depth_and_the_overlap_volume(poke):
    a, b = cube(0, 0, 0), cube(10 - poke, 10 - poke, 10 - poke)
    _, volume = common(a, b)
    assert volume == pytest.approx(poke**3, rel=1e-9)
    pc = measure_pair("a", a, "b", b)
    assert pc.interferes and pc.state == "interference"
    assert pc.overlap_volume == pytest.approx(poke**3, rel=1e-9)
    assert pc.depth == pytest.approx(poke, abs=EXACT)
    assert pc.clearance == pytest.approx(-poke, abs=EXACT)
    # the deepest point is a corner of one box inside the other, the nearest point on the other's face
    deep, near = np.array(pc.point_a), np.array(pc.point_b)
    assert np.linalg.norm(deep - near) == pytest.approx(poke, abs=EXACT)
    corners = [np.array([10.0, 10, 10]), np.full(3, 10 - poke)]
    assert min(np.linalg.norm(deep - c) for c in corners) < EXACT


def test_overlap_depth_reads_both_boundaries():
    # an overlap that is a vertex of b deep inside a, and one of a just inside b
    a = cq.Solid.makeBox(20, 20, 20)
    b = cq.Solid.makeBox(10, 10, 10, cq.Vector(14, 14, 14))  # b's corner (14,14,14) lies 6 inside a
    overlap, _ = common(a, b)
    depth, deep, near = overlap_depth(overlap, a, b)
    assert depth == pytest.approx(6, abs=EXACT)
    assert np.linalg.norm(np.subtract(deep, near)) == pytest.approx(6, abs=EXACT)
    depth_ba, _, _ = overlap_depth(overlap, b, a)
    assert depth_ba == pytest.approx(6, abs=EXACT)


def plate(bore=0.0, r=50.0, t=4.0):
    """A disk plate: its inner face is z = 0 with the body on +z; a bore of radius ``bore``."""
    disk = cq.Solid.makeCylinder(r, t, cq.Vector(0, 0, 0), cq.Vector(0, 0, 1))
    if bore:
        disk = disk.cut(cq.Solid.makeCylinder(bore, t, cq.Vector(0, 0, 0), cq.Vector(0, 0, 1)))
    return disk


FACE = (np.zeros(3), np.array([0.0, 0.0, 1.0]), 50.0, 0.0)


def test_a_block_pushed_right_through_the_plate_reports_its_full_reach():
    block = cq.Solid.makeBox(20, 20, 15, cq.Vector(10, -10, -5))  # reaches z = 10 past the face z = 0
    depth, point = depth_past_inner_face(block, FACE)
    assert depth == pytest.approx(10, abs=EXACT) and point[2] == pytest.approx(10, abs=EXACT)
    pc = measure_pair("block", block, "plate", plate(), inner_face=FACE)
    assert pc.interferes and pc.depth == pytest.approx(10, abs=EXACT)
    assert pc.clearance == pytest.approx(-10, abs=EXACT)
    assert pc.overlap_volume == pytest.approx(20 * 20 * 4, rel=1e-9)
    assert pc.point_a[2] == pytest.approx(10, abs=EXACT) and pc.point_b[2] == pytest.approx(0, abs=EXACT)
    # without the inner face only the vertices of the overlap count: they lie on the boundaries
    plain = measure_pair("block", block, "plate", plate())
    assert plain.interferes and plain.depth < 10 - 1


def test_an_axle_through_the_bore_is_not_counted_past_the_face():
    face = (np.zeros(3), np.array([0.0, 0.0, 1.0]), 50.0, 15.0)
    axle = cq.Solid.makeCylinder(12.5, 40, cq.Vector(0, 0, -10), cq.Vector(0, 0, 1))
    assert depth_past_inner_face(axle, face)[0] == pytest.approx(0, abs=EXACT)
    # a block 3 mm into the plate's ring beside the axle: 3 mm past the face, the axle's 30 mm not
    block = cq.Solid.makeBox(10, 10, 8, cq.Vector(25, -5, -5))
    both = axle.fuse(block)
    assert depth_past_inner_face(both, face)[0] == pytest.approx(3, abs=EXACT)
    pc = measure_pair("part", both, "plate", plate(bore=15.0), inner_face=face)
    assert pc.interferes and pc.depth == pytest.approx(3, abs=EXACT)


def test_a_part_behind_the_face_reaches_nowhere_past_it():
    block = cq.Solid.makeBox(10, 10, 5, cq.Vector(0, 0, -7))  # wholly on the gap side, z in [-7, -2]
    depth, point = depth_past_inner_face(block, FACE)
    assert depth == 0 and all(np.isnan(point))


def test_the_clearance_record_reads_its_sign_and_state():
    clear = PairClearance("a", "b", 2.0, (0, 0, 0), (2, 0, 0))
    assert (clear.clearance, clear.state, clear.interferes) == (2.0, "clear", False)
    touching = PairClearance("a", "b", 0.0, (0, 0, 0), (0, 0, 0), overlap_volume=1e-9)
    assert (touching.clearance, touching.state, touching.interferes) == (0.0, "contact", False)
    deep = PairClearance("a", "b", 0.0, (0, 0, 0), (0, 0, 0), overlap_volume=5.0, depth=1.5)
    assert (deep.clearance, deep.state, deep.interferes) == (-1.5, "interference", True)


def test_a_face_turned_off_the_z_axis_with_a_narrow_bore():
    # the plate of the test above turned so that its inner face is x = 0, body on +x, with a bore of
    # 0.5 mm radius: a pin of 0.3 mm radius through the bore is not counted, a block 2 mm into the ring is
    face = (np.zeros(3), np.array([1.0, 0.0, 0.0]), 50.0, 0.5)
    pin = cq.Solid.makeCylinder(0.3, 30, cq.Vector(-10, 0, 0), cq.Vector(1, 0, 0))
    assert depth_past_inner_face(pin, face)[0] == pytest.approx(0, abs=EXACT)
    block = cq.Solid.makeBox(7, 10, 10, cq.Vector(-5, 20, -5))  # x in [-5, 2], 20..30 mm off the axis
    depth, point = depth_past_inner_face(pin.fuse(block), face)
    assert depth == pytest.approx(2, abs=EXACT) and point[0] == pytest.approx(2, abs=EXACT)


def test_an_interfering_pair_keeps_its_names():
    pc = measure_pair("seed_baffle", cube(0, 0, 0), "disk_left", cube(8, 8, 8))
    assert pc.interferes and (pc.a, pc.b) == ("seed_baffle", "disk_left")
    touching = measure_pair("bracket", cube(0, 0, 0), "hub_left", cube(10, 0, 0))
    assert (touching.a, touching.b, touching.state) == ("bracket", "hub_left", "contact")


def test_a_failed_occt_operation_is_an_error_that_says_which(monkeypatch):
    import OCP.BRepAlgoAPI
    import OCP.BRepExtrema

    class NotDone:
        def __init__(self, *args):
            pass

        def __getattr__(self, name):
            return lambda *args: None

        def IsDone(self):
            return False

    monkeypatch.setattr(OCP.BRepExtrema, "BRepExtrema_DistShapeShape", NotDone)
    with pytest.raises(RuntimeError, match=r"^OCCT could not compute the distance$"):
        distance(cube(0, 0, 0), cube(20, 0, 0))
    monkeypatch.setattr(OCP.BRepAlgoAPI, "BRepAlgoAPI_Common", NotDone)
    with pytest.raises(RuntimeError, match=r"^OCCT could not compute the common part$"):
        common(cube(0, 0, 0), cube(5, 0, 0))


# --- what the mutation run of 2026-12-15 found unchecked (docs/mutation.md) ---------------------------

def test_face_to_face_contact_gives_both_points_on_the_shared_face():
    # a: x in [0, 10]; b: x in [10, 20], y and z in [3, 13]: they share the face x = 10, y, z in [3, 10]
    pc = measure_pair("a", cube(0, 0, 0), "b", cube(10, 3, 3))
    assert pc.state == "contact" and pc.depth == 0
    for p in (pc.point_a, pc.point_b):
        assert len(p) == 3 and p[0] == pytest.approx(10, abs=EXACT)
        assert 3 - EXACT <= p[1] <= 10 + EXACT and 3 - EXACT <= p[2] <= 10 + EXACT
    assert np.linalg.norm(np.subtract(pc.point_a, pc.point_b)) == pytest.approx(0, abs=EXACT)


def test_an_overlap_at_the_noise_volume_is_contact_with_that_volume_and_no_depth():
    # a slab 1 x 1 x 1e-6 mm wholly inside a 10 mm box: the common part is the slab, 1e-6 mm^3 (exactly the
    # noise volume: not interference, as PairClearance.interferes reads it), so no depth is computed and the
    # record keeps the distance's points (0 apart, on the slab) and the volume
    slab = cq.Solid.makeBox(1, 1, 1e-6)
    big = cq.Solid.makeBox(10, 10, 10, cq.Vector(-5, -5, -5))
    pc = measure_pair("slab", slab, "big", big)
    assert pc.overlap_volume == pytest.approx(1e-6, rel=1e-9) and not pc.interferes
    assert pc.depth == 0 and pc.state == "contact" and pc.clearance == pytest.approx(0, abs=EXACT)
    pa, pb = np.array(pc.point_a), np.array(pc.point_b)
    assert pa.shape == pb.shape == (3,) and np.linalg.norm(pa - pb) == pytest.approx(0, abs=EXACT)
    assert all(-EXACT <= x <= 1 + EXACT for x in pa[:2]) and -EXACT <= pa[2] <= 1e-6 + EXACT


def test_a_tiny_overlap_below_the_noise_volume_keeps_its_volume():
    # corners overlapping in a 0.001 x 0.001 x 0.1 mm box: 1e-7 mm^3, below the noise volume
    a, b = cube(0, 0, 0), cube(10 - 0.001, 10 - 0.001, 10 - 0.1)
    pc = measure_pair("a", a, "b", b)
    assert pc.overlap_volume == pytest.approx(1e-7, rel=1e-6)
    assert not pc.interferes and pc.state == "contact" and pc.depth == 0
    assert len(pc.point_a) == len(pc.point_b) == 3


def test_solids_apart_are_not_intersected(monkeypatch):
    # the common part is computed only when the solids touch (within the default contact of 1e-6 mm)
    import opener_cad.rules.clearance as clearance

    calls = []
    real = clearance.common

    def counted(a, b):
        calls.append(1)
        return real(a, b)

    monkeypatch.setattr(clearance, "common", counted)
    pc = clearance.measure_pair("a", cube(0, 0, 0), "b", cube(10.5, 0, 0))
    assert pc.distance == pytest.approx(0.5, abs=EXACT) and calls == []
    pc = clearance.measure_pair("a", cube(0, 0, 0), "b", cube(10, 0, 0))  # touching: intersected
    assert pc.state == "contact" and calls == [1]


def test_distance_asks_occt_for_its_threads(monkeypatch):
    import OCP.BRepExtrema

    made = []
    real = OCP.BRepExtrema.BRepExtrema_DistShapeShape

    def make(*args):
        made.append(real(*args))
        return made[-1]

    monkeypatch.setattr(OCP.BRepExtrema, "BRepExtrema_DistShapeShape", make)
    d, _ = distance(cube(0, 0, 0), cube(12, 0, 0))
    assert d == pytest.approx(2, abs=EXACT)
    assert len(made) == 1 and made[0].IsMultiThread() is True


def test_a_distance_without_solution_points_gives_nan_points(monkeypatch):
    # OCCT may report a distance with no solution: the record then has NaN points, three coordinates each
    import opener_cad.rules.clearance as clearance

    monkeypatch.setattr(clearance, "distance", lambda a, b: (distance(a, b)[0], []))
    pc = clearance.measure_pair("a", cube(0, 0, 0), "b", cube(13, 0, 0))
    assert pc.distance == pytest.approx(3, abs=EXACT) and pc.state == "clear" and pc.points == ()
    for p in (pc.point_a, pc.point_b):
        assert len(p) == 3 and all(np.isnan(p))


def test_overlap_depth_of_an_empty_overlap_is_zero_with_nan_points():
    a, b = cube(0, 0, 0), cube(10, 0, 0)  # face to face: the common part is empty
    overlap, volume = common(a, b)
    assert volume == pytest.approx(0, abs=1e-9)
    depth, deep, near = overlap_depth(overlap, a, b)
    assert depth == 0
    for p in (deep, near):
        assert len(p) == 3 and all(np.isnan(p))


def test_a_part_behind_the_face_gives_a_nan_point_of_three_coordinates():
    block = cq.Solid.makeBox(10, 10, 5, cq.Vector(0, 0, -7))
    depth, point = depth_past_inner_face(block, FACE)
    assert depth == 0 and len(point) == 3 and all(np.isnan(point))


def test_an_interference_record_has_distance_zero_and_its_solution_points():
    a, b = cube(0, 0, 0), cube(8, 8, 8)  # overlapping: the smallest distance is 0, attained where they meet
    pc = measure_pair("a", a, "b", b)
    assert pc.interferes and pc.distance == 0
    assert isinstance(pc.points, tuple) and len(pc.points) >= 1
    for pa, pb in pc.points:
        assert len(pa) == len(pb) == 3 and np.linalg.norm(np.subtract(pa, pb)) == pytest.approx(0, abs=EXACT)


def test_the_face_depth_point_is_the_foot_on_the_inner_face():
    # the block of the test above pushed 10 mm past the face z = 0: the nearest point is the deepest
    # point's foot on that face, straight back along the normal
    block = cq.Solid.makeBox(20, 20, 15, cq.Vector(10, -10, -5))
    pc = measure_pair("block", block, "plate", plate(), inner_face=FACE)
    deep, near = np.array(pc.point_a), np.array(pc.point_b)
    assert deep[2] == pytest.approx(10, abs=EXACT) and 10 - EXACT <= deep[0] <= 30 + EXACT
    assert near == pytest.approx(deep - np.array([0, 0, 10]), abs=EXACT)
    assert pc.distance == 0
