"""``--study``: the fitted response surfaces of a study at the page's design, beside the paper's optimum.

A study is a folder of ``opener-cad doe bbd`` whose run table has its responses filled in (or only
such a run table, a results CSV as ``opener_cad/data/bbd_table3.csv``, the paper's Table 3). Every
complete response is fitted as ``opener-cad doe fit`` fits it; with the paper's two responses the
desirability is the paper's goals' (Y1 min, Y2 max), as ``doe optimize`` and ``doe report`` take it.
The page gets, for its design, each response's prediction and, inside the study's factor box, the
desirability (outside the box the surfaces are extrapolations, and the optimisation never goes
there: the page says so and gives no desirability); beside it the same at the paper's optimum and
at the study's own optimum.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass(frozen=True)
class StudyModel:
    source: str
    factors: tuple  # opener_cad.doe.levels.Factor
    fits: tuple  # opener_cad.doe.rsm.ResponseFit, one per complete response
    goals: tuple  # opener_cad.doe.desirability.Goal (empty without the paper's two responses)
    design_points: object  # (runs, factors) coded levels of the runs (the optimisation starts there too)
    optimum: tuple | None = None  # the study's optimum (actual levels, factor order), once found

    def optimise(self) -> tuple:
        """The study's optimum, as ``opener-cad doe optimize`` finds it (seconds of work: the server runs it
        in a process of its own, :func:`study_optimum`)."""
        from ..doe.desirability import optimize

        used = [f for f in self.fits if f.response in {g.response for g in self.goals}]
        return tuple(optimize(used, self.goals, design_points=self.design_points).best.actual)


def study_optimum(spec: str) -> tuple:
    """:meth:`StudyModel.optimise` of the study ``spec`` (for a process of its own)."""
    return load_study(spec).optimise()


def load_study(spec: str) -> StudyModel:
    """Fit the study ``spec`` (a study folder or a results CSV); its errors are the doe commands'. The
    optimum is not searched here (:meth:`StudyModel.optimise`)."""
    from ..doe.desirability import parse_goal
    from ..doe.errors import DoeError
    from ..doe.report import PAPER_GOALS, read_study
    from ..doe.results import read_results
    from ..doe.rsm import fit_results
    from ..errors import BuildFolderError

    path = Path(spec)
    if path.is_dir():
        _, results, _ = read_study(path)
    elif path.is_file():
        results = read_results(path)
    else:
        raise BuildFolderError(str(path), "not a study folder (opener-cad doe bbd) or a results CSV")
    complete = [k for k, v in results.responses.items() if not np.isnan(v).any()]
    if not complete:
        raise DoeError(f"{spec}: no response column is complete: fill in the run table from the simulations")
    fits = tuple(fit_results(results, complete))
    goals = ()
    if all(g.split("=")[0] in complete for g in PAPER_GOALS):
        goals = tuple(parse_goal(g, fits) for g in PAPER_GOALS)
    return StudyModel(str(spec), tuple(fits[0].factors), fits, goals, results.coded)


def _point(model: StudyModel, actual) -> dict:
    """Predictions (and, inside the factor box, desirabilities) at ``actual`` (factor order, mm/deg)."""
    from ..doe.desirability import desirability_at

    inside = all(f.low - 1e-9 <= a <= f.high + 1e-9 for f, a in zip(model.factors, actual))
    out = {"factors": {f.key: float(a) for f, a in zip(model.factors, actual)}, "inside": inside,
           "predictions": {fit.response: float(fit.predict_actual(np.array([actual]))[0]) for fit in model.fits}}
    if model.goals and inside:
        used = [f for f in model.fits if f.response in {g.response for g in model.goals}]
        sol = desirability_at(used, model.goals, actual)
        out["desirabilities"] = sol.desirabilities
        out["desirability"] = sol.desirability
    return out


def study_view(model: StudyModel, design) -> dict:
    """The responses at ``design``, at the paper's optimum and at the study's optimum (JSON data)."""
    from ..space.figures import PAPER_OPTIMUM

    values = design.values()
    out = {"source": model.source,
           "factors": [{"key": f.key, "label": f.label, "unit": f.unit, "low": f.low, "high": f.high}
                       for f in model.factors],
           "responses": [fit.response for fit in model.fits],
           "goals": [f"{g.response}={g.kind}" for g in model.goals],
           "current": _point(model, [values[f.key] for f in model.factors])}
    if all(f.key in PAPER_OPTIMUM for f in model.factors):
        out["paper_optimum"] = _point(model, [PAPER_OPTIMUM[f.key] for f in model.factors])
    if model.optimum is not None:
        out["study_optimum"] = _point(model, list(model.optimum))
    elif model.goals:
        out["study_optimum"] = "searching"
    return out
