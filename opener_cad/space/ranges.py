"""Ranges of the design space: the paper's for its factors, the allowed ones as the outer limit.

Parsing of "key=value" and "low,high" with units happens here (pure; errors are ParameterError).
"""

from __future__ import annotations

from ..design import parameter
from ..errors import ParameterError
from ..units import format_quantity, parse_quantity

#: The paper's ranges of its three factors (section "Structural design", Table 2) and the sowing
#: depth's +-10 mm of the default deck's rule factor.depth.
PAPER_RANGES = {"disk_diameter": (320.0, 400.0), "disk_angle": (10.0, 20.0), "convergence_angle": (55.0, 75.0),
                "depth": (30.0, 50.0)}


def default_range(key: str) -> tuple[float, float]:
    """The paper's range for its factors; else half to one and a half times the default, within the
    allowed range."""
    if key in PAPER_RANGES:
        return PAPER_RANGES[key]
    p = parameter(key, "parameter")
    lo, hi = 0.5 * p.default, 1.5 * p.default
    if p.default == 0:
        lo, hi = p.low, min(p.high, p.low + 10.0)
    return max(lo, p.low), min(hi, p.high)


def check_in_allowed(key: str, lo: float, hi: float, option: str) -> None:
    p = parameter(key, option)
    for v in (lo, hi):
        if not p.contains(v):
            raise ParameterError(option, f"{key} {format_quantity(v, p.kind)}",
                                 f"outside the allowed range of {key}, {p.allowed()}")
    if not lo < hi:
        raise ParameterError(option, f"{format_quantity(lo, p.kind)}..{format_quantity(hi, p.kind)}",
                             "an empty range: the low end must lie below the high end")


def parse_range(key: str, text: str | None, option: str) -> tuple[float, float]:
    """"low,high" with units (or None: :func:`default_range`), checked against the allowed range."""
    p = parameter(key, option)
    if text is None:
        lo, hi = default_range(key)
    else:
        parts = [s for s in str(text).split(",")]
        if len(parts) != 2:
            raise ParameterError(option, text, f"expected LOW,HIGH such as '{format_quantity(p.low, p.kind)},"
                                 f"{format_quantity(p.high, p.kind)}'")
        lo, hi = (parse_quantity(s, p.kind, option) for s in parts)
    check_in_allowed(key, lo, hi, option)
    return lo, hi


def parse_assignments(items, option: str = "--at") -> dict[str, float]:
    """["key=value", ...] -> {key: value in mm/deg}; the value within the allowed range."""
    out = {}
    for item in items or ():
        key, sep, value = str(item).partition("=")
        key = key.strip()
        if not sep or not value.strip():
            raise ParameterError(option, item, "expected key=value such as 'convergence_angle=58.4 deg'")
        p = parameter(key, option)
        v = parse_quantity(value.strip(), p.kind, key)
        if not p.contains(v):
            raise ParameterError(key, format_quantity(v, p.kind), f"allowed range is {p.allowed()} ({option})")
        out[key] = v
    return out


def parse_list(key: str, text: str | None, option: str) -> list[float]:
    """"v1,v2,..." with units -> floats, each within the allowed range (at least one)."""
    p = parameter(key, option)
    if text is None:
        return []
    parts = [s.strip() for s in str(text).split(",") if s.strip()]
    if not parts:
        raise ParameterError(option, repr(text), "an empty list: give at least one value")
    values = [parse_quantity(s, p.kind, option) for s in parts]
    for v in values:
        if not p.contains(v):
            raise ParameterError(option, format_quantity(v, p.kind), f"allowed range of {key} is {p.allowed()}")
    return values
