"""Factors of the study and their three levels (coded -1, 0, +1).

The default is the paper's Table 2: D 320/360/400 mm, phi 10/15/20 deg, beta
55/65/75 deg. Other factors and levels come from a TOML levels file, values with
units (``"320 mm"``), every factor a parameter of :class:`~opener_cad.design.Design`::

    [factors.disk_diameter]
    levels = ["320 mm", "360 mm", "400 mm"]   # low, centre, high

    [factors.depth]
    low = "30 mm"                             # or just the two ends
    high = "50 mm"

    [fixed]                                   # optional: held in every run
    disk_thickness = "5 mm"

Values are floats in mm or deg inside (the design's internal units).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from ..design import FACTORS, PARAMETER_BY_KEY, Design, design_from_mapping, unknown_parameter
from ..errors import ParameterError
from ..units import format_quantity, parse_quantity
from .errors import LevelsFileError

#: How a parameter's symbol is printed in tables and equations.
_PRETTY = {"phi": "φ", "beta": "β"}

#: Box-Behnken designs this package generates: every pair of factors at ±1 (Box & Behnken 1960).
MIN_FACTORS, MAX_FACTORS = 3, 5


@dataclass(frozen=True)
class Factor:
    """One factor: a design parameter varied over ``low`` .. ``high`` (mm or deg).

    The coded level is ``(x - centre) / half_range``, so low, centre and high are
    -1, 0, +1 (Design-Expert's coding of a Box-Behnken factor).
    """

    key: str
    low: float
    high: float

    def __post_init__(self):
        if self.key not in PARAMETER_BY_KEY:
            raise ParameterError(self.key, "", "not a design parameter; 'opener-cad params' lists them")
        if not (math.isfinite(self.low) and math.isfinite(self.high)) or not self.low < self.high:
            raise ParameterError(self.key, f"{self.low:g} .. {self.high:g}",
                                 "the low level must be below the high level")

    @property
    def param(self):
        return PARAMETER_BY_KEY[self.key]

    @property
    def unit(self) -> str:
        return self.param.unit

    @property
    def kind(self) -> str:
        return self.param.kind

    @property
    def symbol(self) -> str:
        """Short ASCII name: D, phi, beta, h, or the parameter key."""
        return self.param.symbol or self.key

    @property
    def label(self) -> str:
        """Name for people: D, φ, β, or the key."""
        return _PRETTY.get(self.symbol, self.symbol)

    @property
    def column(self) -> str:
        """Header of the actual-level column in a run table: ``D_mm``, ``phi_deg``."""
        return f"{self.symbol}_{self.unit}"

    @property
    def center(self) -> float:
        return (self.low + self.high) / 2

    @property
    def half_range(self) -> float:
        return (self.high - self.low) / 2

    @property
    def levels(self) -> tuple[float, float, float]:
        return (self.low, self.center, self.high)

    def coded(self, actual):
        """Coded level(s) of actual value(s) (float or numpy array)."""
        return (actual - self.center) / self.half_range

    def actual(self, coded):
        """Actual value(s) in mm or deg of coded level(s)."""
        return self.center + coded * self.half_range

    def describe(self) -> str:
        lo, c, hi = (format_quantity(v, self.kind, 6) for v in self.levels)
        return f"{self.label} ({self.key}): {lo} / {c} / {hi}"


@dataclass(frozen=True)
class Levels:
    """The factors of a study (in order) and the design every run starts from."""

    factors: tuple[Factor, ...]
    base: Design = field(default_factory=Design)
    source: str = "Table 2 of the paper"

    def __post_init__(self):
        keys = [f.key for f in self.factors]
        if len(set(keys)) != len(keys):
            raise ParameterError("factors", ", ".join(keys), "each factor may appear once")

    @property
    def keys(self) -> tuple[str, ...]:
        return tuple(f.key for f in self.factors)

    def design(self, actual: Mapping[str, float], name: str) -> Design:
        """The base design with the factors set to ``actual`` (mm/deg by key)."""
        return self.base.replace(name=name, **{k: float(v) for k, v in actual.items()})

    def to_dict(self) -> dict[str, Any]:
        return {"source": self.source,
                "factors": [{"key": f.key, "symbol": f.symbol, "unit": f.unit,
                             "levels": list(f.levels)} for f in self.factors]}


#: The paper's Table 2.
TABLE2 = Levels(factors=(Factor("disk_diameter", 320.0, 400.0),
                         Factor("disk_angle", 10.0, 20.0),
                         Factor("convergence_angle", 55.0, 75.0)))
assert TABLE2.keys == FACTORS


def load_levels(path: str | Path) -> Levels:
    """Read a TOML levels file (see the module docstring); errors name the file and factor."""
    from ..tomlfile import read_toml

    p = Path(path)
    text, data = read_toml(p, "levels file", lambda reason, line: LevelsFileError(
        str(path), reason + (f" (line {line})" if line else "")))
    unknown = set(data) - {"factors", "fixed"}
    if unknown:
        raise LevelsFileError(str(path), f"unknown table or key {sorted(unknown)[0]!r}: "
                              "allowed are [factors.<parameter>] and [fixed]")
    table = data.get("factors")
    if not isinstance(table, dict) or not table:
        raise LevelsFileError(str(path), "no factors: add [factors.<parameter>] tables with "
                              "levels = [\"low\", \"centre\", \"high\"]")
    factors = [_factor(str(path), key, spec) for key, spec in table.items()]
    if not MIN_FACTORS <= len(factors) <= MAX_FACTORS:
        raise LevelsFileError(str(path), f"{len(factors)} factors: a Box-Behnken design here has "
                              f"{MIN_FACTORS} to {MAX_FACTORS} factors")
    fixed = data.get("fixed", {})
    if not isinstance(fixed, dict):
        raise LevelsFileError(str(path), "[fixed] must be a table of parameter = \"value unit\"")
    clash = set(fixed) & {f.key for f in factors}
    if clash:
        key = sorted(clash)[0]
        raise LevelsFileError(str(path), "a factor cannot also be fixed", key)
    try:
        base = design_from_mapping(fixed, source=str(path)) if fixed else Design()
    except ParameterError as exc:
        raise LevelsFileError(str(path), f"[fixed] {exc.parameter} = {exc.value}: {exc.allowed}",
                              exc.parameter) from None
    levels = Levels(tuple(factors), base=base, source=str(path))
    _check_corners(levels, str(path))
    return levels


def _factor(path: str, key: str, spec: object) -> Factor:
    if key not in PARAMETER_BY_KEY:
        raise LevelsFileError(path, unknown_parameter(key), key)
    param = PARAMETER_BY_KEY[key]
    if not isinstance(spec, dict):
        raise LevelsFileError(path, 'expected a table with levels = ["low", "centre", "high"]', key)
    extra = set(spec) - {"levels", "low", "high"}
    if extra:
        raise LevelsFileError(path, f"unknown key {sorted(extra)[0]!r}: allowed are levels, or low and high", key)

    def read(raw: object) -> float:
        try:
            value = parse_quantity(raw, param.kind, key)
        except ParameterError as exc:
            raise LevelsFileError(path, f"{exc.value}: {exc.allowed}", key) from None
        if not param.contains(value):
            raise LevelsFileError(path, f"{format_quantity(value, param.kind, 6)} is outside the "
                                  f"allowed range {param.allowed()}", key)
        return value

    if "levels" in spec:
        if "low" in spec or "high" in spec:
            raise LevelsFileError(path, "give either levels or low and high, not both", key)
        raw = spec["levels"]
        if not isinstance(raw, list) or len(raw) != 3:
            raise LevelsFileError(path, 'levels must list three values: ["low", "centre", "high"]', key)
        low, mid, high = (read(v) for v in raw)
        if not low < high:
            raise LevelsFileError(path, "the levels must rise: low < centre < high", key)
        if abs(mid - (low + high) / 2) > 1e-9 * (high - low):
            raise LevelsFileError(path, f"centre level {format_quantity(mid, param.kind, 6)} is not "
                                  f"midway between low and high ({format_quantity((low + high) / 2, param.kind, 6)}): "
                                  "Box-Behnken levels are equally spaced (-1, 0, +1)", key)
    else:
        if "low" not in spec or "high" not in spec:
            raise LevelsFileError(path, "give levels = [low, centre, high], or both low and high", key)
        low, high = read(spec["low"]), read(spec["high"])
        if not low < high:
            raise LevelsFileError(path, "low must be below high", key)
    return Factor(key, low, high)


def _check_corners(levels: Levels, path: str) -> None:
    """Every combination of the extreme levels must make a valid design."""
    import itertools

    for combo in itertools.product(*[(f.low, f.high) for f in levels.factors]):
        values = dict(zip(levels.keys, combo))
        try:
            levels.design(values, "check")
        except ParameterError as exc:
            desc = ", ".join(f"{k} = {v:g}" for k, v in values.items())
            raise LevelsFileError(path, f"at {desc}: {exc}", exc.parameter) from None

