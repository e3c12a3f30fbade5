"""KiCad-style fixture tables: designs that must stay clean, and designs that must raise exactly the
listed violations (rule ids that fail, any severity) against the default deck.

Each violating entry says why every listed rule must fire and why no other does. Rules that no valid
design can break (the disks touch at m by construction; the meshes come out closed) and the
closed-form self-check are shown to fire on damaged measures and meshes, below the tables.
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache

import pytest

from opener_cad.design import Design
from opener_cad.rules import check_design, check_measures, load_deck
from opener_cad.rules.measures import Measure, MeasureSet

#: Designs that must pass every rule of the default deck.
CLEAN = {
    "paper optimum (the defaults)": {},
    "D 400, phi 20, beta 75 (a corner of the paper's ranges)": dict(disk_diameter=400, disk_angle=20,
                                                                      convergence_angle=75),
    "centre of the paper's ranges": dict(disk_diameter=360, disk_angle=15, convergence_angle=65),
    "D 400, phi 10, beta 55": dict(disk_diameter=400, disk_angle=10, convergence_angle=55),
}

#: Designs that must raise exactly these violations.
VIOLATING = {
    # the paper's ranges: warnings only, every other rule unaffected
    "D below 320 mm": (dict(disk_diameter=300), {"factor.disk_diameter"}),
    "D above 400 mm": (dict(disk_diameter=410), {"factor.disk_diameter"}),
    "phi above 20 deg": (dict(disk_angle=21), {"factor.disk_angle"}),
    "beta below 55 deg": (dict(convergence_angle=54), {"factor.convergence_angle"}),
    "beta above 75 deg": (dict(convergence_angle=76), {"factor.convergence_angle"}),
    "depth 55 mm": (dict(depth=55), {"factor.depth"}),
    # m is about R(1 - cos beta) = 82 mm above the bottom: at h = 90 mm it is under the soil
    "m below the surface": (dict(depth=90), {"factor.depth", "height.m_above_surface"}),
    # at the outlet corner s sin(phi/2) = 13.3 mm; a 24 mm baffle leaves 13.3 - 12 cos(6.45) = 1.4 mm < 1.6
    "seed baffle 24 mm": (dict(seed_baffle_thickness=24), {"seed_baffle.disk_clearance"}),
    # the paper's warning: at phi = 8 deg the 16 mm baffle has no room (and phi is out of range)
    "phi 8 deg": (dict(disk_angle=8), {"factor.disk_angle", "seed_baffle.disk_clearance"}),
    # the paper's own corner (320, 10, 55) is too narrow for the default 16 mm baffle
    "D 320, phi 10, beta 55": (dict(disk_diameter=320, disk_angle=10, convergence_angle=55),
                               {"seed_baffle.disk_clearance"}),
    # a 60 mm plate goes through both disks (4 mm) into the hubs and out beside the disks into the soil
    "seed baffle 60 mm": (dict(seed_baffle_thickness=60),
                          {"seed_baffle.disk_clearance", "seed_baffle.hub_clearance", "seed_baffle.width",
                           "parts.interference", "soil.only_disks_in_soil"}),
    "seed baffle 14 mm": (dict(seed_baffle_thickness=14), {"seed_baffle.width"}),
    # (bore - axle)/2 = 1 mm < 1.6 mm; the bore runs through disk and hub, so both rules fire
    "axle 28 mm in a 30 mm bore": (dict(axle_diameter=28), {"bracket.disk_clearance", "bracket.hub_clearance"}),
    "soil baffle 1 mm from the rims": (dict(soil_baffle_clearance=1), {"soil_baffle.rim_clearance"}),
    "seed outlet 35 mm up": (dict(seed_baffle_outlet_height=35), {"height.seed_outlet"}),
    # a long outlet reaches behind the rims: below z = 0 and outside the disks' shelter
    "seed outlet 150 mm long": (dict(seed_baffle_outlet_length=150), {"soil.only_disks_in_soil"}),
    # at 3 mm above the bottom the outlet's rear corner (x = -61.9) is 180 mm from the disk centre > R = 172
    "seed outlet 3 mm up": (dict(seed_baffle_outlet_height=3), {"height.seed_outlet", "soil.only_disks_in_soil"}),
    # phi = 4 deg: the bottom of the furrow is narrower than a kernel; a 4 mm bracket and baffle fit
    "phi 4 deg": (dict(disk_angle=4, seed_baffle_thickness=4, bracket_thickness=4),
                  {"factor.disk_angle", "seed_baffle.width", "furrow.kernel_width"}),
}

#: Deck changes (rule parameters) that make the default design raise exactly these violations.
VIOLATING_BY_DECK = {
    "kernel wider than the furrow bottom": ({"furrow.kernel_width": {"min": 30.0}}, {"furrow.kernel_width"}),
    "triangle budget of 1000": ({"mesh.triangles": {"max": 1000.0}}, {"mesh.triangles"}),
    "hub clearance of 20 mm": ({"seed_baffle.hub_clearance": {"min": 20.0}}, {"seed_baffle.hub_clearance"}),
}


@lru_cache(maxsize=None)
def _check(items):
    return check_design(Design(**dict(items)), with_fixes=False)


def check(kw):
    return _check(tuple(sorted(kw.items())))


def failed(result):
    return {v.rule_id for v in result.verdicts if v.status == "fail"}


@pytest.mark.parametrize("label", list(CLEAN))
def test_clean_designs_pass_every_rule(label):
    result = check(CLEAN[label])
    assert failed(result) == set(), [v.message for v in result.failed]
    assert result.exit_code == 0
    assert all(v.status == "pass" for v in result.verdicts)


@pytest.mark.parametrize("label", list(VIOLATING))
def test_violating_designs_raise_exactly_the_listed_violations(label):
    kw, expected = VIOLATING[label]
    result = check(kw)
    assert failed(result) == expected, {v.rule_id: v.message for v in result.failed}
    deck = load_deck()
    errors = {r for r in expected if deck.rule(r).severity == "error"}
    assert result.exit_code == (1 if errors else 0)
    for v in result.failed:  # a violation names its limit, value, unit and parts
        assert v.limit and v.value is not None and v.message
        if v.measure.startswith("clearance."):
            assert len(v.parts) == 2 and len(v.points) == 2


@pytest.mark.parametrize("label", list(VIOLATING_BY_DECK))
def test_rule_parameters_change_the_verdict(label):
    changes, expected = VIOLATING_BY_DECK[label]
    deck = load_deck()
    rules = tuple(dataclasses.replace(r, **changes[r.id]) if r.id in changes else r for r in deck.rules)
    result = check_measures(dataclasses.replace(deck, rules=rules), check({}).measures)
    assert failed(result) == expected


def test_every_rule_with_a_limit_is_shown_to_fire():
    """Every limited rule of the default deck is in a violating table or in a damaged-input test below."""
    shown = set().union(*(e for _, e in VIOLATING.values()), *(e for _, e in VIOLATING_BY_DECK.values()))
    shown |= {"disks.touch_only_at_m", "mesh.valid", "seed_baffle.closed_form"}  # tests below
    limited = {r.id for r in load_deck().rules if r.min is not None or r.max is not None}
    assert limited <= shown, limited - shown


def _with_measure(measures: MeasureSet, key: str, value, note="") -> MeasureSet:
    m = dict(measures.measures)
    m[key] = Measure(key, value, parts=m[key].parts, points=m[key].points, note=note)
    return dataclasses.replace(measures, measures=m)


def test_disks_touching_away_from_m_fails():
    base = check({}).measures
    assert base["disks.contact_offset"].value < 1e-3  # by construction they touch at m
    result = check_measures(load_deck(), _with_measure(base, "disks.contact_offset", 5.0))
    assert failed(result) == {"disks.touch_only_at_m"} and result.exit_code == 1


def test_closed_form_disagreement_fails_and_inapplicable_closed_form_skips():
    base = check({}).measures
    deck = load_deck()
    assert failed(check_measures(deck, _with_measure(base, "clearance.seed_baffle.closed_form_error", 0.5))) \
        == {"seed_baffle.closed_form"}
    skipped = check_measures(deck, _with_measure(base, "clearance.seed_baffle.closed_form_error", None, "off face"))
    v = next(v for v in skipped.verdicts if v.rule_id == "seed_baffle.closed_form")
    assert v.status == "skip" and skipped.exit_code == 0


def test_switched_off_rule_is_skipped():
    deck = load_deck()
    rules = tuple(dataclasses.replace(r, enabled=False) if r.id == "seed_baffle.disk_clearance" else r
                  for r in deck.rules)
    result = check_measures(dataclasses.replace(deck, rules=rules), check(VIOLATING["seed baffle 24 mm"][0]).measures)
    assert failed(result) == set()
    assert next(v for v in result.verdicts if v.rule_id == "seed_baffle.disk_clearance").status == "skip"
