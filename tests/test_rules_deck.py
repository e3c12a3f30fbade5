"""Rule decks: the default deck, user decks (extends, override, disable, new rules), and every kind of
malformed deck refused with its file, line and reason. No CAD kernel here."""

from __future__ import annotations

import re
import textwrap

import pytest
from typer.testing import CliRunner

from opener_cad.cli import app
from opener_cad.errors import RuleDeckError
from opener_cad.rules.catalogue import MEASURE_BY_KEY
from opener_cad.rules.deck import DECK_DIR, SEVERITIES, load_deck
from opener_cad.units import QuantityError, to_internal

HEADER = "format = 1\n"
GOOD_RULE = """
[[rule]]
id = "my.rule"
title = "A rule"
measure = "clearance.seed_baffle.disk"
min = "2 mm"
severity = "error"
rationale = "test"
"""


def write(tmp_path, text, name="deck.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def line_of(path, marker, nth=1):
    """1-based line of the nth line containing ``marker`` (found in the text, not by the code under test)."""
    for n, line in enumerate(path.read_text().splitlines(), start=1):
        if marker in line:
            nth -= 1
            if nth == 0:
                return n
    raise AssertionError(marker)


def test_default_deck_is_complete():
    deck = load_deck()
    ids = [r.id for r in deck.rules]
    assert len(ids) == len(set(ids))
    for r in deck.rules:
        assert r.measure in MEASURE_BY_KEY
        assert r.severity in SEVERITIES
        assert r.source or r.rationale, r.id
    text = (DECK_DIR / "default.toml").read_text()
    assert text.startswith("#") and "GRAMMAR" in text.split("format = 1")[0]
    # the sourced limits of the issue
    assert deck.rule("seed_baffle.disk_clearance").min == pytest.approx(1.6)
    assert (deck.rule("factor.disk_diameter").min, deck.rule("factor.disk_diameter").max) == (320, 400)
    assert (deck.rule("factor.disk_angle").min, deck.rule("factor.disk_angle").max) == (10, 20)
    assert (deck.rule("factor.convergence_angle").min, deck.rule("factor.convergence_angle").max) == (55, 75)
    assert (deck.rule("seed_baffle.width").min, deck.rule("seed_baffle.width").max) == (16, 24)
    assert deck.rule("furrow.kernel_width").min == 10


def parse_limit(text, kind):
    """A limit as the deck reads it: units inline (a bare number only for the plain kinds)."""
    return to_internal(text, kind, bare_number=False)


def test_limits_read_with_their_units():
    assert parse_limit("0.0625 in", "length") == pytest.approx(1.5875)
    assert parse_limit("0.35 rad", "angle") == pytest.approx(20.0535228, rel=1e-6)
    assert parse_limit("1 cm^3", "volume") == pytest.approx(1000.0)
    assert parse_limit("0", "count") == 0
    for bad, kind in (("1.6", "length"), (1.6, "length"), ("1.6 mm", "angle"), ("20 deg", "length"),
                      ("1 mm^2", "volume"), ("3 mm", "count"), ("1.6 furlongz", "length"), ("abc", "length")):
        with pytest.raises(QuantityError):
            parse_limit(bad, kind)


def test_user_deck_extends_overrides_disables_and_adds(tmp_path):
    p = write(tmp_path, HEADER + """
        extends = "default"
        disable = ["mesh.triangles"]
        [override."furrow.kernel_width"]
        min = "12 mm"
        severity = "warning"
        [override."height.seed_outlet"]
        max = "none"
        """ + GOOD_RULE)
    deck = load_deck(p)
    base = load_deck()
    assert [r.id for r in deck.rules] == [r.id for r in base.rules] + ["my.rule"]
    assert not deck.rule("mesh.triangles").enabled
    k = deck.rule("furrow.kernel_width")
    assert (k.min, k.severity) == (12, "warning")
    assert deck.rule("height.seed_outlet").max is None and deck.rule("height.seed_outlet").min == 5
    assert deck.rule("my.rule").min == 2
    assert deck.chain[-1] == str(p)


def test_example_deck_loads():
    deck = load_deck(DECK_DIR / "examples" / "strict.toml")
    assert deck.rule("seed_baffle.disk_clearance").min == 3
    assert not deck.rule("mesh.triangles").enabled


# one malformed deck per kind: (text, marker of the offending line, words the reason must contain)
MALFORMED = {
    "unknown measure": (HEADER + GOOD_RULE.replace('"clearance.seed_baffle.disk"', '"clearance.seed_baffel.disk"'),
                        "seed_baffel", ["unknown measure", "did you mean"]),
    "bad unit": (HEADER + GOOD_RULE.replace('"2 mm"', '"2 furlongz"'), "furlongz", ["bad unit"]),
    "length limit on an angle": (HEADER + GOOD_RULE.replace('"clearance.seed_baffle.disk"',
                                                            '"factor.disk_angle"'),
                                 'min = "2 mm"', ["angle"]),
    "angle limit on a length": (HEADER + GOOD_RULE.replace('"2 mm"', '"2 deg"'), '"2 deg"', ["angle", "length"]),
    "bare number on a length": (HEADER + GOOD_RULE.replace('"2 mm"', '2'), "min = 2", ["unit inline"]),
    "duplicate id": (HEADER + GOOD_RULE + GOOD_RULE.replace('"A rule"', '"Again"'), ('id = "my.rule"', 2),
                     ["duplicate"]),
    "duplicate id against the base deck": (HEADER + 'extends = "default"\n' + GOOD_RULE.replace(
        '"my.rule"', '"furrow.kernel_width"'), '"furrow.kernel_width"', ["duplicate", "override"]),
    "syntax error": (HEADER + GOOD_RULE.replace('severity = "error"', 'severity = "error'), 'severity = "error',
                     ["TOML syntax"]),
    "unknown severity": (HEADER + GOOD_RULE.replace('"error"', '"fatal"'), "fatal", ["severity"]),
    "unknown rule field": (HEADER + GOOD_RULE.replace("rationale", "rationle"), "rationle", ["unknown rule field"]),
    "min above max": (HEADER + GOOD_RULE.replace('min = "2 mm"', 'min = "2 mm"\nmax = "1 mm"'), 'min = "2 mm"',
                      ["above max"]),
    "override of an unknown rule": (HEADER + 'extends = "default"\n[override."furrow.kernel_widht"]\nmin = "1 mm"\n',
                                    "kernel_widht", ["unknown rule"]),
    "disable of an unknown rule": (HEADER + 'extends = "default"\ndisable = ["nope"]\n', "disable", ["unknown rule"]),
    "override id without quotes": (HEADER + 'extends = "default"\n[override.furrow.kernel_width]\nmin = "1 mm"\n',
                                   "[override.furrow", ["quotes"]),
    "extends a missing deck": (HEADER + 'extends = "no_such_deck"\n', "extends", ["no such deck"]),
    "wrong format version": ("format = 2\n" + GOOD_RULE, "format = 2", ["format"]),
    "missing source and rationale": (HEADER + GOOD_RULE.replace('rationale = "test"\n', ""), "[[rule]]",
                                     ["source", "rationale"]),
}


@pytest.mark.parametrize("kind", list(MALFORMED))
def test_malformed_deck_is_refused_with_file_line_and_reason(tmp_path, kind):
    text, marker, words = MALFORMED[kind]
    p = write(tmp_path, text)
    with pytest.raises(RuleDeckError) as info:
        load_deck(p)
    exc = info.value
    assert exc.path == str(p)
    marker, nth = marker if isinstance(marker, tuple) else (marker, 1)
    assert exc.line == line_of(p, marker, nth), (kind, str(exc))
    for w in words:
        assert w.lower() in exc.reason.lower(), (kind, exc.reason)
    assert str(exc).startswith(f"{p}:{exc.line}: ")


def test_cli_refuses_a_malformed_deck_with_exit_2(tmp_path):
    text, marker, _ = MALFORMED["bad unit"]
    p = write(tmp_path, text)
    runner = CliRunner()
    for args in (["check", "--rules", str(p)], ["rules", "show", "--rules", str(p)]):
        res = runner.invoke(app, args)
        assert res.exit_code == 2, res.output
        assert re.search(rf"{re.escape(str(p))}:{line_of(p, marker)}: ", res.output)
        assert "Traceback" not in res.output
    res = runner.invoke(app, ["check", "--rules", str(tmp_path / "missing.toml")])
    assert res.exit_code == 2 and "no such rule deck" in res.output


def test_cli_rules_show_and_measures_list():
    runner = CliRunner()
    res = runner.invoke(app, ["rules", "show"])
    assert res.exit_code == 0
    for r in load_deck().rules:
        assert r.id in res.output
    res = runner.invoke(app, ["rules", "measures"])
    assert res.exit_code == 0
    for key in MEASURE_BY_KEY:
        assert key in res.output
    assert runner.invoke(app, ["rules", "show", "--format", "yaml"]).exit_code == 2


def test_extends_cycle_is_refused(tmp_path):
    a = write(tmp_path, HEADER + 'extends = "b.toml"\n', "a.toml")
    write(tmp_path, HEADER + 'extends = "a.toml"\n', "b.toml")
    with pytest.raises(RuleDeckError) as info:
        load_deck(a)
    assert "cycle" in info.value.reason
