"""check_design and check_build (opener_cad/rules/checks.py) on a real build: the deck given is the deck
used, the build's tolerances reach the measures, and fixes come with failing clearance rules only.

The design puts the soil baffle 1 mm from the rims, under the deck's 1.6 mm. By construction the
baffle's cut-outs are soil_baffle_clearance beyond the rims, so the fix is the smallest 0.01 mm step
at or above 1.6 mm that OCCT confirms. The build slices its furrow profile in 2 mm steps: the bottom
width (one step above the bottom) is the closed form's at z = -h + 2 mm (opener_cad/closed_forms.py),
within the two mesh deflections the sliced mesh may lie inside the exact solid, and clearly apart
from the width 1 mm above the bottom.
"""

from __future__ import annotations

import numpy as np
import pytest

from opener_cad import closed_forms as cf
from opener_cad.build import build_design
from opener_cad.design import Design
from opener_cad.design_arrays import design_arrays
from opener_cad.frame import frame_arrays
from opener_cad.rules.checks import check_build, check_design, check_measures
from opener_cad.rules.deck import Deck, load_deck
from opener_cad.tolerances import Tolerances

DESIGN = Design(soil_baffle_clearance=1.0)
STEP2 = Tolerances(profile_step=2.0)
RULE = "soil_baffle.rim_clearance"


def one_rule_deck():
    return Deck("one", "one.toml", (load_deck().rule(RULE),))


def assert_the_rim_fix(verdict):
    assert verdict.rule_id == RULE and verdict.status == "fail"
    assert verdict.value == pytest.approx(1.0, abs=1e-6)  # the cut-out's clearance, by construction
    (fix,) = verdict.fixes
    assert fix.parameter == "soil_baffle_clearance" and fix.current == 1.0
    assert fix.value in (1.6, 1.61) and fix.verified_value >= 1.6
    assert fix.verified_value == pytest.approx(fix.value, abs=1e-6)


def bottom_width_closed_form(step):
    da = design_arrays(DESIGN.values())
    w = cf.bottom_width(da, frame_arrays(da), step=step)
    assert bool(w.holds)
    return float(w.width)


def test_check_design_uses_its_deck_and_tolerances(monkeypatch):
    import opener_cad.build

    real, built = opener_cad.build.build_design, []

    def build_once(design, tolerances):  # one build serves both checks below (check_design builds through it)
        if not built:
            built.append((design, tolerances, real(design, tolerances)))
        assert built[0][:2] == (design, tolerances)
        return built[0][2]

    monkeypatch.setattr(opener_cad.build, "build_design", build_once)
    bare = check_design(DESIGN, one_rule_deck(), STEP2, with_fixes=False)
    assert [(v.rule_id, v.status, v.fixes) for v in bare.verdicts] == [(RULE, "fail", ())]
    result = check_design(DESIGN, one_rule_deck(), STEP2)
    assert [v.rule_id for v in result.verdicts] == [RULE] and result.deck_name == "one"
    assert_the_rim_fix(result.verdicts[0])
    exact2, exact1 = bottom_width_closed_form(2.0), bottom_width_closed_form(1.0)
    assert exact2 - exact1 > 1.0  # the two steps are told apart
    measured = result.measures["furrow.bottom_width"].value
    assert exact2 - 2 * STEP2.mesh_deflection <= measured <= exact2 + 1e-9


def test_check_build_fixes_failing_clearances_only_when_asked():
    res = build_design(DESIGN)
    deck = load_deck()
    full = check_build(res)  # the default deck, with fixes
    assert len(full.verdicts) == len(deck.rules)
    failed = [v for v in full.verdicts if v.status == "fail"]
    assert [v.rule_id for v in failed] == [RULE]
    assert_the_rim_fix(failed[0])
    assert all(v.fixes == () for v in full.verdicts if v.status != "fail")
    bare = check_build(res, one_rule_deck(), with_fixes=False)
    (v,) = bare.verdicts
    assert v.status == "fail" and v.fixes == () and v.value == failed[0].value
    # check_measures computes fixes by default when it has the design
    again = check_measures(one_rule_deck(), full.measures, res.design)
    assert_the_rim_fix(again.verdicts[0])
    assert np.isfinite(full.measures["furrow.bottom_width"].value)
