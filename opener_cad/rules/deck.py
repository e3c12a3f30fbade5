"""Rule decks: versioned TOML files of rules (data), read, validated and resolved here (no printing).

The grammar is documented at the top of ``rules/default.toml``. In short::

    format = 1                          # version of this grammar (required)
    name = "my-deck"                    # optional
    extends = "default"                 # optional: a deck name in rules/ or a path relative to this file
    disable = ["mesh.triangles"]        # optional: switch rules of the base deck off

    [[rule]]                            # a new rule
    id = "seed_baffle.disk_clearance"   # stable id: lower-case letters, digits, '.', '_', '-'
    title = "..."
    measure = "clearance.seed_baffle.disk"   # a key of the measure catalogue
    min = "1.6 mm"                      # limits with their unit inline (min and/or max, or none)
    severity = "error"                  # error | warning | info
    source = "..."                      # and/or rationale = "..." (at least one)
    enabled = true                      # optional

    [override."furrow.kernel_width"]    # change fields of a rule of the base deck
    min = "12 mm"

Every error names the file, the line and the reason (:class:`RuleDeckError`).
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import RuleDeckError, did_you_mean
from ..tomlfile import TomlLines, shipped_folder
from .catalogue import MEASURE_BY_KEY
from ..units import QuantityError, format_quantity, to_internal

FORMAT_VERSION = 1
SEVERITIES = ("error", "warning", "info")
RULE_KEYS = ("id", "title", "measure", "min", "max", "severity", "source", "rationale", "enabled")
OVERRIDE_KEYS = ("title", "min", "max", "severity", "source", "rationale", "enabled")
TOP_KEYS = ("format", "name", "extends", "disable", "rule", "override", "description", "general_tolerance")
#: The general tolerances of the workshop drawings when a deck names none (ISO 2768-1, class m),
#: and the classes a deck may name: ISO 2768-1's f, m, c, v, optionally with ISO 2768-2's H, K, L.
GENERAL_TOLERANCE = "ISO 2768-m"
GENERAL_TOLERANCE_PATTERN = re.compile(r"ISO 2768-[fmcv][HKL]?")
ID_PATTERN = re.compile(r"[a-z0-9][a-z0-9_.\-]{0,79}")

#: The folder of the decks shipped with opener-cad (rules/ at the top of the repository).
DECK_DIR = shipped_folder("rules", "decks")
DEFAULT_DECK = "default"


@dataclass(frozen=True)
class Rule:
    """One rule: a limit (min and/or max) on one measure, with severity and provenance."""

    id: str
    title: str
    measure: str
    severity: str
    min: float | None = None  # in the measure's unit
    max: float | None = None
    source: str = ""
    rationale: str = ""
    enabled: bool = True
    origin: str = ""  # "file:line" where the rule (or its last override) was written

    @property
    def kind(self) -> str:
        return MEASURE_BY_KEY[self.measure].kind

    def limit_text(self) -> str:
        """'>= 1.6 mm', '<= 0 mm^3', '320 mm .. 400 mm', or '' for a rule without limits."""
        lo = None if self.min is None else format_quantity(self.min, self.kind)
        hi = None if self.max is None else format_quantity(self.max, self.kind)
        if lo and hi:
            return f"{lo} .. {hi}"
        if lo:
            return f">= {lo}"
        if hi:
            return f"<= {hi}"
        return ""


@dataclass(frozen=True)
class Deck:
    """A resolved deck: its rules in order (base deck's first), disabled ones kept with enabled=False."""

    name: str
    path: str
    rules: tuple[Rule, ...]
    chain: tuple[str, ...] = field(default=())  # the files read, base first
    general_tolerance: str = GENERAL_TOLERANCE  # for dimensions without their own (the workshop drawings)

    def rule(self, rule_id: str) -> Rule:
        for r in self.rules:
            if r.id == rule_id:
                return r
        raise KeyError(rule_id)


# ----------------------------------------------------------------------------
# locating lines

class _Lines(TomlLines):
    """The lines of a deck's keys: top-level keys, the rules ([[rule]]) and the overrides."""

    def rule(self, index: int, key: str | None = None) -> int | None:
        return self.line(("rule",), key, index)

    def override(self, rule_id: str, key: str | None = None) -> int | None:
        return self.line(("override", rule_id), key)

    def top(self, key: str) -> int | None:
        return self.keys.get(((), None, key))


# ----------------------------------------------------------------------------
# reading

def resolve_deck_path(name_or_path: str | Path, relative_to: Path | None = None) -> Path:
    """A deck name ('default') -> rules/<name>.toml; a path is taken as is (relative to ``relative_to``)."""
    text = str(name_or_path)
    if re.fullmatch(r"[A-Za-z0-9_\-]+", text) and not text.endswith(".toml"):
        return DECK_DIR / f"{text}.toml"
    p = Path(text)
    if not p.is_absolute() and relative_to is not None:
        p = relative_to / p
    return p


def load_deck(name_or_path: str | Path | None = None) -> Deck:
    """Read and resolve a deck (default: ``rules/default.toml``); raises :class:`RuleDeckError`."""
    path = resolve_deck_path(name_or_path or DEFAULT_DECK)
    return _load(path, seen=())


def _load(path: Path, seen: tuple[str, ...]) -> Deck:
    where = str(path)
    key = str(path.resolve()) if path.exists() else where
    if key in seen:
        raise RuleDeckError(where, "'extends' makes a cycle: " + " -> ".join(seen + (key,)))
    from ..tomlfile import read_toml

    text, data = read_toml(path, "rule deck", lambda reason, line: RuleDeckError(where, reason, line))
    lines = _Lines(text)

    def err(reason: str, line: int | None):
        raise RuleDeckError(where, reason, line)

    for k in data:
        if k not in TOP_KEYS:
            err(f"unknown key '{k}'{did_you_mean(k, TOP_KEYS)}; allowed are {', '.join(TOP_KEYS)}",
                lines.top(k) or lines.line((k,)))
    fmt = data.get("format")
    if fmt is None:
        err(f"missing 'format = {FORMAT_VERSION}' (the version of the deck grammar)", 1)
    if isinstance(fmt, bool) or fmt != FORMAT_VERSION:
        err(f"format = {fmt!r}: this opener-cad reads rule decks of format {FORMAT_VERSION}", lines.top("format"))

    base: Deck | None = None
    if "extends" in data:
        ext = data["extends"]
        if not isinstance(ext, str) or not ext.strip():
            err("extends: expected a deck name such as \"default\" or a path", lines.top("extends"))
        base_path = resolve_deck_path(ext, relative_to=path.parent)
        if not base_path.exists():
            err(f"extends = \"{ext}\": no such deck ({base_path})", lines.top("extends"))
        base = _load(base_path, seen + (key,))
    rules: list[Rule] = list(base.rules) if base else []
    base_ids = {r.id for r in rules}

    # new rules
    raw_rules = data.get("rule", [])
    if not isinstance(raw_rules, list):
        err("'rule' must be an array of tables: write each rule under [[rule]]", lines.top("rule"))
    own_ids: dict[str, int] = {}
    for i, raw in enumerate(raw_rules):
        rule = _parse_rule(raw, i, where, lines)
        line = lines.rule(i, "id")
        if rule.id in own_ids:
            err(f"duplicate rule id '{rule.id}' (first at line {own_ids[rule.id]})", line)
        if rule.id in base_ids:
            err(f"duplicate rule id '{rule.id}': the base deck has it; change it with "
                f"[override.\"{rule.id}\"] or pick a new id", line)
        own_ids[rule.id] = line or 0
        rules.append(rule)

    # overrides of base rules
    overrides = data.get("override", {})
    if not isinstance(overrides, dict):
        err("'override' must be tables: [override.\"rule.id\"]", lines.top("override"))
    for rule_id, changes in overrides.items():
        line = lines.override(rule_id)
        if rule_id not in base_ids and isinstance(changes, dict) and any(isinstance(v, dict) for v in changes.values()):
            line = next((n for (name, _), n in lines.headers.items() if name[:2] == ("override", rule_id)), None)
            err(f"override.{rule_id}...: write the rule id in quotes, e.g. [override.\"furrow.kernel_width\"]", line)
        if rule_id not in base_ids:
            known = sorted(base_ids) if base_ids else []
            err(f"override of unknown rule '{rule_id}'{did_you_mean(rule_id, known)}"
                + ("" if base else " (this deck extends no deck)"), line)
        if not isinstance(changes, dict):
            err(f"override \"{rule_id}\": expected a table of fields", line)
        idx = next(j for j, r in enumerate(rules) if r.id == rule_id)
        rules[idx] = _apply_override(rules[idx], changes, where, lines, rule_id)

    # switching rules off
    disable = data.get("disable", [])
    if not isinstance(disable, list) or not all(isinstance(x, str) for x in disable):
        err("disable: expected a list of rule ids", lines.top("disable"))
    known_ids = [r.id for r in rules]
    for rule_id in disable:
        if rule_id not in known_ids:
            err(f"disable: unknown rule '{rule_id}'{did_you_mean(rule_id, known_ids)}", lines.top("disable"))
        idx = known_ids.index(rule_id)
        rules[idx] = dataclasses.replace(rules[idx], enabled=False, origin=f"{where}:{lines.top('disable')}")

    name = data.get("name", path.stem)
    if not isinstance(name, str):
        err("name: expected a string", lines.top("name"))
    general = data.get("general_tolerance", base.general_tolerance if base else GENERAL_TOLERANCE)
    if not isinstance(general, str) or not GENERAL_TOLERANCE_PATTERN.fullmatch(general):
        err(f"general_tolerance = {general!r}: expected an ISO 2768 class such as \"ISO 2768-m\" or "
            "\"ISO 2768-mK\" (f, m, c or v; then H, K or L)", lines.top("general_tolerance"))
    chain = (base.chain if base else ()) + (where,)
    return Deck(name=name, path=where, rules=tuple(rules), chain=chain, general_tolerance=general)


def _parse_rule(raw, index: int, where: str, lines: _Lines) -> Rule:
    def err(reason: str, key: str | None = None):
        raise RuleDeckError(where, reason, lines.rule(index, key))

    if not isinstance(raw, dict):
        err("each [[rule]] must be a table")
    for k in raw:
        if k not in RULE_KEYS:
            err(f"unknown rule field '{k}'{did_you_mean(k, RULE_KEYS)}; allowed are {', '.join(RULE_KEYS)}", k)
    for k in ("id", "title", "measure", "severity"):
        if k not in raw:
            err(f"rule #{index + 1}{' ' + repr(raw.get('id')) if 'id' in raw else ''}: missing '{k}'")
        if not isinstance(raw[k], str) or not raw[k].strip():
            err(f"{k}: expected a non-empty string", k)
    rule_id = raw["id"]
    if not ID_PATTERN.fullmatch(rule_id):
        err(f"id '{rule_id}': use lower-case letters, digits, '.', '_' or '-' (at most 80)", "id")
    measure = raw["measure"]
    if measure not in MEASURE_BY_KEY:
        err(f"rule '{rule_id}': unknown measure '{measure}'{did_you_mean(measure, MEASURE_BY_KEY)}; "
            "'opener-cad rules measures' lists them", "measure")
    if not (raw.get("source") or raw.get("rationale")):
        err(f"rule '{rule_id}': give its 'source' or its 'rationale'")
    fields = _common_fields(raw, MEASURE_BY_KEY[measure].kind,
                            lambda reason, key: err(f"rule '{rule_id}': {reason}", key))
    rule = Rule(id=rule_id, title=raw["title"].strip(), measure=measure,
                origin=f"{where}:{lines.rule(index, 'id')}", **fields)
    _check_limits(rule, lambda reason: err(f"rule '{rule_id}': {reason}", "min"))
    return rule


def _apply_override(rule: Rule, changes: dict, where: str, lines: _Lines, rule_id: str) -> Rule:
    def err(reason: str, key: str | None = None):
        raise RuleDeckError(where, f"override \"{rule_id}\": {reason}", lines.override(rule_id, key))

    for k in changes:
        if k not in OVERRIDE_KEYS:
            hint = " (a rule's id and measure cannot be overridden: add a new rule)" if k in ("id", "measure") else ""
            err(f"unknown field '{k}'{did_you_mean(k, OVERRIDE_KEYS)}{hint}", k)
    fields = _common_fields(changes, rule.kind, err)
    for k in ("title",):
        if k in changes:
            if not isinstance(changes[k], str) or not changes[k].strip():
                err(f"{k}: expected a non-empty string", k)
            fields[k] = changes[k].strip()
    # a limit written as "none" removes it
    new = dataclasses.replace(rule, origin=f"{where}:{lines.override(rule_id)}", **fields)
    _check_limits(new, lambda reason: err(reason, "min"))
    return new


def _common_fields(raw: dict, kind: str, err) -> dict:
    out: dict = {}
    if "severity" in raw:
        if raw["severity"] not in SEVERITIES:
            err(f"severity '{raw['severity']}': allowed are {', '.join(SEVERITIES)}", "severity")
        out["severity"] = raw["severity"]
    for k in ("min", "max"):
        if k in raw:
            if raw[k] == "none":
                out[k] = None
                continue
            try:  # units inline: a bare number only for the plain kinds (count, ratio)
                out[k] = to_internal(raw[k], kind, bare_number=False)
            except QuantityError as exc:
                err(f"{k} = {raw[k]!r}: {exc}", k)
    for k in ("source", "rationale"):
        if k in raw:
            if not isinstance(raw[k], str):
                err(f"{k}: expected a string", k)
            out[k] = raw[k].strip()
    if "enabled" in raw:
        if not isinstance(raw["enabled"], bool):
            err("enabled: expected true or false", "enabled")
        out["enabled"] = raw["enabled"]
    return out


def _check_limits(rule: Rule, err) -> None:
    if rule.min is not None and rule.max is not None and rule.min > rule.max:
        err(f"min ({format_quantity(rule.min, rule.kind)}) is above max ({format_quantity(rule.max, rule.kind)})")
