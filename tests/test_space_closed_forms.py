"""Closed forms over arrays of designs against the scalar code, an independent hull oracle and the checker (OCCT)."""

from __future__ import annotations

import numpy as np
import pytest

from opener_cad import closed_forms as cf
from opener_cad.design import MIN_WALL_MM, PARAMETERS, Design
from opener_cad.design_arrays import design_arrays
from opener_cad.errors import ParameterError
from opener_cad.frame import eq20_width, frame_arrays, opener_frame, plate_circles
from opener_cad.layout import opener_layout
from opener_cad.space.evaluate import verdict

from oracles import disk_hull_points, max_y_of_hull_at_height


def random_allowed(n_draw, seed):
    """Designs drawn uniformly over the allowed range of every parameter, kept where buildable."""
    rng = np.random.default_rng(seed)
    vals = {p.key: rng.uniform(p.low, p.high, n_draw) for p in PARAMETERS}
    da = design_arrays(vals)
    return vals, da, cf.buildable(da)


def test_buildable_agrees_with_design_and_layout():
    vals, da, ok = random_allowed(3000, 5)
    for i in range(3000):
        try:
            opener_layout(da.design(i))
            real = True
        except ParameterError:
            real = False
        assert real == bool(ok[i]), i
    assert 0 < ok.sum() < 3000  # both branches reached


def test_relations_at_their_limits_agree_with_design():
    """Designs on either side of each relation's limit (MIN_WALL_MM walls): the arrays' verdict is Design's."""
    base = Design(disk_bevel_width=40)  # a hub at its limit within the hub's own range
    R = base.disk_diameter / 2
    cases = {"hub_diameter": 2 * (R - base.disk_bevel_width - MIN_WALL_MM),
             "bore_diameter": base.hub_diameter - 2 * MIN_WALL_MM,
             "bolt_hole_diameter": min(base.bolt_spacing_x, base.bolt_spacing_y) - MIN_WALL_MM,
             "bolt_spacing_y": base.flange_width - base.bolt_hole_diameter - 2 * MIN_WALL_MM,
             "disk_edge_thickness": base.disk_thickness, "axle_diameter": base.bore_diameter, "depth": 150.0}
    seen = set()
    for key, limit in cases.items():
        values = {"disk_diameter": 300.0} if key == "depth" else {}  # R = 150 mm within the depth's range
        for value in (limit - 1e-9, limit, limit + 1e-9):
            try:
                base.replace(**values, **{key: value})
                real = True
            except ParameterError as exc:
                assert exc.parameter == key
                real = False
            da = design_arrays({**values, key: value}, base=base)
            assert bool(da.in_allowed_ranges() & da.relations_hold()) == real, (key, value)
            seen.add(real)
    assert seen == {True, False}


def test_arrays_of_designs_are_each_design_alone():
    """Broadcasting keeps designs apart: the frame, the clearance and eq. 20 of an array, design by design,
    are those of the design alone (opener_frame, Design)."""
    vals, da, ok = random_allowed(400, 11)
    idx = np.nonzero(ok)[0][:20]
    sub = design_arrays({k: v[idx] for k, v in vals.items()})
    f = frame_arrays(sub)
    c = cf.seed_baffle_clearance(sub, f)
    b = eq20_width(sub.disk_diameter, sub.disk_angle, sub.convergence_angle)
    for j in range(len(idx)):
        d = sub.design(j)
        fr = opener_frame(d)
        for got, want in ((f.centre, fr.centre_left), (f.normal, fr.normal_left), (f.m, fr.m), (f.axle, fr.axle_point)):
            assert np.allclose([g[j] for g in got], want, atol=1e-9)
        one = cf.seed_baffle_clearance(design_arrays(d.values()))
        assert float(one.corner_form) == pytest.approx(c.corner_form[j], abs=1e-12)
        assert int(one.method) == c.method[j]
        assert b[j] == pytest.approx(fr.eq20_width, rel=1e-12)


def test_hull_slice_against_the_pairs_oracle():
    """The dual closed form of the plate's slice against the brute-force hull oracle of tests/oracles.py."""
    rng = np.random.default_rng(3)
    for _ in range(25):
        d = Design(disk_diameter=rng.uniform(200, 600), disk_angle=rng.uniform(2, 40),
                   convergence_angle=rng.uniform(30, 80), depth=rng.uniform(10, 90),
                   disk_thickness=rng.uniform(2, 12), disk_bevel_width=rng.choice([0.0, rng.uniform(2, 20)]),
                   disk_edge_thickness=0.5, hub_diameter=60, bore_diameter=25, axle_diameter=20)
        fr = opener_frame(d)
        pts = disk_hull_points(d, fr.centre_left, fr.normal_left, n=4000)
        da = design_arrays(d.values())
        f = frame_arrays(da)
        for z0 in (0.0, -d.depth + 1.0, -d.depth / 2):
            got = cf.hull_slice_max_y(f.centre[1], f.centre[2], f.normal[1], f.normal[2], plate_circles(da), z0)
            # the oracle samples each circle at 4000 points: it lies inside the hull by < R (1 - cos(pi/4000))
            assert float(got) == pytest.approx(max_y_of_hull_at_height(pts, z0), abs=2e-3)
    # below the disks there is no slice
    assert np.isneginf(cf.hull_slice_max_y(f.centre[1], f.centre[2], f.normal[1], f.normal[2],
                                           plate_circles(da), -d.depth - 1.0))


def test_clearance_and_verdict_against_occt_for_300_random_allowed_designs():
    """The judged check: 300 seeded designs over the allowed ranges of every parameter.

    The exact measure is the checker's: OCCT's distance between the built seed baffle and the left
    disk's plate (rules/solids.disk_pieces; the right side is its mirror image, rules/measures.py).
    Where that distance is above the contact tolerance it is the rule's value; at or below it the
    checker reports contact or interference, a value <= 1e-6 mm, which fails the 1.6 mm rule either
    way, so the verdict needs no boolean operation (test_space_check.py runs the full checker).
    """
    from opener_cad.parts.seed_baffle import build_seed_baffle
    from opener_cad.rules.checks import evaluate
    from opener_cad.rules.clearance import measure_pair
    from opener_cad.rules.deck import load_deck
    from opener_cad.rules.measures import Measure, MeasureSet
    from opener_cad.rules.solids import disk_pieces, piece_face
    from opener_cad.tolerances import DEFAULT_TOLERANCES

    rule = load_deck().rule("seed_baffle.disk_clearance")
    vals, da, ok = random_allowed(12000, 2024)
    idx = np.nonzero(ok)[0][:300]
    assert len(idx) == 300
    sub = design_arrays({k: v[idx] for k, v in vals.items()})
    c = cf.seed_baffle_clearance(sub)
    v = verdict(rule.min, rule.max, {"clearance_lower": c.lower, "clearance_upper": c.upper},
                "clearance.seed_baffle.disk")
    methods = np.bincount(c.method, minlength=4)
    assert methods[cf.CORNER] > 100 and methods[cf.RIM] > 10 and methods[cf.INTERFERENCE] > 10
    assert methods[cf.UNKNOWN] > 0
    worst, agree = 0.0, 0
    for j in range(300):
        lay = opener_layout(sub.design(j))
        # the checker's measure (rules/measures.py, clearance_measures) and its verdict (rules/checks.py)
        pc = measure_pair("seed_baffle", build_seed_baffle(lay), "disk_left", disk_pieces(lay.frame).plate_left,
                          DEFAULT_TOLERANCES.contact, inner_face=piece_face(lay.frame, "left", "plate"))
        measure = Measure("clearance.seed_baffle.disk", pc.clearance, note=pc.state)
        status = evaluate(rule, MeasureSet(f"sample{j}", {measure.key: measure})).status
        if pc.state == "clear":
            assert c.lower[j] - 1e-6 <= pc.clearance <= c.upper[j] + 1e-6, j
            if c.exact_known[j]:
                worst = max(worst, abs(c.value[j] - pc.clearance))
        assert v[j] in (0, 1), (j, c.method[j])  # no design of the 300 is left undetermined
        assert ("pass" if v[j] == 1 else "fail") == status, (j, c.method[j], c.value[j], pc.clearance, pc.state)
        agree += 1
    assert agree == 300 and worst <= 1e-6, worst
    print(f"300 designs: methods {dict(zip(cf.METHOD_NAMES, methods.tolist()))}, verdicts agree on {agree}, "
          f"largest deviation where exact {worst:.3g} mm")


def test_every_clearance_method_has_a_design():
    """One design per branch of the clearance: corner form, rim search, interference, bounds only."""
    base = Design()
    cases = {cf.CORNER: base.values(),
             cf.RIM: {**base.values(), "seed_baffle_outlet_height": 0.5},  # outlet corner below the rim
             cf.INTERFERENCE: {**base.values(), "seed_baffle_thickness": 60}}
    for method, values in cases.items():
        c = cf.seed_baffle_clearance(design_arrays(values))
        assert int(c.method) == method, method
        if method != cf.INTERFERENCE:
            assert float(c.lower) == float(c.upper) == float(c.value)
        else:
            assert float(c.upper) <= 0 and np.isneginf(c.lower)
    c = cf.seed_baffle_clearance(design_arrays(base.values()), refine=False)
    assert int(c.method) == cf.CORNER


def test_mesh_width_verdicts_allow_for_the_mesh():
    """The checker measures the furrow widths on the mesh (inside the exact solid by up to a deflection per
    side): a closed-form width within two deflections above a minimum cannot tell the checker's verdict,
    and where the closed form leaves parts out it is a lower bound only."""
    figs = {"furrow.bottom_width": np.array([10.2, 10.05, 9.9, 9.9]),
            "bottom_width_holds": np.array([True, True, True, False])}
    assert verdict(10.0, None, figs, "furrow.bottom_width").tolist() == [1, -1, 0, -1]
    assert verdict(None, 10.1, figs, "furrow.bottom_width").tolist() == [-1, 1, 1, -1]
