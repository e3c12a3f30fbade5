"""The design-rule checker: rule decks (data), measures (computed once per design), verdicts, fixes.

- :func:`load_deck` reads a versioned TOML deck (``rules/default.toml`` when none is named);
- :func:`compute_measures` measures a built design, one function per group of the catalogue (exact OCCT clearances, interference,
  heights, furrow, soil contact, mesh validity); :func:`solid_measures` takes those of the solids alone and
  :func:`combine_measures` adds the rest;
- :func:`check_build` / :func:`check_design` apply a deck and return a :class:`CheckResult`
  of :class:`Verdict` records, failing clearance rules with computed :class:`Fix` records;
- :mod:`opener_cad.rules.render` renders verdicts as a text table, JSON or Markdown.

Nothing here prints or writes files.
"""

from .checks import CheckResult, Verdict, check_build, check_build_measured, check_design, check_measures
from .deck import Deck, Rule, load_deck
from .measures import MeasureSet, SolidMeasures, combine_measures, compute_measures, solid_measures

__all__ = ["CheckResult", "Verdict", "check_build", "check_build_measured", "check_design", "check_measures",
           "Deck", "Rule", "load_deck", "MeasureSet", "SolidMeasures", "combine_measures", "compute_measures",
           "solid_measures"]
