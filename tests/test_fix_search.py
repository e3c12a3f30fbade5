"""How opener_cad/rules/fixes.py finds a fix, checked against roots found independently.

The computed fixes are verified by a clearance check ``ok``; here that check is the direct
construction of tests/oracles.py (the seed baffle's corners measured to the disk's inner-face plane),
so the search runs in milliseconds and its answer is known: the extreme parameter value at which the
construction gives the limit, found by Brent's method on the construction, rounded by 0.01 to the safe
side. The bisection and the stepping of a fix that does not verify are checked with limits set by hand.
The real thing, each fix rebuilt on the exact solids, is tests/test_rules_exact.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from oracles import seed_baffle_oracle
from scipy.optimize import brentq

from opener_cad.design import Design
from opener_cad.errors import ParameterError
from opener_cad.rules import fixes
from opener_cad.rules.deck import Rule
from opener_cad.rules.measures import Measure, MeasureSet
from opener_cad.tolerances import Tolerances

LIMIT = 1.6  # mm, the default deck's seed-baffle clearance


def seed_rule(measure="clearance.seed_baffle.disk", min=LIMIT):
    return Rule("seed_baffle.disk_clearance", "Seed baffle clears the disks", measure, "error", min=min)


def construction_ok(limit=LIMIT):
    calls = []

    def ok(d, sides=("left", "right")):
        calls.append(sides)
        value = seed_baffle_oracle(d)["value"]
        return value >= limit, value

    ok.calls = calls
    return ok


def root(design, key, lo, hi, limit=LIMIT):
    return brentq(lambda v: seed_baffle_oracle(design.replace(**{key: v}))["value"] - limit, lo, hi, xtol=1e-12)


def down(v):
    return math.floor(v * 100 + 1e-6) / 100


def up(v):
    return math.ceil(v * 100 - 1e-6) / 100


def by_parameter(found):
    return {f.parameter: f for f in found if f is not None}


def test_the_seed_baffle_fixes_are_the_constructions_roots():
    design = Design(disk_angle=9)
    assert seed_baffle_oracle(design)["value"] < LIMIT
    found = by_parameter(fixes._seed_baffle_fixes(seed_rule(), design, LIMIT, construction_ok()))
    assert set(found) == {"seed_baffle_thickness", "seed_baffle_outlet_height", "disk_angle"}
    t = found["seed_baffle_thickness"]
    assert t.value == pytest.approx(down(root(design, "seed_baffle_thickness", 1.0, 16.0)), abs=1e-9)
    assert (t.unit, t.current, t.rule_id) == ("mm", 16.0, "seed_baffle.disk_clearance")
    assert t.verified_value == pytest.approx(seed_baffle_oracle(design.replace(seed_baffle_thickness=t.value))["value"])
    assert t.text == (f"largest seed-baffle thickness that fits: seed_baffle_thickness = {t.value:.2f} mm "
                      "(now 16 mm; at most this, others unchanged)")
    h = found["seed_baffle_outlet_height"]
    assert h.value == pytest.approx(up(root(design, "seed_baffle_outlet_height", 20.0, 200.0)), abs=1e-9)
    assert h.text.startswith("lowest outlet height that fits: seed_baffle_outlet_height = ")
    assert h.text.endswith("(now 20 mm; at least this, others unchanged)")
    phi = found["disk_angle"]
    assert phi.value == pytest.approx(up(root(design, "disk_angle", 9.0, 20.0)), abs=1e-9)
    assert phi.unit == "deg" and phi.current == 9.0


def test_an_outlet_fix_above_the_soil_surface_says_so():
    design = Design(disk_angle=6)
    found = by_parameter(fixes._seed_baffle_fixes(seed_rule(), design, LIMIT, construction_ok()))
    h = found["seed_baffle_outlet_height"]
    assert h.value == pytest.approx(up(root(design, "seed_baffle_outlet_height", 20.0, 250.0)), abs=1e-9)
    assert h.value > design.depth  # the outlet above z = 0
    assert h.text.endswith("; the outlet would then be above the soil surface")
    below = by_parameter(fixes._seed_baffle_fixes(seed_rule(), Design(disk_angle=9), LIMIT, construction_ok()))
    assert "soil surface" not in below["seed_baffle_outlet_height"].text


def test_a_baffle_that_fits_at_no_disk_angle_gets_no_disk_angle_fix():
    design = Design(seed_baffle_thickness=80, disk_angle=4)
    assert fixes._smallest_phi(design, 200.0) is None  # 200 mm clearance: no angle below 60 deg gives it
    assert fixes._smallest_phi(Design(), LIMIT) == Design().disk_angle  # it fits already
    phi = fixes._smallest_phi(Design(disk_angle=9), LIMIT)
    assert phi == pytest.approx(root(Design(disk_angle=9), "disk_angle", 9.0, 20.0), abs=1e-5)


def test_the_smallest_phi_steps_over_angles_the_layout_refuses():
    # a small opener whose seed outlet sits just under the flange: from about 25 deg on the flange comes
    # down past the outlet and the layout refuses the design; the search passes over those angles
    from opener_cad.layout import opener_layout

    d = Design(disk_diameter=150.0, depth=20.0, bracket_boss_diameter=20.0, hub_diameter=40.0, bore_diameter=20.0,
               axle_diameter=15.0, seed_baffle_thickness=30, seed_baffle_outlet_height=168.0, disk_angle=5.0)
    with pytest.raises(ParameterError):
        opener_layout(d.replace(disk_angle=40.0))
    phi = fixes._smallest_phi(d, LIMIT)
    assert phi == pytest.approx(root(d, "disk_angle", 5.0, 20.0), abs=1e-5)
    assert fixes._smallest_phi(d, 20.0) is None  # 20 mm would need an angle the layout refuses


def test_try_steps_a_value_that_does_not_verify_and_gives_up():
    design = Design()
    seen = []

    def ok_from(threshold):
        def ok(d, sides=("left", "right")):
            seen.append(d.seed_baffle_thickness)
            return d.seed_baffle_thickness <= threshold, 2.0 - d.seed_baffle_thickness / 100
        return ok

    fix = fixes._try(seed_rule(), design, "seed_baffle_thickness", 12.0, -1, ok_from(11.97), "thinner")
    assert seen == [12.0, 11.99, 11.97]  # steps of 0.01, then 0.02
    assert fix.value == 11.97 and fix.verified_value == pytest.approx(2.0 - 0.1197)
    assert fix.text == "thinner: seed_baffle_thickness = 11.97 mm (now 16 mm; at most this, others unchanged)"
    seen.clear()
    assert fixes._try(seed_rule(), design, "seed_baffle_thickness", 12.0, -1, ok_from(11.0), "thinner") is None
    assert seen == [12.0, 11.99, 11.97, 11.93]  # four tries: 0.01, 0.02, 0.04
    seen.clear()
    assert fixes._try(seed_rule(), design, "seed_baffle_thickness", 12.0, -1, ok_from(11.0), "x", tries=5) is None
    assert seen == [12.0, 11.99, 11.97, 11.93, 11.85]
    up_fix = fixes._try(seed_rule(), design, "seed_baffle_outlet_height", 30.0, +1,
                        lambda d, sides=None: (d.seed_baffle_outlet_height >= 30.01, 1.7), "higher", note="; n")
    assert up_fix.value == 30.01 and up_fix.text.endswith("(now 20 mm; at least this, others unchanged); n")


def test_try_refuses_values_outside_the_range_or_the_layout():
    design = Design()
    never = pytest.fail

    assert fixes._try(seed_rule(), design, "seed_baffle_thickness", 0.5, -1, never, "x") is None  # below 1 mm
    # stepping out of the range ends the search
    assert fixes._try(seed_rule(), design, "seed_baffle_thickness", 1.01, -1,
                      lambda d, sides=None: (False, 0.0), "x") is None
    # a design the relations refuse (an axle as wide as the bore) is no fix
    assert fixes._try(seed_rule(), design, "axle_diameter", 30.0, -1, never, "x") is None

    def refused(d, sides=None):
        raise ParameterError("seed_baffle_outlet_height", "x", "above the flange")

    assert fixes._try(seed_rule(), design, "seed_baffle_outlet_height", 250.0, +1, refused, "x") is None


def test_bisection_finds_the_largest_value_that_verifies():
    design = Design(bracket_thickness=30)
    sides_seen = set()

    def ok(d, sides=("left", "right")):
        sides_seen.add(sides)
        return d.bracket_thickness <= 13.37, 0.0

    best = fixes._bisect_largest(design, "bracket_thickness", 2.0, 30.0, ok)
    assert 13.35 <= best <= 13.37 and abs(best * 100 - round(best * 100)) < 1e-9
    assert sides_seen == {("left",)}  # the mirror image need not be measured while searching
    assert fixes._bisect_largest(design, "bracket_thickness", 2.0, 30.0, lambda d, sides=None: (False, 0)) is None

    def refuses_thick(d, sides=None):
        if d.bracket_thickness > 20:
            raise ParameterError("bracket_thickness", d.bracket_thickness, "too thick")
        return True, 0.0

    best = fixes._bisect_largest(design, "bracket_thickness", 2.0, 30.0, refuses_thick)
    assert 19.98 <= best <= 20.0

    def refuses_all(d, sides=None):
        raise ParameterError("bracket_thickness", d.bracket_thickness, "no")

    assert fixes._bisect_largest(design, "bracket_thickness", 2.0, 30.0, refuses_all) is None


def test_the_bracket_fixes_are_the_bore_play_and_the_bisection():
    c = 1.0
    rule = Rule("bracket.disk_clearance", "t", "clearance.bracket.disk", "error", min=c)

    def axle_binds(d, sides=None):  # the axle is coaxial with the bore: its clearance is half the play
        return (d.bore_diameter - d.axle_diameter) / 2 >= c, (d.bore_diameter - d.axle_diameter) / 2

    found = by_parameter(fixes._bracket_fixes(rule, Design(axle_diameter=29), c, axle_binds))
    assert set(found) == {"axle_diameter"} and found["axle_diameter"].value == pytest.approx(28.0)
    assert found["axle_diameter"].text.startswith("largest axle diameter that fits the bore: axle_diameter = 28.00 mm")

    def plate_binds(d, sides=None):
        return d.bracket_thickness <= 21.5, 1.0

    found = by_parameter(fixes._bracket_fixes(rule, Design(bracket_thickness=30), c, plate_binds))
    assert set(found) == {"bracket_thickness"} and 21.48 <= found["bracket_thickness"].value <= 21.5


def measures(**values):
    return MeasureSet("probe", {k: Measure(k, v) for k, v in values.items()})


def test_fixes_for_dispatches_by_the_measure(monkeypatch):
    calls = []

    def clearance(d, part, piece, contact, sides):
        calls.append((part, piece, contact, sides))
        if part == "seed_baffle":
            return seed_baffle_oracle(d)["value"]
        return d.soil_baffle_clearance - 0.25  # the soil baffle's gap to the rims, by construction, less a hair

    monkeypatch.setattr(fixes, "exact_clearance", clearance)
    design = Design(disk_angle=9)
    for measure in ("clearance.seed_baffle.disk", "clearance.seed_baffle.disk_left",
                    "clearance.seed_baffle.disk_right"):
        found = by_parameter(fixes.fixes_for(seed_rule(measure), design, measures(), Tolerances(contact=1e-4)))
        assert set(found) == {"seed_baffle_thickness", "seed_baffle_outlet_height", "disk_angle"}
        assert {(p, q) for p, q, _, _ in calls} == {("seed_baffle", "plate")}
        assert {c for _, _, c, _ in calls} == {1e-4}
        calls.clear()
    hub = fixes.fixes_for(seed_rule("clearance.seed_baffle.hub"), design, measures(), None)
    assert hub and {(p, q, c) for p, q, c, _ in calls} == {("seed_baffle", "hub", 1e-6)}
    # no fixes for a rule without a minimum, or on a measure that is not a clearance of a part
    assert fixes.fixes_for(seed_rule(min=None), design, measures(), None) == []
    assert fixes.fixes_for(Rule("f", "f", "furrow.surface_width", "info", min=10.0), design, measures(), None) == []
    # the soil baffle: its clearance parameter raised by what the measure lacks
    soil = Rule("soil_baffle.rim_clearance", "s", "clearance.soil_baffle.rim", "error", min=3.0)
    found = fixes.fixes_for(soil, Design(soil_baffle_clearance=1.0), measures(**{"clearance.soil_baffle.rim": 0.75}),
                            None)
    assert [(f.parameter, f.value) for f in found] == [("soil_baffle_clearance", 3.25)]
    assert found[0].text.startswith("smallest soil_baffle_clearance that fits: soil_baffle_clearance = 3.25 mm")


def test_rounding_to_the_safe_side():
    assert fixes._floor(12.3456) == pytest.approx(12.34) and fixes._ceil(12.3411) == pytest.approx(12.35)
    assert fixes._floor(12.34) == pytest.approx(12.34) and fixes._ceil(12.34) == pytest.approx(12.34)
    assert fixes._floor(12.339999999999) == pytest.approx(12.34)  # round-off below a step is that step
    assert fixes._ceil(12.340000000001) == pytest.approx(12.34)
    assert fixes._floor(-0.005) == pytest.approx(-0.01) and fixes._ceil(-0.005) == pytest.approx(0.0)
    assert np.isclose(fixes.STEP, 0.01)


def test_the_bracket_fixes_step_on_when_the_first_value_does_not_verify():
    c = 1.6
    rule = Rule("bracket.disk_clearance", "t", "clearance.bracket.disk", "error", min=c)

    def axle_below(d, sides=None):  # a check that wants the axle 0.03 mm thinner than the play allows
        return d.axle_diameter <= 30.0 - 2 * c - 0.03 + 1e-9, 0.0

    design = Design(axle_diameter=29.0)
    assert design.bore_diameter == 30.0
    (axle,) = fixes._bracket_fixes(rule, design, c, axle_below)
    # the bore play gives 26.80; 26.79 and 26.77 (steps of 0.01 then 0.02 down) are tried next
    assert axle.parameter == "axle_diameter" and axle.value == pytest.approx(26.77)

    def plate_binds(d, sides=("left", "right")):  # both sides checked: 0.05 mm less than one side alone
        return d.bracket_thickness <= (21.5 if sides == ("left",) else 21.45), 1.7

    found = by_parameter(fixes._bracket_fixes(rule, Design(bracket_thickness=30), c, plate_binds))
    thick = found["bracket_thickness"]
    # the bisection on the left side finds 21.49 or 21.50; stepping down by 0.01, 0.02, 0.04 verifies
    assert thick.value in (pytest.approx(21.42), pytest.approx(21.43))
    # which of the two: the documented steps from the bisection's value (itself tested above)
    from opener_cad.design import PARAMETER_BY_KEY

    best = fixes._bisect_largest(Design(bracket_thickness=30), "bracket_thickness",
                                 PARAMETER_BY_KEY["bracket_thickness"].low, 30.0, plate_binds)
    assert thick.value == pytest.approx(stepped(best, -1, lambda v: v <= 21.45))
    assert thick.text == (f"largest bracket thickness that fits: bracket_thickness = {thick.value:.2f} mm "
                          "(now 30 mm; at most this, others unchanged)")
    assert thick.verified_value == 1.7


def test_exact_clearance_reads_the_plate_or_the_hub_and_the_reach_past_the_inner_face():
    # against the seed-baffle closed form (tests/oracles.py): where the foot falls on the inner face
    # the clearance to the plate is the corner form; every point of the hub lies at least the plate's
    # thickness t further out; a baffle too thick for its angle reaches past the inner face by minus
    # the corner form (its deepest corner lies over the face)
    d = Design()
    e = seed_baffle_oracle(d)
    assert e["valid"]
    assert fixes.exact_clearance(d, "seed_baffle", "plate") == pytest.approx(e["value"], abs=1e-6)
    assert fixes.exact_clearance(d, "seed_baffle", "hub") >= e["value"] + d.disk_thickness - 1e-6
    thick = Design(seed_baffle_thickness=60)
    e = seed_baffle_oracle(thick)
    assert e["valid"] and e["value"] < -10
    for sides in (("left",), ("right",), ("left", "right")):
        assert fixes.exact_clearance(thick, "seed_baffle", "plate", sides=sides) == pytest.approx(e["value"], abs=1e-6)


def test_a_fix_record_for_the_report():
    f = fixes.Fix("bracket.disk_clearance", "axle_diameter", 26.77, "mm", 29.0, "largest axle ...", 1.615)
    assert f.to_dict() == {"parameter": "axle_diameter", "value": 26.77, "unit": "mm", "current": 29.0,
                           "text": "largest axle ...", "verified_value": 1.615}


def stepped(first, direction, accepts):
    """The value the documented search reaches: first, then steps of 0.01, 0.02, 0.04 in ``direction``."""
    v, step = first, 0.01
    for _ in range(4):
        if accepts(v):
            return round(v, 2)
        v, step = round(v + direction * step, 2), step * 2
    return None


def test_the_seed_baffle_fixes_step_on_where_the_root_does_not_verify():
    # verified against a check 0.02 mm stricter than the rule: the rounded roots fail it, and the search
    # steps (0.01, 0.02, 0.04) each parameter the way that widens the gap
    design = Design(disk_angle=9)
    strict = LIMIT + 0.02
    found = by_parameter(fixes._seed_baffle_fixes(seed_rule(), design, LIMIT, construction_ok(strict)))

    def fits(key):
        return lambda v: seed_baffle_oracle(design.replace(**{key: v}))["value"] >= strict

    t0 = down(root(design, "seed_baffle_thickness", 1.0, 16.0))
    h0 = up(root(design, "seed_baffle_outlet_height", 20.0, 200.0))
    p0 = up(root(design, "disk_angle", 9.0, 20.0))
    assert not fits("seed_baffle_thickness")(t0) and not fits("disk_angle")(p0)
    assert found["seed_baffle_thickness"].value == pytest.approx(stepped(t0, -1, fits("seed_baffle_thickness")))
    # the outlet's four steps (0.07 mm up in all) do not win 0.02 mm of clearance: no outlet fix
    assert stepped(h0, +1, fits("seed_baffle_outlet_height")) is None
    assert "seed_baffle_outlet_height" not in found
    phi = found["disk_angle"]
    assert phi.value == pytest.approx(stepped(p0, +1, fits("disk_angle")))
    assert phi.text == (f"smallest disk angle at which the current baffle fits: disk_angle = {phi.value:.2f} deg "
                        "(now 9 deg; at least this, others unchanged)")


def test_a_design_that_fits_already_keeps_its_disk_angle():
    # clearance 0.5 mm above the limit at the current angle: the smallest angle is the current one
    base = Design()
    phi = root(base, "disk_angle", 2.0, base.disk_angle + 5, limit=LIMIT + 0.5)
    d = base.replace(disk_angle=phi)
    assert fixes._smallest_phi(d, LIMIT) == phi


def test_fixes_for_the_bracket_and_the_soil_baffle_step_their_parameter(monkeypatch):
    # the exact clearance replaced by figures known by construction, a little short of what the rule's
    # own figure promises: the bore play for the axle, the cut-out's clearance for the soil baffle
    def clearance(d, part, piece, contact, sides):
        if part == "bracket":
            return (d.bore_diameter - d.axle_diameter) / 2 - 0.012
        return d.soil_baffle_clearance - 0.27

    monkeypatch.setattr(fixes, "exact_clearance", clearance)
    bracket = Rule("bracket.disk_clearance", "b", "clearance.bracket.disk_left", "error", min=1.6)
    found = fixes.fixes_for(bracket, Design(axle_diameter=29.0), measures(), None)
    # the play gives 26.80 mm (half of 3.2 mm is 1.6); 26.79 and 26.77 follow, 26.77 with 1.615 - 0.012;
    # the axle binds at every bracket thickness, so the bisection finds none
    assert [(f.parameter, f.value) for f in found] == [("axle_diameter", 26.77)]
    soil = Rule("soil_baffle.rim_clearance", "s", "clearance.soil_baffle.rim", "error", min=3.0)
    found = fixes.fixes_for(soil, Design(soil_baffle_clearance=1.0), measures(**{"clearance.soil_baffle.rim": 0.75}),
                            None)
    # 3.25 mm measures 2.98, 3.26 gives 2.99, 3.28 gives 3.01: the first at or above the limit
    assert [(f.parameter, f.value) for f in found] == [("soil_baffle_clearance", 3.28)]


def test_an_outlet_fix_less_than_a_millimetre_above_the_surface_says_so():
    # the disk angle at which the construction's outlet fix lies 0.5 mm above the soil surface (z = 0,
    # depth mm above the furrow's bottom): the note is due for any height above the surface
    def above_surface(phi):
        d = Design(disk_angle=phi)
        return root(d, "seed_baffle_outlet_height", 20.0, 250.0) - d.depth - 0.5

    phi = brentq(above_surface, 6.0, 9.0, xtol=1e-9)
    design = Design(disk_angle=phi)
    found = by_parameter(fixes._seed_baffle_fixes(seed_rule(), design, LIMIT, construction_ok()))
    h = found["seed_baffle_outlet_height"]
    assert h.value == pytest.approx(up(design.depth + 0.5), abs=1e-9)
    assert h.text.endswith("(now 20 mm; at least this, others unchanged); the outlet would then be above the soil surface")


def test_the_smallest_phi_finds_a_window_narrower_than_a_degree_below_the_refused_angles():
    # the small opener of the test above: the layout refuses every angle from a_ref on (found here by
    # bisection on the layout's refusal). Starting 1.2 deg below a_ref, the half-degree search tries
    # a_ref - 0.7 (short of the limit), then a_ref - 0.2 (past it): the root, set by the construction at
    # a_ref - 0.45, lies in the only half-degree bracket below the refused angles
    from opener_cad.layout import opener_layout

    d = Design(disk_diameter=150.0, depth=20.0, bracket_boss_diameter=20.0, hub_diameter=40.0, bore_diameter=20.0,
               axle_diameter=15.0, seed_baffle_thickness=30, seed_baffle_outlet_height=168.0, disk_angle=5.0)

    def refused(phi):
        try:
            opener_layout(d.replace(disk_angle=phi))
        except ParameterError:
            return True
        return False

    lo, hi = 20.0, 40.0
    assert not refused(lo) and refused(hi)
    while hi - lo > 1e-9:
        lo, hi = (lo, (lo + hi) / 2) if refused((lo + hi) / 2) else ((lo + hi) / 2, hi)
    a_ref = hi
    assert all(refused(a) for a in (a_ref + 0.3, a_ref + 1.0, 40.0, 59.0))
    r = a_ref - 0.45
    limit = seed_baffle_oracle(d.replace(disk_angle=r))["value"]
    start = d.replace(disk_angle=a_ref - 1.2)
    assert seed_baffle_oracle(start)["value"] < limit < seed_baffle_oracle(d.replace(disk_angle=a_ref - 0.2))["value"]
    assert fixes._smallest_phi(start, limit) == pytest.approx(r, abs=1e-5)


def test_an_outlet_fix_that_misses_by_a_hair_steps_up_by_a_hundredth():
    # verified against a check set between the construction's clearance at the rounded root and at
    # 0.01 mm above it: the root fails, the first step up (0.01 mm) passes
    design = Design(disk_angle=9)
    h0 = up(root(design, "seed_baffle_outlet_height", 20.0, 200.0))

    def clearance(h):
        return seed_baffle_oracle(design.replace(seed_baffle_outlet_height=h))["value"]

    assert clearance(h0) < clearance(h0 + 0.01)
    strict = (clearance(h0) + clearance(h0 + 0.01)) / 2
    found = by_parameter(fixes._seed_baffle_fixes(seed_rule(), design, LIMIT, construction_ok(strict)))
    assert found["seed_baffle_outlet_height"].value == pytest.approx(h0 + 0.01, abs=1e-9)
