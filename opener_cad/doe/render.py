"""Text, JSON and Markdown renderings of fits and optima. Returns strings; never prints.

Numbers are printed the way Design-Expert prints them (and the paper copies):
magnitudes of 1 or more with two decimals, smaller ones with four significant
digits, p-values with four decimals or "< 0.0001", ties rounded away from zero.
"""

from __future__ import annotations

import json
import math
from decimal import ROUND_HALF_UP, Decimal
from typing import Any, Sequence

from .desirability import ONE
from .rsm import LETTERS, ResponseFit

FORMATS = ("text", "json", "md")


def de_number(x: float | None, signed: bool = False) -> str:
    """Design-Expert's style: 26831.17, 0.1120, -0.7088; '-' for None."""
    if x is None:
        return "-"
    if not math.isfinite(x):
        return "inf" if x > 0 else ("-inf" if x < 0 else "nan")
    if x == 0:
        decimals = 2
    else:
        mag = math.floor(math.log10(abs(x)))
        decimals = 2 if abs(x) >= 1 else 3 - mag
    text = _round_half_up(x, decimals)
    if signed and not text.startswith("-"):
        text = "+" + text
    return text


def _round_half_up(x: float, decimals: int) -> str:
    # first to 10 significant digits, so that 0.20024999999999998 (binary noise) counts as 0.20025
    d = Decimal(f"{x:.10g}")
    q = Decimal(1).scaleb(-decimals)
    return f"{d.quantize(q, rounding=ROUND_HALF_UP):f}"


def de_p(p: float | None) -> str:
    if p is None:
        return "-"
    return "< 0.0001" if p < 0.0001 else _round_half_up(p, 4)


def _source_label(fit: ResponseFit, source: str) -> str:
    """'A-D' for a factor's own term, the source otherwise."""
    labels = [f.label for f in fit.factors]
    if source in labels:
        return f"{LETTERS[labels.index(source)]}-{source}"
    return source


def _significance(source: str, p: float | None) -> str:
    if p is None:
        return ""
    if source == "Lack of Fit":
        return "not significant" if p >= 0.05 else "significant"
    if source == "Model":
        return "significant" if p < 0.05 else "not significant"
    return ""


# ---------------------------------------------------------------- equations
def coded_equation(fit: ResponseFit, name: str | None = None) -> str:
    """``Y = +391.22 +18.27 D ... +29.17 β²`` (coded factors, eq. 24's form)."""
    parts = [f"{name or fit.response} ="]
    for c in fit.coefficient_table:
        value = de_number(c.estimate, signed=True)
        parts.append(value if c.term == "Intercept" else f"{value} {c.label}")
    return " ".join(parts)


def actual_equation(fit: ResponseFit, name: str | None = None, digits: int = 6) -> str:
    """The same model in actual units (factors in mm and deg)."""
    labels = [f.label for f in fit.factors]
    parts = [f"{name or fit.response} ="]
    for t, a in zip(fit.terms, fit.actual_coefficients):
        value = f"{a:+.{digits}g}"
        parts.append(value if t.degree == 0 else f"{value} {t.name(labels, sep='·')}")
    return " ".join(parts)


def _factor_units(fit: ResponseFit) -> str:
    return ", ".join(f"{f.label} in {f.unit}" for f in fit.factors)


# ---------------------------------------------------------------- fit: dict
def fit_to_dict(fit: ResponseFit) -> dict[str, Any]:
    s = fit.stats
    return {
        "response": fit.response,
        "model": "full quadratic in coded factors",
        "runs": fit.n_runs,
        "factors": [{"letter": LETTERS[i], "key": f.key, "symbol": f.label, "unit": f.unit,
                     "low": f.low, "centre": f.center, "high": f.high}
                    for i, f in enumerate(fit.factors)],
        "anova": [{"source": r.source, "sum_of_squares": r.ss, "df": r.df, "mean_square": r.ms,
                   "f_value": r.f, "p_value": r.p} for r in fit.anova],
        "fit_statistics": {"std_dev": s.std_dev, "mean": s.mean, "cv_percent": s.cv_percent,
                           "r2": s.r2, "adjusted_r2": s.adj_r2, "predicted_r2": s.pred_r2,
                           "adequate_precision": s.adeq_precision, "press": s.press},
        "coefficients": [{"term": c.term, "label": c.label, "estimate": c.estimate, "std_error": c.se,
                          "ci95_low": c.ci_low, "ci95_high": c.ci_high, "vif": c.vif}
                         for c in fit.coefficient_table],
        "coded_equation": coded_equation(fit),
        "actual_equation": {"text": actual_equation(fit, digits=10), "units": _factor_units(fit),
                            "coefficients": [{"term": t.name([f.symbol for f in fit.factors], sep="*"),
                                              "value": float(a)}
                                             for t, a in zip(fit.terms, fit.actual_coefficients)]},
    }


# ---------------------------------------------------------------- fit: text / markdown
def _anova_rows(fit: ResponseFit) -> list[list[str]]:
    rows = []
    for r in fit.anova:
        rows.append([_source_label(fit, r.source), de_number(r.ss), str(r.df), de_number(r.ms),
                     de_number(r.f), de_p(r.p), _significance(r.source, r.p)])
    return rows


def _coef_rows(fit: ResponseFit) -> list[list[str]]:
    return [[c.term if c.term == "Intercept" else f"{c.term}-{c.label}" if len(c.term) == 1 else c.label,
             de_number(c.estimate), "1", de_number(c.se), de_number(c.ci_low), de_number(c.ci_high),
             "-" if c.vif is None else de_number(c.vif)] for c in fit.coefficient_table]


def _stat_rows(fit: ResponseFit) -> list[list[str]]:
    s = fit.stats
    return [["Std. Dev.", de_number(s.std_dev)], ["Mean", de_number(s.mean)],
            ["C.V. %", de_number(s.cv_percent)], ["R²", f"{s.r2:.4f}"],
            ["Adjusted R²", f"{s.adj_r2:.4f}"], ["Predicted R²", f"{s.pred_r2:.4f}"],
            ["Adeq Precision", f"{s.adeq_precision:.4f}"], ["PRESS", de_number(s.press)]]


ANOVA_HEADER = ["Source", "Sum of Squares", "df", "Mean Square", "F-value", "p-value", ""]
COEF_HEADER = ["Factor", "Coefficient Estimate", "df", "Standard Error", "95% CI Low", "95% CI High", "VIF"]


def _text_table(header: Sequence[str], rows: Sequence[Sequence[str]], left: int = 1) -> str:
    widths = [max(len(str(x)) for x in col) for col in zip(header, *rows)]
    out = []
    for row in [header, *rows]:
        cells = [str(c).ljust(w) if i < left or i == len(row) - 1 and not str(c)[:1].isdigit()
                 else str(c).rjust(w) for i, (c, w) in enumerate(zip(row, widths))]
        out.append("  ".join(cells).rstrip())
    return "\n".join(out)


def _md_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(h or " " for h in header) + " |",
             "|" + "|".join("---" if i == 0 else "---:" for i in range(len(header))) + "|"]
    lines += ["| " + " | ".join(c or " " for c in row) + " |" for row in rows]
    return "\n".join(lines)


def _fit_notes(fit: ResponseFit) -> list[str]:
    notes = []
    pred, adj = fit.stats.pred_r2, fit.stats.adj_r2
    if adj - pred > 0.2:
        notes.append(f"Predicted R² ({pred:.4f}) is not within 0.2 of adjusted R² ({adj:.4f}) "
                     "(Design-Expert's rule of thumb): the model may predict new runs less well than it fits.")
    if fit.stats.adeq_precision < 4:
        notes.append("Adequate precision below 4: inadequate signal-to-noise.")
    return notes


def render_fits(fits: Sequence[ResponseFit], fmt: str = "text") -> str:
    """All fits as one document in ``fmt`` ('text', 'json' or 'md')."""
    if fmt == "json":
        return json.dumps(_finite({"fits": [fit_to_dict(f) for f in fits]}), indent=2, allow_nan=False,
                          default=_json_default)
    blocks = []
    for fit in fits:
        title = f"Response {fit.response}: full quadratic model in coded factors, {fit.n_runs} runs"
        coding = "; ".join(f"{LETTERS[i]} = {f.label} ({f.key}): -1 = {f.low:g} {f.unit}, "
                           f"+1 = {f.high:g} {f.unit}" for i, f in enumerate(fit.factors))
        if fmt == "md":
            parts = [f"## {title}", "", f"Coding: {coding}.", "",
                     "### ANOVA (Type III partial sums of squares)", "", _md_table(ANOVA_HEADER, _anova_rows(fit)),
                     "", "### Fit statistics", "", _md_table(["Statistic", "Value"], _stat_rows(fit)),
                     "", "### Coefficients (coded factors)", "", _md_table(COEF_HEADER, _coef_rows(fit)),
                     "", "### Regression equations", "",
                     f"Coded factors: `{coded_equation(fit)}`", "",
                     f"Actual factors ({_factor_units(fit)}): `{actual_equation(fit)}`"]
            parts += [f"\n> {n}" for n in _fit_notes(fit)]
        else:
            parts = [title, "=" * len(title), f"Coding: {coding}", "",
                     "ANOVA (Type III partial sums of squares)", _text_table(ANOVA_HEADER, _anova_rows(fit)),
                     "", "Fit statistics", _text_table(["", ""], _stat_rows(fit)), "",
                     "Coefficients in terms of coded factors", _text_table(COEF_HEADER, _coef_rows(fit)), "",
                     "Final equation in terms of coded factors:", "  " + coded_equation(fit), "",
                     f"Final equation in terms of actual factors ({_factor_units(fit)}):",
                     "  " + actual_equation(fit)]
            parts += [f"Note: {n}" for n in _fit_notes(fit)]
        blocks.append("\n".join(parts))
    return ("\n\n" if fmt == "md" else "\n\n\n").join(blocks) + "\n"


def _finite(obj):
    """JSON has no infinity: an infinite F (zero residual) or NaN becomes null."""
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def _json_default(obj):
    import numpy as np

    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"not JSON serialisable: {type(obj).__name__}")


# ---------------------------------------------------------------- optimum
def optimum_to_dict(opt, paper_point=None) -> dict[str, Any]:
    def sol(s):
        return {"desirability": s.desirability,
                "factors": {f.key: {"value": v, "unit": f.unit, "coded": c}
                            for f, v, c in zip(opt.factors, s.actual, s.coded)},
                "predictions": s.predictions, "desirabilities": s.desirabilities}

    out = {"goals": [{"response": g.response, "goal": g.kind, "lower_limit": g.low, "upper_limit": g.high,
                      "weight": g.weight, "importance": g.importance} for g in opt.goals],
           "starting_points": opt.starts, "seed": opt.seed,
           "solutions": [sol(s) for s in opt.solutions],
           "chosen": sol(opt.best),
           "region": None}
    if opt.region is not None:
        r = opt.region
        out["region"] = {"desirability": 1.0,
                         "bounds": {f.key: {"low": r.bounds[f.key][0], "high": r.bounds[f.key][1], "unit": f.unit}
                                    for f in opt.factors},
                         "fraction_of_factor_box": r.fraction, "samples": r.samples,
                         "condition": {g.response: f"{'<=' if g.kind == 'min' else '>='} {g.full_limit:.10g}"
                                       for g in opt.goals},
                         "representative": sol(r.representative)}
    return out


def _sol_rows(opt, sols) -> list[list[str]]:
    rows = []
    for n, s in enumerate(sols, start=1):
        rows.append([str(n)] + [f"{v:.4g}" for v in s.actual]
                    + [f"{s.predictions[g.response]:.6g}" for g in opt.goals] + [f"{s.desirability:.3f}"])
    return rows


def render_optimum(opt, fmt: str = "text") -> str:
    """The optimisation's result in ``fmt`` ('text', 'json' or 'md')."""
    if fmt == "json":
        return json.dumps(_finite(optimum_to_dict(opt)), indent=2, allow_nan=False,
                          default=_json_default) + "\n"
    md = fmt == "md"
    header = ["#"] + [f"{f.label} [{f.unit}]" for f in opt.factors] + [g.response for g in opt.goals] + ["desirability"]
    table = _md_table if md else _text_table
    goal_text = "; ".join(
        f"{g.response}: {'minimise' if g.kind == 'min' else 'maximise'}, d from 0 at "
        f"{(g.high if g.kind == 'min' else g.low):.6g} to 1 at {g.full_limit:.6g} (weight {g.weight:g}, "
        f"importance {g.importance})" for g in opt.goals)
    ranges = ", ".join(f"{f.low:g} <= {f.label} <= {f.high:g} {f.unit}" for f in opt.factors)
    lines = [("## " if md else "") + "Desirability optimisation (Derringer-Suich, Design-Expert defaults)", "",
             f"Goals: {goal_text}.", f"Factors in range: {ranges}.",
             f"{opt.starts} starting points (seed {opt.seed}); the geometric mean D of the individual "
             "desirabilities is maximised.", ""]
    r = opt.region
    if r is not None:
        cond = " and ".join(f"{g.response} {'<=' if g.kind == 'min' else '>='} {g.full_limit:.6g}"
                            for g in opt.goals)
        lines += [("### " if md else "") + "Desirability 1 over a region, not at one point", "",
                  f"D = 1 wherever the model predicts {cond}. That region fills {100 * r.fraction:.2f} % "
                  f"of the factor box ({r.samples} quasi-random samples); every point in it is an equally "
                  "good answer to these goals. Its bounds (the smallest box around it):", ""]
        rows = [[f"{f.label} ({f.key})", f"{r.bounds[f.key][0]:.4g}", f"{r.bounds[f.key][1]:.4g}", f.unit]
                for f in opt.factors]
        lines += [table(["factor", "low", "high", "unit"], rows), ""]
        s = r.representative
        pt = ", ".join(f"{f.label} = {v:.4g} {f.unit}" for f, v in zip(opt.factors, s.actual))
        pr = ", ".join(f"{k} = {v:.6g}" for k, v in s.predictions.items())
        lines += [f"Chosen point (deepest inside the region, the largest margin to every limit): {pt}; "
                  f"predicted {pr}.", ""]
        lines += [("### " if md else "") + "Some of the solutions found (all with D = 1)", ""]
        shown = [s for s in opt.solutions if s.desirability >= ONE]
    else:
        lines += [("### " if md else "") + "Solutions, best first", ""]
        shown = list(opt.solutions)
    lines.append(table(header, _sol_rows(opt, shown)))
    return "\n".join(lines) + "\n"
