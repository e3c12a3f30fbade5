"""A 2-run study built for the real `dem run` (LIGGGHTS), shared by the study tests that run the engine.

Runs 1 and 2 of Table 2's design (D 400 mm, φ 10°, β 65° and D 400 mm, φ 15°, β 55°) as a study
folder of their own (``doe.json`` and ``run_table.csv`` of 2 runs) with both runs built with 0.5 mm
meshes, made once
per test session and copied for each test; the DEM options (:data:`TINY`) put every run in the tiny
bin of `dem run`, and the tests give every run one bed cache per session, so that a bed is made once.
"""

from __future__ import annotations

import json
from pathlib import Path


#: every `dem run` of these tests: the tiny bin (550 x 150 x 80 mm) filled with 20 mm spheres (about 750,
#: against 6 600 of 10 mm): a pass takes about 11 s on one process instead of about 4 min (measured on
#: this 2-core machine while it was shared). What these tests check is the study's plumbing with the
#: real engine (the responses reach the table, a killed run is redone, srun starts the engine), not
#: the soil's physics, which issue 9's tests and docs/open-study.md measure with 10 mm spheres.
TINY = ("--bin", "tiny", "--particle-diameter", "20 mm")
#: the runs' meshes, as the open study builds them (the DEM's moving meshes cost half of the default's)
MESH_DEFLECTION_MM = 0.5


def make_two_run_study(folder: Path) -> Path:
    """The study folder of runs 1 and 2, both built (as `doe bbd` builds a run)."""
    from opener_cad.doe import study
    from opener_cad.doe.batch import build_runs, builder_for
    from opener_cad.doe.bbd import make_runs
    from opener_cad.doe.levels import TABLE2

    runs = make_runs(TABLE2)[:2]
    study.prepare(folder, TABLE2, runs, study.DEFAULT_RESPONSES,
                  study.plan(TABLE2, runs, 0, False, None, MESH_DEFLECTION_MM))
    designs = [(r.name, TABLE2.design(dict(zip(TABLE2.keys, r.actual)), r.name)) for r in runs]
    outcomes = build_runs(designs, folder, builder=builder_for(MESH_DEFLECTION_MM), workers=1)
    assert [o.status for o in outcomes] == ["built", "built"], [o.error for o in outcomes]
    for r in runs:  # built as `doe bbd --tolerance "0.5 mm"` builds them
        report = json.loads((folder / r.name / "report.json").read_text())
        assert report["tolerances"]["mesh_deflection_mm"] == MESH_DEFLECTION_MM
    return folder


def results_of(study: Path) -> dict[int, dict]:
    """Each run's published result.json, read here with json (not by the code under test)."""
    out = {}
    for n in (1, 2):
        found = list((study / f"run_{n:02d}" / "dem").glob("*/result.json"))
        assert len(found) <= 1, found
        if found:
            out[n] = json.loads(found[0].read_text())
    return out
