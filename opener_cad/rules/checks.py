"""Rules applied to measures: one verdict per rule (pure; the engine never prints).

A verdict is a record: the rule (id, title, severity), its status (pass, fail
or skip), the limit, the actual value with its unit, the parts involved and,
for a clearance, the two points between which it was measured. Rendering is
:mod:`opener_cad.rules.render`'s job.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

from ..units import format_quantity
from .deck import Deck, Rule
from .measures import MeasureSet, SolidMeasures

if TYPE_CHECKING:
    from ..build import BuildResult

STATUSES = ("pass", "fail", "skip")


@dataclass(frozen=True)
class Verdict:
    rule_id: str
    title: str
    severity: str
    status: str  # pass | fail | skip
    measure: str
    value: float | None
    unit: str
    kind: str
    min: float | None
    max: float | None
    limit: str  # '>= 1.6 mm', '320 mm .. 400 mm', '' (report only)
    message: str
    parts: tuple[str, ...] = ()
    points: tuple = ()
    source: str = ""
    rationale: str = ""
    fixes: tuple = field(default=())  # opener_cad.rules.fixes.Fix records

    @property
    def is_error_failure(self) -> bool:
        return self.status == "fail" and self.severity == "error"

    def to_dict(self) -> dict:
        """The report.json record: id, severity, status, value, unit, limit, message, and the extras."""
        from .records import jsonable, where_measured

        out = {"id": self.rule_id, "severity": self.severity, "status": self.status,
               "value": jsonable(self.value), "unit": self.unit, "limit": self.limit, "message": self.message,
               "title": self.title, "measure": self.measure, "min": self.min, "max": self.max,
               **where_measured(self.parts, self.points)}
        if self.source:
            out["source"] = self.source
        if self.rationale:
            out["rationale"] = self.rationale
        if self.fixes:
            out["fixes"] = [f.to_dict() for f in self.fixes]
        return out


@dataclass(frozen=True)
class CheckResult:
    """The verdicts of one design against one deck, and the measures they read."""

    design_name: str
    deck_name: str
    deck_path: str
    verdicts: tuple[Verdict, ...]
    measures: MeasureSet

    @property
    def failed(self) -> tuple[Verdict, ...]:
        return tuple(v for v in self.verdicts if v.status == "fail")

    @property
    def error_failures(self) -> tuple[Verdict, ...]:
        return tuple(v for v in self.verdicts if v.is_error_failure)

    @property
    def exit_code(self) -> int:
        """0 when no rule of severity error fails, 1 when one does."""
        return 1 if self.error_failures else 0

    def to_dict(self) -> dict:
        return {"design": self.design_name, "deck": self.deck_name, "deck_path": self.deck_path,
                "summary": {s: sum(v.status == s for v in self.verdicts) for s in STATUSES}
                | {"error_failures": len(self.error_failures)},
                "rules": [v.to_dict() for v in self.verdicts]}


def evaluate(rule: Rule, measures: MeasureSet) -> Verdict:
    """The verdict of one rule (fixes are added later, by :mod:`fixes`)."""
    m = measures[rule.measure]
    value = m.value
    base = dict(rule_id=rule.id, title=rule.title, severity=rule.severity, measure=rule.measure,
                value=value, unit=m.unit, kind=m.kind, min=rule.min, max=rule.max, limit=rule.limit_text(),
                parts=m.parts, points=m.points, source=rule.source, rationale=rule.rationale)
    if not rule.enabled:
        return Verdict(status="skip", message="switched off by the deck", **base)
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return Verdict(status="skip", message=m.note or "not applicable to this design", **base)
    text = format_quantity(value, m.kind)
    state = f" ({m.note})" if m.note in ("interference", "contact") else ""
    extra = ""
    if m.note == "interference" and m.detail.get("overlap_volume_mm3"):
        extra = f", overlap volume {format_quantity(m.detail['overlap_volume_mm3'], 'volume')}"
    elif m.note and m.note not in ("clear", "contact", "interference"):
        extra = f"; {m.note}"
    if rule.min is not None and value < rule.min:
        what = "interference" if m.note == "interference" else "below the minimum"
        return Verdict(status="fail", message=f"{text}: {what}{extra} (limit {rule.limit_text()})", **base)
    if rule.max is not None and value > rule.max:
        return Verdict(status="fail", message=f"{text}: above the maximum (limit {rule.limit_text()}){extra}",
                       **base)
    if rule.min is None and rule.max is None:
        return Verdict(status="pass", message=f"{text} (reported)", **base)
    return Verdict(status="pass", message=f"{text}{state}", **base)


def check_measures(deck: Deck, measures: MeasureSet, design=None, parts=None, tolerances=None,
                   with_fixes: bool = True) -> CheckResult:
    """Apply every rule of ``deck`` to ``measures``; failing clearance rules get computed fixes
    (which need the ``design``)."""
    verdicts = [evaluate(rule, measures) for rule in deck.rules]
    if with_fixes and design is not None:
        verdicts = [v if v.status != "fail" else _with_fixes(v, deck.rule(v.rule_id), design, measures, tolerances)
                    for v in verdicts]
    return CheckResult(measures.design_name, deck.name, deck.path, tuple(verdicts), measures)


def _with_fixes(verdict: Verdict, rule: Rule, design, measures, tolerances) -> Verdict:
    import dataclasses

    from .fixes import fixes_for

    found = fixes_for(rule, design, measures, tolerances)
    return dataclasses.replace(verdict, fixes=tuple(found)) if found else verdict


def check_build(result: BuildResult, deck: Deck | None = None, with_fixes: bool = True) -> CheckResult:
    """Measures and verdicts of a :class:`~opener_cad.build.BuildResult` (nothing is built again)."""
    from .measures import solid_measures

    return check_build_measured(result, solid_measures(result.design, result.parts, result.tolerances), deck,
                                with_fixes)


def check_build_measured(result: BuildResult, solid: SolidMeasures, deck: Deck | None = None,
                         with_fixes: bool = True) -> CheckResult:
    """:func:`check_build` with the measures of the solids already taken (``solid``, from
    :func:`~opener_cad.rules.measures.solid_measures` of the same design and tolerances)."""
    from .deck import load_deck
    from .measures import combine_measures

    deck = deck or load_deck()
    measures = combine_measures(result, solid)
    return check_measures(deck, measures, result.design, result.parts, result.tolerances, with_fixes)


def check_design(design, deck: Deck | None = None, tolerances=None, with_fixes: bool = True) -> CheckResult:
    """Build ``design`` in memory (parts, meshes, furrow) and check it against ``deck`` (default deck if None)."""
    from ..build import build_design
    from ..tolerances import DEFAULT_TOLERANCES

    return check_build(build_design(design, tolerances or DEFAULT_TOLERANCES), deck, with_fixes)
