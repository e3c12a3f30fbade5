"""The Latin-hypercube sweep: N designs over given ranges, seeded; verdicts and extremes (pure data)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..design import FACTORS, PARAMETERS
from ..errors import ParameterError
from ..design_arrays import design_arrays
from .evaluate import CLOSED_FORM_MEASURES, Y1_KEY, figures_of, rule_verdicts

#: The columns of the sweep's CSV after the parameters: catalogue measure keys, then the rest.
SWEEP_FIGURES = ("clearance.seed_baffle.disk", "clearance.seed_baffle.closed_form", "furrow.eq20_width",
                 "furrow.surface_width", "furrow.bottom_width", "height.m_above_surface", "height.m_above_bottom",
                 "height.seed_outlet_above_bottom")


def check_samples(n) -> None:
    """Refuse an empty sweep (a ParameterError naming --samples)."""
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ParameterError("--samples", n, "an empty sweep: give at least one sample")


def latin_hypercube(n: int, ranges: dict, seed: int) -> dict:
    """{key: (n,) array}: one stratum per sample and key, strata shuffled independently (seeded)."""
    check_samples(n)
    rng = np.random.default_rng(seed)
    out = {}
    for key, (lo, hi) in ranges.items():
        u = (rng.permutation(n) + rng.random(n)) / n
        out[key] = lo + u * (hi - lo)
    return out


@dataclass(frozen=True)
class SweepResult:
    samples: dict  # key -> (n,)
    figures: dict  # measure key -> (n,)
    per_rule: dict  # rule id -> {"pass": k, "fail": k, "undetermined": k, "fraction": float}
    overall: dict  # {"errors": {...}, "all": {...}}
    skipped_rules: tuple
    extremes: dict  # figure -> {"min": ..., "max": ..., "argmin": row, "argmax": row}
    seed: int
    ranges: dict

    def to_dict(self) -> dict:
        return {"samples": len(next(iter(self.samples.values()))), "seed": self.seed,
                "ranges": {k: list(v) for k, v in self.ranges.items()}, "rules": self.per_rule,
                "overall": self.overall, "not_evaluated": [{"id": i, "reason": r} for i, r in self.skipped_rules],
                "extremes": self.extremes}


def _counts(v: np.ndarray) -> dict:
    n = v.size
    p, f, u = int((v == 1).sum()), int((v == 0).sum()), int((v == -1).sum())
    return {"pass": p, "fail": f, "undetermined": u, "feasible_fraction": p / n if n else float("nan")}


def sweep(n: int, ranges: dict | None = None, seed: int = 0, fixed: dict | None = None, deck=None,
          mechanics=None) -> SweepResult:
    """Draw ``n`` designs (Latin hypercube over ``ranges``, default the paper's three factors) and
    evaluate every closed form and every rule the closed forms can decide."""
    from ..rules.deck import load_deck
    from .ranges import PAPER_RANGES

    ranges = dict(ranges or {k: PAPER_RANGES[k] for k in FACTORS})
    deck = deck or load_deck()
    samples = latin_hypercube(n, ranges, seed)
    da = design_arrays({**(fixed or {}), **samples})
    figs = figures_of(da, mechanics)
    rv = rule_verdicts(deck, figs)
    per_rule = {r.id: {"severity": r.severity, "limit": r.limit_text(), **_counts(v)} for r, v in rv.evaluated}
    overall = {"errors": _counts(rv.overall(("error",))),
               "all": _counts(rv.overall(("error", "warning", "info")))}
    extremes = {}
    for key in SWEEP_FIGURES + ((Y1_KEY,) if Y1_KEY in figs else ()):
        v = np.asarray(figs[key], dtype=float)
        if np.isfinite(v).any():
            i, j = int(np.nanargmin(v)), int(np.nanargmax(v))
            extremes[key] = {"min": float(v[i]), "argmin": i, "max": float(v[j]), "argmax": j}
    samples_all = {p.key: np.asarray(da.full(p.key)) for p in PARAMETERS}
    return SweepResult(samples_all, figs, per_rule, overall, rv.skipped, extremes, seed, ranges)


def sweep_rows(result: SweepResult) -> tuple[list[str], list[list]]:
    """(header, rows): one column per parameter key (mm, deg), one per figure by its measure key."""
    figs = [k for k in SWEEP_FIGURES + (Y1_KEY,) if k in result.figures]
    header = [p.key for p in PARAMETERS] + figs + ["clearance_method", "buildable"]
    cols = [result.samples[p.key] for p in PARAMETERS] + [result.figures[k] for k in figs]
    cols += [result.figures["clearance_method"], result.figures["buildable"]]
    return header, [list(r) for r in zip(*cols)]


