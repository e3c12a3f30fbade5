"""The map, sweep and forces jobs: parse-free orchestration from options to data and files.

Each job checks every input and the output target before it computes, and writes only through
:mod:`opener_cad.exporters.tables` (all or nothing), so a bad input leaves nothing behind. The
CLI (opener_cad/cli/space.py) only turns options into arguments and prints what the jobs return.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..design import parameter
from ..errors import ParameterError
from . import ranges as rg


def _deck(rules):
    from ..rules.deck import load_deck

    return load_deck(rules)


def _mechanics(soil):
    from ..forces.model import mechanics

    return mechanics(soil)


#: Significant digits of the map's grid.csv and grid.json (1 um in a 344 mm diameter; the grid's own
#: spacing is coarser by far).
MAP_DIGITS = 6


@dataclass(frozen=True)
class MapInputs:
    """Every input of a map, read and checked before any work (the axes, ranges, fixed values, the list of
    seed-baffle thicknesses, the deck, the soil's constants, the output folder)."""

    x_key: str
    y_key: str
    x_range: tuple
    y_range: tuple
    resolution: int
    fixed: dict
    thicknesses: tuple
    deck: object
    mechanics: object
    target: Path


def map_inputs(x_key, y_key, at=(), thickness=None, rules=None, out=None, resolution=200, x_range=None,
               y_range=None, soil=None, force=False) -> MapInputs:
    """Read and check the options of ``opener-cad map``; refuse the output folder before any work."""
    from ..exporters.atomic import check_writable_target
    from .grid import check_resolution

    parameter(x_key, "--x")
    parameter(y_key, "--y")
    fixed = rg.parse_assignments(at)
    xr = rg.parse_range(x_key, x_range, "--x-range")
    yr = rg.parse_range(y_key, y_range, "--y-range")
    if "seed_baffle_thickness" in (x_key, y_key) and thickness is not None:
        raise ParameterError("--seed-baffle-thickness", thickness, "seed_baffle_thickness is on an axis of the map")
    values = rg.parse_list("seed_baffle_thickness", "16,20,24" if thickness is None else thickness,
                           "--seed-baffle-thickness")
    check_resolution(resolution)
    target = Path(out) if out is not None else Path("outputs") / f"map-{x_key}-{y_key}"
    inputs = MapInputs(x_key, y_key, xr, yr, resolution, fixed, tuple(values), _deck(rules), _mechanics(soil),
                       target)
    check_writable_target(target, force)
    return inputs


def compute_map(inputs: MapInputs):
    """The map's grid (:class:`opener_cad.space.grid.MapGrid`)."""
    from .grid import map_grid

    return map_grid(inputs.x_key, inputs.y_key, inputs.x_range, inputs.y_range, inputs.resolution, inputs.fixed,
                    "seed_baffle_thickness", inputs.thicknesses, inputs.deck, inputs.mechanics)


def map_summary(inputs: MapInputs, grid) -> dict:
    """What grid.json says of the map besides its arrays (and what the CLI prints)."""
    n = grid.feasible.shape[0]
    soil = inputs.mechanics.soil
    return {
        "x": {"key": grid.x_key, "range": list(inputs.x_range)},
        "y": {"key": grid.y_key, "range": list(inputs.y_range)},
        "resolution": inputs.resolution, "fixed": grid.fixed,
        "list": {"key": grid.list_key, "values": list(grid.list_values)},
        "deck": inputs.deck.name, "clearance_rule": grid.boundary_rule,
        "clearance_limits_mm": list(grid.clearance_limits),
        "soil": soil.provenance() if soil else None,
        "feasible_fraction": [float((grid.feasible[i] == 1).mean()) for i in range(n)],
        "undetermined": [int((grid.feasible[i] == -1).sum()) for i in range(n)],
        "rules_not_evaluated": [{"id": i, "reason": r} for i, r in grid.skipped_rules],
        "figures_layout": "figures[key][j][k] at y_values[j], x_values[k] where the figure is the same for every "
                          "value of the list, else figures[key][i][j][k] for list value i (null: not known)",
    }


def map_csv(grid) -> str:
    """grid.csv: one row per list value, y and x (opener_cad.space.grid.grid_columns)."""
    from ..exporters.tables import float_columns_csv
    from .grid import grid_columns

    return float_columns_csv(*grid_columns(grid, MAP_DIGITS), digits=MAP_DIGITS)


def map_json(grid, summary: dict) -> str:
    """grid.json: the summary, the axes, and per mapped figure and for the verdict ``feasible`` a 2-D array
    over (y, x), or one per value of the list where the figure differs between them."""
    from ..exporters.tables import json_array, json_text
    from .figures import MAP_FIGURES

    figures = {key: np.asarray(grid.figures[key]) for key, *_ in MAP_FIGURES if key in grid.figures}
    figures["feasible"] = grid.feasible
    arrays = []
    for key, v in figures.items():
        same = np.array_equal(v, np.broadcast_to(v[:1], v.shape), equal_nan=v.dtype.kind == "f")
        arrays.append(f"{json.dumps(key)}: {json_array(v[0] if same else v, MAP_DIGITS)}")
    raw = {"x_values": json_array(grid.x, MAP_DIGITS), "y_values": json_array(grid.y, MAP_DIGITS),
           "figures": "{" + ",".join(arrays) + "}"}
    return json_text(summary, raw)


def map_job(x_key, y_key, at=(), thickness=None, rules=None, out=None, resolution=200, x_range=None,
            y_range=None, soil=None, force=False) -> dict:
    """Compute the map and write it (a PNG per figure, grid.csv, grid.json) into ``out``, all or nothing."""
    from ..exporters.tables import write_folder
    from .figures import map_figures

    inputs = map_inputs(x_key, y_key, at, thickness, rules, out, resolution, x_range, y_range, soil, force)
    grid = compute_map(inputs)
    summary = map_summary(inputs, grid)
    texts = {"grid.csv": map_csv(grid), "grid.json": map_json(grid, summary)}
    files = write_folder(inputs.target, texts, map_figures(grid), force=force)
    return {"out": str(inputs.target), "grid": grid, "summary": summary, "files": files}


def parse_ranges(items) -> dict:
    """["key=low,high", ...] -> {key: (low, high)} within the allowed ranges."""
    out = {}
    for item in items or ():
        key, sep, text = str(item).partition("=")
        if not sep:
            raise ParameterError("--range", item, "expected key=LOW,HIGH such as 'disk_angle=10 deg,20 deg'")
        out[key.strip()] = rg.parse_range(key.strip(), text, "--range")
    return out


def sweep_job(samples, seed=0, ranges=(), at=(), rules=None, soil=None, out=None, force=False) -> dict:
    from ..design import FACTORS
    from ..exporters.atomic import check_output_file, write_output_file
    from ..exporters.tables import csv_text
    from .sweep import check_samples, sweep, sweep_rows

    check_samples(samples)
    given = parse_ranges(ranges)
    fixed = rg.parse_assignments(at)
    both = set(given) & set(fixed)
    if both:
        raise ParameterError("--at", sorted(both)[0], "is swept by --range; it cannot also be fixed")
    rr = given or {k: rg.PAPER_RANGES[k] for k in FACTORS if k not in fixed}
    deck = _deck(rules)
    k = _mechanics(soil)
    if out is not None:
        check_output_file(Path(out), force)
    result = sweep(samples, rr, seed, fixed, deck, k)
    if out is not None:
        header, rows = sweep_rows(result)
        write_output_file(Path(out), csv_text(header, rows), force=force)
    return {"out": None if out is None else str(out), "result": result}
