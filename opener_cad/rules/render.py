"""Verdicts, measures and decks rendered for people and programs: text table, JSON, Markdown (pure).

Functions return strings; printing them is the CLI's job.
"""

from __future__ import annotations

import json

from .catalogue import MEASURES
from .checks import CheckResult
from .deck import Deck
from ..units import format_quantity, unit_of

FORMATS = ("text", "json", "md")
_MARK = {"pass": "ok", "fail": "FAIL", "skip": "skip"}


def _points(points) -> str:
    if not points or len(points) != 2 or any(p is None for p in points):
        return ""
    return " and ".join("(" + ", ".join(f"{c:.2f}" for c in p) + ")" for p in points) + " mm"


def render(result: CheckResult, fmt: str = "text") -> str:
    """The verdicts of ``result`` in ``fmt`` (text, json or md)."""
    if fmt == "json":
        return json.dumps(result.to_dict(), indent=2) + "\n"
    if fmt == "md":
        return render_markdown(result)
    if fmt == "text":
        return render_text(result)
    raise ValueError(f"unknown format {fmt!r}; allowed are {', '.join(FORMATS)}")


def _summary(result: CheckResult) -> str:
    n = {s: sum(v.status == s for v in result.verdicts) for s in ("pass", "fail", "skip")}
    errors = len(result.error_failures)
    return (f"{len(result.verdicts)} rules: {n['pass']} passed, {n['fail']} failed ({errors} of severity error), "
            f"{n['skip']} skipped")


def render_text(result: CheckResult) -> str:
    rows = [(_MARK[v.status], v.severity, v.rule_id, format_quantity(v.value, v.kind), v.limit or "-", v.message)
            for v in result.verdicts]
    head = ("status", "severity", "rule", "value", "limit", "message")
    widths = [max(len(r[i]) for r in rows + [head]) for i in range(5)]
    line = lambda r: "  ".join(c.ljust(w) for c, w in zip(r[:5], widths)) + "  " + r[5]  # noqa: E731
    out = [f"design {result.design_name}, rule deck {result.deck_name} ({result.deck_path})", "",
           line(head), line(tuple("-" * w for w in widths) + ("-" * 7,))]
    out += [line(r) for r in rows]
    failed = result.failed
    if failed:
        out += ["", "failed rules:"]
    for v in failed:
        out.append(f"  {v.rule_id} [{v.severity}]: {v.title}")
        if v.parts:
            out.append(f"    parts: {', '.join(v.parts)}")
        where = _points(v.points)
        if where:
            out.append(f"    measured between {where}")
        for f in v.fixes:
            out.append(f"    fix: {f.text}")
    out += ["", _summary(result)]
    return "\n".join(out) + "\n"


def render_markdown(result: CheckResult) -> str:
    out = [f"## Design rules: `{result.design_name}` against deck `{result.deck_name}`", "",
           "| rule | severity | status | value | limit | message |", "|---|---|---|---:|---|---|"]
    for v in result.verdicts:
        status = f"**{v.status}**" if v.status == "fail" else v.status
        out.append(f"| `{v.rule_id}` | {v.severity} | {status} | {format_quantity(v.value, v.kind)} | "
                   f"{v.limit or '-'} | {v.message} |")
    if result.failed:
        out += ["", "### Failed rules", ""]
    for v in result.failed:
        parts = f" ({', '.join(v.parts)})" if v.parts else ""
        where = _points(v.points)
        out.append(f"- `{v.rule_id}`{parts}: {v.message}" + (f"; measured between {where}" if where else ""))
        for f in v.fixes:
            out.append(f"  - fix: {f.text}")
    out += ["", _summary(result)]
    return "\n".join(out) + "\n"


def render_measures(measures=None, fmt: str = "text") -> str:
    """The measure catalogue (key, kind, unit, description), with the values of ``measures`` if given."""
    rows = []
    for spec in MEASURES:
        m = measures[spec.key] if measures is not None else None
        rows.append({"key": spec.key, "kind": spec.kind, "unit": unit_of(spec.kind), "group": spec.group,
                     "description": spec.description,
                     **({"value": m.value, "parts": list(m.parts), "note": m.note} if m is not None else {})})
    if fmt == "json":
        return json.dumps({"design": measures.design_name if measures is not None else None,
                           "measures": rows}, indent=2) + "\n"
    if fmt == "md":
        head = "| measure | kind | unit |" + (" value |" if measures is not None else "") + " description |"
        out = [head, "|---|---|---|" + ("---:|" if measures is not None else "") + "---|"]
        for r in rows:
            val = f" {format_quantity(r['value'], r['kind'])} |" if measures is not None else ""
            out.append(f"| `{r['key']}` | {r['kind']} | {r['unit'] or '-'} |{val} {r['description']} |")
        return "\n".join(out) + "\n"
    if fmt != "text":
        raise ValueError(f"unknown format {fmt!r}; allowed are {', '.join(FORMATS)}")
    w = max(len(r["key"]) for r in rows)
    out = []
    if measures is not None:
        out += [f"measures of design {measures.design_name}", ""]
    for r in rows:
        val = f"{format_quantity(r['value'], r['kind']):>14}  " if measures is not None else ""
        out.append(f"{r['key']:<{w}}  {r['kind']:<6}  {val}{r['description']}")
    return "\n".join(out) + "\n"


def render_deck(deck: Deck, fmt: str = "text") -> str:
    """The resolved rules of ``deck``."""
    rows = [{"id": r.id, "title": r.title, "measure": r.measure, "severity": r.severity, "limit": r.limit_text(),
             "min": r.min, "max": r.max, "unit": unit_of(r.kind), "enabled": r.enabled, "source": r.source,
             "rationale": r.rationale, "origin": r.origin} for r in deck.rules]
    if fmt == "json":
        return json.dumps({"deck": deck.name, "path": deck.path, "chain": list(deck.chain), "rules": rows},
                          indent=2) + "\n"
    if fmt == "md":
        out = [f"Rule deck `{deck.name}`", "", "| rule | measure | limit | severity | source / rationale |",
               "|---|---|---|---|---|"]
        for r in rows:
            why = "; ".join(x for x in (r["source"], r["rationale"]) if x)
            off = " (off)" if not r["enabled"] else ""
            out.append(f"| `{r['id']}`{off} | `{r['measure']}` | {r['limit'] or '-'} | {r['severity']} | {why} |")
        return "\n".join(out) + "\n"
    if fmt != "text":
        raise ValueError(f"unknown format {fmt!r}; allowed are {', '.join(FORMATS)}")
    wi = max(len(r["id"]) for r in rows)
    wl = max(len(r["limit"] or "-") for r in rows)
    out = [f"rule deck {deck.name}: " + " <- ".join(reversed(deck.chain)), ""]
    for r in rows:
        off = "  (off)" if not r["enabled"] else ""
        out.append(f"{r['id']:<{wi}}  {r['severity']:<7}  {r['limit'] or '-':<{wl}}  {r['title']}{off}")
    return "\n".join(out) + "\n"
