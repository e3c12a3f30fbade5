"""Rule verdicts (opener_cad/rules/checks.py) on measures whose verdict is known by hand.

Each branch of a verdict is reached with a rule and a measure written here: off, not applicable,
below the minimum (with and without interference), above the maximum, on the limits, report-only, a
pass in contact; the messages are the words a user reads, spelt out; the JSON records and the summary
counted by hand. No build: the rule tables (tests/test_rules_tables.py) check real designs.
"""

from __future__ import annotations

import math

import pytest

from opener_cad.rules.checks import CheckResult, Verdict, check_measures, evaluate
from opener_cad.rules.deck import Deck, Rule
from opener_cad.rules.fixes import Fix
from opener_cad.rules.measures import Measure, MeasureSet


def measures(*ms: Measure) -> MeasureSet:
    return MeasureSet("probe", {m.key: m for m in ms})


GAP = "clearance.seed_baffle.disk"
P, Q = (1.0, 2.0, 3.0), (4.0, 5.0, 6.5)


def gap(value, note="clear", overlap=0.0):
    return Measure(GAP, value, parts=("seed_baffle", "disk_left"), points=(P, Q), note=note,
                   detail={"overlap_volume_mm3": overlap, "state": note})


def rule(**kw):
    base = dict(id="seed_baffle.disk_clearance", title="Seed baffle clears the disks", measure=GAP,
                severity="error", min=1.6, source="a handbook", rationale="seeds must pass")
    return Rule(**(base | kw))


def test_a_clearance_above_its_minimum_passes_with_every_field_of_the_rule():
    v = evaluate(rule(), measures(gap(2.5)))
    assert (v.status, v.message) == ("pass", "2.5 mm")
    assert (v.rule_id, v.title, v.severity, v.measure) == ("seed_baffle.disk_clearance", "Seed baffle clears the disks",
                                                          "error", GAP)
    assert (v.value, v.unit, v.kind, v.min, v.max, v.limit) == (2.5, "mm", "length", 1.6, None, ">= 1.6 mm")
    assert (v.parts, v.points, v.source, v.rationale) == (("seed_baffle", "disk_left"), (P, Q), "a handbook",
                                                         "seeds must pass")
    assert v.fixes == () and not v.is_error_failure


def test_on_the_limits_is_a_pass():
    assert evaluate(rule(), measures(gap(1.6))).status == "pass"
    assert evaluate(rule(min=None, max=3.0), measures(gap(3.0))).status == "pass"
    both = evaluate(rule(min=1.0, max=3.0), measures(gap(3.0)))
    assert (both.status, both.limit, both.min, both.max) == ("pass", "1 mm .. 3 mm", 1.0, 3.0)


def test_below_the_minimum_fails():
    v = evaluate(rule(), measures(gap(1.2)))
    assert (v.status, v.message) == ("fail", "1.2 mm: below the minimum (limit >= 1.6 mm)")
    assert v.is_error_failure
    warning = evaluate(rule(severity="warning"), measures(gap(1.2)))
    assert warning.status == "fail" and not warning.is_error_failure


def test_an_interference_fails_as_interference_with_its_overlap_volume():
    v = evaluate(rule(), measures(gap(-0.75, "interference", overlap=12.5)))
    assert (v.status, v.message) == ("fail", "-0.75 mm: interference, overlap volume 12.5 mm^3 (limit >= 1.6 mm)")
    no_volume = evaluate(rule(), measures(gap(-0.75, "interference", overlap=0.0)))
    assert no_volume.message == "-0.75 mm: interference (limit >= 1.6 mm)"


def test_contact_is_named_in_a_pass_and_in_a_fail():
    ok = evaluate(rule(min=0.0), measures(gap(0.0, "contact")))
    assert (ok.status, ok.message) == ("pass", "0 mm (contact)")
    bad = evaluate(rule(), measures(gap(0.0, "contact")))
    assert (bad.status, bad.message) == ("fail", "0 mm: below the minimum (limit >= 1.6 mm)")
    inter = evaluate(rule(min=-5.0), measures(gap(-0.5, "interference")))
    assert (inter.status, inter.message) == ("pass", "-0.5 mm (interference)")


def test_above_the_maximum_fails_with_the_measures_note():
    m = Measure("interference.volume", 30.0, note="bracket / disk_left 30 mm^3")
    r = Rule("interference.none", "No part overlaps another", "interference.volume", "error", max=0.0)
    v = evaluate(r, measures(m))
    assert (v.status, v.message) == ("fail",
                                     "30 mm^3: above the maximum (limit <= 0 mm^3); bracket / disk_left 30 mm^3")
    assert (v.unit, v.kind, v.limit) == ("mm^3", "volume", "<= 0 mm^3")
    below = evaluate(Rule("x", "x", GAP, "warning", min=5.0), measures(gap(2.0, "closer than usual")))
    assert below.message == "2 mm: below the minimum; closer than usual (limit >= 5 mm)"


def test_a_rule_without_limits_reports_the_value():
    r = Rule("furrow.width", "Furrow width", "furrow.surface_width", "info")
    v = evaluate(r, measures(Measure("furrow.surface_width", 48.25)))
    assert (v.status, v.message, v.limit) == ("pass", "48.25 mm (reported)", "")


def test_off_and_not_applicable_rules_are_skipped():
    off = evaluate(rule(enabled=False), measures(gap(-3.0, "interference")))
    assert (off.status, off.message) == ("skip", "switched off by the deck")
    for value in (None, math.nan):
        v = evaluate(rule(), measures(Measure(GAP, value)))
        assert (v.status, v.message) == ("skip", "not applicable to this design")
    noted = evaluate(rule(), measures(Measure(GAP, None, note="closed form does not apply")))
    assert (noted.status, noted.message) == ("skip", "closed form does not apply")


def test_the_report_record_of_a_verdict():
    v = evaluate(rule(), measures(gap(1.2)))
    assert v.to_dict() == {
        "id": "seed_baffle.disk_clearance", "severity": "error", "status": "fail", "value": 1.2, "unit": "mm",
        "limit": ">= 1.6 mm", "message": "1.2 mm: below the minimum (limit >= 1.6 mm)",
        "title": "Seed baffle clears the disks", "measure": GAP, "min": 1.6, "max": None,
        "parts": ["seed_baffle", "disk_left"], "points_mm": [list(P), list(Q)],
        "source": "a handbook", "rationale": "seeds must pass"}
    bare = evaluate(Rule("r", "t", "furrow.area", "info"), measures(Measure("furrow.area", math.nan)))
    assert bare.to_dict() == {"id": "r", "severity": "info", "status": "skip", "value": None, "unit": "mm^2",
                              "limit": "", "message": "not applicable to this design", "title": "t",
                              "measure": "furrow.area", "min": None, "max": None}
    fix = Fix("seed_baffle.disk_clearance", "seed_baffle_thickness", 12.5, "mm", 16.0, "thinner", 1.7)
    with_fix = Verdict(**{**v.__dict__, "fixes": (fix,)})
    assert with_fix.to_dict()["fixes"] == [{"parameter": "seed_baffle_thickness", "value": 12.5, "unit": "mm",
                                            "current": 16.0, "text": "thinner", "verified_value": 1.7}]


def test_a_check_counts_its_verdicts_and_sets_the_exit_code():
    ms = measures(gap(1.2), Measure("furrow.surface_width", 40.0), Measure("factor.disk_diameter", 500.0))
    deck = Deck("probe-deck", "/decks/probe.toml", (
        rule(),
        Rule("furrow.width", "Furrow width", "furrow.surface_width", "info"),
        Rule("factor.disk_diameter", "D in range", "factor.disk_diameter", "warning", min=320.0, max=400.0),
        rule(id="off", enabled=False),
    ))
    result = check_measures(deck, ms)  # without a design: no fixes are computed
    assert [v.status for v in result.verdicts] == ["fail", "pass", "fail", "skip"]
    assert [v.rule_id for v in result.failed] == ["seed_baffle.disk_clearance", "factor.disk_diameter"]
    assert [v.rule_id for v in result.error_failures] == ["seed_baffle.disk_clearance"]
    assert result.exit_code == 1
    d = result.to_dict()
    assert (d["design"], d["deck"], d["deck_path"]) == ("probe", "probe-deck", "/decks/probe.toml")
    assert d["summary"] == {"pass": 1, "fail": 2, "skip": 1, "error_failures": 1}
    assert [r["id"] for r in d["rules"]] == ["seed_baffle.disk_clearance", "furrow.width", "factor.disk_diameter", "off"]
    assert result.measures is ms
    warnings_only = check_measures(Deck("w", "w.toml", deck.rules[1:]), ms)
    assert warnings_only.exit_code == 0 and len(warnings_only.failed) == 1


def test_a_failing_rule_without_a_computed_fix_keeps_its_verdict():
    from opener_cad.design import Design

    ms = measures(Measure("factor.disk_diameter", 500.0))
    deck = Deck("d", "d.toml", (Rule("factor.disk_diameter", "D", "factor.disk_diameter", "warning", max=400.0),))
    result = check_measures(deck, ms, design=Design())  # fixes are computed for clearances only
    assert result.verdicts[0].status == "fail" and result.verdicts[0].fixes == ()
    assert isinstance(result, CheckResult)
