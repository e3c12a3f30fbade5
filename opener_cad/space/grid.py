"""The map: two parameters on a grid, the others fixed, one more taking a list of values (pure data)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import ParameterError
from ..design_arrays import design_arrays
from .evaluate import CLEARANCE, Y1_KEY, figures_of, rule_verdicts, verdict

#: The rule whose limits draw the feasible region's boundary on the clearance map.
BOUNDARY_RULE = "seed_baffle.disk_clearance"


@dataclass(frozen=True)
class MapGrid:
    x_key: str
    y_key: str
    x: np.ndarray  # (nx,)
    y: np.ndarray  # (ny,)
    list_key: str
    list_values: tuple[float, ...]  # () when the list's key is on an axis: then the first axis has length 1
    fixed: dict  # key -> value (mm, deg) of the --at options
    figures: dict  # measure key -> (n_list, ny, nx)
    clearance_limits: tuple  # (min, max) of the boundary rule, mm (None where absent)
    feasible: np.ndarray  # (n_list, ny, nx) int8: 1 pass, 0 fail, -1 undetermined (boundary rule)
    rule_verdicts: dict = field(default_factory=dict)  # rule id -> (n_list, ny, nx)
    skipped_rules: tuple = ()
    boundary_rule: str = BOUNDARY_RULE


def check_resolution(resolution) -> None:
    """Refuse an empty or degenerate grid (a ParameterError naming --resolution)."""
    if isinstance(resolution, bool) or not isinstance(resolution, int) or not 2 <= resolution <= 2000:
        raise ParameterError("--resolution", resolution, "an empty grid: give 2 to 2000 points per axis")


def map_grid(x_key: str, y_key: str, x_range, y_range, resolution: int, fixed: dict | None = None,
             list_key: str = "seed_baffle_thickness", list_values=(), deck=None, mechanics=None) -> MapGrid:
    """Evaluate every closed form on a ``resolution`` x ``resolution`` grid of (x_key, y_key)."""
    from ..rules.deck import load_deck

    if x_key == y_key:
        raise ParameterError("--y", y_key, f"must differ from --x ({x_key})")
    check_resolution(resolution)
    fixed = dict(fixed or {})
    for k in (x_key, y_key):
        if k in fixed:
            raise ParameterError("--at", k, "is on an axis of the map; it cannot also be fixed")
    deck = deck or load_deck()
    x = np.linspace(x_range[0], x_range[1], resolution)
    y = np.linspace(y_range[0], y_range[1], resolution)
    arrays = dict(fixed)
    arrays[x_key] = x[None, None, :]
    arrays[y_key] = y[None, :, None]
    values = () if list_key in (x_key, y_key) else tuple(float(v) for v in list_values)
    if values:
        if list_key in fixed:
            raise ParameterError("--at", list_key, "takes a list of values on the map; it cannot also be fixed")
        arrays[list_key] = np.asarray(values, dtype=float)[:, None, None]
    da = design_arrays(arrays)
    figs = figures_of(da, mechanics)
    rv = rule_verdicts(deck, figs)
    rule = next((r for r in deck.rules if r.id == BOUNDARY_RULE), None)
    limits = (rule.min, rule.max) if rule is not None else (None, None)
    feasible = verdict(limits[0], limits[1], figs, CLEARANCE)
    return MapGrid(x_key, y_key, x, y, list_key, values, fixed, figs, limits, feasible,
                   {r.id: v for r, v in rv.evaluated}, rv.skipped)


#: The figures of grid.csv after the varying parameters, by catalogue measure key where they are one: the
#: mapped figures, and for the clearance its method and its upper bound (the exact value where known, the
#: deepest reach into a disk where the baffle interferes).
GRID_COLUMNS = ("clearance.seed_baffle.disk", "clearance_upper", "clearance_method", "furrow.eq20_width",
                "furrow.surface_width", "height.m_above_surface", Y1_KEY)


def grid_columns(grid: MapGrid, digits: int = 6) -> tuple[list[str], list[np.ndarray]]:
    """(header, columns) of grid.csv: one row per list value, y value and x value (x fastest); the varying
    parameters (mm or deg; as text with ``digits`` significant digits, each value formatted once), the
    figures of :data:`GRID_COLUMNS` the grid has, and the boundary rule's verdict ``feasible`` (1 pass,
    0 fail, -1 undetermined)."""
    from ..exporters.tables import formatted_values

    shape = grid.feasible.shape
    axes = {grid.list_key: np.asarray(grid.list_values)[:, None, None]} if grid.list_values else {}
    axes.update({grid.y_key: grid.y[None, :, None], grid.x_key: grid.x[None, None, :]})
    axes = {k: formatted_values(v, digits) for k, v in axes.items()}
    names = [c for c in GRID_COLUMNS if c in grid.figures]
    header = list(axes) + names + ["feasible"]
    columns = [np.broadcast_to(v, shape) for v in axes.values()]
    columns += [np.broadcast_to(grid.figures[c], shape) for c in names] + [grid.feasible]
    return header, columns
