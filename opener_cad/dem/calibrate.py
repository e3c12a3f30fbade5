"""``dem calibrate``: the soil-soil cohesion energy density k fitted so that DEM runs hit a target Y1.

One constant, one target: Y1 grows monotonically with k (measured: Y1 - Y0 ~ k^2.4, docs/dem.md),
so a one-dimensional root finder on log k suffices. Each evaluation is a ``dem run`` of the target
design with the trial k (:func:`calibrate` takes it as a function). The steps (:func:`next_k`):

- from one point: the power law with the measured exponent ``EXPONENT``: k1 = k0 (Y* / Y1(k0))^(1/2.4);
- from two or more: the secant of ln Y1 against ln k through the two latest points (its slope kept
  within [0.5, 6], else the measured exponent), a step of at most a factor 2 either way.

It stops when |Y1 - Y*| is within the acceptance (by default the larger of 1 % of Y* and the
evaluation's own batch-means standard error: closer than its own noise means nothing) or after
``max_evaluations``; the last evaluation within acceptance is the result (else the closest).

The targets are runs of the paper's Table 3 (the shipped CSV): all must be one design (the default
is the centre point, runs 3, 8, 9, 10 and 14: D 360 mm, phi 15 deg, beta 65 deg, Y1 mean 391.2 N).
:func:`soil_file_text` writes the calibrated soil file: the original text with k's line replaced
(``calibrated = true``) and a ``[dem.calibration]`` table with the targets, the settings, the date
and every evaluation.
"""

from __future__ import annotations

import csv
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

from ..errors import ParameterError
from .soilmodel import CALIBRATED_KEY

EXPONENT = 2.4
CENTRE_RUNS = (3, 8, 9, 10, 14)
SLOPE_LIMITS = (0.5, 6.0)
MAX_STEP = 2.0


@dataclass(frozen=True)
class Evaluation:
    k: float  # J/m^3
    y1: float  # N
    se: float  # N
    run: str  # the run folder
    wall_s: float
    cpu_s: float


@dataclass(frozen=True)
class Target:
    runs: tuple
    factors: dict  # parameter key -> value (mm, deg)
    y1: float  # N
    text: str


def table3_file() -> Path:
    from importlib.resources import files

    return Path(str(files("opener_cad") / "data" / "bbd_table3.csv"))


def table3_target(runs: Sequence[int], y1: float | None = None) -> Target:
    """The target of Table 3 ``runs`` (one design; Y1 = the mean of theirs, or ``y1``)."""
    with open(table3_file(), newline="") as fh:
        rows = {int(r["run"]): r for r in csv.DictReader(fh)}
    bad = [r for r in runs if r not in rows]
    if not runs or bad:
        raise ParameterError("runs", ",".join(map(str, runs)), f"must be run numbers of Table 3 (1-{len(rows)})")
    designs = {(float(rows[r]["D_mm"]), float(rows[r]["phi_deg"]), float(rows[r]["beta_deg"])) for r in runs}
    if len(designs) != 1:
        raise ParameterError("runs", ",".join(map(str, runs)), "must all be one design (one D, phi, beta): "
                             "this calibration fits one constant on one design")
    (dd, phi, beta), = designs
    mean = sum(float(rows[r]["Y1_resistance_N"]) for r in runs) / len(runs)
    value = mean if y1 is None else y1
    text = (f"Y1 = {value:.1f} N: " + (f"mean of Table 3 runs {', '.join(map(str, runs))}" if y1 is None else
                                       f"given (Table 3 runs {', '.join(map(str, runs))} give {mean:.1f} N)")
            + f"; D {dd:g} mm, phi {phi:g} deg, beta {beta:g} deg")
    return Target(tuple(runs), {"disk_diameter": dd, "disk_angle": phi, "convergence_angle": beta}, value, text)


def next_k(history: Sequence[Evaluation], target: float) -> float:
    """The next trial k (module docstring)."""
    last = history[-1]
    slope = EXPONENT
    if len(history) >= 2:
        a, b = history[-2], history[-1]
        if a.k != b.k and a.y1 > 0 and b.y1 > 0:
            s = (math.log(b.y1) - math.log(a.y1)) / (math.log(b.k) - math.log(a.k))
            if SLOPE_LIMITS[0] <= s <= SLOPE_LIMITS[1]:
                slope = s
    if last.y1 <= 0:
        return rounded(last.k * MAX_STEP)
    factor = (target / last.y1) ** (1.0 / slope)
    return rounded(last.k * min(max(factor, 1 / MAX_STEP), MAX_STEP))


def rounded(k: float) -> float:
    """k to the 4 significant digits the soil file writes: the k evaluated is the k written."""
    return float(f"{k:.4g}")


def calibrate(evaluate: Callable[[float], Evaluation], k0: float, target: float, accept: float | None,
              max_evaluations: int) -> tuple[list[Evaluation], Evaluation, bool]:
    """(history, chosen evaluation, converged): evaluations from ``k0`` until |Y1 - target| <= acceptance."""
    if max_evaluations < 1:
        raise ParameterError("max_evaluations", max_evaluations, "must be at least 1")
    history: list[Evaluation] = []
    k = rounded(k0)
    for _ in range(max_evaluations):
        e = evaluate(k)
        history.append(e)
        if abs(e.y1 - target) <= acceptance(e, target, accept):
            return history, e, True
        k = next_k(history, target)
    best = min(history, key=lambda e: abs(e.y1 - target))
    return history, best, False


def acceptance(e: Evaluation, target: float, accept: float | None) -> float:
    return accept if accept is not None else max(0.01 * target, e.se if math.isfinite(e.se) else 0.0)


def _toml_str(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def soil_file_text(original: str, chosen: Evaluation, history: Sequence[Evaluation], target: Target,
                   converged: bool, settings: dict, date: str, command: str, name: str | None = None) -> str:
    """The calibrated soil file (module docstring)."""
    lines = original.splitlines()
    out, in_cal, seen_dem = [], False, False
    key_line = (f"{CALIBRATED_KEY} = {{ value = \"{chosen.k:.4g} J/m^3\", calibrated = {str(converged).lower()}, "
                f"source = {_toml_str(f'calibrated by opener-cad dem calibrate on {date}: {target.text}; ' + (f'Y1 = {chosen.y1:.1f} ± {chosen.se:.1f} N' if converged else f'NOT converged, closest Y1 = {chosen.y1:.1f} N') + '; see [dem.calibration]')} }}")
    section = None
    for line in lines:
        header = re.match(r"^\s*\[([^\]]+)\]", line)
        if header:
            section = header.group(1).strip()
            in_cal = section == "dem.calibration"
            seen_dem = seen_dem or section == "dem"
            if in_cal:
                continue
        if in_cal:
            continue
        if name is not None and section is None and re.match(r"^\s*name\s*=", line):
            line = f"name = {_toml_str(name)}"
        if section == "dem" and re.match(rf"^\s*{CALIBRATED_KEY}\s*=", line):
            line = key_line
        out.append(line)
    while out and not out[-1].strip():
        out.pop()
    cal = ["", "[dem.calibration]   # written by opener-cad dem calibrate",
           f"calibrated = [{_toml_str(CALIBRATED_KEY)}]",
           f"target = {_toml_str(target.text)}",
           f"target_runs = [{', '.join(str(r) for r in target.runs)}]",
           f"target_Y1 = \"{target.y1:.2f} N\"",
           f"converged = {str(converged).lower()}",
           f"result_Y1 = \"{chosen.y1:.1f} N\"", f"result_Y1_se = \"{chosen.se:.1f} N\"",
           f"date = {_toml_str(date)}", f"command = {_toml_str(command)}",
           "settings = { " + ", ".join(f"{k} = {_toml_str(str(v))}" for k, v in settings.items()) + " }",
           "history = ["]
    for e in history:
        cal.append(f"  {{ k = \"{e.k:.4g} J/m^3\", Y1 = \"{e.y1:.1f} N\", Y1_se = \"{e.se:.1f} N\", "
                   f"wall = \"{e.wall_s:.0f} s\", cpu = \"{e.cpu_s:.0f} s\", run = {_toml_str(e.run)} }},")
    cal.append("]")
    return "\n".join(out + cal) + "\n"
