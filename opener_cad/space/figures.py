"""Figures of the map (matplotlib Figure objects; nothing is written here: exporters save them).

Each map colours one figure over the two axes for the first value of the list, draws the
clearance rule's feasible boundary for every value of the list, shades where the verdict is
undetermined, boxes the paper's ranges, marks the Table 3 points and stars the paper's optimum
when the axes are two of the paper's factors.

Drawn for speed (``opener-cad map`` has a budget of 2 s, benchmarks/bench_space.py): the colour
is one image per map (the grid is regular), each boundary is traced once (contourpy, which
matplotlib's own contours use) and the same lines are drawn on every map, the legend names the
boundaries (no label placement search), and the layout is fixed (no tight_layout).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass

import numpy as np

from ..design import PARAMETER_BY_KEY
from .ranges import PAPER_RANGES

#: The paper's optimum (D mm, phi deg, beta deg).
PAPER_OPTIMUM = {"disk_diameter": 344.0, "disk_angle": 12.9, "convergence_angle": 58.4}
_TABLE3_COLUMNS = {"disk_diameter": "D_mm", "disk_angle": "phi_deg", "convergence_angle": "beta_deg"}

#: (figure key, file stem, title, unit) of the maps.
MAP_FIGURES = (
    ("clearance.seed_baffle.disk", "clearance", "seed-baffle clearance to the disks", "mm"),
    ("furrow.eq20_width", "eq20_width", "eq. 20 furrow width b", "mm"),
    ("furrow.surface_width", "surface_width", "furrow width at the soil surface", "mm"),
    ("height.m_above_surface", "m_above_surface", "height of m above the soil surface", "mm"),
    ("analytic.Y1_resistance_N", "y1_analytic", "analytic resistance Y1 (eqs. 1-19)", "N"),
)

#: Size of each map: 640 x 500 pixels.
FIGSIZE_IN, DPI = (6.4, 5.0), 100
_STYLES = ("-", "--", ":", "-.")
_COLOURS = ("white", "#ff7f0e", "#d62728", "#9467bd")


def table3_points() -> dict:
    """{factor key: (17,) array} of the paper's Table 3 runs."""
    from ..doe.results import table3_path

    with open(table3_path(), newline="") as fh:
        rows = list(csv.DictReader(fh))
    return {k: np.array([float(r[c]) for r in rows]) for k, c in _TABLE3_COLUMNS.items()}


@dataclass(frozen=True)
class Boundary:
    """The feasible region's boundary for one value of the list: polylines (k, 2) in axis units."""

    label: str
    lines: tuple
    style: str
    colour: str


def boundaries(grid) -> list[Boundary]:
    """Each list value's clearance boundaries at the rule's limits, traced once for all the maps.

    Where the exact clearance is not known the upper bound stands in (an interference's depth);
    the undetermined points are shaded apart."""
    from contourpy import contour_generator

    lo, hi = grid.clearance_limits
    unit = PARAMETER_BY_KEY[grid.list_key].unit
    out = []
    for i in range(grid.feasible.shape[0]):
        c = np.asarray(grid.figures["clearance.seed_baffle.disk"][i], dtype=float)
        c = np.where(np.isfinite(c), c, np.asarray(grid.figures["clearance_upper"][i], dtype=float))
        gen = contour_generator(grid.x, grid.y, np.ma.masked_invalid(c), line_type="Separate")
        lines = tuple(seg for limit in (lo, hi) if limit is not None for seg in gen.lines(limit))
        label = f"boundary at {grid.list_key} {grid.list_values[i]:g} {unit}" if grid.list_values else "boundary"
        if not lines:
            share = float((np.asarray(grid.feasible[i]) == 1).mean())
            label += ": feasible everywhere" if share == 1 else ": feasible nowhere" if share == 0 else ""
        out.append(Boundary(label, lines, _STYLES[i % 4], _COLOURS[i % 4]))
    return out


def map_figures(grid):
    """Yield ``(file stem, Figure)`` for every map figure the grid has, one after the other.

    The maps share everything but their colour: the axes, the boundaries, the paper's ranges, the
    Table 3 runs and the legend are drawn into one Figure once, and each map swaps in its image,
    its colour bar and its title. Save each Figure before taking the next."""
    from matplotlib.collections import LineCollection
    from matplotlib.figure import Figure

    maps = [(key, stem, title, unit) for key, stem, title, unit in MAP_FIGURES if key in grid.figures]
    fig = Figure(figsize=FIGSIZE_IN, dpi=DPI)
    ax = fig.add_axes((0.12, 0.25, 0.68, 0.62))
    cax = fig.add_axes((0.83, 0.25, 0.03, 0.62))
    x, y = grid.x, grid.y
    dx, dy = (x[1] - x[0]) / 2, (y[1] - y[0]) / 2
    extent = (x[0] - dx, x[-1] + dx, y[0] - dy, y[-1] + dy)
    image = ax.imshow(np.zeros((len(y), len(x))), origin="lower", extent=extent, aspect="auto",
                      interpolation="nearest", cmap="viridis")
    colorbar = fig.colorbar(image, cax=cax)
    undetermined = (np.asarray(grid.feasible) == -1).any(axis=0)
    if undetermined.any():
        shade = np.zeros(undetermined.shape + (4,))
        shade[undetermined] = (0.5, 0.5, 0.5, 0.6)
        ax.imshow(shade, origin="lower", extent=extent, aspect="auto", interpolation="nearest")
        ax.plot([], [], "s", color=(0.5, 0.5, 0.5, 0.6), label="clearance undetermined")
    for b in boundaries(grid):
        ax.add_collection(LineCollection(b.lines, colors=b.colour, linestyles=b.style, linewidths=1.6,
                                         label=b.label))
    xr, yr = PAPER_RANGES.get(grid.x_key), PAPER_RANGES.get(grid.y_key)
    if xr and yr:
        ax.plot([xr[0], xr[1], xr[1], xr[0], xr[0]], [yr[0], yr[0], yr[1], yr[1], yr[0]], color="k", lw=0.8,
                label="paper's ranges")
    if grid.x_key in _TABLE3_COLUMNS and grid.y_key in _TABLE3_COLUMNS:
        table3 = table3_points()
        ax.plot(table3[grid.x_key], table3[grid.y_key], "o", mfc="none", mec="k", ms=6, label="Table 3 runs")
        ax.plot([PAPER_OPTIMUM[grid.x_key]], [PAPER_OPTIMUM[grid.y_key]], "*", color="gold", mec="k", ms=14,
                label="paper's optimum")
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_xlabel(f"{grid.x_key} [{PARAMETER_BY_KEY[grid.x_key].unit}]")
    ax.set_ylabel(f"{grid.y_key} [{PARAMETER_BY_KEY[grid.y_key].unit}]")
    ax.legend(loc="upper center", bbox_to_anchor=(0.55, -0.13), ncol=2, fontsize=7, frameon=False)
    lo, hi = grid.clearance_limits
    limit = " and ".join(t for t in (f">= {lo:g} mm" if lo is not None else "",
                                     f"<= {hi:g} mm" if hi is not None else "") if t)
    fixed = ", ".join(f"{k} {v:g}" for k, v in grid.fixed.items())
    lp = PARAMETER_BY_KEY[grid.list_key]
    colour = f"colour: {grid.list_key} {grid.list_values[0]:g} {lp.unit}; " if grid.list_values else ""
    for key, stem, title, unit in maps:
        value = np.ma.masked_invalid(np.asarray(grid.figures[key][0], dtype=float))
        image.set_data(value)
        image.set_clim(*((value.min(), value.max()) if value.count() else (0.0, 1.0)))
        colorbar.set_label(f"{title} [{unit}]")
        ax.set_title(f"{title}\n{colour}lines: clearance {limit}" + (f"; {fixed}" if fixed else ""), fontsize=8)
        yield stem, fig
