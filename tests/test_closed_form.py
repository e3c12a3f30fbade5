"""The seed-baffle closed form (opener_cad/rules/closed_form.py, opener_cad/closed_forms.py) against a direct
construction.

The oracle measures each corner of the plate's face y = +t/2 straight to the left disk's inner-face
plane of tests/oracles.py's placed disk, (c - P) . n, drops the perpendicular there and checks where
its foot falls (on the face between the bore and the rim, or off it); the signed hinge distance is
the distance from the line through m along u, signed by the side the disks are on. No CAD kernel: real
layouts, with the foot put on the rim, in the bore and exactly on their edges by root finding.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from oracles import placed_exactly, seed_baffle_oracle as oracle
from scipy.optimize import brentq

from opener_cad.design import Design
from opener_cad.layout import opener_layout
from opener_cad.closed_forms import hinge_distance
from opener_cad.frame import frame_arrays
from opener_cad.rules.closed_form import seed_baffle_closed_form


PLACE = 1e-9  # mm: round-off of two constructions of the same point

DESIGNS = {
    "default": Design(),
    "paper corner": Design(disk_diameter=400, disk_angle=20, convergence_angle=75, seed_baffle_thickness=24),
    "thick baffle, small phi": Design(disk_angle=6, seed_baffle_thickness=30),
    "outlet on the bottom (foot beyond the rim)": Design(seed_baffle_outlet_height=0),
    "outlet at the centre, small boss (foot in the bore)": Design(bracket_boss_diameter=10,
                                                                  seed_baffle_outlet_height=172),
}


@pytest.mark.parametrize("label", list(DESIGNS))
def test_closed_form_against_the_direct_construction(label):
    d = DESIGNS[label]
    cf = seed_baffle_closed_form(opener_layout(d))
    e = oracle(d)
    assert cf.value == pytest.approx(e["value"], abs=PLACE)
    assert np.allclose(cf.corner, e["corner"], atol=1e-9)
    assert np.allclose(cf.foot, e["foot"], atol=2 * PLACE)
    assert cf.hinge_distance == pytest.approx(e["s"], abs=PLACE)
    assert cf.valid is e["valid"]


def test_the_two_cases_off_the_face_are_real_designs():
    beyond = oracle(DESIGNS["outlet on the bottom (foot beyond the rim)"])
    inside = oracle(DESIGNS["outlet at the centre, small boss (foot in the bore)"])
    assert beyond["r"] > 172 + 0.5 and not beyond["valid"]
    assert inside["r"] < 15 - 0.5 and not inside["valid"]


def test_the_closed_form_does_not_depend_on_where_the_outline_starts():
    for label in ("default", "paper corner"):
        lay = opener_layout(DESIGNS[label])
        expected = oracle(DESIGNS[label])
        for k in range(1, 4):
            outline = lay.seed_baffle_outline
            rolled = dataclasses.replace(lay, seed_baffle_outline=outline[k:] + outline[:k])
            cf = seed_baffle_closed_form(rolled)
            assert cf.value == pytest.approx(expected["value"], abs=PLACE)
            assert np.allclose(cf.corner, expected["corner"], atol=1e-9)


def test_hinge_distance_of_points_on_both_sides():
    d = Design()
    f = frame_arrays(d)
    c, n, m = placed_exactly(d)
    b = np.radians(d.convergence_angle)
    u, w = np.array([np.cos(b), np.sin(b)]), np.array([-np.sin(b), np.cos(b)])  # in the plane y = 0 (x, z)
    pts = [m[[0, 2]] + a * u + s * w for a in (-50.0, 0.0, 80.0) for s in (-30.0, 0.0, 12.5)]
    pts = np.array(pts)
    got = np.asarray(hinge_distance(f, pts[:, 0], pts[:, 1]))
    assert got.shape == (9,)
    expected = [s for a in (-50.0, 0.0, 80.0) for s in (-30.0, 0.0, 12.5)]
    assert np.allclose(got, expected, atol=PLACE)
    # positive towards the disks: the centre is R from the hinge, turned phi/2 out of the plane y = 0
    expected_centre = d.radius * np.cos(np.radians(d.disk_angle) / 2)
    assert float(hinge_distance(f, c[0], c[2])) == pytest.approx(expected_centre, abs=PLACE)


def _outlet_for_radius(design, target, lo, hi):
    """The outlet height at which the binding corner's foot lies ``target`` mm from the disk's centre."""
    return brentq(lambda h: oracle(design.replace(seed_baffle_outlet_height=h))["r"] - target, lo, hi, xtol=1e-13)


@pytest.mark.parametrize("edge, offset", [("rim", -0.5), ("rim", 0.0), ("rim", 0.5),
                                          ("bore", -0.5), ("bore", 0.0), ("bore", 0.5)])
def test_the_foot_on_and_beside_the_edges_of_the_inner_face(edge, offset):
    # a foot on the rim or on the bore's edge lies on the face (to round-off); half a millimetre
    # beyond either does not
    if edge == "rim":
        base = Design()
        h = _outlet_for_radius(base, base.radius + offset, 0.0, 40.0)
    else:
        base = Design(bracket_boss_diameter=10)  # the plate's front edge 5 mm behind the axle point
        h = _outlet_for_radius(base, base.bore_diameter / 2 + offset, 172.0, 240.0)
    d = base.replace(seed_baffle_outlet_height=h)
    cf = seed_baffle_closed_form(opener_layout(d))
    e = oracle(d)
    inside = offset == 0.0 or (offset < 0) == (edge == "rim")
    assert cf.valid is inside
    assert np.linalg.norm(cf.foot - e["foot"]) < 1e-9
