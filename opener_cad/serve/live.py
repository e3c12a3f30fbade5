"""What the page shows while a slider moves: the closed forms of one design, and the map through it.

Nothing is derived here: the figures are :func:`opener_cad.space.evaluate.figures_of` of the design
(the code of ``opener-cad map`` and ``sweep``: eq. 20's b, the furrow widths, m's heights, the
seed-baffle clearance with its method and bounds, the analytic Y1 of ``opener-cad forces``), the
verdicts are :func:`~opener_cad.space.evaluate.rule_verdicts` of the deck (every rule the closed
forms decide; the others wait for the exact build), and the map is
:func:`opener_cad.space.grid.map_grid` over two parameters with every other parameter at the
design's value, its feasible boundary traced by :func:`opener_cad.space.figures.boundaries`.
The results are plain data for the page (JSON); the page only draws them.
"""

from __future__ import annotations

import base64
import functools
import math
from dataclasses import dataclass

import numpy as np

from ..design import PARAMETER_BY_KEY, PARAMETERS, Design, parameter
from ..rules.catalogue import MEASURE_BY_KEY
from ..units import format_quantity, unit_of

#: The closed-form figures the page lists, in order: (key, label); units from the catalogue (Y1: N).
SHOWN = (
    ("furrow.eq20_width", "eq. 20: b = D (1 − cos β) sin(φ/2)"),
    ("furrow.surface_width", "furrow width at the soil surface"),
    ("furrow.bottom_width", "furrow width one step above the bottom"),
    ("height.m_above_surface", "m above the soil surface"),
    ("height.m_above_bottom", "m above the furrow bottom"),
    ("height.seed_outlet_above_bottom", "seed outlet above the furrow bottom"),
    ("clearance.seed_baffle.disk", "seed-baffle clearance to the disks"),
    ("clearance.seed_baffle.closed_form", "corner form s sin(φ/2) − (t/2) cos(φ/2)"),
    ("analytic.Y1_resistance_N", "analytic resistance Y1 (eqs. 1–19)"),
)
#: Where a closed-form width leaves a part out, the flag that says so (space.evaluate.MESH_WIDTHS).
HOLDS = {"furrow.surface_width": "surface_width_holds", "furrow.bottom_width": "bottom_width_holds"}
VERDICT_NAMES = {1: "pass", 0: "fail", -1: "undetermined"}

#: Grid points per axis of the page's map (``opener-cad map`` draws 200; the page redraws it as a slider
#: of a parameter off its axes moves, so it takes fewer).
MAP_RESOLUTION = 72
#: The parameter whose value draws the map's feasible boundary (opener-cad map lists several).
LIST_KEY = "seed_baffle_thickness"


def _number(v) -> float | None:
    v = float(np.asarray(v))
    return v if math.isfinite(v) else None


def _unit_and_text(key: str, value: float | None) -> tuple[str, str]:
    """The unit of a shown figure and its value for people (``format_quantity``; Y1 as ``forces`` prints it)."""
    if key not in MEASURE_BY_KEY:  # the analytic Y1
        return "N", "n/a" if value is None else f"{value:.2f} N"
    kind = MEASURE_BY_KEY[key].kind
    return unit_of(kind), format_quantity(value, kind, 5)


def closed_form_view(design: Design, deck, mechanics) -> dict:
    """The closed forms of ``design`` and the verdicts of every rule of ``deck`` they decide (JSON data)."""
    from ..closed_forms import METHOD_NAMES
    from ..design_arrays import design_arrays
    from ..space.evaluate import CLEARANCE, figures_of, rule_verdicts

    figs = figures_of(design_arrays(design.values()), mechanics)
    shown = []
    for key, label in SHOWN:
        if key not in figs:
            continue
        value = _number(figs[key])
        unit, text = _unit_and_text(key, value)
        row = {"key": key, "label": label, "value": value, "unit": unit, "text": text}
        if key in HOLDS:
            row["exact"] = bool(figs[HOLDS[key]])
        shown.append(row)
    method = METHOD_NAMES[int(figs["clearance_method"])]
    clearance = {"value": _number(figs[CLEARANCE]), "lower": _number(figs["clearance_lower"]),
                 "upper": _number(figs["clearance_upper"]), "method": method}
    verdicts = rule_verdicts(deck, figs)
    rules = [{"id": rule.id, "title": rule.title, "severity": rule.severity, "limit": rule.limit_text(),
              "measure": rule.measure, "status": VERDICT_NAMES[int(v)],
              "value": _number(figs[rule.measure]) if rule.measure in figs else None}
             for rule, v in verdicts.evaluated]
    return {"design": design.name, "values": design.values(), "figures": shown, "clearance": clearance,
            "buildable": bool(figs["buildable"]), "rules": rules,
            "after_build": [{"id": i, "reason": r} for i, r in verdicts.skipped]}


@dataclass(frozen=True)
class MapAxes:
    """The two parameters of the page's map."""

    x: str
    y: str

    def check(self) -> "MapAxes":
        parameter(self.x, "map x")
        parameter(self.y, "map y")
        if self.x == self.y:
            from ..errors import ParameterError

            raise ParameterError("map y", self.y, f"must differ from the map's x ({self.x})")
        return self


DEFAULT_AXES = MapAxes("disk_angle", "disk_diameter")


def axis_range(key: str, value: float) -> tuple[float, float]:
    """The map's (and a slider's) range of ``key``: ``opener-cad map``'s default range, widened to hold
    ``value`` with a margin, within the allowed range."""
    from ..space.ranges import default_range

    lo, hi = default_range(key)
    p = PARAMETER_BY_KEY[key]
    if not lo <= value <= hi:
        margin = 0.1 * (hi - lo)
        lo, hi = min(lo, value - margin), max(hi, value + margin)
    eps = 1e-6 * (p.high - p.low)
    return max(lo, p.low + (eps if p.low_open else 0.0)), min(hi, p.high - (eps if p.high_open else 0.0))


def map_key(design: Design, axes: MapAxes) -> tuple:
    """What the map of ``design`` depends on: the axes, their ranges and every other value."""
    values = design.values()
    ranges = (axis_range(axes.x, values[axes.x]), axis_range(axes.y, values[axes.y]))
    return (axes, ranges, tuple(v for k, v in values.items() if k not in (axes.x, axes.y)))


def map_view(design: Design, axes: MapAxes, deck, resolution: int = MAP_RESOLUTION) -> dict:
    """The feasible-region map of ``opener-cad map`` over ``axes`` through ``design`` (JSON data): the
    clearance on the grid (bytes, 0-254 over its range, 255 where unknown), the boundary rule's verdict
    per point, the boundary's polylines, the design's point, and the paper's box, runs and optimum where
    both axes are the paper's factors."""
    from ..space.figures import PAPER_OPTIMUM, boundaries
    from ..space.grid import map_grid
    from ..space.ranges import PAPER_RANGES

    axes.check()
    values = design.values()
    (xr, yr) = map_key(design, axes)[1]
    on_axis = LIST_KEY in (axes.x, axes.y)
    fixed = {k: v for k, v in values.items() if k not in (axes.x, axes.y, LIST_KEY)}
    grid = map_grid(axes.x, axes.y, xr, yr, resolution, fixed, LIST_KEY, () if on_axis else (values[LIST_KEY],),
                    deck)
    clearance = np.broadcast_to(grid.figures["clearance.seed_baffle.disk"], grid.feasible.shape)[0]
    clearance = np.asarray(clearance, dtype=float)
    known = np.isfinite(clearance)
    lo, hi = (float(clearance[known].min()), float(clearance[known].max())) if known.any() else (0.0, 1.0)
    scaled = np.where(known, np.round(254 * (clearance - lo) / max(hi - lo, 1e-12)), 255).astype(np.uint8)
    feasible = (np.asarray(grid.feasible[0]) + 1).astype(np.uint8)  # 0 undetermined, 1 fail, 2 pass
    (boundary,) = boundaries(grid)
    both_factors = axes.x in PAPER_OPTIMUM and axes.y in PAPER_OPTIMUM
    out = {
        "x": {"key": axes.x, "unit": PARAMETER_BY_KEY[axes.x].unit, "range": list(xr), "values": grid.x.tolist()},
        "y": {"key": axes.y, "unit": PARAMETER_BY_KEY[axes.y].unit, "range": list(yr), "values": grid.y.tolist()},
        "resolution": resolution,
        "clearance": {"bytes": base64.b64encode(scaled.tobytes()).decode("ascii"), "range_mm": [lo, hi]},
        "feasible": base64.b64encode(feasible.tobytes()).decode("ascii"),
        "rule": grid.boundary_rule, "limits_mm": list(grid.clearance_limits),
        "boundary": [np.round(line, 5).tolist() for line in boundary.lines], "boundary_label": boundary.label,
        "point": [values[axes.x], values[axes.y]],
        "list": None if on_axis else {"key": LIST_KEY, "value": values[LIST_KEY]},
        "feasible_fraction": float((np.asarray(grid.feasible[0]) == 1).mean()),
    }
    if axes.x in PAPER_RANGES and axes.y in PAPER_RANGES:
        out["paper_box"] = [list(PAPER_RANGES[axes.x]), list(PAPER_RANGES[axes.y])]
    if both_factors:
        t3 = _table3()
        out["table3"] = [[float(a), float(b)] for a, b in zip(t3[axes.x], t3[axes.y])]
        out["optimum"] = [PAPER_OPTIMUM[axes.x], PAPER_OPTIMUM[axes.y]]
    return out


@functools.lru_cache(maxsize=1)
def _table3() -> dict:
    """The paper's Table 3 runs (read once: the map is redrawn as sliders move)."""
    from ..space.figures import table3_points

    return table3_points()


def colour_table() -> list[list[int]]:
    """The map's colours, 256 RGB rows (matplotlib's viridis, the colours of ``opener-cad map``'s PNGs)."""
    from matplotlib import colormaps

    rgb = colormaps["viridis"](np.linspace(0.0, 1.0, 256))[:, :3]
    return np.round(255 * rgb).astype(int).tolist()


def parameter_rows(design: Design) -> list[dict]:
    """Every parameter as ``opener-cad params`` lists it (unit, default, allowed range, meaning), with the
    slider range of :func:`axis_range`, a step and the design's value as its field's text."""
    from .inputs import value_texts

    texts = value_texts(design)
    values = design.values()
    rows = []
    for p in PARAMETERS:
        lo, hi = axis_range(p.key, values[p.key])
        rows.append({"key": p.key, "symbol": p.symbol, "kind": p.kind, "unit": p.unit, "default": p.default,
                     "low": p.low, "high": p.high, "low_open": p.low_open, "high_open": p.high_open,
                     "allowed": p.allowed(), "group": p.group, "description": p.description,
                     "slider": [lo, hi], "step": slider_step(lo, hi), "value": values[p.key],
                     "text": texts[p.key]})
    return rows


def slider_step(lo: float, hi: float) -> float:
    """A round step of about a five-hundredth of the range (1, 2 or 5 times a power of ten)."""
    raw = (hi - lo) / 500
    power = 10 ** math.floor(math.log10(raw))
    return next(m * power for m in (1, 2, 5, 10) if m * power >= raw)
