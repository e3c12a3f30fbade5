"""opener_cad/closed_forms.py against independent computations, quick enough for mutation testing.

* The seed-baffle clearance of every method (corner form, rim search, interference, bounds only)
  against OCCT's distance between the built seed baffle and the left disk's plate, the checker's own
  measure, for a few seeded designs of each method over the allowed ranges (the 300-design check of
  tests/test_space_closed_forms.py, cut to what reaches each branch).
* The dual closed form of a slice of the plate and of the hub against tests/oracles.py's brute-force
  hull of sampled circles (exact for the sampled hull, inside the true one by R (1 - cos(pi/n))).
"""

from __future__ import annotations

import numpy as np
import pytest
from oracles import circle_points, max_y_of_hull_at_height

from opener_cad import closed_forms as cf
from opener_cad.design import PARAMETERS, Design
from opener_cad.design_arrays import design_arrays
from opener_cad.frame import frame_arrays, opener_frame, plate_circles
from opener_cad.layout import opener_layout

EXACT = 1e-6  # mm: OCCT's distance against a closed form, both to round-off of a few operations
PER_METHOD = 3


def _designs_of_each_method():
    rng = np.random.default_rng(2024)
    vals = {p.key: rng.uniform(p.low, p.high, 6000) for p in PARAMETERS}
    da = design_arrays(vals)
    idx = np.nonzero(cf.buildable(da))[0]
    sub = design_arrays({k: v[idx] for k, v in vals.items()})
    method = cf.seed_baffle_clearance(sub).method
    picked = {m: idx[np.nonzero(method == m)[0][:PER_METHOD]] for m in range(4)}
    return {m: [Design(**{k: float(v[i]) for k, v in vals.items()}) for i in ii] for m, ii in picked.items()}


DESIGNS = _designs_of_each_method()


def _occt_clearance(design):
    from opener_cad.parts.seed_baffle import build_seed_baffle
    from opener_cad.rules.clearance import measure_pair
    from opener_cad.rules.solids import disk_pieces, piece_face

    lay = opener_layout(design)
    return measure_pair("seed_baffle", build_seed_baffle(lay), "disk_left", disk_pieces(lay.frame).plate_left,
                        1e-6, inner_face=piece_face(lay.frame, "left", "plate"))


@pytest.mark.parametrize("method", [cf.CORNER, cf.RIM, cf.INTERFERENCE, cf.UNKNOWN],
                         ids=list(cf.METHOD_NAMES))
def test_clearance_of_each_method_against_occt(method):
    designs = DESIGNS[method]
    assert len(designs) == PER_METHOD  # the seeded draw reaches the branch
    seen = set()
    for d in designs:
        c = cf.seed_baffle_clearance(design_arrays(d.values()))
        assert int(c.method) == method
        pc = _occt_clearance(d)
        lower, upper, value = float(c.lower), float(c.upper), float(c.value)
        if method in (cf.CORNER, cf.RIM):  # the exact value: equal to OCCT's, bounds closed on it
            assert pc.state == "clear"
            assert value == pytest.approx(pc.clearance, abs=EXACT)
            assert lower == upper == value
            # the minimising points: the corner form's corner and foot, or the rim search's pair
            if method == cf.CORNER:
                corner = np.array([float(x) for x in c.corner])
                foot = np.array([float(x) for x in c.foot])
                assert np.linalg.norm(corner - foot) == pytest.approx(pc.clearance, abs=EXACT)
                assert min(np.linalg.norm(corner - np.array(pa)) for pa, _ in pc.points or [(pc.point_a, 0)]) < 1e-4
        elif method == cf.INTERFERENCE:  # reaches into the disk: the upper bound is negative
            assert pc.state == "interference"
            assert np.isneginf(lower) and upper < 0
            assert np.isnan(value)
            assert pc.clearance <= upper + EXACT
        else:  # bounds only, holding the exact value: a separating plane's gap, or none where the
            # projections overlap (then the baffle may reach into the plate, as OCCT finds it does)
            assert np.isnan(value)
            assert np.isfinite(upper) and upper >= 0.0
            assert lower - EXACT <= pc.clearance <= upper + EXACT
            assert np.isneginf(lower) or 0.0 <= lower <= upper
            seen.add((bool(np.isneginf(lower)), pc.state))
    if method == cf.UNKNOWN:  # both cases among the seeded designs
        assert seen == {(False, "clear"), (True, "interference")}


HULL_DESIGNS = [
    Design(),
    Design(disk_diameter=400, disk_angle=20, convergence_angle=75, disk_bevel_width=0),
    Design(disk_diameter=300, disk_angle=35, convergence_angle=40, depth=80, disk_thickness=10,
           disk_bevel_width=15, disk_edge_thickness=1),
]


@pytest.mark.parametrize("design", HULL_DESIGNS, ids=["default", "no bevel", "steep"])
def test_plate_and_hub_slices_against_the_sampled_hull(design):
    n = 2000
    fr = opener_frame(design)
    da = design_arrays(design.values())
    f = frame_arrays(da)
    args = (f.centre[1], f.centre[2], f.normal[1], f.normal[2])
    c, nrm = fr.centre_left, fr.normal_left
    for circles in (plate_circles(da), cf.hub_circles(da)):
        pts = np.vstack([circle_points(c + float(a) * nrm, nrm, float(r), n) for r, a in circles])
        sag = max(float(r) for r, _ in circles) * (1 - np.cos(np.pi / n)) + 1e-9
        zlo, zhi = pts[:, 2].min(), pts[:, 2].max()
        for z0 in np.linspace(zlo + 3.0, zhi - 3.0, 7):  # away from the tangent heights, where a chord is short
            got = float(cf.hull_slice_max_y(*args, circles, z0))
            want = max_y_of_hull_at_height(pts, z0)
            # the sampled hull lies inside the true one: the closed form is never below it
            assert want - 1e-9 <= got <= want + 2 * sag, (z0, got, want)
        for z0 in (zlo - 0.5, zhi + 0.5):  # no slice outside the hull's height
            assert np.isneginf(cf.hull_slice_max_y(*args, circles, z0))
