"""A study folder: the run table (CSV), its plan (doe.json) and one folder per run.

``run_table.csv`` has, per run: ``run``, ``std_order``, the coded levels
(``D_coded`` ...), the actual levels with their unit in the header (``D_mm`` ...),
the run's ``folder`` and empty response columns for the simulation results.
``doe.json`` records the plan (factors, levels, centre points, order, seed).

Writing into a folder that already holds a study resumes it when the plan is the
same: the run table is kept as it is (with whatever responses were filled in) and
only missing runs are built. A different plan, or a folder holding something
else, is refused unless ``force``, which writes a fresh run table.
"""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path
from typing import Sequence

from ..errors import OutputError
from .bbd import Run
from .errors import StudyExistsError
from .levels import Levels

RUN_TABLE = "run_table.csv"
PLAN_FILE = "doe.json"
#: The paper's two responses: furrow resistance Y1 in N, furrow-depth stability Y2 in %.
DEFAULT_RESPONSES = ("Y1_resistance_N", "Y2_stability_pct")


def plan(levels: Levels, runs: Sequence[Run], center_points: int, randomize: bool, seed: int | None,
         mesh_deflection: float | None = None) -> dict:
    """The plan of a study; ``mesh_deflection`` (mm) when the runs are built with one of their own
    (``doe bbd --tolerance``), so that resuming with another is refused."""
    out = {"design": "Box-Behnken", "levels": levels.to_dict(),
           "fixed": {k: v for k, v in levels.base.values().items()
                     if k not in levels.keys},
           "center_points": center_points, "randomize": randomize, "seed": seed,
           "order": [r.std_order for r in runs]}
    if mesh_deflection is not None:
        out["mesh_deflection_mm"] = mesh_deflection
    return out


def run_table_text(levels: Levels, runs: Sequence[Run], responses: Sequence[str]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    fs = levels.factors
    w.writerow(["run", "std_order"] + [f"{f.symbol}_coded" for f in fs] + [f.column for f in fs]
               + ["folder"] + list(responses))
    for r in runs:
        w.writerow([r.run, r.std_order] + [f"{c:g}" for c in r.coded] + [f"{a:.10g}" for a in r.actual]
                   + [r.name] + [""] * len(responses))
    return buf.getvalue()


def prepare(out_dir: Path, levels: Levels, runs: Sequence[Run], responses: Sequence[str], the_plan: dict,
            force: bool = False) -> str:
    """Create or resume the study folder; returns 'created', 'resumed' or 'replaced'."""
    from ..exporters.atomic import write_into_folder

    out_dir = Path(out_dir)
    if len(set(responses)) != len(responses) or not responses:
        from .errors import DoeError

        raise DoeError("response names must be given once each, at least one")
    state = "created"
    if out_dir.exists():
        if not out_dir.is_dir():
            raise OutputError(str(out_dir), "it is a file, not a folder")
        plan_path = out_dir / PLAN_FILE
        if plan_path.is_file() and (out_dir / RUN_TABLE).is_file():
            try:
                old = json.loads(plan_path.read_text(encoding="utf-8"))
            except (OSError, ValueError):
                old = None
            if old == json.loads(json.dumps(the_plan)) and not force:
                return "resumed"
            if not force:
                raise StudyExistsError(str(out_dir), "it holds a study with a different plan (factors, "
                                       "levels, centre points, order or fixed values)")
            state = "replaced"
        elif any(out_dir.iterdir()):
            if not force:
                raise StudyExistsError(str(out_dir), f"it holds files but no study ({RUN_TABLE} and {PLAN_FILE})")
            state = "replaced"
    write_into_folder(out_dir, {PLAN_FILE: json.dumps(the_plan, indent=2) + "\n",
                                RUN_TABLE: run_table_text(levels, runs, responses)})
    return state


def saved_seed(out_dir: Path) -> int | None:
    """The seed of a randomised study already in ``out_dir`` (to resume it), else None."""
    try:
        old = json.loads((Path(out_dir) / PLAN_FILE).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return old.get("seed") if old.get("randomize") else None
